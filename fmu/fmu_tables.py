"""The variable table of each FMU: the one source of truth for every FMI variable (name,
type, causality, variability, start value, range, unit, C storage name). gen_fmu.py writes
the model descriptions and the C tables from it. Slot sizes come from src/base/sizes.h.
Only the standard library is used: this runs inside the CMake build."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEG = math.pi / 180.0
INF = float("inf")


def read_sizes() -> dict[str, int]:
    """Parse ``#define NAME value`` lines of src/sizes.h."""
    text = (HERE / "src" / "base" / "sizes.h").read_text()
    return {m[1]: int(m[2]) for m in re.finditer(r"#define\s+(\w+)\s+(\d+)", text)}


@dataclass
class Var:
    """One FMI variable. ``cname`` is the C storage macro (``R_K_d`` ...)."""

    name: str
    type: str  # Real | Integer | Boolean
    causality: str  # parameter | input | output
    description: str
    start: float | int | bool | None = None
    unit: str | None = None
    lo: float = -INF
    hi: float = INF
    lo_open: bool = False  # value must be > lo (strict), checked in C
    display_unit: str | None = None
    cname: str = ""
    group: str | None = None  # slot group: cname is then indexed by slot
    field: str | None = None  # slot groups: the field name (FMI 3.0: array "group.field")

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"


def real(name: str, caus: str, desc: str, start: float | None = None, unit: str | None = None,
         lo: float = -INF, hi: float = INF, lo_open: bool = False, deg: bool = False,
         cname: str | None = None) -> Var:
    return Var(name, "Real", caus, desc, start, unit, lo, hi, lo_open,
               "deg" if deg else None, cname or "R_" + c_ident(name))


def integer(name: str, caus: str, desc: str, start: int | None = None, lo: float = -INF,
            hi: float = INF, cname: str | None = None) -> Var:
    return Var(name, "Integer", caus, desc, start, None, lo, hi, False, None,
               cname or "I_" + c_ident(name))


def boolean(name: str, caus: str, desc: str, start: bool | None = None,
            cname: str | None = None) -> Var:
    return Var(name, "Boolean", caus, desc, start, None, -INF, INF, False, None,
               cname or "B_" + c_ident(name))


def c_ident(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]", "_", name)


def slots(prefix: str, n: int, fields: list[Var]) -> list[Var]:
    """Expand ``fields`` (names without prefix) into ``prefix[i].field`` for i < n.

    Storage of one field is contiguous over the slots, so C indexes it as
    ``CNAME(i)`` = ``CNAME_0 + i``."""
    out: list[Var] = []
    for f in fields:
        for i in range(n):
            v = Var(**{**f.__dict__})
            v.name = f"{prefix}[{i}].{f.name}"
            v.description = f"{f.description} (slot {i})"
            v.cname = f"{f.cname}"
            v.group = prefix
            v.field = f.name
            out.append(v)
    return out


def limits_and_gains(v_max: float) -> list[Var]:
    return [
        real("l_b", "parameter", "Wheelbase", 2.5, "m", 0.0, INF, True),
        real("V_max", "parameter", "Speed limit", v_max, "m/s", 0.0, INF, True),
        real("gamma_max", "parameter", "Steering limit", 20 * DEG, "rad", 0.0, 89 * DEG, True,
             deg=True),
        real("dt", "parameter", "Internal sample time (any communication step: the outputs are "
             "held between samples)", 0.02, "s", 0.0, 1.0, True),
    ]


# The default experiment simulated alone shows something: NSbSWR.fmu drives towards four
# waypoints of a gentle S ahead of its start pose (the monitor verifies the first segment at
# initialization); Vehicle.fmu, its inputs unconnected, drives a constant left turn.
DEFAULT_WP = ((10.0, 0.0), (20.0, 3.0), (30.0, 3.0), (40.0, 0.0))
DEFAULT_VEHICLE_INPUTS = {"V": 5.0, "gamma": 0.1}


