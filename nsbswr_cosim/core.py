"""ctypes binding of the C core's API (``libnsbswr_core.so``): the same kernels as the FMUs.

Python never re-implements the control law, the plant or the assignment: it calls them
here. The ctypes structures mirror ``fmu/capi/nsbswr_capi.h`` and ``fmu/src/types.h``;
:func:`library` checks their sizes against the C side when it loads.
"""

from __future__ import annotations

import ctypes as C
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .binaries import core_library
from .scenario import DEFAULT_GENERATORS, DEFAULT_PIECES, Gains, Scenario, Vehicle, Waypoint


class CoreError(ValueError):
    """The C API refused its arguments (the message says why)."""


class CPose(C.Structure):
    _fields_ = [("x", C.c_double), ("y", C.c_double), ("th", C.c_double)]


class CLimits(C.Structure):
    _fields_ = [("l_b", C.c_double), ("gamma_max", C.c_double), ("V_max", C.c_double)]


class CGains(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("K_d", "K_l", "K_o", "K_x", "K_VT", "K_th", "eps")] + [
        ("literal", C.c_int)]


class CWaypoint(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("x", "y", "th", "V_T", "c_T", "E_d", "E_angle")]


class CControlOut(C.Structure):
    _fields_ = [(n, C.c_double) for n in ("d", "e_VT", "e_th", "e_x", "e_y", "xP", "V_L", "B",
                                          "c_c", "V", "gamma")] + [
        ("steer_sat", C.c_int), ("speed_sat", C.c_int)]


class CSimSpec(C.Structure):
    _fields_ = [("gains", CGains), ("lim", CLimits), ("dt", C.c_double),
                ("x0_half", C.c_double * 3), ("w_bound", C.c_double * 3),
                ("n_bound", C.c_double * 3), ("max_steps", C.c_int),
                ("fixed_headings", C.c_int), ("seed", C.c_uint64), ("a_max", C.c_double),
                ("b_max", C.c_double), ("v0", C.c_double)]


NSB_MAX_HULL = 32


class CFootprint(C.Structure):
    _fields_ = [("length", C.c_double), ("width", C.c_double), ("rear", C.c_double)]


class CIv(C.Structure):
    _fields_ = [("lo", C.c_double), ("hi", C.c_double)]


class CReachSpec(C.Structure):
    _fields_ = [("gains", CGains), ("lim", CLimits), ("dt", C.c_double), ("mode", C.c_int),
                ("order", C.c_int), ("generators", C.c_int), ("horizon", C.c_int),
                ("w_bound", C.c_double * 3), ("n_bound", C.c_double * 3), ("fp", CFootprint),
                ("pieces", C.c_int), ("a_max", C.c_double), ("b_max", C.c_double),
                ("v0", CIv)]


class CPt(C.Structure):
    _fields_ = [("x", C.c_double), ("y", C.c_double)]


class CReachResult(C.Structure):
    _fields_ = [("status", C.c_int), ("reason", C.c_int), ("steps", C.c_int), ("t_f", C.c_int),
                ("fail_step", C.c_int), ("exit_box", CIv * 3), ("last_box", CIv * 3),
                ("hull_n", C.c_int), ("hull", CPt * NSB_MAX_HULL), ("cpu_us", C.c_double),
                ("message", C.c_char * 200), ("pieces", C.c_int)]


class COrbit(C.Structure):
    """nsb_orbit (fmu/src/avoid.h): the limit-cycle ellipse and its tracking law."""

    _fields_ = [("cx", C.c_double), ("cy", C.c_double), ("phi", C.c_double), ("a", C.c_double),
                ("b", C.c_double), ("cphi", C.c_double), ("sphi", C.c_double),
                ("ia", C.c_double), ("ib", C.c_double), ("mu", C.c_double), ("K_h", C.c_double),
                ("V", C.c_double), ("dir", C.c_int)]


class CFsSpec(C.Structure):
    """nsb_fs_spec (fmu/src/failsafe.h): the fail-safe braking manoeuvre's settings."""

    _fields_ = [("lim", CLimits), ("fp", CFootprint), ("dt", C.c_double),
                ("w_bound", C.c_double * 3), ("b", C.c_double), ("margin", C.c_double),
                ("obs_a_max", C.c_double), ("hold", C.c_double),
                ("static_margin", C.c_double)]


class CFsResult(C.Structure):
    _fields_ = [("verified", C.c_int), ("kind", C.c_int), ("obstacle", C.c_int),
                ("depth", C.c_double), ("clearance", C.c_double), ("t_stop", C.c_double),
                ("dist", C.c_double), ("samples", C.c_int), ("hull_n", C.c_int),
                ("hull", CPt * 32), ("end", C.c_double * 6), ("held_up", C.c_int)]


