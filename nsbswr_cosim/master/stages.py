"""One sample of the co-simulation as named stages, in the coupling order of
:mod:`nsbswr_cosim.cosim`: read the world, feed the controller, step the controller, keep a
new analysis, log the sample, (judge: :mod:`.judge`), step the plant, mirror the ego into
the world. Each stage is given what it needs; what the run keeps for its summary goes into
one :class:`Trace`. A new stage (a judge, a traffic rule) is one more function here."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from ..core import NSB_MAX_HULL
from ..fmu import FMU, Channel
from ..logs import ObstacleLog, StepLog
from ..road import RoadGeometry
from ..world import Obstacle, World
from .inputs import BOUNDARY_EVERY, NSB_MAX_OBS, ControllerInputs, JunctionAhead
from .params import POSE

CTRL_OUT_REAL = ["V", "gamma", "V_L", "e_d", "e_theta", "e_VT", "K_theta_used",
                 "speed_setpoint", "failsafe.clearance"]
CTRL_OUT_INT = ["target", "switches", "reach.status", "reach.count", "gain_changes", "mode",
                "avoid.dir", "failsafe.kind", "failsafe.obstacle", "speed_changes",
                "avoid.obstacle", "lane", "lane_changes"]
CTRL_OUT_BOOL = ["done", "steer_saturated", "failsafe.verified"]
REACH_OUT = ["reach.t_f", "reach.cpu_us"]
REACH_INT = ["reach.target", "reach.steps", "reach.reason", "hull.count", "risk.kind",
             "risk.obstacle", "adapt.tried", "risk.count", "risk.beyond", "reach.pieces_used"]
RISK_REAL = ["risk.depth", "risk.theta_R"] + [f"clear.{k}{a}" for k in ("left", "right", "obs")
                                              for a in ("", ".ax", ".ay", ".bx", ".by")]
VEH_OUT = ["V_applied", "accel"]
REACH_STATUS = {0: "NONE", 1: "VERIFIED", 2: "UNVERIFIED", 3: "ERROR"}
RISK_KINDS = {0: None, 1: "left", 2: "right", 3: "obstacle"}
MODES = {0: "nominal", 1: "avoid", 2: "slow", 3: "stop", 4: "failsafe", 5: "emergency"}

Pose = Sequence[float]  # x, y, theta [m, m, rad]


@dataclass
class Channels:
    """The FMUs' variables the loop reads and writes, looked up once per run."""

    ctrl: FMU
    veh: FMU
    pose_in: Channel
    pose_out: Channel
    real: Channel
    int_: Channel
    bool_: Channel
    cmd: Channel
    plant: Channel
    reach_real: Channel
    reach_int: Channel
    risk_real: Channel
    hull_xy: Channel

    @classmethod
    def of(cls, ctrl: FMU, veh: FMU) -> Channels:
        return cls(ctrl, veh, ctrl.channel(POSE), veh.channel(POSE),
                   ctrl.channel(CTRL_OUT_REAL), ctrl.channel(CTRL_OUT_INT),
                   ctrl.channel(CTRL_OUT_BOOL), veh.channel(["V", "gamma"]),
                   veh.channel(VEH_OUT), ctrl.channel(REACH_OUT), ctrl.channel(REACH_INT),
                   ctrl.channel(RISK_REAL),
                   ctrl.channel([f"hull[{m}].{a}" for a in ("x", "y")
                                 for m in range(NSB_MAX_HULL)]))


class ControllerOut(NamedTuple):
    """NSbSWR.fmu's outputs of one sample (CTRL_OUT_REAL, CTRL_OUT_INT, CTRL_OUT_BOOL; a
    tuple: built every sample, it costs what a tuple costs)."""

    V: float
    gamma: float
    V_L: float
    e_d: float
    e_theta: float
    e_VT: float
    K_theta: float
    speed_setpoint: float
    fs_clearance: float
    target: int
    switches: int
    reach_status: int
    reach_count: int
    gain_changes: int
    mode: int
    avoid_dir: int
    fs_kind: int
    fs_slot: int
    speed_changes: int
    avoid_slot: int
    lane: int
    lane_changes: int
    done: bool
    saturated: bool
    fs_verified: bool


@dataclass
class Ride:
    """How smoothly a vehicle drives, sample by sample (the ego's plant, or SUMO's driver):
    time standing, sign changes of the acceleration, the largest jerk."""

    dt: float = 0.02
    stopped: float = 0.0  # s below 0.1 m/s
    sign_changes: int = 0
    peak_jerk: float = 0.0  # m/s^3
    _a: float | None = None
    _sign: int = 0

    def add(self, speed: float, accel: float) -> None:
        self.stopped += self.dt if speed < 0.1 else 0.0
        a6 = round(accel, 6)  # below a micro-m/s^2 it holds its speed
        sign = (a6 > 0.0) - (a6 < 0.0)
        if sign and self._sign and sign != self._sign:
            self.sign_changes += 1
        self._sign = sign or self._sign
        if self._a is not None:
            self.peak_jerk = max(self.peak_jerk, abs(accel - self._a) / self.dt)
        self._a = accel

    def figures(self) -> dict[str, float]:
        return {"time_stopped_s": round(self.stopped, 4), "accel_sign_changes": self.sign_changes,
                "peak_jerk": round(self.peak_jerk, 3)}


