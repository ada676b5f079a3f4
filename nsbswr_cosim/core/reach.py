"""The reachability monitor through the C API: one segment's analysis (nominal or on the limit
cycle), the limit cycle itself, Algorithm 3's gain table, and the monitor's numerics for
property tests."""

from __future__ import annotations

import ctypes as C
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..scenario import DEFAULT_GENERATORS, DEFAULT_PIECES
from .lib import (
    CFootprint,
    CGains,
    CIv,
    CLimits,
    COrbit,
    CoreError,
    CPose,
    CReachResult,
    CReachSpec,
    CWaypoint,
    _check,
    library,
)

MODES = {"paper": 1, "enhanced": 2}


STATUS = {0: "NONE", 1: "VERIFIED", 2: "UNVERIFIED", 3: "ERROR"}


@dataclass
class ReachResult:
    """One segment's analysis: status, t_f [steps], per-step boxes (steps + 1, 3, 2),
    inter-sample boxes (steps, 3, 2), the reachable-space hull (n, 2), CPU time [us], the
    most zonotopes the enhanced mode's set was split into."""

    status: str
    reason: int
    message: str
    steps: int
    t_f: int
    boxes: np.ndarray
    apriori: np.ndarray
    exit_box: np.ndarray
    hull: np.ndarray
    cpu_us: float
    pieces: int = 1

    @property
    def verified(self) -> bool:
        return self.status == "VERIFIED"


def reach_spec(g: CGains, lim: CLimits, dt: float = 0.02, mode: str = "enhanced",
               order: int = 2, generators: int = DEFAULT_GENERATORS, horizon: int = 750,
               w_bound: Sequence[float] = (0, 0, 0), n_bound: Sequence[float] = (0, 0, 0),
               footprint: tuple[float, float, float] = (4.0, 1.8, 0.7),
               pieces: int = DEFAULT_PIECES, a_max: float = math.inf,
               b_max: float = math.inf, v0: tuple[float, float] = (0.0, 0.0)) -> CReachSpec:
    """A reachability specification (footprint = length, width, rear overhang [m];
    ``pieces``: zonotopes the enhanced mode may split its set into; ``a_max``, ``b_max``
    [m/s^2]: the speed command's limits, ``v0`` the interval of the command before the
    first sample [m/s])."""
    if mode not in MODES:
        raise CoreError(f"mode: expected one of {sorted(MODES)}, got {mode!r}")
    return CReachSpec(g, lim, dt, MODES[mode], order, generators, horizon,
                      (C.c_double * 3)(*w_bound), (C.c_double * 3)(*n_bound),
                      CFootprint(*footprint), pieces, a_max, b_max, CIv(*v0))


def reach(spec: CReachSpec, target: CWaypoint, x0: Sequence[Sequence[float]],
          orbit: COrbit | None = None, fixed: int = 0) -> ReachResult:
    """Analyse one segment from the initial box x0 = [[x_lo, x_hi], [y..], [th..]]; with an
    orbit, while avoiding on it (over ``fixed`` steps, or with 0 until avoid.h's exit rule
    and then with the nominal law: nsb_reach_avoid)."""
    res = CReachResult()
    h = max(int(spec.horizon), 1)
    boxes = np.full((h + 1, 3, 2), np.nan)
    apri = np.full((h, 3, 2), np.nan)
    flat = (C.c_double * 6)(*[float(v) for pair in x0 for v in pair])
    if orbit is None:
        _check(library().nsb_reach_segment(C.byref(spec), C.byref(target), flat, C.byref(res),
                                           boxes.ctypes.data, apri.ctypes.data))
    else:
        _check(library().nsb_reach_avoid_segment(C.byref(spec), C.byref(target), C.byref(orbit),
                                                 fixed, flat, C.byref(res), boxes.ctypes.data,
                                                 apri.ctypes.data))
    n = res.steps
    return ReachResult(STATUS.get(res.status, str(res.status)), res.reason,
                       res.message.decode(errors="replace"), n, res.t_f, boxes[: n + 1],
                       apri[:n], np.array([[b.lo, b.hi] for b in res.exit_box]),
                       np.array([[p.x, p.y] for p in res.hull[: res.hull_n]]), res.cpu_us,
                       res.pieces)


