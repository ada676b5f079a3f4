"""Validation of the reachability monitor on the Section 3.2 segment (SPEC section 6).

Reproduces the paper's batch: 200 Monte Carlo runs with the Table 1 noise (V_T = 1 m/s,
V_max = 3 m/s), with true-state feedback and with EKF localization, against the
enclosures of both modes; adds the adversarial inner bound (bang-bang disturbance
sequences by a costate iteration, every point of which is reachable). Reports containment
counts (Monte Carlo and adversarial points outside each enclosure), width ratios
enclosure / inner bound per axis over time, and the plots of Figs. 7-10.

Monte Carlo is not evidence of soundness or tightness (it covers ~10 % of the true width);
the adversarial inner bound is the yardstick.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from . import core
from .estimation import EKF, truncated_normal
from .scenario import DEFAULT_GENERATORS, DEFAULT_PIECES

DEG = math.pi / 180.0


@dataclass(frozen=True)
class Segment:
    """One reachability problem: start-box centre and half-widths, target, noise, limits."""

    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)
    half: tuple[float, float, float] = (0.05, 0.05, 0.5 * DEG)
    target: tuple[float, float, float] = (18.0, 3.0, 15 * DEG)
    V_T: float = 1.0
    V_max: float = 3.0
    E_d: float = 1.0
    E_angle: float = 15 * DEG
    w: tuple[float, float, float] = (0.05, 0.05, 0.5 * DEG)
    horizon: int = 750

    @property
    def waypoint(self) -> core.CWaypoint:
        return core.CWaypoint(*self.target, self.V_T, 0.0, self.E_d, self.E_angle)

    @property
    def limits(self) -> core.CLimits:
        return core.CLimits(2.5, 20 * DEG, self.V_max)

    @property
    def box(self) -> list[list[float]]:
        return [[c - h, c + h] for c, h in zip(self.centre, self.half)]


SECTION_32 = Segment()
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)


def analyse(seg: Segment, mode: str, generators: int = DEFAULT_GENERATORS,
            pieces: int = DEFAULT_PIECES) -> core.ReachResult:
    spec = core.reach_spec(GAINS, seg.limits, mode=mode, generators=generators, pieces=pieces,
                           horizon=seg.horizon, w_bound=seg.w)
    return core.reach(spec, seg.waypoint, seg.box)


def monte_carlo(seg: Segment, runs: int, seed: int) -> np.ndarray:
    """States (runs, horizon + 1, 3) with true-state feedback (in C); after a run switches
    its last state is repeated. Headings unwrapped."""
    wps = core.waypoint_array([(*seg.target, seg.V_T, seg.E_d, seg.E_angle)])
    r = core.simulate(GAINS, seg.limits, wps, seg.centre, runs=runs, max_steps=seg.horizon,
                      x0_half=seg.half, w_bound=seg.w, seed=seed, fixed_headings=True)
    st = r.states.copy()
    st[:, :, 2] = seg.centre[2] + np.unwrap(st[:, :, 2] - seg.centre[2], axis=1)
    return st


def monte_carlo_ekf(seg: Segment, runs: int, seed: int, progress: bool = False) -> np.ndarray:
    """States with EKF localization in the loop: the controller sees the estimate from a
    pose measurement with the Table 1 noise (the same bounds as the initial box)."""
    rng = np.random.default_rng(seed)
    t = seg.waypoint
    dt = 0.02
    out = np.zeros((runs, seg.horizon + 1, 3))
    half, w = np.array(seg.half), np.array(seg.w)
    for r in tqdm(range(runs), desc="EKF runs", disable=not progress, leave=False):
        x = np.array(seg.centre) + truncated_normal(rng, half)
        ekf = EKF.start(np.array(seg.centre), half, w, half, dt, 2.5)
        done = False
        for k in range(seg.horizon + 1):
            out[r, k] = x
            if done or k == seg.horizon:
                continue
            c = core.control(GAINS, seg.limits, t, tuple(ekf.x))
            if c.xP >= 0 or (c.d <= seg.E_d and abs(c.e_th) <= seg.E_angle):
                done = True
                out[r, k + 1:] = x
                continue
            x = np.array(core.plant_step(seg.limits, tuple(x), c.V, c.gamma,
                                         tuple(truncated_normal(rng, w)), dt))
            ekf.predict(c.V, c.gamma, dt)
            ekf.update(x + truncated_normal(rng, half))
    out[:, :, 2] = seg.centre[2] + np.unwrap(out[:, :, 2] - seg.centre[2], axis=1)
    return out


def inner_bound(seg: Segment, K: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Adversarial lower / upper bounds per axis at step K and the six trajectories."""
    lo, hi, trajs = np.zeros(3), np.zeros(3), []
    for i in range(3):
        for sign in (1.0, -1.0):
            d = [0.0, 0.0, 0.0]
            d[i] = sign
            traj, v, _ = core.adversarial(GAINS, seg.limits, seg.waypoint, seg.centre, K, d,
                                          seg.half, seg.w)
            trajs.append(traj)
            if sign > 0:
                hi[i] = v
            else:
                lo[i] = -v
    return lo, hi, trajs


def outside(states: np.ndarray, boxes: np.ndarray, upto: int) -> int:
    """Number of (run, step) points outside the boxes for steps <= upto (NaN states, a run
    that has switched, are not counted)."""
    st = states[:, : upto + 1]
    lo, hi = boxes[None, : upto + 1, :, 0] - 1e-9, boxes[None, : upto + 1, :, 1] + 1e-9
    live = ~np.isnan(st).any(axis=2)
    return int(np.sum(live & ~np.all((st >= lo) & (st <= hi), axis=2)))


