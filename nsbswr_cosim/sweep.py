"""Soundness sweep of the reachability monitor over random segments (SPEC section 6).

The Section 3.2 segment and the two_bends segments are a handful of cases; a safety bug may
hide in the corners between them (a saturated steering limit, a slow approach, a perception
error, a split set, a guard step). The sweep draws many segments from wide ranges, analyses
each in both modes, and checks two kinds of reachable points against the step boxes:

- Monte Carlo runs of the real controller (``core.simulate``: noise drawn per sample, the
  switch rule on the seen pose), each up to the sample where it switches;
- the adversarial inner bound (``core.adversarial``: bang-bang disturbances by a costate
  iteration, per axis and sign, to thirds of the analysed horizon), each point up to the
  first where the switch rule holds (with a perception error, where it holds for any
  corner of the seen-pose box: the trajectory may have switched there).

Every such point is reachable, so any point outside a box is a soundness bug. So is a run
whose state where it switches lies outside a VERIFIED analysis' exit box (the next
segment's initial set), or a Monte Carlo state whose vehicle rectangle (``reach_spec``'s
footprint) leaves the analysis' hull, the reachable space the risk check uses. ``shrink``
narrows every box before the check (tests use it to show that the check has teeth: the
adversarial points reach the boxes' borders).

``random_segments`` is the narrower set of segments a co-simulation meets, for speed and
verification counts (``benchmarks/reach.py``); ``scenario_segments`` a scenario's own
segments (the tests, ``nsbswr-cosim reach --scenario`` and ``sweep --scenario``). The
avoidance detours are in ``sweep_avoid``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np
from shapely import intersects_xy
from shapely.geometry import Polygon
from tqdm import tqdm

from . import core, road
from .scenario import DEFAULT_PIECES, Scenario
from .validate import GAINS  # the Section 3.2 gains

DEG = math.pi / 180.0
FOOTPRINT = (4.0, 1.8, 0.7)  # core.reach_spec's default: length, width, rear overhang [m]


@dataclass(frozen=True)
class Case:
    """One segment: target, vehicle limits, start heading, half-widths of the initial box,
    bounds of the derivative disturbance w and of the perception error n (m, m, rad; per
    second for w), the start position (the origin unless given), the gains (the Section
    3.2 ones unless given) and the footprint (length, width, rear overhang [m])."""

    target: core.CWaypoint
    limits: core.CLimits
    theta0: float
    half: tuple[float, float, float]
    w: tuple[float, float, float]
    n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_xy: tuple[float, float] = (0.0, 0.0)
    gains: core.CGains = GAINS
    footprint: tuple[float, float, float] = FOOTPRINT
    # the speed command's limits [m/s^2] (inf: the paper's instantaneous speed) and the
    # command of the sample before the first [m/s]
    accel: tuple[float, float] = (math.inf, math.inf)
    v0: float = 0.0

    @property
    def rate_limited(self) -> bool:
        return bool(np.isfinite(self.accel).any())

    @property
    def start(self) -> tuple[float, float, float]:
        """The centre of the initial box."""
        return (*self.start_xy, self.theta0)

    @property
    def box(self) -> list[list[float]]:
        """The initial box [[x_lo, x_hi], [y..], [theta..]]."""
        return [[m - h, m + h] for m, h in zip(self.start, self.half)]

    def monte_carlo(self, runs: int, steps: int, seed: int = 1
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Monte Carlo runs of the real controller over steps samples (``core.simulate``:
        noise drawn per sample, the switch rule on the seen pose): states (runs, steps + 1,
        3), headings unwrapped about theta0 and NaN after each run's switch (it leaves the
        segment there), and the switch steps (-1: none)."""
        t = self.target
        mc = core.simulate(self.gains, self.limits,
                           core.waypoint_array([(t.x, t.y, t.th, t.V_T, t.E_d, t.E_angle)]),
                           self.start, runs=runs, max_steps=steps, x0_half=self.half,
                           w_bound=self.w, n_bound=self.n, seed=seed, fixed_headings=True,
                           a_max=self.accel[0], b_max=self.accel[1], v0=self.v0)
        st = mc.states.copy()
        st[:, :, 2] = self.theta0 + np.unwrap(st[:, :, 2] - self.theta0, axis=1)
        st[np.arange(steps + 1)[None, :] > np.where(mc.finish >= 0, mc.finish, steps)[:, None]] \
            = np.nan
        return st, mc.finish


