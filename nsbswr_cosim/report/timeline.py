"""The run over time, one figure: speeds, acceleration, driving mode, K_theta and the
predicted intersections of each analysis, with the fail-safe's braking and the standing
intervals shaded and the stop of a run that did not get there marked. Read from the step
log and ``reach.json`` as written; nothing is re-computed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

MODES = ("nominal", "avoid", "slow", "stop", "failsafe", "emergency")
KIND_COLOURS = {"left": "tab:purple", "right": "tab:orange", "obstacle": "tab:red"}
STANDING = 0.05  # m/s: the ego counts as standing below this applied speed


def intervals(flag: np.ndarray, t: np.ndarray, dt: float) -> list[tuple[float, float]]:
    """The [start, end) times of each run of True samples in ``flag``."""
    out: list[tuple[float, float]] = []
    f = np.concatenate([[False], np.asarray(flag, bool), [False]])
    edges = np.flatnonzero(np.diff(f.astype(np.int8)))
    for a, b in zip(edges[::2], edges[1::2]):
        out.append((float(t[a]), float(t[b - 1]) + dt))
    return out


def _shade(axs, df: pd.DataFrame, dt: float) -> None:
    t = df.t.to_numpy()
    braking = df["mode"].isin(["failsafe", "emergency"]).to_numpy()
    standing = (df.V_applied.abs() < STANDING).to_numpy()
    for ax in axs:
        for a, b in intervals(standing, t, dt):
            ax.axvspan(a, b, color="0.85", lw=0, zorder=0)
        for a, b in intervals(braking, t, dt):
            ax.axvspan(a, b, color="tab:red", alpha=0.15, lw=0, zorder=0)


def _predictions(ax, analyses: list[dict]) -> None:
    """One marker per analysis that predicted an intersection, at its time and depth: the
    colour says with what (hollow: it still stands after the risk management); a
    mitigated one is a green dot at depth 0 (``reach.json`` keeps what remains after the
    risk management, so its first kind is not there)."""
    shown = set()
    for a in analyses:
        if not (a.get("predicted") or a.get("risk")):
            continue
        if a.get("mitigated"):  # (unlabelled: they come in bursts while a lever acts)
            key, c, depth, note = "mitigated", "tab:green", 0.0, ""
        else:
            key = a.get("risk_kind") or "obstacle"
            c, depth = KIND_COLOURS.get(key, "black"), a.get("risk_depth") or 0.0
            note = f"{key}{' ' + a['risk_obstacle'] if a.get('risk_obstacle') else ''}"
        ax.plot([a["t"]], [depth], "o", ms=7, color=c, mfc=c if key == "mitigated" else "white",
                label=None if key in shown else key)
        if note:
            ax.annotate(note, (a["t"], depth), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
        shown.add(key)
    ax.set_ylabel("predicted\ndepth [m]")
    if shown:
        ax.legend(fontsize=7, loc="upper right")


def timeline(df: pd.DataFrame, analyses: list[dict], path: Path, dt: float, title: str,
             stopped: str | None = None) -> Path:
    """The run over time (see the module). ``stopped``: the stop reason of a run that did not
    reach its last waypoint, drawn as a line at its last sample."""
    fig, axs = plt.subplots(5, 1, figsize=(10, 11), sharex=True,
                            gridspec_kw={"height_ratios": [3, 2, 2, 2, 2]})
    _shade(axs, df, dt)
    ax = axs[0]
    ax.plot(df.t, df.V_applied, label="applied speed", color="tab:blue")
    ax.plot(df.t, df.V, label="speed command", color="tab:blue", lw=0.7, alpha=0.6)
    ax.plot(df.t, df.speed_setpoint, label="set-point", color="black", lw=0.8, ls="--")
    ax.set_ylabel("speed [m/s]")
    ax.legend(fontsize=7, loc="upper right")
    axs[1].plot(df.t, df.accel, color="tab:green")
    axs[1].axhline(0.0, color="0.5", lw=0.5)
    axs[1].set_ylabel("acceleration\n[m/s^2]")
    code = df["mode"].map({m: i for i, m in enumerate(MODES)}).fillna(-1)
    axs[2].step(df.t, code, where="post", color="tab:brown")
    axs[2].set_yticks(range(len(MODES)), MODES, fontsize=7)
    axs[2].set_ylim(-0.5, len(MODES) - 0.5)
    axs[2].set_ylabel("mode")
    axs[3].step(df.t, df.K_theta, where="post", color="tab:red")
    changed = df[df.K_theta.diff().fillna(0) != 0]
    axs[3].plot(changed.t, changed.K_theta, "v", color="tab:red", ms=5, label="gain change")
    axs[3].set_ylabel("K_theta")
    if len(changed):
        axs[3].legend(fontsize=7, loc="upper right")
    _predictions(axs[4], analyses)
    axs[4].set_xlabel("t [s]")
    if stopped and len(df):
        end = float(df.t.iloc[-1])
        for a in axs:
            a.axvline(end, color="black", lw=1.2)
        axs[0].annotate(f"stopped: {stopped}", (end, axs[0].get_ylim()[1]), fontsize=8,
                        rotation=90, va="top", ha="right")
    for a in axs:
        a.grid(alpha=0.3)
    axs[0].set_title(f"{title}\n(grey: standing, red: the fail-safe braking)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