def with_default_waypoints(v: list[Var]) -> list[Var]:
    for var in v:
        for k, (x, y) in enumerate(DEFAULT_WP):
            if var.name == f"wp[{k}].x":
                var.start = x
            elif var.name == f"wp[{k}].y":
                var.start = y
            elif var.name == f"wp[{k}].V_T":
                var.start = 5.0
    return v


def _gains_and_waypoints(sz: dict[str, int]) -> list[Var]:
    """Gains, limits and the waypoint slots (with their uncertainty overrides)."""
    n_wp = sz["NSB_MAX_WP"]
    v: list[Var] = [
        real("K_d", "parameter", "Distance gain", 0.1, None, 0.0, INF, True),
        real("K_l", "parameter", "Lateral gain", 1.8, None, 0.0, INF, True),
        real("K_o", "parameter", "Orientation gain", 60.0, None, 0.0, INF, True),
        real("K_x", "parameter", "Speed gain", 0.4, None, 0.0, INF, True),
        real("K_VT", "parameter", "Target-angle gain", 0.01, None, 0.0, INF, True),
        real("K_theta", "parameter", "Heading gain K_theta (> 0 for stability)", 0.19, None,
             0.0, INF, True),
        real("eps", "parameter", "Regularisation of 1/sin(e_theta) (ignored by literal_law)",
             0.05, None, 0.0, 1.0, True),
        boolean("literal_law", "parameter",
                "Use the original 1/sin(e_theta) instead of the regularised term", False),
        *limits_and_gains(10.0),
        integer("wp.count", "parameter", "Number of waypoints in use", len(DEFAULT_WP), 1, n_wp),
    ]
    v += slots("wp", n_wp, [
        real("x", "parameter", "Waypoint x", 0.0, "m", cname="R_WP_X"),
        real("y", "parameter", "Waypoint y", 0.0, "m", cname="R_WP_Y"),
        real("theta", "parameter",
             "Waypoint heading, used only when fixed_theta (else Eq. 9)", 0.0, "rad",
             -math.pi, math.pi, deg=True, cname="R_WP_TH"),
        boolean("fixed_theta", "parameter", "Use theta instead of the Eq. 9 heading", False,
                cname="B_WP_FIXED"),
        real("V_T", "parameter", "Set-point speed", 1.0, "m/s", 0.0, INF, True,
             cname="R_WP_VT"),
        real("E_d", "parameter", "Error-circle radius", 1.0, "m", 0.0, INF, cname="R_WP_ED"),
        real("E_angle", "parameter", "Heading tolerance of the error circle", 15 * DEG, "rad",
             0.0, math.pi, deg=True, cname="R_WP_EA"),
        real("lane_left", "parameter", "Distance from this waypoint to the centre of the "
             "adjacent lane of its direction on its left (0: none there, or not to be used): "
             "where a verified lane change may move it", 0.0, "m", 0.0, 20.0, cname="R_WP_LL"),
        real("lane_right", "parameter", "Distance to the centre of the adjacent lane of its "
             "direction on its right (0: none)", 0.0, "m", 0.0, 20.0, cname="R_WP_LR"),
    ])
    v += slots("wp", n_wp, [
        real("unc.x", "parameter", "Period ending here: x half-width of the initial box and "
             "bound of w_x (Table 3); -1: the global unc.x0.x / unc.w.x", -1.0, None, -1.0,
             cname="R_WP_UX"),
        real("unc.y", "parameter", "Period ending here: y half-width and w_y bound; -1: global",
             -1.0, None, -1.0, cname="R_WP_UY"),
        real("unc.theta", "parameter", "Period ending here: heading half-width [rad] and w_theta "
             "bound [rad/s]; -1: global", -1.0, None, -1.0, cname="R_WP_UT"),
    ])
    return v