def orbit(obstacle: Sequence[float], clearance: float, mu: float, K_h: float, V: float,
          direction: int) -> COrbit:
    """The avoidance orbit of an obstacle (x, y, heading, length, width) for a clearance
    (LD + half the footprint width + margin) [m], as NSbSWR.fmu builds it."""
    o = COrbit()
    _check(library().nsb_orbit_api((C.c_double * 5)(*obstacle), clearance, mu, K_h, V,
                                   direction, C.byref(o)))
    return o


def avoid_control(o: COrbit, lim: CLimits, pose: Sequence[float],
                  target: Sequence[float]) -> tuple[float, bool]:
    """The avoidance controller's steering at pose and whether o obstructs the way to the
    target point: (gamma [rad], obstructs)."""
    g, ob = C.c_double(), C.c_int()
    _check(library().nsb_avoid_api(C.byref(o), C.byref(lim), C.byref(CPose(*pose)),
                                   float(target[0]), float(target[1]), C.byref(g), C.byref(ob)))
    return g.value, bool(ob.value)


IV_OPS = ["add", "sub", "mul", "div", "sqr", "sqrt", "sin", "cos", "tan", "atan", "atan2",
          "sinc", "dsinc", "wrap"]


def iv_eval(op: str, a: Sequence[float], b: Sequence[float] = (0.0, 0.0),
            lib: C.CDLL | None = None) -> tuple[float, float]:
    """One outward-rounded interval operation of the C core (for property tests)."""
    lib = lib or library()
    out = (C.c_double * 2)()
    rc = lib.nsb_iv_eval(IV_OPS.index(op), (C.c_double * 2)(*a), (C.c_double * 2)(*b), out)
    _check(rc)
    return out[0], out[1]


def step_ad2(gains: CGains, lim: CLimits, target: CWaypoint, box: Sequence[Sequence[float]],
             h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """The C core's second-order interval AD of the one-sample closed-loop map over a box
    ((lo, hi) per state): value (3, 2), Jacobian (3, 3, 2) (row = component), Hessians
    (3, 3, 3, 2) and whether a clip straddles a limit over the box (for property tests)."""
    out = (C.c_double * 60)()
    flat = (C.c_double * 6)(*[v for b in box for v in b])
    rc = library().nsb_step_ad2_api(C.byref(gains), C.byref(lim), C.byref(target), flat, h, out)
    if rc < 0:
        _check(rc)
    a = np.array(out[:])
    H = np.empty((3, 3, 3, 2))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                q = ((0, 1, 2), (1, 3, 4), (2, 4, 5))[j][k]
                H[i, j, k] = a[24 + 12 * i + 2 * q: 26 + 12 * i + 2 * q]
    return a[:6].reshape(3, 2), a[6:24].reshape(3, 3, 2), H, bool(rc)


def zono_reduce(centre: Sequence[float], generators: np.ndarray, max_gen: int) -> np.ndarray:
    """The C core's zonotope order reduction: at most max_gen generators (rows) enclosing
    the zonotope centre + generators' xi, xi in [-1, 1]^m (the centre is unchanged)."""
    g = np.ascontiguousarray(generators, dtype=np.float64).copy()
    buf = (C.c_double * max(3 * len(g), 3 * (max_gen + 3)))(*g.ravel())
    k = library().nsb_zono_reduce_api((C.c_double * 3)(*centre), buf, len(g), max_gen)
    if k < 0:
        _check(k)
    return np.array(buf[: 3 * k]).reshape(-1, 3)


def gain_table(g: CGains, lim: CLimits, target: CWaypoint, start: Sequence[float],
               K: Sequence[float], steps: int = 100, dt: float = 0.02) -> np.ndarray:
    """Rotation [rad] of the nominal path's direction for each K_theta, relative to g's
    K_theta (Algorithm 3's table; the same C code the FMU runs online)."""
    Ka = (C.c_double * len(K))(*K)
    rot = (C.c_double * len(K))()
    _check(library().nsb_gain_table_api(C.byref(g), C.byref(lim), C.byref(target),
                                        C.byref(CPose(*start)), dt, steps, Ka, len(K), rot))
    return np.array(rot[:])
