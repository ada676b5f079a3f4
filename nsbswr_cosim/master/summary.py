"""What a run did (:class:`RunResult`, summary.json) and its closing files: reach.json,
events.json, and summary.json last and atomically, with the digests of the logs it
describes (a summary whose logs do not match is not a finished run)."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..logs import file_digest
from ..road import RoadGeometry
from ..scenario import Scenario
from ..world import World
from .clearances import clearances
from .stages import Trace
from .verdict import judge


@dataclass
class RunResult:
    """What a run did; also written as summary.json."""

    scenario: str
    out_dir: str
    stop_reason: str
    steps: int
    sim_time: float
    waypoints: int
    switches: int
    finish_time: float | None
    wall_time: float
    error: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def reached_all(self) -> bool:
        return self.stop_reason == "done" and self.switches == self.waypoints


def write_summary(out_dir: Path, result: RunResult) -> None:
    """summary.json, written last and atomically (a temporary file renamed), with the row
    count and SHA-256 of each log it describes: a summary whose logs do not match is not a
    finished run (batch --resume runs it again)."""
    logs: dict[str, Any] = {}
    for name in ("steps.csv", "obstacles.csv", "steps.parquet"):
        f = out_dir / name
        if f.is_file():
            logs[name] = file_digest(f)
    data = asdict(result) | {"logs": logs}
    tmp = out_dir / "summary.json.tmp"
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, out_dir / "summary.json")


def finish(scn: Scenario, out_dir: Path, result: RunResult, trace: Trace,
           geom: RoadGeometry | None, world: World | None, sumo: bool) -> None:
    """The run's closing files: reach.json, events.json, then summary.json (last), with the
    trace's figures in the summary's extra."""
    analyses, events, modes = trace.analyses, trace.events, trace.modes
    # compact: the C encoder (indent makes json use its Python one, 3x slower)
    (out_dir / "reach.json").write_text(json.dumps(analyses) + "\n")
    (out_dir / "events.json").write_text(json.dumps(events, indent=1) + "\n")
    result.extra = clearances(scn, trace.poses, trace.obs_rows, geom)
    result.extra["world"] = world.name if world is not None else ("sumo" if sumo else "scenario")
    result.extra["scenario_file"] = str(scn.path)  # which copy a name resolved to
    # any contact counts, whoever judged it: the exact footprints, or SUMO's own check
    result.extra["contacts"] = sum(e["event"] == "contact" for e in events)
    result.extra["sumo_collisions"] = sum(e["event"] == "collision" for e in events)
    result.extra["collisions"] = len({e["with"] for e in events
                                      if e["event"] in ("contact", "collision")})
    session = getattr(world, "session", None)
    if session is not None:  # SUMO's seed is the run's (the .sumocfg's is overridden)
        result.extra["sumo_seed"] = session.seed
        result.extra["ego_inserted"] = session.inserted  # by the tool, not the routes
    result.extra["speed_changes"] = trace.speed_changes
    result.extra["lane_changes"] = trace.lane_changes
    result.extra["stopped_in_junction_s"] = round(trace.stopped_in_junction * scn.dt, 4)
    result.extra["failsafe_samples"] = modes.get("failsafe", 0)
    result.extra["emergency_samples"] = modes.get("emergency", 0)
    result.extra["max_braking"] = round(trace.max_brake, 4)  # m/s^2, the plant's largest
    result.extra.update(trace.ride.figures())  # time standing, sign changes, peak jerk
    result.extra["max_acceleration"] = round(trace.max_accel, 4)
    if analyses:
        cpu = [a["cpu_us"] for a in analyses]
        result.extra.update({
            "reach_analyses": len(analyses),
            "reach_verified": sum(a["status"] == "VERIFIED" for a in analyses),
            "reach_cpu_us_mean": round(sum(cpu) / len(cpu), 1),
            "reach_cpu_us_max": round(max(cpu), 1),
            "predicted_intersections": sum(a["predicted"] for a in analyses),
            "gain_changes": sum(a["K_theta"] != scn.gains.K_theta for a in analyses),
            "mitigated": sum(a["mitigated"] for a in analyses),
            "unmitigated": sum(a["predicted"] and not a["mitigated"] for a in analyses),
            "predicted_in_periods": [a["target"] for a in analyses if a["predicted"]]})
    if modes:
        result.extra["samples_by_mode"] = dict(modes.most_common())
    if trace.warnings:
        result.extra["warnings"] = list(trace.warnings)
    why = judge(scn, asdict(result))  # the verdict, as batch and run judge the run
    result.extra["verdict"] = "fail" if why else "pass"
    result.extra["verdict_reasons"] = why.split("; ") if why else []
    write_summary(out_dir, result)
