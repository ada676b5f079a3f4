"""The verified fail-safe through the C API: the braking plan from a pose and its enclosure,
and the per-sample decision."""

from __future__ import annotations

import ctypes as C
import math
from collections.abc import Sequence

import numpy as np

from .geometry import OBS_PATH, obstacle_row
from .lib import (
    CFootprint,
    CFsDecision,
    CFsPlan,
    CFsResult,
    CFsSpec,
    CFsState,
    CGains,
    CLimits,
    CWaypoint,
    _check,
    library,
)

FS_MODES = {0: "nominal", 4: "brake", 5: "emergency"}


def _obstacle_rows(obstacles: Sequence[Sequence[float]]) -> np.ndarray:
    """Obstacles as the C API's rows (:func:`obstacle_row`): (x, y, heading, length, width,
    speed[, kappa_lo, kappa_hi[, s_max[, turn_lo, turn_hi[, lat, lat_max, head]]]]), the
    ones left out 0 (straight on, no stop line, no turn bounds, no path)."""
    rows = [obstacle_row(o) for o in obstacles]
    return np.ascontiguousarray(np.asarray(rows, dtype=float).reshape(-1, 15 + 2 * OBS_PATH))


class FailSafe:
    """The fail-safe decision of NSbSWR.fmu sample by sample (nsb_fs_decide), for tests and
    studies without the FMU: ``decide`` takes the command and the surroundings of one
    sample and returns (mode, V, tan gamma) to send; the held plan lives in ``state``."""

    def __init__(self, g: CGains, lim: CLimits, wps: C.Array[CWaypoint], *, b: float,
                 b_emergency: float = math.inf, dt: float = 0.02,
                 w_bound: Sequence[float] = (0, 0, 0), margin: float = 0.2,
                 obs_a_max: float = 3.0,
                 footprint: tuple[float, float, float] = (4.0, 1.8, 0.7), hold: float = 0.0,
                 static_margin: float = 0.0, a: float = math.inf,
                 junction: np.ndarray | None = None, follow: tuple[float, float] = (0.0, 0.0)):
        # junction: the junction box, (n, 2) counter-clockwise vertices (kept alive here);
        # follow: a follower's reaction time [s] and braking [m/s^2] (0: any behaviour)
        self._box = np.ascontiguousarray(junction if junction is not None else np.zeros((0, 2)),
                                         dtype=float)
        self.spec = CFsSpec(lim, CFootprint(*footprint), dt, (C.c_double * 3)(*w_bound), b,
                            margin, obs_a_max, hold, static_margin, a,
                            self._box.ctypes.data if len(self._box) else None, len(self._box),
                            *follow)
        self.g, self.wps, self.b_emergency = g, wps, b_emergency
        self.state = CFsState()
        self.last = CFsDecision()

    def decide(self, cur: int, pose: Sequence[float], half: Sequence[float], V: float,
               tg: float, left: np.ndarray | None = None, right: np.ndarray | None = None,
               obstacles: Sequence[Sequence[float]] = ()) -> tuple[str, float, float]:
        lf = np.ascontiguousarray(left if left is not None else np.zeros((0, 2)), dtype=float)
        rt = np.ascontiguousarray(right if right is not None else np.zeros((0, 2)), dtype=float)
        ob = _obstacle_rows(obstacles)
        box = (C.c_double * 6)(*[v for m, h in zip(pose, half) for v in (m - h, m + h)])
        d = CFsDecision()
        _check(library().nsb_failsafe_decide_api(
            C.byref(self.spec), C.byref(self.g), self.wps, len(self.wps), cur,
            (C.c_double * 3)(*pose), box, V, tg, self.b_emergency, lf.ctypes.data, len(lf),
            rt.ctypes.data, len(rt), ob.ctypes.data, len(ob), C.byref(self.state),
            C.byref(d)))
        self.last = d
        return FS_MODES[d.mode], d.V, d.tg