def _monitor_parameters(sz: dict[str, int]) -> list[Var]:
    """The monitor's parameters: modes, the uncertainty, the footprint, LD."""
    v: list[Var] = [
        integer("reach.mode", "parameter", "Reachability monitor: 0 off, 1 paper (Algorithm 2), "
                "2 enhanced (default)", 2, 0, 2),
        integer("reach.order", "parameter", "Paper mode: Taylor order k", 2, 1, 8),
        integer("reach.generators", "parameter", "Enhanced mode: zonotope generators kept", 40,
                4, sz["NSB_MAX_GEN"]),
        integer("reach.pieces", "parameter", "Enhanced mode: zonotopes the set may be split "
                "into where the heading straddles the regularisation band (1: none)", 8, 1,
                sz["NSB_MAX_PIECES"]),
        integer("reach.horizon", "parameter", "Analysis horizon [samples]", 1500, 1, 3000),
        integer("reach.rerun", "parameter", "Re-run the analysis every N samples (0: only when "
                "a waypoint is assigned)", 0, 0, 1000000),
        real("unc.x0.x", "parameter", "Initial-box half-width x (Table 1)", 0.05, "m", 0.0),
        real("unc.x0.y", "parameter", "Initial-box half-width y", 0.05, "m", 0.0),
        real("unc.x0.theta", "parameter", "Initial-box half-width heading", 0.5 * DEG, "rad", 0.0,
             deg=True),
        real("unc.w.x", "parameter", "Bound of the x-derivative disturbance", 0.05, "m/s", 0.0),
        real("unc.w.y", "parameter", "Bound of the y-derivative disturbance", 0.05, "m/s", 0.0),
        real("unc.w.theta", "parameter", "Bound of the heading-rate disturbance", 0.5 * DEG,
             "rad/s", 0.0, deg=True),
        real("unc.n.x", "parameter", "Bound of the perception error x", 0.0, "m", 0.0),
        real("unc.n.y", "parameter", "Bound of the perception error y", 0.0, "m", 0.0),
        real("unc.n.theta", "parameter", "Bound of the perception error heading", 0.0, "rad", 0.0,
             deg=True),
        real("veh.length", "parameter", "Footprint length", 4.0, "m", 0.0, INF, True),
        real("veh.width", "parameter", "Footprint width", 1.8, "m", 0.0, INF, True),
        real("veh.rear", "parameter", "Rear overhang behind the reference point", 0.7, "m", 0.0),
        real("LD", "parameter", "Safety distance to road boundaries and obstacles", 1.0, "m",
             0.0),
        real("LD.moving", "parameter", "Safety distance of the reachable space to moving "
             "obstacles' predicted occupancy (LD applies to the borders and the static "
             "ones)", 1.0, "m", 0.0),
        real("obs.a_max", "parameter", "Bound of a moving obstacle's acceleration for its "
             "predicted occupancy", 3.0, "m/s2", 0.0),
    ]
    return v


