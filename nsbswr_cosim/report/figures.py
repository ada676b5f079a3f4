"""Every figure of a finished run folder, then its page: what ``run`` leaves beside the logs
(``plots/*.png``, ``report.html``)."""

from __future__ import annotations

import json
from pathlib import Path

from .. import logs, plots, road
from ..scenario import Scenario
from . import page
from .timeline import timeline


def road_of(scn: Scenario, sumo: bool) -> road.RoadGeometry | None:
    """The road the run drove: its SUMO route's borders and LD lines, else the scenario's own
    road (None: a SUMO run's road is drawn from its network only)."""
    if sumo and scn.sumo is not None:
        from ..sumo.network import route_geometry

        return route_geometry(scn.sumo.net, list(scn.sumo.route), scn.LD)
    return road.geometry(scn.road) if scn.road is not None else None


def make(scn: Scenario, out: Path, sumo: bool) -> Path | None:
    """The run's figures in ``out/plots/`` and ``out/report.html``; None when the run left
    no summary or no sample to show."""
    if not (out / "summary.json").is_file():
        return None
    summary = json.loads((out / "summary.json").read_text())
    df = logs.read_steps(out)
    if df.empty:
        return None
    import pandas as pd

    (out / "plots").mkdir(exist_ok=True)
    analyses = json.loads((out / "reach.json").read_text())
    geom = road_of(scn, sumo)
    obstacles = pd.read_csv(out / "obstacles.csv")
    stopped = None if summary["stop_reason"] == "done" else summary["stop_reason"]
    plots.trajectory(scn, df, out / "plots" / "trajectory.png", analyses=analyses,
                     geom=geom, obstacles=obstacles, stopped=stopped)
    plots.errors(scn, df, out / "plots" / "errors.png")
    plots.avoidance_run(scn, df, obstacles, out / "plots" / "avoidance.png", geom=geom)
    world = summary.get("extra", {}).get("world", "sumo" if sumo else "no-sumo")
    title = f"{scn.id} ({world}): {summary['stop_reason']} after {summary['sim_time']:.2f} s"
    timeline(df, analyses, out / "plots" / "timeline.png", scn.dt, title, stopped)
    return page.write(out, title, summary, analyses)
