"""The control law, the plant and the navigator through the C API: one sample of the law, one
step of the exact arc, the Eq. 9 headings, seeded Monte Carlo runs of the closed loop and
the adversarial inner bound."""

from __future__ import annotations

import ctypes as C
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..scenario import Gains, Scenario, Vehicle, Waypoint
from .lib import CControlOut, CGains, CLimits, CPose, CSimSpec, CWaypoint, _check, library


def max_waypoints() -> int:
    """Number of waypoint slots compiled into the core (and the FMU)."""
    return int(library().nsb_max_waypoints())


def gains_struct(g: Gains) -> CGains:
    return CGains(g.K_d, g.K_l, g.K_o, g.K_x, g.K_VT, g.K_theta, g.eps, int(g.literal_law))


def limits_struct(v: Vehicle) -> CLimits:
    return CLimits(v.wheelbase, v.gamma_max, v.V_max)


def waypoint_array(wps: Sequence[Waypoint | tuple[float, ...]]) -> C.Array[CWaypoint]:
    """Waypoints as a C array; a tuple is ``(x, y, th, V_T, E_d, E_angle)``."""
    arr = (CWaypoint * len(wps))()
    for i, w in enumerate(wps):
        if isinstance(w, Waypoint):
            arr[i] = CWaypoint(w.x, w.y, 0.0, w.V_T, 0.0, w.E_d, w.E_angle)
        else:
            x, y, th, vt, ed, ea = w
            arr[i] = CWaypoint(x, y, th, vt, 0.0, ed, ea)
    return arr


def control(g: CGains, lim: CLimits, target: CWaypoint, pose: Sequence[float]) -> CControlOut:
    """One evaluation of the control law (errors, V_L, B, c_c, V, gamma)."""
    out = CControlOut()
    _check(library().nsb_control_step(C.byref(g), C.byref(lim), C.byref(target),
                                      C.byref(CPose(*pose)), C.byref(out)))
    return out


def plant_step(lim: CLimits, pose: Sequence[float], V: float, gamma: float,
               w: Sequence[float] = (0.0, 0.0, 0.0), h: float = 0.02) -> tuple[float, ...]:
    """One exact-arc plant step; returns the new (x, y, theta)."""
    p = CPose(*pose)
    _check(library().nsb_plant_step_api(C.byref(lim), C.byref(p), V, gamma,
                                        (C.c_double * 3)(*w), h))
    return (p.x, p.y, p.th)


def headings(wps: C.Array[CWaypoint]) -> np.ndarray:
    """Eq. 9 headings of a waypoint array (filled in place, also returned)."""
    _check(library().nsb_headings(wps, len(wps)))
    return np.array([w.th for w in wps])


@dataclass
class SimResult:
    """Closed-loop runs: arrays indexed [run, step]; ``finish`` is the step at which the
    last waypoint was switched (-1 if never)."""

    states: np.ndarray  # (runs, steps + 1, 3)
    target: np.ndarray  # (runs, steps + 1)
    V_L: np.ndarray  # (runs, steps + 1)
    steer_sat: np.ndarray  # (runs, steps + 1)
    finish: np.ndarray  # (runs,)


def simulate(g: CGains, lim: CLimits, wps: C.Array[CWaypoint], start: Sequence[float],
             runs: int = 1, max_steps: int = 1000, dt: float = 0.02,
             x0_half: Sequence[float] = (0, 0, 0), w_bound: Sequence[float] = (0, 0, 0),
             n_bound: Sequence[float] = (0, 0, 0), seed: int = 1,
             fixed_headings: bool = False, a_max: float = math.inf, b_max: float = math.inf,
             v0: float = 0.0) -> SimResult:
    """Closed-loop point simulation of ``runs`` noisy runs in C (see nsb_simulate); the
    speed command within ``a_max``/``b_max`` [m/s^2] of the previous one (``v0`` first)."""
    spec = CSimSpec(g, lim, dt, (C.c_double * 3)(*x0_half), (C.c_double * 3)(*w_bound),
                    (C.c_double * 3)(*n_bound), max_steps, int(fixed_headings), seed, a_max,
                    b_max, v0)
    n = max_steps + 1
    states = np.zeros((runs, n, 3))
    target = np.zeros((runs, n), dtype=np.int32)
    vl = np.zeros((runs, n))
    sat = np.zeros((runs, n), dtype=np.int32)
    finish = np.zeros(runs, dtype=np.int32)
    _check(library().nsb_simulate(C.byref(spec), wps, len(wps), C.byref(CPose(*start)), runs,
                                  states, target, vl, sat, finish))
    return SimResult(states, target, vl, sat, finish)


def scenario_sim(scn: Scenario, runs: int = 1, max_steps: int | None = None,
                 **kw: object) -> SimResult:
    """:func:`simulate` on a scenario's gains, vehicle, waypoints and start."""
    steps = max_steps if max_steps is not None else int(round(scn.duration / scn.dt))
    return simulate(gains_struct(scn.gains), limits_struct(scn.vehicle),
                    waypoint_array(scn.waypoints), (scn.start.x, scn.start.y, scn.start.theta),
                    runs=runs, max_steps=steps, dt=scn.dt, **kw)  # type: ignore[arg-type]


def adversarial(g: CGains, lim: CLimits, target: CWaypoint, start: Sequence[float], K: int,
                direction: Sequence[float], x0_half: Sequence[float], w_bound: Sequence[float],
                n_bound: Sequence[float] = (0, 0, 0), dt: float = 0.02,
                max_iter: int = 30) -> tuple[np.ndarray, float, int]:
    """Bang-bang adversarial trajectory maximising direction . x_K (an inner bound).
    Returns the trajectory (K + 1, 3), the objective and the iterations used."""
    spec = CSimSpec(g, lim, dt, (C.c_double * 3)(*x0_half), (C.c_double * 3)(*w_bound),
                    (C.c_double * 3)(*n_bound), K, 1, 0, math.inf, math.inf, 0.0)
    traj = np.zeros((K + 1, 3))
    value = C.c_double()
    it = library().nsb_adversarial(C.byref(spec), C.byref(target), C.byref(CPose(*start)), K,
                                   (C.c_double * 3)(*direction), max_iter, traj.ctypes.data,
                                   C.byref(value))
    if it < 0:
        _check(it)
    return traj, value.value, it