def _policy_parameters(sz: dict[str, int]) -> list[Var]:
    """The policy's parameters: limits, the fail-safe, Algorithm 3, the speed lever, avoidance."""
    v: list[Var] = [
        real("a_max", "parameter", "Acceleration limit of the speed command (0: none, the "
             "paper's instantaneous speed)", 0.0, "m/s2", 0.0),
        real("b_max", "parameter", "Comfortable braking: the limit of the speed command's "
             "decrease and the fail-safe's braking (0: none)", 0.0, "m/s2", 0.0),
        real("b_emergency", "parameter", "Hardest braking, used only when even the fail-safe "
             "cannot be verified (0: none)", 0.0, "m/s2", 0.0),
        boolean("failsafe.mode", "parameter", "Verified fail-safe: each sample, send the "
                "command only if braking at b_max after it is verified clear of the obstacles "
                "and the borders; else brake (failsafe.h)", True),
        real("failsafe.margin", "parameter", "Clearance the fail-safe keeps from obstacles and "
             "road borders", 0.2, "m", 0.0, 100.0),
        real("failsafe.static_margin", "parameter", "Clearance the fail-safe keeps from static "
             "obstacles (|speed| <= 0.1 m/s: parked cars, whose doors may open); below "
             "failsafe.margin that margin holds", 0.2, "m", 0.0, 100.0),
        real("failsafe.hold", "parameter", "How long the stand-still after the command's stop "
             "must stay clear of the moving obstacles' occupancy (those following the vehicle "
             "aside): the vehicle does not drive on into a place where crossing or turning "
             "traffic may come while it stands (0: not checked)", 0.0, "s", 0.0, 30.0),
        real("failsafe.follower_reaction", "parameter", "Reaction time of a vehicle following "
             "this one (behind it, driving its way): it reacts within this time at up to "
             "obs.a_max, then brakes (failsafe.follower_braking)", 1.0, "s", 0.0, 10.0),
        real("failsafe.follower_braking", "parameter", "Braking of a follower once it reacts: "
             "its occupancy goes no further than it takes to stop (the RSS rear distance; the "
             "follower answers for running into this vehicle); 0: any behaviour", 4.0, "m/s2",
             0.0, 100.0),
        boolean("lane_change.mode", "parameter", "Verified lane changes: when a static "
                "obstacle obstructs the waypoints' lane within lane_change.lookahead, move the "
                "waypoints ahead to an adjacent lane (wp[k].lane_left / lane_right) if driving "
                "past the obstacle there and stopping verifies against the traffic; back once "
                "past, as verified (lanes.h)", True),
        real("lane_change.lookahead", "parameter", "How far ahead along the waypoints a static "
             "obstacle obstructing the lane starts a lane change", 30.0, "m", 0.0, 1000.0),
        boolean("failsafe.junction_box", "parameter", "Experimental: no stand-still in the "
                "junction box input (box): a command goes only if its stop ends outside it or "
                "a plan through it to a stop beyond verifies against the traffic", False),
        integer("adapt.mode", "parameter", "Risk management (Algorithm 3): 0 off, 1 the "
                "offline table adapt.table (the paper's), 2 an online table per segment "
                "(default)", 2, 0, 2),
        integer("adapt.table.count", "parameter", "Entries of the offline K_theta -> rotation "
                "table in use (table mode)", 0, 0, 34),
        real("adapt.margin", "parameter", "Rotation beyond |theta_R| a candidate K_theta must "
             "give", 2.0 * DEG, "rad", 0.0, math.pi / 2, deg=True),
        integer("adapt.tries", "parameter", "Re-verifications at most per assignment", 3, 0, 10),
        boolean("adapt.early_stop", "parameter", "Stop a re-verification once its reachable "
                "space so far enters a forbidden region at least as deep as the best result "
                "so far (it can then be neither chosen nor clear)", True),
        boolean("slow.mode", "parameter", "Speed fallback: when a moving obstacle's predicted "
                "intersection survives the K_theta adaptation, re-verify at 0.75, 0.5 and 0.25 "
                "of the set-point speed, else stop; re-check every slow.recheck samples", True),
        integer("slow.recheck", "parameter", "Samples between re-checks while slowed or "
                "stopped", 25, 1, 10000),
        boolean("slow.static", "parameter", "Speed as a mitigation lever for predictions that "
                "act on a static obstacle grown by LD or a road border itself: re-verify at 0.75, "
                "0.5 and 0.25 of the set-point speed when K_theta does not clear them "
                "(needs slow.mode)", True),
        boolean("avoid.mode", "parameter", "Limit-cycle obstacle avoidance: orbit a static "
                "obstacle that obstructs the way to the target (avoid.h)", False),
        real("avoid.mu", "parameter", "Radial gain of the elliptic limit cycle (in the frame "
             "where the ellipse is the unit circle)", 1.0, "1/s", 1e-6, 100.0),
        real("avoid.margin", "parameter", "Clearance around the obstacle rectangle beyond LD "
             "and half the footprint width (the orbit ellipse passes the grown corners)", 0.3,
             "m", 0.0, 100.0),
        real("avoid.activation", "parameter", "Start avoiding when the orbit ellipse is this "
             "close", 15.0, "m", 0.0, 1000.0),
        real("avoid.K_h", "parameter", "Heading-tracking gain while avoiding", 3.0, "1/s",
             1e-3, 100.0),
    ]
    return v


