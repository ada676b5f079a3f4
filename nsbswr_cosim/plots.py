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


def _finish_plan(fig, ax, title: str, path: Path, legend: bool = True) -> Path:
    """Axes of a plan view (equal scale, metres), legend, grid; save and close."""
    ax.set_aspect("equal", adjustable="datalim" if legend else "box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    if legend:
        ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    if legend:
        fig.tight_layout()
    fig.savefig(path, dpi=120, bbox_inches=None if legend else "tight")
    plt.close(fig)
    return path


GAP_SHOWN = 3.0  # m: clearance segments (Fig. 14) longer than this are not drawn


def trajectory(scn: Scenario, df: pd.DataFrame, path: Path, footprint_every: float = 0.5,
               analyses: list[dict] | None = None, geom: road.RoadGeometry | None = None,
               obstacles: pd.DataFrame | None = None, stopped: str | None = None) -> Path:
    """Trajectory PNG: road borders (grey), LD lines (green), obstacles, waypoints with
    their Eq. 9 headings and error circles, the path and footprints every
    ``footprint_every`` seconds, and the reachable-space hull of each analysis (solid:
    VERIFIED, dashed: UNVERIFIED), with its clearance segments up to GAP_SHOWN long and
    its entries (red crosses); ``stopped``: the stop reason of a run that did not get
    there, marked where it stopped."""
    fig, ax = plt.subplots(figsize=(12, 8))
    fig.subplots_adjust(right=0.76)
    _draw_analyses(ax, analyses or [])
    g = geom if geom is not None else (road.geometry(scn.road) if scn.road is not None else None)
    if g is not None:
        draw_road(ax, g)
    _draw_obstacles(ax, scn, obstacles)
    draw_waypoints(ax, scn)
    every = max(1, int(round(footprint_every / scn.dt)))
    for _, r in df.iloc[::every].iterrows():
        xs, ys = road.footprint(scn.vehicle, r.x, r.y, r.theta).exterior.xy
        ax.plot(xs, ys, color="tab:blue", lw=0.5, alpha=0.5)
    ax.plot(df.x, df.y, color="tab:blue", lw=1.5, label="ego (rear axle)")
    ax.plot([scn.start.x], [scn.start.y], "ko", ms=4, label="start")
    if stopped and len(df):
        end = df.iloc[-1]
        ax.plot([end.x], [end.y], "X", color="black", mfc="yellow", ms=12,
                label=f"stopped here: {stopped} at t = {end.t:.2f} s")
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _trajectory_keys(footprint_every, g is not None,
                                                 bool(analyses)),
              loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, borderaxespad=0.0)
    _frame_route(fig, ax, scn, df, g)
    return _finish_plan(fig, ax, f"{scn.id}: {scn.description}", path, legend=False)


def _draw_analyses(ax, analyses: list[dict]) -> None:
    """Each analysis' hull (red: with a prediction; dashed: not verified), its clearance
    segments up to GAP_SHOWN long (Fig. 14's green ones) and its entries (red crosses)."""
    for a in analyses:
        if len(a["hull"]) >= 3:
            h = np.array(a["hull"] + a["hull"][:1])
            ok = a["status"] == "VERIFIED"
            ax.plot(h[:, 0], h[:, 1], color="tab:red" if a.get("risk") else "tab:purple",
                    lw=0.8, ls="-" if ok else "--", alpha=0.8)
        for reg in a.get("regions", {}).values():  # Fig. 14: green gaps, red entries
            (x0, y0), (x1, y1) = reg["a"], reg["b"]
            if 0 < reg["clearance"] <= GAP_SHOWN:
                ax.plot([x0, x1], [y0, y1], color="tab:green", lw=2.5, alpha=0.8)
            elif reg["clearance"] > 0:
                continue  # a far region (the parked car seen from the far bend) says nothing
            else:
                ax.plot([x0], [y0], "x", color="tab:red", ms=7, mew=2)


def draw_road(ax, g: road.RoadGeometry) -> None:
    """The road borders, the LD lines and the centre line."""
    for line in (g.left, g.right):
        ax.plot(line[:, 0], line[:, 1], color="0.45", lw=2)
    for line in (g.left_LD, g.right_LD):
        ax.plot(line[:, 0], line[:, 1], color="tab:green", lw=1, ls="--")
    ax.plot(g.centre[:, 0], g.centre[:, 1], color="0.75", lw=0.8, ls=":")