class CRisk(C.Structure):
    _fields_ = [("risk", C.c_int), ("kind", C.c_int), ("obstacle", C.c_int), ("depth", C.c_double),
                ("clear", C.c_double * 3), ("a", CPt * 3), ("b", CPt * 3), ("hit", C.c_int * 3),
                ("first_step", C.c_int), ("last_step", C.c_int), ("beyond", C.c_int)]


_STRUCTS = {"nsb_pose": CPose, "nsb_limits": CLimits, "nsb_gains": CGains,
            "nsb_waypoint": CWaypoint, "nsb_control_out": CControlOut, "nsb_sim_spec": CSimSpec,
            "nsb_reach_spec": CReachSpec, "nsb_reach_result": CReachResult, "nsb_risk": CRisk,
            "nsb_orbit": COrbit, "nsb_fs_spec": CFsSpec, "nsb_fs_result": CFsResult}
_dp = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
_ip = np.ctypeslib.ndpointer(dtype=np.int32, flags="C_CONTIGUOUS")


class CoreMismatch(ImportError):
    """The C core found is not the one this Python package was built with."""


@functools.cache
def library() -> C.CDLL:
    """Load the C API once and check the struct layouts."""
    path = core_library()
    lib = C.CDLL(str(path))
    lib.nsb_sizeof.argtypes = [C.c_char_p]
    lib.nsb_strerror.restype = C.c_char_p
    for name, cls in _STRUCTS.items():
        n = lib.nsb_sizeof(name.encode())
        if n != C.sizeof(cls):
            raise CoreMismatch(f"the C core at {path} does not match this nsbswr_cosim "
                               f"({name}: C has {n} bytes, the ctypes mirror "
                               f"{C.sizeof(cls)}): reinstall the package, or point "
                               "NSBSWR_BIN_DIR at a build of the same version")
    lib.nsb_control_step.argtypes = [C.POINTER(CGains), C.POINTER(CLimits),
                                     C.POINTER(CWaypoint), C.POINTER(CPose),
                                     C.POINTER(CControlOut)]
    lib.nsb_plant_step_api.argtypes = [C.POINTER(CLimits), C.POINTER(CPose), C.c_double,
                                       C.c_double, C.POINTER(C.c_double), C.c_double]
    lib.nsb_headings.argtypes = [C.POINTER(CWaypoint), C.c_int]
    lib.nsb_simulate.argtypes = [C.POINTER(CSimSpec), C.POINTER(CWaypoint), C.c_int,
                                 C.POINTER(CPose), C.c_int, _dp, _ip, _dp, _ip, _ip]
    lib.nsb_reach_segment.argtypes = [C.POINTER(CReachSpec), C.POINTER(CWaypoint),
                                      C.POINTER(C.c_double), C.POINTER(CReachResult),
                                      C.c_void_p, C.c_void_p]
    lib.nsb_reach_avoid_segment.argtypes = [C.POINTER(CReachSpec), C.POINTER(CWaypoint),
                                            C.POINTER(COrbit), C.c_int, C.POINTER(C.c_double),
                                            C.POINTER(CReachResult), C.c_void_p, C.c_void_p]
    lib.nsb_orbit_api.argtypes = [C.POINTER(C.c_double), C.c_double, C.c_double, C.c_double,
                                  C.c_double, C.c_int, C.POINTER(COrbit)]
    lib.nsb_avoid_api.argtypes = [C.POINTER(COrbit), C.POINTER(CLimits), C.POINTER(CPose),
                                  C.c_double, C.c_double, C.POINTER(C.c_double),
                                  C.POINTER(C.c_int)]
    lib.nsb_adversarial.argtypes = [C.POINTER(CSimSpec), C.POINTER(CWaypoint), C.POINTER(CPose),
                                    C.c_int, C.POINTER(C.c_double), C.c_int, C.c_void_p,
                                    C.POINTER(C.c_double)]
    P = C.POINTER(C.c_double)
    lib.nsb_failsafe_api.argtypes = [C.POINTER(CFsSpec), C.POINTER(CGains),
                                     C.POINTER(CWaypoint), C.c_int, C.c_int,
                                     C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_double,
                                     C.c_double, C.c_void_p, C.c_int, C.c_void_p, C.c_int,
                                     C.c_void_p, C.c_int, C.POINTER(CFsResult),
                                     C.POINTER(CFsPlan)]
    lib.nsb_failsafe_decide_api.argtypes = [
        C.POINTER(CFsSpec), C.POINTER(CGains), C.POINTER(CWaypoint), C.c_int, C.c_int,
        C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_double, C.c_double, C.c_double,
        C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.POINTER(CFsState),
        C.POINTER(CFsDecision)]
    lib.nsb_policy_acts_api.argtypes = [C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.c_void_p,
                                        C.c_int, C.c_void_p, C.c_int, C.c_double,
                                        C.POINTER(CRisk)]
    lib.nsb_geo_hull.argtypes = [P, C.c_int, P]
    lib.nsb_geo_acc_hull.argtypes = [P, C.c_int, C.c_int, P]
    lib.nsb_zono_reduce_api.argtypes = [P, P, C.c_int, C.c_int]
    lib.nsb_step_ad2_api.argtypes = [C.POINTER(CGains), C.POINTER(CLimits),
                                     C.POINTER(CWaypoint), P, C.c_double, P]
    lib.nsb_geo_seg_dist.argtypes = [P, P, P]
    lib.nsb_geo_seg_dist.restype = C.c_double
    lib.nsb_geo_convex_intersect.argtypes = [P, C.c_int, P, C.c_int]
    lib.nsb_geo_convex_dist.argtypes = [P, C.c_int, P, C.c_int, P]
    lib.nsb_geo_convex_dist.restype = C.c_double
    lib.nsb_geo_polyline_side.argtypes = [P, C.c_int, P]
    lib.nsb_geo_polyline_side.restype = C.c_double
    lib.nsb_gain_table_api.argtypes = [C.POINTER(CGains), C.POINTER(CLimits),
                                       C.POINTER(CWaypoint), C.POINTER(CPose), C.c_double,
                                       C.c_int, P, C.c_int, P]
    lib.nsb_geo_polyline_offset.argtypes = [P, C.c_int, C.c_double, P]
    # addresses of numpy buffers (c_void_p: ~5x cheaper per call than ctypes.data_as)
    V = C.c_void_p
    lib.nsb_polyline_locate.argtypes = [V, V, C.c_int, V, C.c_int, V]
    lib.nsb_polyline_window.argtypes = [V, V, C.c_int, C.c_double, C.c_double, C.c_int,
                                        C.c_double, V]
    lib.nsb_risk_api.argtypes = [P, C.c_int, P, C.c_int, P, C.c_int, P, C.c_int, C.c_double,
                                 C.c_void_p, C.c_int, C.c_double, P, C.c_double,
                                 C.POINTER(CRisk)]
    lib.nsb_occupancy_api.argtypes = [P, C.c_double, C.c_double, C.c_double, C.c_double, P]
    lib.nsb_iv_eval.argtypes = [C.c_int, C.POINTER(C.c_double), C.POINTER(C.c_double),
                                C.POINTER(C.c_double)]
    return lib


