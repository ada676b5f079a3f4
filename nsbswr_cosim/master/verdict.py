"""The verdict on a run, from its summary: what batch and run judge a run by (any stop but
``done``, a collision by either judge, the scenario's ``[expected]`` waypoints and finish
time missed). The closing files carry it, so a summary says whether its run passed."""

from __future__ import annotations

from typing import Any

from .. import scenario


def judge(scn: scenario.Scenario, summary: dict[str, Any]) -> str:
    """Why a run's summary fails its scenario's expectations ("" when it passes): any stop
    other than ``done``, a collision, or ``[expected]`` waypoints / finish time missed."""
    why = []
    extra = summary.get("extra", {})
    if summary["stop_reason"] != "done":
        why.append(f"stopped by {summary['stop_reason']}"
                   + (f" ({summary['error']})" if summary.get("error") else ""))
    if extra.get("collisions", 0):
        why.append(f"{extra['collisions']} collision(s): {extra.get('contacts', 0)} by the "
                   f"exact footprints, {extra.get('sumo_collisions', 0)} reported by SUMO")
    exp = scn.expected
    if exp.waypoints_reached is not None and summary["switches"] != exp.waypoints_reached:
        why.append(f"expected {exp.waypoints_reached} waypoints, reached {summary['switches']}")
    t = summary.get("finish_time")
    if t is not None and exp.time_min is not None and t < exp.time_min:
        why.append(f"finish time {t} below the expected minimum {exp.time_min} s")
    if t is not None and exp.time_max is not None and t > exp.time_max:
        why.append(f"finish time {t} above the expected maximum {exp.time_max} s")
    return "; ".join(why)