def _draw_obstacles(ax, scn: Scenario, obstacles: pd.DataFrame | None) -> None:
    """The logged obstacles every 2 s and their tracks, or the scenario's own ones."""
    if obstacles is not None and len(obstacles):
        every = max(1, int(round(2.0 / scn.dt)))
        snap = obstacles[obstacles.step % every == 0]
        for i, (_, o) in enumerate(snap.iterrows()):
            xs, ys = road.rectangle(o.x, o.y, o.theta, o.length, o.width).exterior.xy
            ax.fill(xs, ys, color="tab:red", alpha=0.25, label="obstacles (every 2 s)" if i == 0
                    else None)
        for _, tr in obstacles.groupby("id"):
            ax.plot(tr.x, tr.y, color="tab:red", lw=0.6, alpha=0.6)
        return
    for o in scn.obstacles:
        xs, ys = road.obstacle_polygon(o).exterior.xy
        ax.fill(xs, ys, color="tab:red", alpha=0.5, label=f"{o.kind} obstacle")


def draw_waypoints(ax, scn: Scenario) -> None:
    """The waypoints with their error circles, Eq. 9 headings and names."""
    th = core.headings(core.waypoint_array(scn.waypoints))
    for w, h in zip(scn.waypoints, th):
        ax.add_patch(plt.Circle((w.x, w.y), w.E_d, fill=False, color="tab:orange", lw=0.8))
        ax.arrow(w.x, w.y, 1.5 * math.cos(h), 1.5 * math.sin(h), head_width=0.4,
                 color="tab:orange", length_includes_head=True)
        ax.annotate(w.name, (w.x, w.y), textcoords="offset points", xytext=(4, 4), fontsize=8)


def _trajectory_keys(footprint_every: float, borders: bool, analyses: bool) -> list:
    """Legend keys for what has no labelled artist of its own."""
    from matplotlib.lines import Line2D

    keys = [Line2D([], [], color="tab:blue", lw=0.5,
                   label=f"footprint every {footprint_every:g} s"),
            Line2D([], [], color="tab:orange", marker="o", mfc="none", ls="none",
                   label="waypoints, error circle E_d, Eq. 9 heading")]
    if borders:
        keys += [Line2D([], [], color="0.45", lw=2, label="road borders"),
                 Line2D([], [], color="tab:green", lw=1, ls="--", label="LD lines")]
    if analyses:
        keys += [Line2D([], [], color="tab:purple", lw=0.8, label="reachable space, verified"),
                 Line2D([], [], color="tab:purple", lw=0.8, ls="--",
                        label="reachable space, not verified"),
                 Line2D([], [], color="tab:red", lw=0.8, label="a hull with a prediction"),
                 Line2D([], [], color="tab:green", lw=2.5,
                        label=f"clearance (up to {GAP_SHOWN:g} m)"),
                 Line2D([], [], color="tab:red", marker="x", ls="none", label="hull entry")]
    return keys


def _frame_route(fig, ax, scn: Scenario, df: pd.DataFrame, g: road.RoadGeometry | None) -> None:
    """Frame the ego's route (its path and waypoints) with a margin, not the whole network;
    a panel beside it shows the whole network with the frame when that is much larger."""
    xs = np.concatenate([df.x.to_numpy(), [w.x for w in scn.waypoints]])
    ys = np.concatenate([df.y.to_numpy(), [w.y for w in scn.waypoints]])
    m = 12.0
    box = (xs.min() - m, xs.max() + m, ys.min() - m, ys.max() + m)
    full = ax.dataLim
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    w, h = box[1] - box[0], box[3] - box[2]
    fig.set_size_inches(12.0, float(np.clip(8.0 * h / w + 1.5, 4.5, 10.0)))
    if g is not None and (full.width > 2.0 * w or full.height > 2.0 * h):
        inset = fig.add_axes([0.80, 0.06, 0.18, 0.25])
        for line in (g.left, g.right):
            inset.plot(line[:, 0], line[:, 1], color="0.45", lw=0.6)
        inset.add_patch(plt.Rectangle((box[0], box[2]), box[1] - box[0], box[3] - box[2],
                                      fill=False, color="tab:blue", lw=1))
        inset.set_aspect("equal")
        inset.set_xticks([])
        inset.set_yticks([])
        inset.set_title("whole road", fontsize=7)