def failsafe(g: CGains, lim: CLimits, wps: C.Array[CWaypoint], cur: int, pose: Sequence[float],
             half: Sequence[float], V: float, tg: float = math.nan, *, b: float,
             dt: float = 0.02, w_bound: Sequence[float] = (0, 0, 0), margin: float = 0.2,
             obs_a_max: float = 3.0, footprint: tuple[float, float, float] = (4.0, 1.8, 0.7),
             left: np.ndarray | None = None, right: np.ndarray | None = None,
             obstacles: Sequence[Sequence[float]] = (),
             static_margin: float = 0.0) -> tuple[CFsResult, np.ndarray]:
    """The verified fail-safe (fmu/src/policy/failsafe.h) from ``pose`` with the box of
    half-widths ``half`` about it: the first command V [m/s], tan(gamma) ``tg`` (NaN: the
    law's), then braking at ``b`` [m/s^2] along the law's path towards wps[cur:]; borders
    as (n, 2) arrays, obstacles as (x, y, heading, length, width, speed) rows. Returns the
    result and the plan as an (n, 2) array of (V, tan gamma) per sample. A static obstacle
    (speed <= 0.1 m/s) is kept ``static_margin`` away when that is more than ``margin``."""
    spec = CFsSpec(lim, CFootprint(*footprint), dt, (C.c_double * 3)(*w_bound), b, margin,
                   obs_a_max, 0.0, static_margin, math.inf, None, 0, 0.0, 0.0)
    lf = np.ascontiguousarray(left if left is not None else np.zeros((0, 2)), dtype=float)
    rt = np.ascontiguousarray(right if right is not None else np.zeros((0, 2)), dtype=float)
    ob = _obstacle_rows(obstacles)
    res, plan = CFsResult(), CFsPlan()
    box = (C.c_double * 6)(*[v for m, h in zip(pose, half) for v in (m - h, m + h)])
    _check(library().nsb_failsafe_api(C.byref(spec), C.byref(g), wps, len(wps), cur,
                                      (C.c_double * 3)(*pose), box, V, tg, lf.ctypes.data,
                                      len(lf), rt.ctypes.data, len(rt), ob.ctypes.data, len(ob),
                                      C.byref(res), C.byref(plan)))
    n = plan.n
    return res, np.column_stack([np.array(plan.V[:n]), np.array(plan.tg[:n])])


def lane_change(g: CGains, lim: CLimits, wps: C.Array[CWaypoint], cur: int,
                pose: Sequence[float], half: Sequence[float], V0: float, dist: float, *,
                b: float, a: float = math.inf, dt: float = 0.02,
                w_bound: Sequence[float] = (0, 0, 0), margin: float = 0.2,
                obs_a_max: float = 3.0, footprint: tuple[float, float, float] = (4.0, 1.8, 0.7),
                obstacles: Sequence[Sequence[float]] = (), hold: float = 0.0,
                static_margin: float = 0.0, follow: tuple[float, float] = (0.0, 0.0)
                ) -> tuple[bool, CFsResult]:
    """Whether a lane change verifies (fmu/src/policy/lanes.h, nsb_lane_verify): from
    ``pose`` with the box of half-widths ``half`` about it, the first command V0 [m/s],
    the law towards wps[cur:] (the waypoints in the new lane) for ``dist`` metres, then a
    stop at ``b``, against the obstacles' rows as for :func:`failsafe`; ``follow``: a
    follower's reaction time [s] and braking [m/s^2] (0: any behaviour). Returns whether it
    verified and the check."""
    spec = CFsSpec(lim, CFootprint(*footprint), dt, (C.c_double * 3)(*w_bound), b, margin,
                   obs_a_max, hold, static_margin, a, None, 0, *follow)
    ob = _obstacle_rows(obstacles)
    res, ok = CFsResult(), C.c_int(0)
    box = (C.c_double * 6)(*[v for m, h in zip(pose, half) for v in (m - h, m + h)])
    _check(library().nsb_lane_verify_api(C.byref(spec), C.byref(g), wps, len(wps), cur,
                                         (C.c_double * 3)(*pose), box, V0, dist,
                                         ob.ctypes.data, len(ob), C.byref(res), C.byref(ok)))
    return bool(ok.value), res
