"""The judge of each sample: whether the run stops here, and why (a contact of the exact
footprints or a collision the world reported, the last waypoint switched, or the ego
standing still where it cannot go on). It sits outside the controller: nothing here feeds
back into the FMU."""

from __future__ import annotations

import math
from collections import deque
from typing import Any

from .. import road
from ..scenario import Scenario
from ..world import Obstacle
from .contacts import Contact, ContactJudge
from .inputs import nearest_obstacles
from .stages import RISK_KINDS, ControllerOut, Pose, Trace

BLOCKED_PROGRESS = 0.5  # m: less than this in [failsafe] blocked_after, held, is blocked
STANDING = 0.1  # m/s: slower is standing (the FMU's rule for what moves)
HELD_MODES = (3, 4, 5)  # stop, failsafe, emergency


class BlockedWatch:
    """The last blocked_after seconds: where the ego was, and whether it was held (a stop,
    the fail-safe or emergency braking) in that sample. Stuck: the window is full, held in
    at least half of it, and less than BLOCKED_PROGRESS from where it began."""

    def __init__(self, samples: int):
        self.n = samples
        self.recent: deque[tuple[float, float, bool]] = deque(maxlen=samples)
        self.held = 0  # held samples in recent

    def stuck(self, x: float, y: float, held: bool) -> bool:
        if len(self.recent) == self.n:
            self.held -= self.recent[0][2]  # the sample leaving the window
        self.recent.append((x, y, held))
        self.held += held
        return (len(self.recent) == self.n and 2 * self.held >= self.n
                and math.hypot(x - self.recent[0][0], y - self.recent[0][1]) < BLOCKED_PROGRESS)


class Judge:
    """The judge of a run's samples: the exact contact judge, the samples the ego stands
    inside a junction on its route, and the blocked window."""

    def __init__(self, scn: Scenario, junctions: list[list[tuple[float, float]]]):
        from shapely import Polygon, prepare

        self.scn = scn
        self.contacts = ContactJudge(scn.vehicle)
        self.watch = BlockedWatch(max(1, int(round(scn.failsafe.blocked_after / scn.dt))))
        self.junctions = [Polygon(j) for j in junctions]
        for j in self.junctions:
            prepare(j)

    def touching(self, pose: Pose, obs: list[Obstacle], speed: float, trace: Trace
                 ) -> list[Contact]:
        """The obstacles whose exact footprint overlaps the ego's this sample; a sample
        standing (below 0.1 m/s) with the footprint inside a junction is counted."""
        if speed < STANDING and self.junctions:
            fp = road.footprint(self.scn.vehicle, pose[0], pose[1], pose[2])
            trace.stopped_in_junction += any(j.intersects(fp) for j in self.junctions)
        return self.contacts.contacts(pose, obs)

    def sample(self, out: ControllerOut, ev: Any, hits: list[Contact], obs: list[Obstacle],
               pose: Pose, k: int, t: float, trace: Trace) -> bool:
        """The sample's contacts (``hits``), the world's collisions and teleports into the
        events; True when the run stops at this sample (``collision``, ``done``,
        ``unverified`` or ``blocked``, in that order)."""
        if self._collided(ev, hits, pose, k, t, trace):
            return True
        if out.done:
            trace.finish = t
            return trace.stop("done", None, None)
        # the FMU will not drive on an unverified segment
        unverified = out.V == 0.0 and out.reach_status == 2 and out.mode == 0
        held = out.mode in HELD_MODES or unverified
        if not self.watch.stuck(pose[0], pose[1], held):
            return False
        return _held(self.scn, out, obs, pose, k, t, unverified, trace)

    def _collided(self, ev: Any, hits: list[Contact], pose: Pose, k: int, t: float,
                  trace: Trace) -> bool:
        """A contact of the exact footprints, or a collision the world reported: either
        stops the run (``collision``), whatever the other says."""
        for c in hits:
            trace.events.append({"step": k, "t": t, "event": "contact", "with": c.other,
                                 "overlap_m2": c.area, "ego": [pose[0], pose[1], pose[2]],
                                 "other": list(c.pose)})
        for c in ev.collisions:
            trace.events.append({"step": k, "t": t, "event": "collision", "with": c})
        for tp in ev.teleports:
            trace.events.append({"step": k, "t": t, "event": "teleport", "vehicle": tp})
        if not hits and not ev.collisions:
            return False
        why = [f"contact with {c.other} (the exact footprints overlap, {c.area:.3g} m^2)"
               for c in hits]
        if ev.collisions:
            why.append(f"collision with {', '.join(ev.collisions)} reported by the world")
        return trace.stop("collision", f"{'; '.join(why)} at t = {t:.2f} s", None)


def _held(scn: Scenario, out: ControllerOut, obs: list[Obstacle], pose: Pose, k: int,
          t: float, unverified: bool, trace: Trace) -> bool:
    """The run stops where the ego is stuck: ``unverified`` when the FMU will not drive an
    unverified segment, else ``blocked``, naming what held it."""
    wait = scn.failsafe.blocked_after
    if unverified:
        return trace.stop(
            "unverified",
            f"standing still for {wait:g} s at t = {t:.2f} s: the segment to waypoint "
            f"{out.target} ({scn.waypoints[out.target].name}) is not verified, and "
            "NSbSWR.fmu does not drive an unverified segment (fmu.log says why)",
            {"step": k, "t": t, "event": "unverified", "target": out.target})
    near_obs = nearest_obstacles(obs, pose[0], pose[1])
    slot = out.fs_slot if out.fs_slot >= 0 else out.avoid_slot  # met, or not verified around
    who = (near_obs[slot].id if 0 <= slot < len(near_obs)
           else f"the {RISK_KINDS[out.fs_kind]} border" if out.fs_kind else "the road")
    return trace.stop(
        "blocked",
        f"no progress for {wait:g} s at t = {t:.2f} s (held by the fail-safe or a stop): no "
        f"verified way on past {who} (the fail-safe's last check met "
        f"{RISK_KINDS[out.fs_kind] or 'nothing'})",
        {"step": k, "t": t, "event": "blocked", "by": who})