def _inputs(sz: dict[str, int]) -> list[Var]:
    """The inputs: the measured pose, the obstacle slots, the road-border slots."""
    v: list[Var] = [
        real("pose.x", "input", "Measured pose x (rear-axle midpoint)", 0.0, "m"),
        real("pose.y", "input", "Measured pose y", 0.0, "m"),
        real("pose.theta", "input", "Measured heading", 0.0, "rad", deg=True),
        integer("obs.count", "input", "Obstacle slots in use (the first obs.count)", 0, 0,
                sz["NSB_MAX_OBS"]),
    ]
    v += slots("obs", sz["NSB_MAX_OBS"], [
        real("x", "input", "Obstacle footprint centre x", 0.0, "m", cname="R_OBS_X"),
        real("y", "input", "Obstacle footprint centre y", 0.0, "m", cname="R_OBS_Y"),
        real("theta", "input", "Obstacle heading", 0.0, "rad", deg=True, cname="R_OBS_TH"),
        real("length", "input", "Obstacle length", 4.5, "m", 0.0, cname="R_OBS_L"),
        real("width", "input", "Obstacle width", 1.8, "m", 0.0, cname="R_OBS_W"),
        real("speed", "input", "Obstacle speed along its heading", 0.0, "m/s", cname="R_OBS_V"),
        real("kappa_lo", "input", "A moving obstacle's least path curvature: its heading "
             "turns by at least kappa_lo s after s metres (negative: to the right; 0 with "
             "kappa_hi 0: it keeps its heading)", 0.0, "1/m", -1.0, 1.0, cname="R_OBS_KLO"),
        real("kappa_hi", "input", "A moving obstacle's greatest path curvature (positive: to "
             "the left); the occupancy covers every path between the two bounds and straight",
             0.0, "1/m", -1.0, 1.0, cname="R_OBS_KHI"),
        real("s_max", "input", "The furthest a moving obstacle may travel along its path: the "
             "distance to the stop line where it must yield to the vehicle (0: no bound)", 0.0,
             "m", 0.0, 1e9, cname="R_OBS_SMAX"),
        real("turn_lo", "input", "How far a moving obstacle's heading may turn to the right "
             "from now along its path (its lanes ahead turn it no further; 0 with turn_hi 0: "
             "not given, the curvature bounds alone)", 0.0, "rad", -3.141592653589793, 0.0,
             cname="R_OBS_TLO"),
        real("turn_hi", "input", "How far a moving obstacle's heading may turn to the left "
             "from now along its path", 0.0, "rad", 0.0, 3.141592653589793, cname="R_OBS_THI"),
        integer("path_n", "input", "Points of a moving obstacle's path ahead (fewer than 2: "
                "none, the kinematic occupancy): the centre line of the lanes it may use, from "
                "its footprint centre on; its occupancy then follows that path", 0, 0,
                sz["NSB_OBS_PATH"], cname="I_OBS_PATHN"),
        real("lat", "input", "How far a moving obstacle's centre may stray from its path "
             "ahead now (it strays further at 1 m/s at the most)", 0.0, "m", 0.0, 20.0,
             cname="R_OBS_LAT"),
        real("lat_max", "input", "How far a moving obstacle's centre may stray from its path "
             "at the most (the lanes beside it it may change to)", 0.0, "m", 0.0, 20.0,
             cname="R_OBS_LATMAX"),
        real("head", "input", "How far a moving obstacle's heading may stray from its "
             "path's", 0.0, "rad", 0.0, 1.5707963267948966, cname="R_OBS_HEAD"),
        *[real(f"p{a}{k}", "input", f"Point {k} of a moving obstacle's path ahead, {a}",
               0.0, "m", cname=f"R_OBS_P{a.upper()}{k}")
          for a in ("x", "y") for k in range(sz["NSB_OBS_PATH"])],
        boolean("valid", "input", "The slot holds an obstacle", False, cname="B_OBS_VALID"),
    ])
    for side in ("left", "right"):
        v.append(integer(f"bnd_{side}.count", "input", f"Points of the {side} road boundary "
                         "polyline near the ego (0: none). It must reach past the reachable "
                         "space: beyond its ends the border is taken as the extension of the "
                         "end segment", 0, 0, sz["NSB_MAX_BND"]))
        v += slots(f"bnd_{side}", sz["NSB_MAX_BND"], [
            real("x", "input", f"{side.capitalize()} road boundary point x (in driving order)",
                 0.0, "m", cname=f"R_BND{side[0].upper()}_X"),
            real("y", "input", f"{side.capitalize()} road boundary point y", 0.0, "m",
                 cname=f"R_BND{side[0].upper()}_Y"),
        ])
    v.append(integer("box.count", "input", "Vertices of the junction box ahead (0: none): a "
                     "convex polygon, counter-clockwise, where the vehicle must not come to a "
                     "stand-still; it enters only when a plan through it to a stop beyond "
                     "verifies", 0, 0, sz["NSB_MAX_BOX"]))
    v += slots("box", sz["NSB_MAX_BOX"], [
        real("x", "input", "Junction box vertex x", 0.0, "m", cname="R_BOX_X"),
        real("y", "input", "Junction box vertex y", 0.0, "m", cname="R_BOX_Y"),
    ])
    return v