def _check(rc: int) -> None:
    if rc != 0:
        raise CoreError(library().nsb_strerror(rc).decode())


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


# ---------------------------------------------------------------- reachability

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


# ---------------------------------------------------------------- geometry and risk

def _arr(pts) -> C.Array:
    """Points as a C double array (x0, y0, x1, ...; at least 2 slots); the array owns a copy
    (numpy does the flattening: a list comprehension cost ~10 us per 32-point window)."""
    flat = np.array(pts, dtype=np.float64).reshape(-1)
    if flat.size < 2:
        flat = np.resize(flat, 2) if flat.size else np.zeros(2)
    return (C.c_double * flat.size).from_buffer(flat)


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


def occupancy(obstacle: Sequence[float], t0: float, t1: float, a_max: float = 3.0,
              LD: float = 0.0) -> np.ndarray:
    """A moving obstacle's occupancy over [t0, t1] s (the FMU's own rectangle, (4, 2)):
    obstacle = (x, y, heading, length, width, speed, kappa_lo, kappa_hi)."""
    o = (C.c_double * 8)(*obstacle)
    r = (C.c_double * 8)()
    _check(library().nsb_occupancy_api(o, t0, t1, a_max, LD, r))
    return np.array(r[:], dtype=float).reshape(4, 2)


