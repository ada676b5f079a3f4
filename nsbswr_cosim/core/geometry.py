"""The geometry and the risk check through the C API: hulls, distances, polylines, the risk
check of a hull, a moving obstacle's occupancy, whether a prediction acts."""

from __future__ import annotations

import ctypes as C
from collections.abc import Sequence

import numpy as np

from .lib import CRisk, _arr, _check, library


def _hull(points, call) -> np.ndarray:
    """Vertices (k, 2) a C hull routine writes: call(points, n, out) returns k or an error."""
    n = len(points)
    out = (C.c_double * (2 * n + 2))()
    k = call(_arr(points), n, out)
    if k < 0:
        _check(k)
    return np.array(out[: 2 * k]).reshape(-1, 2)


def convex_hull(points) -> np.ndarray:
    """The C core's convex hull (counter-clockwise)."""
    return _hull(points, library().nsb_geo_hull)


def enclosing_hull(points, max_n: int) -> np.ndarray:
    """The convex hull of points simplified to at most ``max_n`` vertices that still
    enclose it (counter-clockwise)."""
    return _hull(points, lambda p, n, out: library().nsb_geo_hull_enclosing(p, n, max_n, out))


def streamed_hull(points, chunk: int = 12) -> np.ndarray:
    """The same hull through the monitor's streaming accumulator (points added ``chunk``
    at a time, compacted whenever its buffer fills; for property tests)."""
    return _hull(points, lambda p, n, out: library().nsb_geo_acc_hull(p, n, chunk, out))


def segment_distance(s1, s2) -> tuple[float, np.ndarray]:
    c = (C.c_double * 4)()
    d = library().nsb_geo_seg_dist(_arr(s1), _arr(s2), c)
    return d, np.array(c[:]).reshape(2, 2)


def convex_intersect(P, Q) -> bool:
    return bool(library().nsb_geo_convex_intersect(_arr(P), len(P), _arr(Q), len(Q)))


def convex_distance(P, Q) -> tuple[float, np.ndarray]:
    c = (C.c_double * 4)()
    d = library().nsb_geo_convex_dist(_arr(P), len(P), _arr(Q), len(Q), c)
    return d, np.array(c[:]).reshape(2, 2)


def polyline_side(line, p) -> float:
    return library().nsb_geo_polyline_side(_arr(line), len(line), _arr([p]))


def polyline_offset(line, d: float) -> np.ndarray:
    """The C core's offset of a polyline by d to its left (mitred joints)."""
    n = len(line)
    out = (C.c_double * (2 * n))()
    _check(library().nsb_geo_polyline_offset(_arr(line), n, d, out))
    return np.frombuffer(out, dtype=np.float64).reshape(-1, 2).copy()


class Polyline:
    """A polyline and its vertices' arc lengths as C arrays, converted once, for the C core's
    boundary-window functions (the master asks them many times per run)."""

    def __init__(self, line: np.ndarray):
        self.xy = np.ascontiguousarray(line, dtype=np.float64).reshape(-1, 2)
        seg = np.diff(self.xy, axis=0)
        self.s = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        self.n = len(self.xy)
        self._line, self._s = self.xy.ctypes.data, self.s.ctypes.data

    def locate(self, points: np.ndarray) -> np.ndarray:
        """Arc length of the polyline point nearest each of points (N, 2)."""
        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        out = np.empty(len(pts))
        _check(library().nsb_polyline_locate(self._line, self._s, self.n, pts.ctypes.data,
                                             len(pts), out.ctypes.data))
        return out

    def window(self, lo: float, hi: float, m: int, inward: float) -> np.ndarray:
        """The part between arc lengths lo and hi resampled at m points, shifted inward by
        its chords' largest deviation (geo_polyline_window)."""
        out = np.empty((m, 2))
        _check(library().nsb_polyline_window(self._line, self._s, self.n, lo, hi, m, inward,
                                             out.ctypes.data))
        return out


RISK_KINDS = {0: None, 1: "left", 2: "right", 3: "obstacle"}