def scenario_segments(scn: Scenario) -> list[Case]:
    """A scenario's segments as the monitor meets them without traffic: segment i starts
    where the nominal run (no noise) is assigned waypoint i, with the scenario's gains,
    vehicle, perception bounds and the period's initial half-widths and disturbance bounds
    (its [uncertainty] period, else the monitor's x0 and w); the target heading is Eq. 9's
    (or the waypoint's own)."""
    wps = core.waypoint_array(scn.waypoints)
    th = core.headings(wps)
    sim = core.scenario_sim(scn)
    tg, st = sim.target[0], sim.states[0]
    g, lim, v = core.gains_struct(scn.gains), core.limits_struct(scn.vehicle), scn.vehicle
    out = []
    for i, w in enumerate(scn.waypoints):
        if i > 0 and not np.any(tg == i):
            break  # the nominal run never reaches it
        k0 = int(np.argmax(tg == i)) if i > 0 else 0
        unc = scn.uncertainty[i] if i < len(scn.uncertainty) else None
        half = tuple(unc) if unc is not None else scn.monitor.x0
        wb = tuple(unc) if unc is not None else scn.monitor.w
        t = core.CWaypoint(w.x, w.y, float(th[i]), w.V_T, 0.0, w.E_d, w.E_angle)
        out.append(Case(t, lim, float(st[k0, 2]), half, wb, scn.monitor.n,  # type: ignore
                        (float(st[k0, 0]), float(st[k0, 1])), g,
                        (v.length, v.width, v.rear_overhang)))
    return out


def random_segments(n: int = 200, seed: int = 7) -> list[Case]:
    """Segments a co-simulation meets: 4-9 m to a waypoint at 2-6 m/s (V_max 10), start
    heading within 17 deg, target heading within 23 deg of the bearing, bounds 5-20 cm and
    0.3-1 deg (the same for the initial box and w), no perception error."""
    rng = np.random.default_rng(seed)
    lim = core.CLimits(2.5, 20 * DEG, 10.0)
    out = []
    for _ in range(n):
        d, ang, V = rng.uniform(4, 9), rng.uniform(-0.6, 0.6), rng.uniform(2, 6)
        th0 = rng.uniform(-0.3, 0.3)
        t = core.CWaypoint(d * math.cos(ang), d * math.sin(ang), ang + rng.uniform(-0.4, 0.4),
                           V, 0.0, 1.0, 15 * DEG)
        u = (rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.2), rng.uniform(0.3, 1.0) * DEG)
        out.append(Case(t, lim, th0, u, u))
    return out


