"""A finished run played back: an animated GIF of the ego's footprint and trail, the traffic
as logged, the reachable-space hull of the analysis in force, the road with its LD lines
and the waypoints, with the time, mode and speed on each frame (a camera that follows the
ego); and the sumo-gui command that replays SUMO's own fcd output of the run."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from gzip import open as gzip_open
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from .. import loader, logs, plots, road  # noqa: E402
from ..scenario import Scenario  # noqa: E402
from .figures import road_of  # noqa: E402

MAX_FRAMES = 600  # a long run is played faster rather than written as a huge file


class ReplayError(Exception):
    """A run folder that cannot be replayed (what is missing is said)."""


def _run(run_dir: Path) -> tuple[Scenario, dict, bool]:
    """The run's scenario (as its summary names it), summary, and whether SUMO ran it."""
    if not (run_dir / "summary.json").is_file():
        raise ReplayError(f"{run_dir}: no summary.json (not a run folder, or the run did not "
                          "start)")
    summary = json.loads((run_dir / "summary.json").read_text())
    extra = summary.get("extra", {})
    sumo = extra.get("world") == "sumo"
    file = extra.get("scenario_file")
    if not file or not Path(file).is_file():
        raise ReplayError(f"{run_dir}: the scenario it ran ({file}) is not there any more")
    return loader.load(file, sumo=sumo), summary, sumo


def gif(run_dir: Path, out: Path | None = None, every: float = 0.1, fps: int = 10,
        window: float = 50.0, progress: bool = False) -> Path:
    """Write the run's animation (default ``RUN/replay.gif``): a frame every ``every``
    simulated seconds (more when the run would need over MAX_FRAMES), ``fps`` frames a
    second, a ``window`` metres wide view centred on the ego."""
    run_dir = Path(run_dir)
    scn, summary, sumo = _run(run_dir)
    df = logs.read_steps(run_dir)
    if df.empty:
        raise ReplayError(f"{run_dir}: the step log has no sample")
    import pandas as pd

    obstacles = pd.read_csv(run_dir / "obstacles.csv")
    by_step = {k: g for k, g in obstacles.groupby("step")}
    analyses = json.loads((run_dir / "reach.json").read_text())
    stride = max(1, round(every / scn.dt), math.ceil(len(df) / MAX_FRAMES))
    frames = list(range(0, len(df), stride))
    if frames[-1] != len(df) - 1:
        frames.append(len(df) - 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    g = road_of(scn, sumo)
    if g is not None:
        plots.draw_road(ax, g)
    plots.draw_waypoints(ax, scn)
    ax.plot(df.x, df.y, color="0.8", lw=0.8)  # the whole path, faint
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    dynamic: list = []
    steps = np.array([a["step"] for a in analyses]) if analyses else np.array([], int)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(frames), unit="frame", desc="replay")

    def draw(i: int) -> list:
        for a in dynamic:
            a.remove()
        dynamic.clear()
        r = df.iloc[i]
        k = int(r.step)
        j = int(np.searchsorted(steps, k, side="right")) - 1
        if j >= 0 and analyses[j].get("hull"):
            h = np.asarray(analyses[j]["hull"])
            dynamic.extend(ax.fill(h[:, 0], h[:, 1], color="tab:purple", alpha=0.15, lw=0))
        for _, o in by_step.get(k, obstacles.iloc[:0]).iterrows():
            xs, ys = road.rectangle(o.x, o.y, o.theta, o.length, o.width).exterior.xy
            dynamic.extend(ax.fill(xs, ys, color="tab:red", alpha=0.6))
        xs, ys = road.footprint(scn.vehicle, r.x, r.y, r.theta).exterior.xy
        dynamic.extend(ax.fill(xs, ys, color="tab:blue", alpha=0.8))
        dynamic.extend(ax.plot(df.x[: i + 1], df.y[: i + 1], color="tab:blue", lw=1.2))
        ax.set_xlim(r.x - window / 2, r.x + window / 2)
        ax.set_ylim(r.y - window * 3 / 8, r.y + window * 3 / 8)
        ax.set_title(f"{scn.id}  t = {r.t:6.2f} s  {r['mode']:<9}  V = {r.V_applied:4.1f} m/s",
                     fontsize=9, family="monospace")
        if bar is not None:
            bar.update(1)
        return dynamic

    out = Path(out) if out else run_dir / "replay.gif"
    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(out, writer=PillowWriter(fps=fps), dpi=80)
    plt.close(fig)
    if bar is not None:
        bar.close()
    return out


def sumo_gui(run_dir: Path, gui: str = "sumo-gui") -> list[str]:
    """The command that replays SUMO's fcd output of the run (``fcd.xml.gz``) in sumo-gui
    (``gui="sumo"``: headless, to check it): the network, and the vehicle types of the
    replayed vehicles (written to ``RUN/replay.add.xml`` with their logged sizes; the ego's
    type is the tool's own and is in no route file)."""
    run_dir = Path(run_dir).resolve()
    scn, summary, sumo = _run(run_dir)
    fcd = run_dir / "fcd.xml.gz"
    if not sumo or scn.sumo is None or not fcd.is_file():
        raise ReplayError(f"{run_dir}: no fcd.xml.gz (a run with SUMO writes it unless "
                          "[sumo] fcd_period = 0)")
    types: dict[str, str] = {}
    with gzip_open(fcd) as f:
        for _, el in ET.iterparse(f):
            if el.tag == "vehicle":
                types.setdefault(el.get("type", ""), el.get("id", ""))
            el.clear()
    import pandas as pd

    dims = pd.read_csv(run_dir / "obstacles.csv").groupby("id")[["length", "width"]].first()
    root = ET.Element("additional")
    for vtype, vid in sorted(types.items()):
        if vid == scn.sumo.ego:
            size = (scn.vehicle.length, scn.vehicle.width)
        elif vid in dims.index:
            size = (float(dims.loc[vid, "length"]), float(dims.loc[vid, "width"]))
        else:
            size = (5.0, 1.8)  # SUMO's default passenger car: a vehicle never near the ego
        ET.SubElement(root, "vType", id=vtype, length=f"{size[0]:g}", width=f"{size[1]:g}",
                      color="blue" if vid == scn.sumo.ego else "yellow")
    ET.ElementTree(root).write(run_dir / "replay.add.xml")
    return [gui, "-n", str(scn.sumo.net), "-a", str(run_dir / "replay.add.xml"),
            "--device.fcd-replay.file", str(fcd), "--step-length", repr(scn.sumo.fcd_period),
            "--end", f"{summary['sim_time']:g}", "--no-step-log", "true"]