def _outputs(sz: dict[str, int]) -> list[Var]:
    """The outputs of the law, the monitor and its risk check."""
    v: list[Var] = [
        real("V", "output", "Speed command (Eq. 5, clipped to [0, V_max], then to the "
             "acceleration limits from the previous command)", unit="m/s"),
        real("gamma", "output", "Steering command (Eq. 6, clipped)", unit="rad", deg=True),
        integer("target", "output", "Index of the current target (wp.count when done)"),
        integer("switches", "output", "Number of waypoint switches so far"),
        boolean("done", "output", "The last waypoint has been switched"),
        real("target.x", "output", "Current target x", unit="m"),
        real("target.y", "output", "Current target y", unit="m"),
        real("target.theta", "output", "Current target heading", unit="rad", deg=True),
        real("V_L", "output", "Lyapunov function (Eq. 3)"),
        real("e_d", "output", "Distance to the target", unit="m"),
        real("e_theta", "output", "Heading error theta_T - theta", unit="rad", deg=True),
        real("e_VT", "output", "Position-angle error theta_T - theta_VT", unit="rad", deg=True),
        boolean("steer_saturated", "output", "Curvature command was clipped"),
        integer("reach.status", "output", "Last analysis: 0 none, 1 VERIFIED, 2 UNVERIFIED, "
                "3 ERROR"),
        integer("reach.reason", "output", "Why not verified (0 ok, 2 horizon, 3 heading, "
                "4 non-finite, 6 Picard, 7 literal law, 8 stopped early)"),
        integer("reach.count", "output", "Analyses run so far"),
        integer("reach.target", "output", "Waypoint index the last analysis was for"),
        integer("reach.steps", "output", "Samples integrated by the last analysis"),
        real("reach.t_f", "output", "Last analysis: time until the whole set switches (-1: "
             "not proven)", unit="s"),
        real("reach.cpu_us", "output", "CPU time of the last analysis [microseconds]"),
        integer("reach.pieces_used", "output", "Most zonotopes the last analysis split its set "
                "into (enhanced mode; 1: never split)"),
        integer("hull.count", "output", "Vertices of the reachable-space hull"),
        boolean("risk", "output", "The last analysis' hull enters a forbidden region"),
        integer("risk.kind", "output", "Deepest entry: 0 none, 1 left border, 2 right border, "
                "3 obstacle"),
        integer("risk.obstacle", "output", "Obstacle slot nearest to (or entered by) the hull, "
                "-1 if none"),
        real("risk.depth", "output", "Penetration depth of the deepest entry", unit="m"),
        integer("risk.count", "output", "Analyses that predicted an intersection so far"),
        real("risk.theta_R", "output", "Rotation theta_R the last prediction asked for (Fig. 13)",
             unit="rad", deg=True),
        boolean("risk.mitigated", "output", "The last predicted intersection was cleared by a "
                "re-verified K_theta"),
        integer("risk.unmitigated", "output", "Predicted intersections not cleared so far"),
        integer("adapt.tried", "output", "Re-verifications run at the last assignment"),
        integer("risk.first", "output", "Moving obstacle entered: first overlapping sample of "
                "the analysis (-1: none)"),
        integer("risk.last", "output", "Moving obstacle entered: last overlapping sample"),
        integer("risk.beyond", "output", "The last analysis' hull reaches past an end of the "
                "boundary inputs (bit 0 left, bit 1 right), where the border is only "
                "extrapolated: feed longer boundaries"),
    ]
    return v


