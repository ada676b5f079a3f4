"""The C API library (``libnsbswr_core.so``) loaded once, the ctypes mirrors of its structs
(``fmu/capi/nsbswr_capi.h``, ``fmu/src/base/types.h``; their sizes checked against the C
side at load), the argument types of every entry point, and its error codes as
:class:`CoreError`."""

from __future__ import annotations

import ctypes as C
import functools

import numpy as np

from ..binaries import core_library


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
    """nsb_orbit (fmu/src/law/avoid.h): the limit-cycle ellipse and its tracking law."""

    _fields_ = [("cx", C.c_double), ("cy", C.c_double), ("phi", C.c_double), ("a", C.c_double),
                ("b", C.c_double), ("cphi", C.c_double), ("sphi", C.c_double),
                ("ia", C.c_double), ("ib", C.c_double), ("mu", C.c_double), ("K_h", C.c_double),
                ("V", C.c_double), ("dir", C.c_int)]


class CFsSpec(C.Structure):
    """nsb_fs_spec (fmu/src/policy/failsafe.h): the fail-safe braking manoeuvre's settings."""

    _fields_ = [("lim", CLimits), ("fp", CFootprint), ("dt", C.c_double),
                ("w_bound", C.c_double * 3), ("b", C.c_double), ("margin", C.c_double),
                ("obs_a_max", C.c_double), ("hold", C.c_double),
                ("static_margin", C.c_double), ("a", C.c_double),
                ("box", C.c_void_p), ("box_n", C.c_int), ("follow_react", C.c_double),
                ("follow_b", C.c_double)]


class CFsResult(C.Structure):
    _fields_ = [("verified", C.c_int), ("kind", C.c_int), ("obstacle", C.c_int),
                ("depth", C.c_double), ("clearance", C.c_double), ("t_stop", C.c_double),
                ("dist", C.c_double), ("samples", C.c_int), ("hull_n", C.c_int),
                ("hull", CPt * 32), ("end", C.c_double * 6), ("held_up", C.c_int)]


class CRisk(C.Structure):
    _fields_ = [("risk", C.c_int), ("kind", C.c_int), ("obstacle", C.c_int), ("depth", C.c_double),
                ("clear", C.c_double * 3), ("a", CPt * 3), ("b", CPt * 3), ("hit", C.c_int * 3),
                ("first_step", C.c_int), ("last_step", C.c_int), ("beyond", C.c_int)]


NSB_FS_MAX = 1024


class CFsPlan(C.Structure):
    _fields_ = [("n", C.c_int), ("V", C.c_double * NSB_FS_MAX), ("tg", C.c_double * NSB_FS_MAX)]


class CFsState(C.Structure):
    _fields_ = [("held", CFsPlan), ("from_", C.c_int), ("through", C.c_int),
                ("V_prev", C.c_double), ("tg_prev", C.c_double), ("mode", C.c_int)]


class CFsDecision(C.Structure):
    _fields_ = [("mode", C.c_int), ("V", C.c_double), ("tg", C.c_double),
                ("first", CFsResult), ("last", CFsResult)]


_STRUCTS = {"nsb_pose": CPose, "nsb_limits": CLimits, "nsb_gains": CGains,
            "nsb_waypoint": CWaypoint, "nsb_control_out": CControlOut, "nsb_sim_spec": CSimSpec,
            "nsb_reach_spec": CReachSpec, "nsb_reach_result": CReachResult, "nsb_risk": CRisk,
            "nsb_orbit": COrbit, "nsb_fs_spec": CFsSpec, "nsb_fs_result": CFsResult}


_dp = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")


_ip = np.ctypeslib.ndpointer(dtype=np.int32, flags="C_CONTIGUOUS")


class CoreMismatch(ImportError):
    """The C core found is not the one this Python package was built with."""


def _policy_types(lib: C.CDLL) -> None:
    """The argument types of the policy's calls: the fail-safe, the lane change, the acts
    rule."""
    lib.nsb_failsafe_api.argtypes = [C.POINTER(CFsSpec), C.POINTER(CGains),
                                     C.POINTER(CWaypoint), C.c_int, C.c_int,
                                     C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_double,
                                     C.c_double, C.c_void_p, C.c_int, C.c_void_p, C.c_int,
                                     C.c_void_p, C.c_int, C.POINTER(CFsResult),
                                     C.POINTER(CFsPlan)]
    lib.nsb_lane_verify_api.argtypes = [
        C.POINTER(CFsSpec), C.POINTER(CGains), C.POINTER(CWaypoint), C.c_int, C.c_int,
        C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_double, C.c_double, C.c_void_p,
        C.c_int, C.POINTER(CFsResult), C.POINTER(C.c_int)]
    lib.nsb_failsafe_decide_api.argtypes = [
        C.POINTER(CFsSpec), C.POINTER(CGains), C.POINTER(CWaypoint), C.c_int, C.c_int,
        C.POINTER(C.c_double), C.POINTER(C.c_double), C.c_double, C.c_double, C.c_double,
        C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.POINTER(CFsState),
        C.POINTER(CFsDecision)]
    lib.nsb_policy_acts_api.argtypes = [C.c_void_p, C.c_int, C.c_void_p, C.c_int, C.c_void_p,
                                        C.c_int, C.c_void_p, C.c_int, C.c_double,
                                        C.POINTER(CRisk)]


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
    _policy_types(lib)
    lib.nsb_geo_hull.argtypes = [P, C.c_int, P]
    lib.nsb_geo_acc_hull.argtypes = [P, C.c_int, C.c_int, P]
    lib.nsb_geo_hull_enclosing.argtypes = [P, C.c_int, C.c_int, P]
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
    lib.nsb_occupancy_api.argtypes = [P, C.c_double, C.c_double, C.c_double, C.c_double, P,
                                      C.POINTER(C.c_int)]
    lib.nsb_iv_eval.argtypes = [C.c_int, C.POINTER(C.c_double), C.POINTER(C.c_double),
                                C.POINTER(C.c_double)]
    return lib


def _check(rc: int) -> None:
    if rc != 0:
        raise CoreError(library().nsb_strerror(rc).decode())


def _arr(pts) -> C.Array:
    """Points as a C double array (x0, y0, x1, ...; at least 2 slots); the array owns a copy
    (numpy does the flattening: a list comprehension cost ~10 us per 32-point window)."""
    flat = np.array(pts, dtype=np.float64).reshape(-1)
    if flat.size < 2:
        flat = np.resize(flat, 2) if flat.size else np.zeros(2)
    return (C.c_double * flat.size).from_buffer(flat)
