"""The soundness sweep's avoidance cases: the monitor's analysis of the limit-cycle detour
(``nsb_reach_avoid``) around a random parked car, against Monte Carlo runs of the real
avoidance controller.

Each case is what NSbSWR.fmu analyses when avoidance starts: the ego ahead of a car near
its line, the orbit of the car's ellipse in one direction, either over a fixed stretch of
75 samples (3 x ``slow.recheck``, as the FMU verifies it) or until the obstruction test
ends avoidance and then under the nominal law up to the switch. The runs use the same C
controller (``core.avoid_control``, then ``core.control``) with random initial states in
the box and disturbances within the bounds, extreme (bang-bang per sample) in every other
run; each run is checked up to the switch rule or the end of the stretch. There is no
adversarial search for this loop, so Monte Carlo with extreme disturbances is the check.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from shapely import intersects_xy
from shapely.geometry import Polygon
from tqdm import tqdm

from . import core, road
from .sweep import DEG, Case, Row

LD = 1.0  # the FMU's default safety distance [m]
MARGIN = 0.3  # avoid.margin [m]
STRETCH = 75  # 3 x slow.recheck samples


@dataclass(frozen=True)
class AvoidCase:
    """A segment while avoiding: the nominal case (target, limits, box, bounds), the
    obstacle (x, y, heading, length, width [m, rad]), the orbit direction (+1
    counter-clockwise, -1 clockwise) and the fixed stretch (0: until the exit rule)."""

    case: Case
    obstacle: tuple[float, float, float, float, float]
    direction: int
    fixed: int

    def orbit(self) -> core.COrbit:
        """The orbit NSbSWR.fmu builds (clearance LD + half the ego width + margin)."""
        return core.orbit(self.obstacle, LD + 0.5 * self.case.footprint[1] + MARGIN, 1.0, 3.0,
                          self.case.target.V_T, self.direction)


def avoid_segments(n: int = 50, seed: int = 2027) -> list[AvoidCase]:
    """Random detours: a car 15-22 m ahead (the ellipse reaches ~11 m ahead of it;
    avoidance starts within 15 m of it), up to 0.6 m off the ego's line, heading within 5
    deg, 4-5 m x 1.7-2 m; the target 20 m past it on the line; 2-5 m/s, steering limits
    18-25 deg; initial half-widths 2-10 cm and 0.2-0.8 deg, w 0.005-0.03 m/s (and 0.05-0.3
    deg/s); either direction; a fixed 75-sample stretch in three cases of four."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        V = rng.uniform(2, 5)
        lim = core.CLimits(2.5, rng.uniform(18, 25) * DEG, 10.0)
        xo, yo = rng.uniform(15, 22), rng.uniform(-0.6, 0.6)
        ob = (xo, yo, rng.uniform(-5, 5) * DEG, rng.uniform(4, 5), rng.uniform(1.7, 2.0))
        t = core.CWaypoint(xo + 20.0, 0.0, 0.0, V, 0.0, 1.0, 15 * DEG)
        half = (rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.1), rng.uniform(0.2, 0.8) * DEG)
        wxy = rng.uniform(0.005, 0.03)
        w = (wxy, wxy, rng.uniform(0.05, 0.3) * DEG)
        c = Case(t, lim, rng.uniform(-0.1, 0.1), half, w,  # type: ignore[arg-type]
                 start_xy=(0.0, rng.uniform(-0.5, 0.5)))
        out.append(AvoidCase(c, ob, int(rng.choice([-1, 1])), 0 if rng.random() < 0.25
                             else STRETCH))
    return out


def check_avoid(ac: AvoidCase, runs: int = 100, seed: int = 1, index: int = 0,
                horizon: int = 600) -> Row:
    """Analyse one detour and count the Monte Carlo points outside its step boxes and the
    footprints (every 5th point) outside its hull; mode ``avoid``. The runs' controller
    works on the pose plus a perception error within the case's n (extreme in the runs with
    extreme disturbances)."""
    c, o = ac.case, ac.orbit()
    spec = core.reach_spec(c.gains, c.limits, w_bound=c.w, n_bound=c.n, horizon=horizon,
                           footprint=c.footprint)
    r = core.reach(spec, c.target, c.box, orbit=o, fixed=ac.fixed)
    t = c.target
    rng = np.random.default_rng(seed)
    pts, out, foot = 0, 0, []
    for run in range(runs):
        p = [m + rng.uniform(-h, h) for m, h in zip(c.start, c.half)]
        avoiding = True
        for k in range(r.steps + 1):
            lo, hi = r.boxes[k, :, 0], r.boxes[k, :, 1]
            pts += 1
            out += not all(lo[i] - 1e-9 <= p[i] <= hi[i] + 1e-9 for i in range(3))
            if k % 5 == 0:
                foot.append(list(p))
            q = p  # the pose the controller sees
            if any(c.n):
                ns = rng.choice([-1.0, 1.0], 3) if run % 2 else rng.uniform(-1, 1, 3)
                q = [p[i] + c.n[i] * ns[i] for i in range(3)]
            e = core.control(c.gains, c.limits, t, q)
            if k == r.steps or e.xP >= 0.0 or (e.d <= t.E_d and abs(e.e_th) <= t.E_angle):
                break  # the switch rule: the run leaves the segment
            gam, obstructs = core.avoid_control(o, c.limits, q, (t.x, t.y))
            avoiding = avoiding and (obstructs or ac.fixed > 0)
            V, gam = (o.V, gam) if avoiding else (e.V, e.gamma)
            s = rng.choice([-1.0, 1.0], 3) if run % 2 else rng.uniform(-1, 1, 3)
            p = list(core.plant_step(c.limits, p, V, gam, [b * x for b, x in zip(c.w, s)]))
    hl_pts = hl_out = 0
    if len(r.hull) >= 3 and foot:
        f = np.array(foot)
        corners = road.rectangle_corners(f[:, 0], f[:, 1], f[:, 2], *c.footprint)
        ins = intersects_xy(Polygon(r.hull), corners[..., 0].ravel(), corners[..., 1].ravel())
        hl_pts, hl_out = len(f), int((~ins.reshape(-1, 4).all(axis=1)).sum())
    return Row(index, "avoid", 1, r.status, r.steps, pts, out, 0, 0, 0, 0, hl_pts, hl_out,
               r.cpu_us)


def iter_avoid_rows(cases: Sequence[AvoidCase], runs: int = 100, seed: int = 1,
                    progress: bool = False) -> Iterator[Row]:
    """:func:`check_avoid` of every case, row by row."""
    for i, ac in enumerate(tqdm(cases, desc="detours", disable=not progress, leave=False)):
        yield check_avoid(ac, runs, seed + i, index=i)