def _policy_outputs(sz: dict[str, int]) -> list[Var]:
    """The outputs of the policy (mode, avoidance, speed lever, fail-safe); the clearance,
    gain-table and hull slots."""
    v: list[Var] = [
        real("K_theta_used", "output", "K_theta the controller uses for the current segment"),
        integer("mode", "output", "Driving mode: 0 nominal, 1 avoid (limit cycle), 2 slow "
                "(reduced set-point speed), 3 stop, 4 fail-safe braking (b_max), 5 emergency "
                "braking (b_emergency)"),
        integer("avoid.dir", "output", "Orbit direction while avoiding: +1 counter-clockwise, "
                "-1 clockwise, 0 not avoiding"),
        integer("avoid.obstacle", "output", "Obstacle slot being avoided (-1: none)"),
        integer("lane", "output", "The lane the waypoints ahead are in: 0 their own, +1 the "
                "adjacent one on the left, -1 on the right (a verified lane change)"),
        integer("lane_changes", "output", "Verified lane changes so far (there and back count "
                "two)"),
        real("avoid.radius", "output", "Semi-minor axis of the orbit ellipse in use, its clearance "
             "beside the obstacle centre (0: not avoiding)", unit="m"),
        real("speed_setpoint", "output", "Set-point speed in use (V_T times the fallback "
             "factor)", unit="m/s"),
        integer("gain_changes", "output", "Segments run with an adapted K_theta so far"),
        integer("speed_changes", "output", "Segments run at a reduced set-point speed chosen by "
                "the risk management (speed as a mitigation lever) so far"),
        boolean("failsafe.verified", "output", "This sample's command was sent with a verified "
                "braking manoeuvre after it"),
        integer("failsafe.kind", "output", "What the unverified manoeuvre met: 0 nothing, 1 "
                "left border, 2 right border, 3 obstacle"),
        integer("failsafe.obstacle", "output", "Obstacle slot the unverified manoeuvre met "
                "(-1: none)"),
        real("failsafe.clearance", "output", "Clearance of the command's braking manoeuvre: "
             "verified, a lower bound of it to the obstacles (1e9: none); not verified, the "
             "smallest to obstacles and borders (<= 0: into the margin)", unit="m"),
        real("failsafe.t_stop", "output", "Time to a stand-still of the last checked "
             "manoeuvre", unit="s"),
        integer("failsafe.count", "output", "Samples braking on the fail-safe so far"),
        integer("emergency.count", "output", "Samples braking at b_emergency so far (the "
                "fail-safe was not verified)"),
    ]
    for k in ("left", "right", "obs"):
        v.append(real(f"clear.{k}", "output", f"Clearance hull to the {k} forbidden region "
                      "(> 0 gap, <= 0 minus the penetration; 1e9: region not given)", unit="m"))
        for ax in ("ax", "ay", "bx", "by"):
            v.append(real(f"clear.{k}.{ax}", "output", f"Closest point {ax[0]} (a: hull, b: "
                          f"region), {ax[1]}", unit="m"))
    v += slots("adapt.table", 34, [
        real("K", "parameter", "Offline table: K_theta", 0.19, None, 0.0, INF, True,
             cname="R_TAB_K"),
        real("rotation", "parameter", "Offline table: rotation of the reachable space for K",
             0.0, "rad", -math.pi, math.pi, deg=True, cname="R_TAB_ROT"),
    ])
    v += slots("hull", sz["NSB_MAX_HULL"], [
        real("x", "output", "Reachable-space hull vertex x (counter-clockwise)", unit="m",
             cname="R_HULL_X"),
        real("y", "output", "Reachable-space hull vertex y", unit="m", cname="R_HULL_Y"),
    ])
    return v