@dataclass
class Trace:
    """What a run keeps beside its logs, for its closing files (and why it stopped)."""

    reason: str = "timeout"
    error: str | None = None
    analyses: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # what the user should know
    modes: Counter[str] = field(default_factory=Counter)  # logged samples per mode
    # what the post-run clearances need, kept as logged (not read back from the files)
    poses: list[tuple[int, float, float, float]] = field(default_factory=list)
    obs_rows: list[tuple[int, float, float, float, float, float]] = field(default_factory=list)
    truncated: bool = False  # obstacles_truncated reported
    max_brake: float = 0.0  # the plant's, over the run [m/s^2]
    max_accel: float = 0.0
    ride: Ride = field(default_factory=Ride)  # how smoothly it drove
    switches: int = 0
    speed_changes: int = 0
    lane_changes: int = 0
    finish: float | None = None
    stopped_in_junction: int = 0  # samples standing with the footprint in a route junction
    seen: int = 0  # analyses read so far
    predicted: int = 0  # predicted intersections counted so far
    active: tuple[str, str, bool] = ("", "", False)  # the last analysis' prediction: kind,
    # obstacle id, mitigated

    def stop(self, reason: str, error: str | None, event: dict[str, Any] | None) -> bool:
        """End the run with this reason (and its event); True, for ``return`` in a stage."""
        self.reason, self.error = reason, error
        if event is not None:
            self.events.append(event)
        return True


def read_world(world: World, pose: Pose, k: int, t: float, trace: Trace,
               obs_log: ObstacleLog) -> tuple[Any, list[Obstacle]] | None:
    """Step the world to t_k and read the obstacles near the ego (logged); None when the
    world lost the ego (the run stops, ``ego_removed``)."""
    ev = world.step()  # traffic to t; the ego is where it was placed
    if not ev.ego_present:
        trace.stop("ego_removed", f"SUMO removed the ego at t = {t:.2f} s",
                   {"step": k, "t": t, "event": "ego_removed"})
        return None
    obs = world.obstacles(pose[0], pose[1])
    if len(obs) > NSB_MAX_OBS and not trace.truncated:
        # more vehicles in range than the FMU has slots: the nearest are fed
        trace.truncated = True
        trace.events.append({"step": k, "t": t, "event": "obstacles_truncated",
                             "seen": len(obs), "slots": NSB_MAX_OBS})
    for o in obs:
        obs_log.append((k, round(t, 6), o.id, o.x, o.y, o.theta, o.length, o.width, o.speed,
                        o.s_max, o.kappa_lo, o.kappa_hi, o.turn_lo, o.turn_hi, o.lat,
                        o.lat_max, o.head, ";".join(f"{x!r} {y!r}" for x, y in o.path),
                        o.lane))
        trace.obs_rows.append((k, o.x, o.y, o.theta, o.length, o.width))
    return ev, obs


def feed_controller(ch: Channels, inputs: ControllerInputs, obs: list[Obstacle],
                    geom: RoadGeometry | None, ahead: JunctionAhead, pose: Pose, k: int
                    ) -> Pose:
    """The obstacles, every BOUNDARY_EVERY samples the road borders, the junction box ahead
    and the measured pose (perfect sensing in the loop; the EKF is in validate) into
    NSbSWR.fmu."""
    inputs.set_obstacles(obs, pose[0], pose[1])
    inputs.set_box(ahead.box(pose))
    if geom is not None and k % BOUNDARY_EVERY == 0:
        inputs.set_boundaries(geom, pose[0], pose[1])
    meas = pose
    ch.pose_in.set(meas)
    return meas


def step_controller(ch: Channels, t: float, dt: float, trace: Trace) -> ControllerOut:
    """NSbSWR.doStep(t_k, dt) and its outputs (its counters into the trace)."""
    ch.ctrl.do_step(t, dt)
    done, sat, fs_ok = ch.bool_.get()
    out = ControllerOut(*ch.real.get(), *ch.int_.get(), bool(done), bool(sat), bool(fs_ok))
    trace.switches, trace.speed_changes = out.switches, out.speed_changes
    trace.lane_changes = out.lane_changes
    return out


