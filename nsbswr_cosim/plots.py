"""matplotlib figures of a run: the trajectory over the road and waypoints, and the
Lyapunov function and errors over time (Figs. 14-16 equivalents without the monitor)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from . import core, road  # noqa: E402
from .scenario import Scenario  # noqa: E402


def trajectory(scn: Scenario, df: pd.DataFrame, path: Path, footprint_every: float = 0.5) -> Path:
    """Trajectory PNG: road borders (grey), LD lines (green), obstacles, waypoints with
    their Eq. 9 headings and error circles, the path and footprints every
    ``footprint_every`` seconds."""
    fig, ax = plt.subplots(figsize=(9, 8))
    if scn.road is not None:
        g = road.geometry(scn.road)
        for line in (g.left, g.right):
            ax.plot(line[:, 0], line[:, 1], color="0.45", lw=2)
        for line in (g.left_LD, g.right_LD):
            ax.plot(line[:, 0], line[:, 1], color="tab:green", lw=1, ls="--")
        ax.plot(g.centre[:, 0], g.centre[:, 1], color="0.75", lw=0.8, ls=":")
    for o in scn.obstacles:
        xs, ys = road.obstacle_polygon(o).exterior.xy
        ax.fill(xs, ys, color="tab:red", alpha=0.5, label=f"{o.kind} obstacle")
    th = core.headings(core.waypoint_array(scn.waypoints))
    for w, h in zip(scn.waypoints, th):
        ax.add_patch(plt.Circle((w.x, w.y), w.E_d, fill=False, color="tab:orange", lw=0.8))
        ax.arrow(w.x, w.y, 1.5 * math.cos(h), 1.5 * math.sin(h), head_width=0.4,
                 color="tab:orange", length_includes_head=True)
        ax.annotate(w.name, (w.x, w.y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    every = max(1, int(round(footprint_every / scn.dt)))
    for _, r in df.iloc[::every].iterrows():
        xs, ys = road.footprint(scn.vehicle, r.x, r.y, r.theta).exterior.xy
        ax.plot(xs, ys, color="tab:blue", lw=0.5, alpha=0.5)
    ax.plot(df.x, df.y, color="tab:blue", lw=1.5, label="ego (rear axle)")
    ax.plot([scn.start.x], [scn.start.y], "ko", ms=4, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{scn.id}: {scn.description}")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def errors(scn: Scenario, df: pd.DataFrame, path: Path) -> Path:
    """V_L, distance and heading errors over time, waypoint switches marked."""
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    sw = df.t[df.switches.diff().fillna(0) > 0]
    axs[0].plot(df.t, df.V_L)
    axs[0].set_ylabel("V_L")
    axs[1].plot(df.t, df.e_d)
    axs[1].set_ylabel("distance error [m]")
    axs[2].plot(df.t, np.degrees(df.e_theta))
    axs[2].set_ylabel("heading error [deg]")
    axs[2].set_xlabel("t [s]")
    for ax in axs:
        for t in sw:
            ax.axvline(t, color="0.7", lw=0.6, ls="--")
        ax.grid(alpha=0.3)
    axs[0].set_title(f"{scn.id}: Lyapunov function and errors (dashed: waypoint switches)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