def nsbswr_vars(sz: dict[str, int]) -> list[Var]:
    """NSbSWR.fmu's variables, in value-reference order."""
    return with_default_waypoints(_gains_and_waypoints(sz) + _monitor_parameters(sz)
                                  + _policy_parameters(sz) + _inputs(sz) + _outputs(sz)
                                  + _policy_outputs(sz))


def vehicle_vars(sz: dict[str, int]) -> list[Var]:
    del sz
    return [
        *limits_and_gains(10.0),
        real("x0", "parameter", "Initial x", 0.0, "m"),
        real("y0", "parameter", "Initial y", 0.0, "m"),
        real("theta0", "parameter", "Initial heading", 0.0, "rad", deg=True),
        real("w.x", "parameter", "Bound of the x-derivative disturbance", 0.0, "m/s", 0.0),
        real("w.y", "parameter", "Bound of the y-derivative disturbance", 0.0, "m/s", 0.0),
        real("w.theta", "parameter", "Bound of the heading-rate disturbance", 0.0, "rad/s", 0.0,
             deg=True),
        integer("seed", "parameter", "Seed of the disturbance generator", 1, 0, 2147483647),
        real("a_max", "parameter", "Acceleration limit of the speed (0: none, the paper's "
             "instantaneous speed)", 0.0, "m/s2", 0.0),
        real("b_emergency", "parameter", "Hardest braking the vehicle can do (0: none)", 0.0,
             "m/s2", 0.0),
        real("V0", "parameter", "Initial speed", 0.0, "m/s", 0.0),
        real("V", "input", "Speed command", DEFAULT_VEHICLE_INPUTS["V"], "m/s"),
        real("gamma", "input", "Steering command", DEFAULT_VEHICLE_INPUTS["gamma"], "rad",
             deg=True),
        real("pose.x", "output", "True x (rear-axle midpoint)", unit="m"),
        real("pose.y", "output", "True y", unit="m"),
        real("pose.theta", "output", "True heading, wrapped to (-pi, pi]", unit="rad", deg=True),
        real("V_applied", "output", "Speed after saturation and the acceleration limits",
             unit="m/s"),
        real("accel", "output", "Mean acceleration over the last communication step (< 0: "
             "braking)", unit="m/s2"),
        real("gamma_applied", "output", "Steering after saturation", unit="rad", deg=True),
    ]


MODELS = {
    "NSbSWR": (nsbswr_vars, "NSbSWR waypoint controller (Lyapunov law, Algorithm 1)"),
    "Vehicle": (vehicle_vars, "Tricycle vehicle with bounded, seeded disturbance"),
}