def policy_acts(hull, left=(), right=(), obstacles=(), LD: float = 1.0) -> tuple[bool, CRisk]:
    """Whether a hull's prediction acts (fmu/src/policy.h): it enters an obstacle grown by LD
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


def gain_table(g: CGains, lim: CLimits, target: CWaypoint, start: Sequence[float],
               K: Sequence[float], steps: int = 100, dt: float = 0.02) -> np.ndarray:
    """Rotation [rad] of the nominal path's direction for each K_theta, relative to g's
    K_theta (Algorithm 3's table; the same C code the FMU runs online)."""
    Ka = (C.c_double * len(K))(*K)
    rot = (C.c_double * len(K))()
    _check(library().nsb_gain_table_api(C.byref(g), C.byref(lim), C.byref(target),
                                        C.byref(CPose(*start)), dt, steps, Ka, len(K), rot))
    return np.array(rot[:])


# ---------------------------------------------------------------- fail-safe

NSB_FS_MAX = 1024


class CFsPlan(C.Structure):
    _fields_ = [("n", C.c_int), ("V", C.c_double * NSB_FS_MAX), ("tg", C.c_double * NSB_FS_MAX)]


class CFsState(C.Structure):
    _fields_ = [("held", CFsPlan), ("from_", C.c_int), ("V_prev", C.c_double),
                ("tg_prev", C.c_double), ("mode", C.c_int)]


class CFsDecision(C.Structure):
    _fields_ = [("mode", C.c_int), ("V", C.c_double), ("tg", C.c_double),
                ("first", CFsResult), ("last", CFsResult)]


FS_MODES = {0: "nominal", 4: "brake", 5: "emergency"}
_STRUCTS.update({"nsb_fs_state": CFsState, "nsb_fs_decision": CFsDecision})


class FailSafe:
    """The fail-safe decision of NSbSWR.fmu sample by sample (nsb_fs_decide), for tests and
    studies without the FMU: ``decide`` takes the command and the surroundings of one
    sample and returns (mode, V, tan gamma) to send; the held plan lives in ``state``."""

    def __init__(self, g: CGains, lim: CLimits, wps: C.Array[CWaypoint], *, b: float,
                 b_emergency: float = math.inf, dt: float = 0.02,
                 w_bound: Sequence[float] = (0, 0, 0), margin: float = 0.2,
                 obs_a_max: float = 3.0,
                 footprint: tuple[float, float, float] = (4.0, 1.8, 0.7), hold: float = 0.0,
                 static_margin: float = 0.0):
        self.spec = CFsSpec(lim, CFootprint(*footprint), dt, (C.c_double * 3)(*w_bound), b,
                            margin, obs_a_max, hold, static_margin)
        self.g, self.wps, self.b_emergency = g, wps, b_emergency
        self.state = CFsState()
        self.last = CFsDecision()

    def decide(self, cur: int, pose: Sequence[float], half: Sequence[float], V: float,
               tg: float, left: np.ndarray | None = None, right: np.ndarray | None = None,
               obstacles: Sequence[Sequence[float]] = ()) -> tuple[str, float, float]:
        lf = np.ascontiguousarray(left if left is not None else np.zeros((0, 2)), dtype=float)
        rt = np.ascontiguousarray(right if right is not None else np.zeros((0, 2)), dtype=float)
        ob = np.ascontiguousarray(np.asarray(obstacles, dtype=float).reshape(-1, 6))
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
    """The verified fail-safe (fmu/src/failsafe.h) from ``pose`` with the box of
    half-widths ``half`` about it: the first command V [m/s], tan(gamma) ``tg`` (NaN: the
    law's), then braking at ``b`` [m/s^2] along the law's path towards wps[cur:]; borders
    as (n, 2) arrays, obstacles as (x, y, heading, length, width, speed) rows. Returns the
    result and the plan as an (n, 2) array of (V, tan gamma) per sample. A static obstacle
    (speed <= 0.1 m/s) is kept ``static_margin`` away when that is more than ``margin``."""
    spec = CFsSpec(lim, CFootprint(*footprint), dt, (C.c_double * 3)(*w_bound), b, margin,
                   obs_a_max, 0.0, static_margin)
    lf = np.ascontiguousarray(left if left is not None else np.zeros((0, 2)), dtype=float)
    rt = np.ascontiguousarray(right if right is not None else np.zeros((0, 2)), dtype=float)
    ob = np.ascontiguousarray(np.asarray(obstacles, dtype=float).reshape(-1, 6))
    res, plan = CFsResult(), CFsPlan()
    box = (C.c_double * 6)(*[v for m, h in zip(pose, half) for v in (m - h, m + h)])
    _check(library().nsb_failsafe_api(C.byref(spec), C.byref(g), wps, len(wps), cur,
                                      (C.c_double * 3)(*pose), box, V, tg, lf.ctypes.data,
                                      len(lf), rt.ctypes.data, len(rt), ob.ctypes.data, len(ob),
                                      C.byref(res), C.byref(plan)))
    n = plan.n
    return res, np.column_stack([np.array(plan.V[:n]), np.array(plan.tg[:n])])