def risk_check(hull, left=(), right=(), obstacles=(), LD: float = 1.0,
               apriori: np.ndarray | None = None, dt: float = 0.02,
               footprint: tuple[float, float, float] = (4.0, 1.8, 0.7),
               a_max: float = 3.0) -> CRisk:
    """The risk assessment of a hull (obstacles as (x, y, th, length, width, speed)); with
    the analysis' inter-sample boxes (steps, 3, 2), moving obstacles are compared step by
    step with their predicted occupancy."""
    out = CRisk()
    ap = None
    steps = 0
    if apriori is not None:
        ap = np.ascontiguousarray(apriori, dtype=float).reshape(-1, 6)
        steps = len(ap)
    _check(library().nsb_risk_api(_arr(hull), len(hull), _arr(left), len(left), _arr(right),
                                  len(right), _arr(obstacles), len(obstacles), LD,
                                  None if ap is None else ap.ctypes.data, steps, dt,
                                  (C.c_double * 3)(*footprint), a_max, C.byref(out)))
    return out


OBS_PATH = 12  # points of an obstacle's path ahead (NSB_OBS_PATH, fmu/src/base/sizes.h)
OCC_PIECES = 6  # rectangles of one occupancy at the most (NSB_OCC_PIECES, occupancy.h)


def obstacle_row(obstacle: Sequence[float], path: Sequence[Sequence[float]] = ()) -> list:
    """The C API's obstacle row (NSB_OBS_ROW): obstacle = (x, y, heading, length, width,
    speed[, kappa_lo, kappa_hi[, s_max[, turn_lo, turn_hi[, lat, lat_max, head]]]]), the
    ones left out 0, and its path ahead (at most OBS_PATH points)."""
    head = list(obstacle)[:14] + [0.0] * (14 - min(len(obstacle), 14))
    pts = list(path)[:OBS_PATH]
    pad = [0.0] * (OBS_PATH - len(pts))
    return [*head, float(len(pts)), *[p[0] for p in pts], *pad, *[p[1] for p in pts], *pad]


def occupancy_pieces(obstacle: Sequence[float], t0: float, t1: float, a_max: float = 3.0,
                     LD: float = 0.0, path: Sequence[Sequence[float]] = ()) -> np.ndarray:
    """A moving obstacle's occupancy over [t0, t1] s, the FMU's own rectangles (n, 4, 2):
    with a path ahead (its lanes' centre line from its footprint centre on), rectangles
    along it (the lane model); else the kinematic model's one (see :func:`occupancy`)."""
    row = obstacle_row(obstacle, path)
    o = (C.c_double * len(row))(*row)
    r = (C.c_double * (8 * OCC_PIECES))()
    n = C.c_int()
    _check(library().nsb_occupancy_api(o, t0, t1, a_max, LD, r, C.byref(n)))
    return np.array(r[: 8 * n.value], dtype=float).reshape(n.value, 4, 2)


def occupancy(obstacle: Sequence[float], t0: float, t1: float, a_max: float = 3.0,
              LD: float = 0.0) -> np.ndarray:
    """A moving obstacle's occupancy over [t0, t1] s by the kinematic model (the FMU's own
    rectangle, (4, 2)): obstacle = (x, y, heading, length, width, speed, kappa_lo,
    kappa_hi[, s_max[, turn_lo, turn_hi]]) (s_max: the furthest it may travel along its
    path, its stop line; 0 or left out: no bound; turn_lo, turn_hi [rad]: how far its
    heading may turn right and left from now, 0, 0 or left out: not given)."""
    return occupancy_pieces(list(obstacle)[:11], t0, t1, a_max, LD)[0]


def policy_acts(hull, left=(), right=(), obstacles=(), LD: float = 1.0) -> tuple[bool, CRisk]:
    """Whether a hull's prediction acts (fmu/src/policy/policy.h): it enters an obstacle grown by LD
    or crosses a border itself; one that only enters the road's LD margin is reported (the
    risk, as reported, is the second value). Static obstacles (x, y, th, length, width,
    speed)."""
    out = CRisk()
    rc = library().nsb_policy_acts_api(_arr(hull), len(hull), _arr(left), len(left),
                                       _arr(right), len(right), _arr(obstacles), len(obstacles),
                                       LD, C.byref(out))
    if rc < 0:
        _check(rc)
    return bool(rc), out