def record_analysis(ch: Channels, out: ControllerOut, inputs: ControllerInputs,
                    trace: Trace, k: int, t: float, fed: list[Obstacle]
                    ) -> dict[str, Any] | None:
    """A new analysis (reach.count moved): its result, hull, prediction and gain into the
    trace (reach.json), the obstacle it predicts named by the world's id (``fed``: the
    obstacles in the FMU's slots this sample); None when there was none this sample."""
    if out.reach_count == trace.seen:
        return None
    trace.seen = out.reach_count
    t_f, cpu = ch.reach_real.get()
    (r_target, r_steps, r_reason, n_hull, kind, obs_slot, tried, n_pred, beyond,
     pieces) = ch.reach_int.get()
    mitigated = ch.ctrl.get(["risk.mitigated"])["risk.mitigated"]
    xy = ch.hull_xy.get()
    rv = ch.risk_real.get()
    hull = [[xy[m], xy[NSB_MAX_HULL + m]] for m in range(n_hull)]
    covered = inputs.windows_cover(hull)
    if not covered:
        trace.events.append({"step": k, "t": t, "event": "hull_beyond_window",
                             "target": r_target})
    regions = {}
    for q, name in enumerate(("left", "right", "obstacle")):
        c = rv[2 + 5 * q: 7 + 5 * q]
        if c[0] < 1e8:
            regions[name] = {"clearance": c[0], "a": c[1:3], "b": c[3:5]}
    analysis = {
        "step": k, "t": t, "target": r_target, "status": REACH_STATUS[out.reach_status],
        "reason": r_reason, "steps": r_steps, "t_f": t_f, "cpu_us": cpu, "pieces": pieces,
        "hull": hull, "window_covered": covered, "border_beyond": beyond,
        "risk": bool(kind), "risk_kind": RISK_KINDS[kind] or "",
        "risk_obstacle": fed[obs_slot].id if kind == 3 and 0 <= obs_slot < len(fed) else "",
        "risk_slot": obs_slot if kind == 3 else -1,
        "risk_depth": rv[0], "theta_R": rv[1], "regions": regions,
        "tried": tried, "mitigated": bool(mitigated), "K_theta": out.K_theta,
        "predicted": n_pred > trace.predicted}
    trace.predicted = n_pred
    trace.analyses.append(analysis)
    p = analysis["predicted"]  # the prediction active until the next analysis
    trace.active = (analysis["risk_kind"] if p else "", analysis["risk_obstacle"] if p else "",
                    bool(p and analysis["mitigated"]))
    return analysis


def log_sample(log: StepLog, trace: Trace, k: int, t: float, pose: Pose, meas: Pose,
               out: ControllerOut, ev: Any, obs: list[Obstacle], plant: tuple[float, float],
               collided: bool) -> None:
    """One row of steps.* for sample k (``collided``: a contact of the exact footprints or
    a collision the world reported), and the trace's per-sample figures."""
    near = min((math.hypot(o.x - pose[0], o.y - pose[1]) for o in obs), default=math.nan)
    mode = MODES[out.mode]
    log.append({
        "step": k, "t": t, "x": pose[0], "y": pose[1], "theta": pose[2],
        "meas_x": meas[0], "meas_y": meas[1], "meas_theta": meas[2],
        "target": out.target, "switches": out.switches, "done": out.done, "V": out.V,
        "gamma": out.gamma, "V_L": out.V_L, "e_d": out.e_d, "e_theta": out.e_theta,
        "e_VT": out.e_VT, "steer_saturated": out.saturated,
        "reach_status": out.reach_status, "reach_count": out.reach_count,
        "K_theta": out.K_theta, "gain_changes": out.gain_changes, "mode": mode,
        "speed_setpoint": out.speed_setpoint, "avoid_dir": out.avoid_dir, "lane": out.lane,
        "V_applied": plant[0], "accel": plant[1], "failsafe_verified": out.fs_verified,
        "failsafe_clearance": out.fs_clearance,
        "failsafe_kind": RISK_KINDS[out.fs_kind] or "", "failsafe_obstacle": out.fs_slot,
        "prediction": trace.active[0], "prediction_with": trace.active[1],
        "prediction_mitigated": trace.active[2],
        "n_obstacles": len(obs), "nearest_obstacle": near,
        "collision": collided, "world_time": ev.time})
    trace.modes[mode] += 1
    trace.poses.append((k, pose[0], pose[1], pose[2]))


def step_plant(ch: Channels, out: ControllerOut, t: float, dt: float, trace: Trace
               ) -> tuple[Pose, tuple[float, float]]:
    """V, gamma into Vehicle.fmu, Vehicle.doStep(t_k, dt): the pose of t_{k+1} and the
    applied speed and acceleration."""
    ch.cmd.set([out.V, out.gamma])
    ch.veh.do_step(t, dt)
    pose = ch.pose_out.get()
    V_app, accel = ch.plant.get()
    trace.max_brake, trace.max_accel = max(trace.max_brake, -accel), max(trace.max_accel, accel)
    trace.ride.add(V_app, accel)
    return pose, (V_app, accel)


def mirror(world: World, pose: Pose, out: ControllerOut) -> None:
    """The ego into the world at its new pose, seen there at the next step."""
    world.place_ego(*pose, out.V)