@dataclass
class Report:
    """Everything ``nsbswr-cosim validate`` found (also written as report.json / .md)."""

    segment: dict[str, Any]
    runs: int
    modes: dict[str, dict[str, Any]] = field(default_factory=dict)
    inner: dict[int, list[float]] = field(default_factory=dict)


def run(out_dir: Path, runs: int = 200, seed: int = 1, steps: tuple[int, ...] = (50, 250, 500),
        ekf: bool = True, progress: bool = True,
        generators: int = DEFAULT_GENERATORS, pieces: int = DEFAULT_PIECES) -> Report:
    """The whole validation; writes report.json, report.md and plots into out_dir
    (``generators``: kept by the enhanced mode's zonotope; ``pieces``: zonotopes its set may
    be split into)."""
    from . import plots

    out_dir.mkdir(parents=True, exist_ok=True)
    seg = SECTION_32
    res = {m: analyse(seg, m, generators, pieces) for m in ("enhanced", "paper")}
    mc = monte_carlo(seg, runs, seed)
    mc_ekf = monte_carlo_ekf(seg, runs, seed, progress) if ekf else None
    report = Report({"centre": seg.centre, "half": seg.half, "target": seg.target,
                     "V_T": seg.V_T, "V_max": seg.V_max, "w": seg.w, "horizon": seg.horizon,
                     "generators": generators, "pieces": pieces},
                    runs)
    grid = sorted(set(list(steps) + list(range(25, seg.horizon + 1, 25))))
    inner: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    adv_trajs: dict[int, list[np.ndarray]] = {}
    last = max(r.steps for r in res.values())
    for K in tqdm([k for k in grid if k <= last], desc="inner bound", disable=not progress,
                  leave=False):
        lo, hi, trajs = inner_bound(seg, K)
        inner[K] = (lo, hi)
        adv_trajs[K] = trajs
        report.inner[K] = list(hi - lo)
    for mode, r in res.items():
        n = r.steps
        adv_out = sum(outside(np.array(tr)[None], r.boxes, min(n, len(tr) - 1))
                      for K, trs in adv_trajs.items() if K <= n for tr in trs)
        widths = {K: list((r.boxes[K, :, 1] - r.boxes[K, :, 0]) / (inner[K][1] - inner[K][0]))
                  for K in inner if K <= n}
        report.modes[mode] = {
            "status": r.status, "message": r.message, "steps": n, "t_f": r.t_f,
            "cpu_ms": r.cpu_us / 1e3,
            "mc_points_outside": outside(mc, r.boxes, n),
            "mc_ekf_points_outside": None if mc_ekf is None else outside(mc_ekf, r.boxes, n),
            "adversarial_points_outside": adv_out,
            "width_ratio": {K: widths[K] for K in steps if K in widths},
            "width_ratio_series": widths,
        }
    (out_dir / "report.json").write_text(json.dumps(
        {"segment": report.segment, "runs": runs, "modes": report.modes,
         "inner_widths": report.inner}, indent=1) + "\n")
    (out_dir / "report.md").write_text(markdown(report, steps))
    plots.validation(seg, res, mc, mc_ekf, inner, out_dir)
    return report


def markdown(rep: Report, steps: tuple[int, ...]) -> str:
    lines = ["# Reachability validation: the Section 3.2 segment", "",
             f"Start box centre {rep.segment['centre']}, half-widths {rep.segment['half']} "
             f"(m, m, rad); target {rep.segment['target']}; V_T = {rep.segment['V_T']} m/s, "
             f"V_max = {rep.segment['V_max']} m/s; w bounds {rep.segment['w']}; enhanced mode "
             f"with {rep.segment.get('generators', DEFAULT_GENERATORS)} generators and up to "
             f"{rep.segment.get('pieces', DEFAULT_PIECES)} pieces; "
             f"{rep.runs} Monte Carlo runs.", "",
             "| mode | status | steps | t_f | CPU [ms] | MC outside | MC+EKF outside | "
             "adversarial outside |", "|---|---|---:|---:|---:|---:|---:|---:|"]
    for m, r in rep.modes.items():
        lines.append(f"| {m} | {r['status']} | {r['steps']} | {r['t_f']} | {r['cpu_ms']:.2f} | "
                     f"{r['mc_points_outside']} | {r['mc_ekf_points_outside']} | "
                     f"{r['adversarial_points_outside']} |")
    lines += ["", "Width ratio enclosure / adversarial inner bound (x / y / theta):", "",
              "| step | inner widths [m, m, deg] | " + " | ".join(rep.modes) + " |",
              "|---:|---|" + "---|" * len(rep.modes)]
    for K in steps:
        if K not in rep.inner:
            continue
        iw = rep.inner[K]
        cells = []
        for r in rep.modes.values():
            w = r["width_ratio"].get(K)
            cells.append(" / ".join(f"{x:.3f}" for x in w) if w else "not reached")
        lines.append(f"| {K} | {iw[0]:.3f} / {iw[1]:.3f} / {iw[2] / DEG:.2f} | "
                     + " | ".join(cells) + " |")
    lines += ["", "Messages: " + "; ".join(f"{m}: {r['message']}" for m, r in rep.modes.items()),
              ""]
    return "\n".join(lines)