def stress_segments(n: int = 200, seed: int = 2026) -> list[Case]:
    """Wider segments for the sweep: 3-12 m at bearings within 57 deg, V_T 1-6 m/s under
    V_max 3, 6 or 10, steering limits 15-30 deg, target heading within 29 deg of the
    bearing, E_d 0.5-1.5 m and E_angle 10-25 deg, start heading within 29 deg, initial
    half-widths 2-25 cm and 0.2-1.5 deg, w 0.3-1.5 times those, and in half of the cases a
    perception error up to 0.3 times them."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        V_max = float(rng.choice([3.0, 6.0, 10.0]))
        lim = core.CLimits(2.5, rng.uniform(15, 30) * DEG, V_max)
        d, ang = rng.uniform(3, 12), rng.uniform(-1.0, 1.0)
        V = rng.uniform(1, min(6.0, V_max))
        th0 = rng.uniform(-0.5, 0.5)
        t = core.CWaypoint(d * math.cos(ang), d * math.sin(ang), ang + rng.uniform(-0.5, 0.5),
                           V, 0.0, rng.uniform(0.5, 1.5), rng.uniform(10, 25) * DEG)
        u = (rng.uniform(0.02, 0.25), rng.uniform(0.02, 0.25), rng.uniform(0.2, 1.5) * DEG)
        w = tuple(float(x * rng.uniform(0.3, 1.5)) for x in u)
        nb = ((0.0, 0.0, 0.0) if rng.random() < 0.5
              else tuple(float(x * rng.uniform(0.0, 0.3)) for x in u))
        out.append(Case(t, lim, th0, u, w, nb))  # type: ignore[arg-type]
    return out


def rate_segments(n: int = 100, seed: int = 11) -> list[Case]:
    """Segments with a rate-limited speed command: the stress ranges (V_max 6 or 10) with
    a_max 1-4 m/s^2, b_max 2-8 m/s^2 and the previous command anywhere in [0, V_max]: from
    a stand-still, slowing down from speed to a low V_T, and in between."""
    rng = np.random.default_rng(seed)
    out = []
    for base in stress_segments(n, seed):
        V_max = float(rng.choice([6.0, 10.0]))
        lim = core.CLimits(base.limits.l_b, base.limits.gamma_max, V_max)
        out.append(Case(base.target, lim, base.theta0, base.half, base.w, base.n,
                        accel=(float(rng.uniform(1, 4)), float(rng.uniform(2, 8))),
                        v0=float(rng.choice([0.0, V_max, rng.uniform(0, V_max)]))))
    return out


@dataclass
class Row:
    """The outcome of one case in one mode."""

    case: int
    mode: str
    pieces: int
    status: str
    steps: int
    mc_points: int
    mc_outside: int
    adversarial_points: int
    adversarial_outside: int
    exit_points: int
    exit_outside: int
    hull_points: int
    hull_outside: int
    cpu_us: float


def _switched(case: Case, p: np.ndarray) -> bool:
    """The switch rule (SPEC section 4) holds at p or, with a perception error, at some
    corner of the box of poses the controller may see."""
    t = case.target
    signs = product((-1.0, 1.0), repeat=3) if any(case.n) else [(0.0, 0.0, 0.0)]
    for s in signs:
        seen = [p[i] + s[i] * case.n[i] for i in range(3)]
        o = core.control(case.gains, case.limits, t, seen)
        if (o.d <= t.E_d and abs(o.e_th) <= t.E_angle) or o.xP >= 0.0:
            return True
    return False


def check(case: Case, mode: str, pieces: int = DEFAULT_PIECES, runs: int = 100,
          seed: int = 1, horizon: int = 600, shrink: float = 0.0, index: int = 0) -> Row:
    """Analyse one case and count the Monte Carlo and adversarial points outside its step
    boxes (each box narrowed by ``shrink`` of its width on either side), the switching
    states outside the exit box and the footprints outside the hull."""
    spec = core.reach_spec(case.gains, case.limits, mode=mode, w_bound=case.w,
                           n_bound=case.n, horizon=horizon, pieces=pieces,
                           footprint=case.footprint, a_max=case.accel[0], b_max=case.accel[1],
                           v0=(case.v0, case.v0))
    r = core.reach(spec, case.target, case.box)
    n = r.steps
    t = case.target
    st, finish = case.monte_carlo(runs, n, seed)
    live = ~np.isnan(st).any(axis=2)  # (runs, n + 1): not yet switched
    lo, hi = r.boxes[None, :, :, 0], r.boxes[None, :, :, 1]
    m = shrink * (hi - lo)
    ok = np.all((st >= lo + m - 1e-9) & (st <= hi - m + 1e-9), axis=2)
    mc_pts, mc_out = int(live.sum()), int((live & ~ok).sum())
    # a VERIFIED set's exit box is the next segment's initial set: every switching state in it
    ex_pts = ex_out = 0
    if r.verified:
        sw = np.flatnonzero(finish >= 0)
        ex = st[sw, finish[sw]]
        ex_pts = len(sw)
        ex_out = int((~np.all((ex >= r.exit_box[:, 0] - 1e-9) & (ex <= r.exit_box[:, 1] + 1e-9),
                              axis=1)).sum())
    adv, adv_k = [], []  # adversarial states up to their switch, and their steps
    # (the costate search models the instantaneous speed: its points are not reachable
    # under a rate-limited command, so such cases rest on Monte Carlo alone)
    horizons = [] if case.rate_limited else sorted({max(1, n // 3), max(1, 2 * n // 3),
                                                     max(1, n)})
    for K in horizons:
        for i, sign in product(range(3), (1.0, -1.0)):
            direction = [0.0, 0.0, 0.0]
            direction[i] = sign
            traj, _, _ = core.adversarial(case.gains, case.limits, t, case.start, K,
                                          direction, case.half, case.w, case.n)
            for k in range(min(K, n) + 1):
                if _switched(case, traj[k]):
                    break
                adv.append(traj[k])
                adv_k.append(k)
    a = np.array(adv).reshape(-1, 3)
    ab = r.boxes[np.array(adv_k, dtype=int)]
    m = shrink * (ab[:, :, 1] - ab[:, :, 0])
    adv_in = np.all((a >= ab[:, :, 0] + m - 1e-9) & (a <= ab[:, :, 1] - m + 1e-9), axis=1)
    # the reachable space: the footprints of the adversarial states and of every 5th live
    # Monte Carlo state in the hull
    hl_pts = hl_out = 0
    if len(r.hull) >= 3:
        p = np.concatenate([a, st[live][::5]])
        corners = road.rectangle_corners(p[:, 0], p[:, 1], p[:, 2], *case.footprint)
        ins = intersects_xy(Polygon(r.hull), corners[..., 0].ravel(), corners[..., 1].ravel())
        hl_pts, hl_out = len(p), int((~ins.reshape(-1, 4).all(axis=1)).sum())
    return Row(index, mode, pieces, r.status, n, mc_pts, mc_out, len(a), int((~adv_in).sum()),
               ex_pts, ex_out, hl_pts, hl_out, r.cpu_us)


def iter_rows(cases: Sequence[Case], runs: int = 100, seed: int = 1,
              modes: Sequence[str] = ("enhanced", "paper"),
              pieces: Sequence[int] = (1, DEFAULT_PIECES), shrink: float = 0.0,
              progress: bool = False) -> Iterator[Row]:
    """:func:`check` of every case in every mode, row by row; the enhanced mode alternates
    between the ``pieces`` values from case to case."""
    for i, case in enumerate(tqdm(cases, desc="segments", disable=not progress, leave=False)):
        for mode in modes:
            p = pieces[i % len(pieces)] if mode == "enhanced" else 1
            yield check(case, mode, p, runs, seed + i, shrink=shrink, index=i)


def run(cases: Sequence[Case], **kw: Any) -> list[Row]:
    """All of :func:`iter_rows` (same keywords)."""
    return list(iter_rows(cases, **kw))


def summary(rows: Sequence[Row]) -> dict[str, dict[str, int]]:
    """Per mode: cases, verified, points checked and outside (Monte Carlo, adversarial, the
    switching Monte Carlo states against the exit box of a VERIFIED analysis, and Monte
    Carlo footprints against the hull)."""
    out: dict[str, dict[str, int]] = {}
    for r in rows:
        s = out.setdefault(r.mode, dict(cases=0, verified=0, mc_points=0, mc_outside=0,
                                        adversarial_points=0, adversarial_outside=0,
                                        exit_points=0, exit_outside=0, hull_points=0,
                                        hull_outside=0))
        s["cases"] += 1
        s["verified"] += r.status == "VERIFIED"
        s["mc_points"] += r.mc_points
        s["mc_outside"] += r.mc_outside
        s["adversarial_points"] += r.adversarial_points
        s["adversarial_outside"] += r.adversarial_outside
        s["exit_points"] += r.exit_points
        s["exit_outside"] += r.exit_outside
        s["hull_points"] += r.hull_points
        s["hull_outside"] += r.hull_outside
    return out