def errors(scn: Scenario, df: pd.DataFrame, path: Path) -> Path:
    """V_L, distance and heading errors over time (Figs. 15-18), waypoint switches
    (dashed) and K_theta changes (red, with the value) marked."""
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    sw = df.t[df.switches.diff().fillna(0) > 0]
    axs[0].plot(df.t, df.V_L)
    axs[0].set_ylabel("V_L")
    axs[1].plot(df.t, df.e_d)
    axs[1].set_ylabel("distance error [m]")
    axs[2].plot(df.t, np.degrees(df.e_theta))
    axs[2].set_ylabel("heading error [deg]")
    axs[2].set_xlabel("t [s]")
    adapted = df[(df.K_theta.diff().fillna(0) != 0)] if "K_theta" in df else df.iloc[:0]
    for ax in axs:
        for t in sw:
            ax.axvline(t, color="0.7", lw=0.6, ls="--")
        for _, r in adapted.iterrows():
            ax.axvline(r.t, color="tab:red", lw=1.0)
        ax.grid(alpha=0.3)
    for _, r in adapted.iterrows():
        axs[0].annotate(f"K_theta {r.K_theta:.3g}", (r.t, axs[0].get_ylim()[1]), fontsize=7,
                        color="tab:red", rotation=90, va="top", ha="right")
    axs[0].set_title(f"{scn.id}: Lyapunov function and errors (dashed: waypoint switches)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _boxes_xy(ax, boxes: np.ndarray, every: int, color: str, label: str) -> None:
    from matplotlib.patches import Rectangle

    for k in range(0, len(boxes), every):
        b = boxes[k]
        ax.add_patch(Rectangle((b[0, 0], b[1, 0]), b[0, 1] - b[0, 0], b[1, 1] - b[1, 0],
                               fill=False, lw=0.6, color=color,
                               label=label if k == 0 else None))


def segment(r, mc: np.ndarray | None, path: Path, title: str) -> Path:
    """Fig. 5 equivalent: step boxes, the reachable-space hull and sampled trajectories."""
    fig, ax = plt.subplots(figsize=(9, 6))
    if mc is not None:
        for tr in mc[:100]:
            ax.plot(tr[: r.steps + 1, 0], tr[: r.steps + 1, 1], color="0.6", lw=0.4)
    _boxes_xy(ax, r.boxes, max(1, len(r.boxes) // 40), "tab:blue", "step boxes (x, y)")
    if len(r.hull):
        h = np.vstack([r.hull, r.hull[:1]])
        ax.plot(h[:, 0], h[:, 1], color="tab:red", lw=1.5, label="reachable-space hull")
    return _finish_plan(fig, ax, f"{title}\n{r.message}", path)


def validation(seg, res: dict, mc: np.ndarray, mc_ekf: np.ndarray | None, inner: dict,
               out_dir: Path) -> list[Path]:
    """Figs. 7-10 equivalents: the batch in 2-D, and x, y, theta over time with the bounds
    of each mode and the adversarial inner bound."""
    paths = [segment(res["enhanced"], mc, out_dir / "fig7_batch_2d.png",
                     "Section 3.2 segment: Monte Carlo runs and the enhanced enclosure")]
    t = np.arange(seg.horizon + 1) * 0.02
    names = ["x [m]", "y [m]", "theta [deg]"]
    scale = [1.0, 1.0, 180.0 / math.pi]
    colors = {"enhanced": "tab:blue", "paper": "tab:red"}
    for i, fname in enumerate(["fig8_x.png", "fig9_y.png", "fig10_theta.png"]):
        fig, ax = plt.subplots(figsize=(9, 4.5))
        for k, tr in enumerate(mc[:100]):
            ax.plot(t, tr[:, i] * scale[i], color="0.7", lw=0.3,
                    label="Monte Carlo runs (the band)" if k == 0 else None)
        if mc_ekf is not None:
            for k, tr in enumerate(mc_ekf[:30]):
                ax.plot(t, tr[:, i] * scale[i], color="tab:green", lw=0.3, alpha=0.6,
                        label="Monte Carlo runs with the EKF" if k == 0 else None)
        for mode, r in res.items():
            n = r.steps + 1
            ax.plot(t[:n], r.boxes[:, i, 0] * scale[i], color=colors[mode], lw=1.2,
                    label=f"{mode} bounds")
            ax.plot(t[:n], r.boxes[:, i, 1] * scale[i], color=colors[mode], lw=1.2)
        ks = sorted(inner)
        ax.plot([k * 0.02 for k in ks], [inner[k][0][i] * scale[i] for k in ks], "k.", ms=3,
                label="adversarial inner bound")
        ax.plot([k * 0.02 for k in ks], [inner[k][1][i] * scale[i] for k in ks], "k.", ms=3)
        lo = min(np.nanmin(mc[:, :, i]), min(inner[k][0][i] for k in ks)) * scale[i]
        hi = max(np.nanmax(mc[:, :, i]), max(inner[k][1][i] for k in ks)) * scale[i]
        pad = 0.5 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(names[i])
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(out_dir / fname, dpi=110)
        plt.close(fig)
        paths.append(out_dir / fname)
    return paths


def gain_table(K: np.ndarray, curves: dict[str, np.ndarray], K_nom: float, path: Path,
               title: str) -> Path:
    """Rotation of the reachable space vs K_theta, one curve per segment."""
    fig, ax = plt.subplots(figsize=(9, 5))
    colours = plt.get_cmap("tab20").colors
    styles = ("-", "--", ":", "-.")
    for j, (name, rot) in enumerate(curves.items()):  # 80 distinct colour and style pairs
        ax.plot(K, rot, lw=1.2, label=name, color=colours[j % 20], ls=styles[j // 20 % 4])
    ax.axvline(K_nom, color="0.4", ls="--", lw=0.8, label="nominal K_theta")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("K_theta")
    ax.set_ylabel("rotation [deg]")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def avoidance(x: np.ndarray, y: np.ndarray, avoiding: np.ndarray, obstacle: dict, LD: float,
              axes: tuple[float, float], targets: list[tuple[float, float]], path: Path,
              geom: road.RoadGeometry | None = None) -> Path:
    """Plan view of a limit-cycle detour: the path (avoid-mode samples highlighted), the
    obstacle, its LD-grown outline the footprint must stay out of, the orbit ellipse of
    semi-axes ``axes`` (from ``core.orbit``, as NSbSWR.fmu builds it), the waypoints and,
    given the road geometry, its LD lines within the view."""
    fig, ax = plt.subplots(figsize=(9, 4))
    car = road.rectangle(obstacle["x"], obstacle["y"], obstacle["theta"], obstacle["length"],
                         obstacle["width"])
    ax.fill(*car.exterior.xy, color="0.4", label="obstacle")
    ax.plot(*car.buffer(LD, join_style=2).exterior.xy, "r--", lw=1, label=f"grown by LD {LD} m")
    phi = np.linspace(0.0, 2.0 * math.pi, 200)
    a, b = axes
    c, s = math.cos(obstacle["theta"]), math.sin(obstacle["theta"])
    u, v = a * np.cos(phi), b * np.sin(phi)
    ax.plot(obstacle["x"] + c * u - s * v, obstacle["y"] + s * u + c * v, ":", color="tab:orange",
            label=f"limit cycle {a:.2f} x {b:.2f} m")
    ax.plot(x, y, color="tab:blue", lw=1, label="rear-axle path")
    ax.plot(x[avoiding], y[avoiding], ".", color="tab:orange", ms=2, label="avoid mode")
    ax.plot([t[0] for t in targets], [t[1] for t in targets], "k*", ms=10, label="waypoints")
    if geom is not None:
        for k, line in enumerate((geom.left_LD, geom.right_LD)):
            ax.plot(line[:, 0], line[:, 1], "g--", lw=1, label="LD lines" if k == 0 else None)
        ax.set_xlim(float(x.min()) - 2.0, float(x.max()) + 2.0)
    return _finish_plan(fig, ax, "Limit-cycle avoidance of a static obstacle", path)


def avoidance_run(scn: Scenario, df: pd.DataFrame, obstacles: pd.DataFrame, path: Path,
                  geom: road.RoadGeometry | None = None) -> Path | None:
    """The detour of a run (the avoid-mode samples and 15 m around them): the obstacle
    nearest to them, its orbit ellipse as NSbSWR.fmu builds it (core.orbit) and the road's
    LD lines when known. None when the run never avoided."""
    from . import core

    av = df[df["mode"] == "avoid"]
    if av.empty or obstacles.empty:
        return None
    cx, cy = float(av.x.mean()), float(av.y.mean())
    first = obstacles.groupby("id").first().reset_index()
    o = first.iloc[int(np.argmin(np.hypot(first.x - cx, first.y - cy)))]
    car = {"x": o.x, "y": o.y, "theta": o.theta, "length": o.length, "width": o.width}
    LD = scn.LD
    a = scn.avoidance
    orb = core.orbit((o.x, o.y, o.theta, o.length, o.width), LD + scn.vehicle.width / 2 + a.margin,
                     a.mu, a.K_h, 1.0, 1)
    lo, hi = float(av.x.min()) - 15.0, float(av.x.max()) + 15.0
    near = df[(df.x > lo) & (df.x < hi)]
    wps = [(w.x, w.y) for w in scn.waypoints if lo < w.x < hi]
    out = avoidance(near.x.to_numpy(), near.y.to_numpy(), (near["mode"] == "avoid").to_numpy(),
                    car, LD, (orb.a, orb.b), wps, path, geom)
    return out
