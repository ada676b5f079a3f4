"""The co-simulation master: NSbSWR.fmu and Vehicle.fmu stepped against a world (SUMO, or
the scenario file's own road and obstacles).

Coupling order per sample k (t_k = k dt; Gauss-Seidel inside the FMU pair):

1. the world steps to t_k (SUMO: one ``simulationStep``; the ego is where step 6 of the
   previous sample placed it, so SUMO checks collisions at the ego's pose of t_k);
2. the obstacles near the ego (SUMO vehicles within the scenario's radius, as footprint
   centres via frames.py) go to NSbSWR's obstacle slots, and every BOUNDARY_EVERY
   samples the road boundaries near the ego to its boundary slots;
3. the measured pose of t_k (perfect sensing) is set and ``NSbSWR.doStep(t_k, dt)``
   samples it: target assignment, the control law, the monitor at an assignment;
4. V, gamma go to Vehicle.fmu and ``Vehicle.doStep(t_k, dt)`` integrates the exact arc to
   the pose of t_{k+1};
5. the ego is mirrored into the world at that pose (``moveToXY``), seen at the next step:
   the one-step coupling delay of the obstacles is that they are read at t_k;
6. one log row for sample k is streamed to disk.

Stop reasons: ``done`` (last waypoint switched), ``timeout``, ``collision`` (SUMO reported
one), ``blocked`` (no progress, held by the fail-safe or a stop), ``unverified`` (standing
still because the current segment's reachability is not verified), ``ego_removed`` (SUMO
removed the ego), ``sumo_error`` (SUMO failed or the net file is unusable), ``fmu_error``
(an FMI call failed; the message is kept). Whatever happens, the rows logged so far,
``summary.json``, ``reach.json``, ``events.json``, ``fmu.log`` and
``effective_config.toml`` are written.
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import os
import signal
import threading
import time
from collections import Counter, deque
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w
from tqdm import tqdm

from . import road
from .binaries import fmu_path
from .core import NSB_MAX_HULL
from .fmu import FMU, Channel, FMUError, LogRecord
from .logs import ObstacleLog, StepLog, file_digest
from .road import RoadGeometry
from .scenario import ADAPT_MODES, MONITOR_MODES, Scenario
from .world import Obstacle, ScenarioWorld, SumoWorld, World

CTRL_OUT_REAL = ["V", "gamma", "V_L", "e_d", "e_theta", "e_VT", "K_theta_used",
                 "speed_setpoint", "failsafe.clearance"]
CTRL_OUT_INT = ["target", "switches", "reach.status", "reach.count", "gain_changes", "mode",
                "avoid.dir", "failsafe.kind", "failsafe.obstacle", "speed_changes",
                "avoid.obstacle"]
REACH_OUT = ["reach.t_f", "reach.cpu_us"]
REACH_INT = ["reach.target", "reach.steps", "reach.reason", "hull.count", "risk.kind",
             "risk.obstacle", "adapt.tried", "risk.count", "risk.beyond", "reach.pieces_used"]
RISK_REAL = ["risk.depth", "risk.theta_R"] + [f"clear.{k}{a}" for k in ("left", "right", "obs")
                              for a in ("", ".ax", ".ay", ".bx", ".by")]
REACH_STATUS = {0: "NONE", 1: "VERIFIED", 2: "UNVERIFIED", 3: "ERROR"}
RISK_KINDS = {0: None, 1: "left", 2: "right", 3: "obstacle"}
MODES = {0: "nominal", 1: "avoid", 2: "slow", 3: "stop", 4: "failsafe", 5: "emergency"}
CTRL_OUT_BOOL = ["done", "steer_saturated", "failsafe.verified"]
VEH_OUT = ["V_applied", "accel"]


def _limit(a: float) -> float:
    """An acceleration limit as the FMUs take it: 0 for none (inf)."""
    return 0.0 if math.isinf(a) else a
POSE = ["pose.x", "pose.y", "pose.theta"]


def nsbswr_parameters(scn: Scenario) -> dict[str, Any]:
    """Start values of NSbSWR.fmu for a scenario (by variable name)."""
    g, v = scn.gains, scn.vehicle
    p: dict[str, Any] = {
        "K_d": g.K_d, "K_l": g.K_l, "K_o": g.K_o, "K_x": g.K_x, "K_VT": g.K_VT,
        "K_theta": g.K_theta, "eps": g.eps, "literal_law": g.literal_law,
        "l_b": v.wheelbase, "V_max": v.V_max, "gamma_max": v.gamma_max, "dt": scn.dt,
        "wp.count": len(scn.waypoints), "a_max": _limit(v.a_max), "b_max": _limit(v.b_max),
        "b_emergency": _limit(v.b_emergency), "failsafe.mode": scn.failsafe.enabled,
        "failsafe.margin": scn.failsafe.margin,
        "failsafe.static_margin": scn.failsafe.static_margin,
        "failsafe.hold": scn.failsafe.hold,
    }
    for i, w in enumerate(scn.waypoints):
        p.update({f"wp[{i}].x": w.x, f"wp[{i}].y": w.y, f"wp[{i}].V_T": w.V_T,
                  f"wp[{i}].E_d": w.E_d, f"wp[{i}].E_angle": w.E_angle})
        if scn.uncertainty:
            ux, uy, ut = scn.uncertainty[i]
            p.update({f"wp[{i}].unc.x": ux, f"wp[{i}].unc.y": uy, f"wp[{i}].unc.theta": ut})
    m = scn.monitor
    p.update({"reach.mode": MONITOR_MODES[m.mode], "adapt.mode": ADAPT_MODES[m.adapt],
              "LD": scn.LD, "reach.order": m.order,
              "reach.generators": m.generators, "reach.pieces": m.pieces,
              "reach.horizon": m.horizon,
              "reach.rerun": m.rerun, "adapt.early_stop": m.early_stop,
              "slow.static": m.speed_lever,
              "veh.length": v.length, "veh.width": v.width, "veh.rear": v.rear_overhang})
    if m.adapt == "table" and m.table is not None:
        K, rot = offline_table(m.table)
        p["adapt.table.count"] = len(K)
        for j, (k, r) in enumerate(zip(K, rot)):
            p[f"adapt.table[{j}].K"] = k
            p[f"adapt.table[{j}].rotation"] = r
    a = scn.avoidance
    p.update({"avoid.mode": a.enabled, "avoid.mu": a.mu, "avoid.margin": a.margin,
              "avoid.activation": a.activation, "avoid.K_h": a.K_h})
    for key, vals in (("x0", m.x0), ("w", m.w), ("n", m.n)):
        p.update({f"unc.{key}.x": vals[0], f"unc.{key}.y": vals[1], f"unc.{key}.theta": vals[2]})
    return p


def offline_table(path: Path) -> tuple[list[float], list[float]]:
    """The paper's single offline table from a gain-table CSV: rotation [rad] per K_theta,
    averaged over the segments (at most 34 entries)."""
    import pandas as pd

    df = pd.read_csv(path)
    mean = df.groupby("K_theta").rotation_deg.mean().sort_index()
    if len(mean) > 34:
        mean = mean.iloc[np.linspace(0, len(mean) - 1, 34).round().astype(int)]
    return list(mean.index), [math.radians(v) for v in mean.to_numpy()]


def vehicle_parameters(scn: Scenario, seed: int | None = None) -> dict[str, Any]:
    """Start values of Vehicle.fmu for a scenario."""
    v, d = scn.vehicle, scn.disturbance
    return {"l_b": v.wheelbase, "V_max": v.V_max, "gamma_max": v.gamma_max, "dt": scn.dt,
            "a_max": _limit(v.a_max), "b_emergency": _limit(v.b_emergency),
            "x0": scn.start.x, "y0": scn.start.y, "theta0": scn.start.theta,
            "w.x": d.w_x, "w.y": d.w_y, "w.theta": d.w_theta,
            "seed": d.seed if seed is None else seed}


@dataclass
class RunResult:
    """What a run did; also written as summary.json."""

    scenario: str
    out_dir: str
    stop_reason: str
    steps: int
    sim_time: float
    waypoints: int
    switches: int
    finish_time: float | None
    wall_time: float
    error: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def reached_all(self) -> bool:
        return self.stop_reason == "done" and self.switches == self.waypoints


class _LogFile:
    """fmu.log: every FMU logger message, one line each, written as it arrives."""

    def __init__(self, path: Path):
        self.f = open(path, "w")

    def __call__(self, r: LogRecord) -> None:
        self.f.write(f"[{r.status}] {r.instance} {r.category}: {r.message}\n")
        self.f.flush()

    def close(self) -> None:
        self.f.close()


NSB_MAX_OBS = 16
NSB_MAX_BND = 32
BLOCKED_PROGRESS = 0.5  # m: less than this in [failsafe] blocked_after, held, is blocked
BOUNDARY_EVERY = 25  # samples between boundary-window updates (the window reaches 60 m ahead)


class _Inputs:
    """The obstacle and road-boundary inputs of NSbSWR.fmu, resolved once."""

    OBS_FIELDS = ("x", "y", "theta", "length", "width", "speed", "kappa_lo", "kappa_hi")

    def __init__(self, ctrl: FMU):
        # one channel per slot count in use (only the used slots are written each step)
        self._ctrl = ctrl
        self._obs_real: dict[int, Channel] = {}
        self.obs_valid = ctrl.channel([f"obs[{j}].valid" for j in range(NSB_MAX_OBS)])
        self._last: list[tuple[float, ...]] | None = None
        self.counts = ctrl.channel(["obs.count", "bnd_left.count", "bnd_right.count"])
        self.bnd = ctrl.channel([f"bnd_{side}[{k}].{a}" for side in ("left", "right")
                                 for a in ("x", "y") for k in range(NSB_MAX_BND)])
        self.n_bnd = (0, 0)
        self.n_obs = 0
        self._geom: RoadGeometry | None = None
        self._windows: tuple[road.Windows, road.Windows] | None = None
        self._bnd_key: tuple[int, ...] | None = None

    def set_obstacles(self, obs: list[Obstacle], x: float, y: float) -> None:
        """Write the used slots with the obstacles nearest (x, y) (nothing when they did not
        change: parked cars)."""
        obs = nearest_obstacles(obs, x, y)
        rows = [(o.x, o.y, o.theta, o.length, o.width, o.speed, o.kappa_lo, o.kappa_hi)
                for o in obs]
        if rows == self._last:
            return
        n = len(rows)
        if n:
            ch = self._obs_real.get(n)
            if ch is None:
                ch = self._obs_real[n] = self._ctrl.channel(
                    [f"obs[{j}].{f}" for j in range(n) for f in self.OBS_FIELDS])
            ch.set([v for r in rows for v in r])
        if self._last is None or len(self._last) != n:
            self.obs_valid.set([j < n for j in range(NSB_MAX_OBS)])
            self.n_obs = n
            self.counts.set([self.n_obs, *self.n_bnd])
        self._last = rows

    def set_boundaries(self, geom: RoadGeometry, x: float, y: float) -> None:
        """Write the boundary windows around (x, y) (nothing when they did not change)."""
        windows = self._windows
        if geom is not self._geom or windows is None:
            self._geom = geom
            windows = self._windows = (road.Windows(geom.left, -1.0, NSB_MAX_BND),
                                       road.Windows(geom.right, 1.0, NSB_MAX_BND))
            self._bnd_key = None
        key = tuple(ws.nearest(x, y) for ws in windows)
        if key == self._bnd_key:
            return
        vals, counts = [], []
        for ws, i in zip(windows, key):
            w = ws.at(i)
            pad = [0.0] * (NSB_MAX_BND - len(w))
            vals += w[:, 0].tolist() + pad + w[:, 1].tolist() + pad
            counts.append(len(w))
        self.bnd.set(vals)
        self.n_bnd = (counts[0], counts[1])
        self.counts.set([self.n_obs, *self.n_bnd])
        self._bnd_key = key

    def windows_cover(self, hull: list[list[float]]) -> bool:
        """Whether the boundary windows last written reach every part of the borders nearest
        the hull (True without borders)."""
        if self._windows is None or self._bnd_key is None:
            return True
        return all(ws.covers(np.asarray(hull), i) for ws, i in zip(self._windows, self._bnd_key))


def nearest_obstacles(obs: list[Obstacle], x: float, y: float) -> list[Obstacle]:
    """The obstacles the FMU's NSB_MAX_OBS slots get: all of them, or the nearest to (x, y)
    when there are more (a world need not sort them)."""
    if len(obs) <= NSB_MAX_OBS:
        return obs
    return sorted(obs, key=lambda o: math.hypot(o.x - x, o.y - y))[:NSB_MAX_OBS]


@contextlib.contextmanager
def _stop_on_signals() -> Iterator[dict[str, str]]:
    """SIGINT and SIGTERM, while a run goes on, only ask it to stop at the next whole step
    (the dict gets the signal's name); the previous handlers come back afterwards. Outside
    the main thread (a Dask worker's thread) nothing is installed."""
    got: dict[str, str] = {}
    if threading.current_thread() is not threading.main_thread():
        yield got
        return

    def ask(signum: int, _frame: object) -> None:
        got["signal"] = signal.Signals(signum).name

    old = {sig: signal.signal(sig, ask) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield got
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def write_summary(out_dir: Path, result: RunResult) -> None:
    """summary.json, written last and atomically (a temporary file renamed), with the row
    count and SHA-256 of each log it describes: a summary whose logs do not match is not a
    finished run (batch --resume runs it again)."""
    logs: dict[str, Any] = {}
    for name in ("steps.csv", "obstacles.csv", "steps.parquet"):
        f = out_dir / name
        if f.is_file():
            logs[name] = file_digest(f)
    data = asdict(result) | {"logs": logs}
    tmp = out_dir / "summary.json.tmp"
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, out_dir / "summary.json")


def run(scn: Scenario, out_dir: Path, seed: int | None = None, progress: bool = True,
        max_steps: int | None = None, sumo: bool = False, gui: bool = False,
        world: World | None = None, wall_budget: float | None = None) -> RunResult:
    """Run a scenario (against SUMO when ``sumo``) and write its outputs to ``out_dir``.
    A run over ``wall_budget`` seconds of wall time ends at the next whole step
    (``wall_timeout``); SIGINT and SIGTERM end it there too (``interrupted``), an OS error
    (disk full, folder removed) with ``io_error``; either way the FMUs and SUMO are closed
    and what can still be written is."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").unlink(missing_ok=True)  # not finished until written again
    with _stop_on_signals() as stop:
        return _run(scn, out_dir, seed, progress, max_steps, sumo, gui, world, stop,
                    wall_budget)


def _run(scn: Scenario, out_dir: Path, seed: int | None, progress: bool,
         max_steps: int | None, sumo: bool, gui: bool, world: World | None,
         stop: dict[str, str], wall_budget: float | None) -> RunResult:
    (out_dir / "effective_config.toml").write_text(tomli_w.dumps(scn.raw))
    t_wall = time.perf_counter()
    n_steps = int(round(scn.duration / scn.dt)) if max_steps is None else max_steps
    sink = _LogFile(out_dir / "fmu.log")
    log = StepLog(out_dir)
    obs_log = ObstacleLog(out_dir / "obstacles.csv")
    ctrl = veh = None
    analyses: list[dict[str, Any]] = []
    events: list[dict[str, Any]] = []
    reason, error, k, t = "timeout", None, 0, 0.0
    switches, finish = 0, None
    modes: Counter[str] = Counter()  # logged samples per driving mode
    # what the post-run clearances need, kept as logged (not read back from the files)
    poses: list[tuple[int, float, float, float]] = []  # step, x, y, theta
    obs_rows: list[tuple[int, float, float, float, float, float]] = []  # step, x, y, th, l, w
    geom = None
    seed_used = scn.disturbance.seed if seed is None else seed
    truncated = False  # obstacles_truncated reported
    max_brake = max_accel = 0.0  # the plant's, over the run [m/s^2]
    speed_changes = 0
    try:
        if world is None:
            world = (SumoWorld(scn, seed_used, gui, out_dir / "sumo.log",
                               out_dir / "collisions.xml") if sumo
                     else ScenarioWorld(scn))
        ctrl = FMU(fmu_path("NSbSWR"), "nsbswr", sink, debug_logging=True)
        veh = FMU(fmu_path("Vehicle"), "vehicle", sink)
        veh.initialize(0.0, vehicle_parameters(scn, seed))
        pose_out = veh.channel(POSE)
        pose = pose_out.get()
        world.start(*pose)
        inputs = _Inputs(ctrl)
        geom = world.road()
        # the first analysis runs when initialization ends: give it the surroundings
        ctrl.enter_initialization(0.0, nsbswr_parameters(scn))
        pose_in = ctrl.channel(POSE)
        pose_in.set(pose)
        inputs.set_obstacles(world.obstacles(pose[0], pose[1]), pose[0], pose[1])
        if geom is not None:
            inputs.set_boundaries(geom, pose[0], pose[1])
        ctrl.exit_initialization()
        c_real, c_int, c_bool = (ctrl.channel(CTRL_OUT_REAL), ctrl.channel(CTRL_OUT_INT),
                                 ctrl.channel(CTRL_OUT_BOOL))
        cmd_in = veh.channel(["V", "gamma"])
        veh_out = veh.channel(VEH_OUT)
        V_app, accel = veh_out.get()
        # the last blocked_after seconds: where the ego was, and whether it was held (stop,
        # fail-safe or emergency braking) in that sample; no progress while held = blocked
        blocked_n = max(1, int(round(scn.failsafe.blocked_after / scn.dt)))
        recent: deque[tuple[float, float, bool]] = deque(maxlen=blocked_n)
        held_n = 0  # held samples in recent
        r_real, r_int = ctrl.channel(REACH_OUT), ctrl.channel(REACH_INT)
        risk_real = ctrl.channel(RISK_REAL)
        hull_xy = ctrl.channel([f"hull[{m}].{a}" for a in ("x", "y")
                                for m in range(NSB_MAX_HULL)])
        seen = predicted_so_far = 0
        bar = tqdm(total=n_steps, desc=scn.id, unit="step", disable=not progress, leave=False)
        for k in range(n_steps + 1):
            t = k * scn.dt
            if stop:  # a signal: end here, after the last whole step
                reason = "interrupted"
                error = f"{stop['signal']} at t = {t:.2f} s"
                events.append({"step": k, "t": t, "event": "interrupted", **stop})
                break
            if wall_budget is not None and time.perf_counter() - t_wall > wall_budget:
                reason = "wall_timeout"
                error = f"over its time budget of {wall_budget:g} s wall at t = {t:.2f} s"
                events.append({"step": k, "t": t, "event": "wall_timeout"})
                break
            ev = world.step()  # traffic to t; the ego is where it was placed
            if not ev.ego_present:
                reason, error = "ego_removed", f"SUMO removed the ego at t = {t:.2f} s"
                events.append({"step": k, "t": t, "event": "ego_removed"})
                break
            obs = world.obstacles(pose[0], pose[1])
            if len(obs) > NSB_MAX_OBS and not truncated:
                # more vehicles in range than the FMU has slots: the nearest are fed
                truncated = True
                events.append({"step": k, "t": t, "event": "obstacles_truncated",
                               "seen": len(obs), "slots": NSB_MAX_OBS})
            inputs.set_obstacles(obs, pose[0], pose[1])
            for o in obs:
                obs_log.append((k, round(t, 6), o.id, o.x, o.y, o.theta, o.length, o.width,
                                o.speed))
                obs_rows.append((k, o.x, o.y, o.theta, o.length, o.width))
            if geom is not None and k % BOUNDARY_EVERY == 0:
                inputs.set_boundaries(geom, pose[0], pose[1])
            meas = pose  # perfect sensing in the loop (the EKF is in validate)
            pose_in.set(meas)
            ctrl.do_step(t, scn.dt)
            V, gamma, V_L, e_d, e_th, e_VT, K_th, v_set, fs_clear = c_real.get()
            (target, switches, r_status, r_count, gain_changes, mode, a_dir, fs_kind,
             fs_slot, speed_changes, a_slot) = c_int.get()
            done, sat, fs_ok = c_bool.get()
            if r_count != seen:  # a new analysis: keep its result and hull
                seen = r_count
                t_f, cpu = r_real.get()
                (r_target, r_steps, r_reason, n_hull, kind, obs_slot, tried, n_pred,
                 beyond, pieces) = r_int.get()
                mitigated = ctrl.get(["risk.mitigated"])["risk.mitigated"]
                xy = hull_xy.get()
                rv = risk_real.get()
                hull = [[xy[m], xy[NSB_MAX_HULL + m]] for m in range(n_hull)]
                covered = inputs.windows_cover(hull)
                if not covered:
                    events.append({"step": k, "t": t, "event": "hull_beyond_window",
                                   "target": r_target})
                regions = {}
                for q, name in enumerate(("left", "right", "obstacle")):
                    c = rv[2 + 5 * q: 7 + 5 * q]
                    if c[0] < 1e8:
                        regions[name] = {"clearance": c[0], "a": c[1:3], "b": c[3:5]}
                analyses.append({
                    "step": k, "t": t, "target": r_target, "status": REACH_STATUS[r_status],
                    "reason": r_reason, "steps": r_steps, "t_f": t_f, "cpu_us": cpu,
                    "pieces": pieces,
                    "hull": hull, "window_covered": covered, "border_beyond": beyond,
                    "risk": bool(kind), "risk_kind": RISK_KINDS[kind], "risk_obstacle": obs_slot,
                    "risk_depth": rv[0], "theta_R": rv[1], "regions": regions,
                    "tried": tried, "mitigated": bool(mitigated), "K_theta": K_th,
                    "predicted": n_pred > predicted_so_far})
                predicted_so_far = n_pred
                if gui:
                    a = analyses[-1]
                    world.draw_hull(f"hull{len(analyses)}", a["hull"], a["risk"])
            near = min((math.hypot(o.x - pose[0], o.y - pose[1]) for o in obs),
                       default=math.nan)
            log.append({
                "step": k, "t": t, "x": pose[0], "y": pose[1], "theta": pose[2],
                "meas_x": meas[0], "meas_y": meas[1], "meas_theta": meas[2],
                "target": target, "switches": switches, "done": bool(done), "V": V,
                "gamma": gamma, "V_L": V_L, "e_d": e_d, "e_theta": e_th, "e_VT": e_VT,
                "steer_saturated": bool(sat), "reach_status": r_status,
                "reach_count": r_count, "K_theta": K_th, "gain_changes": gain_changes,
                "mode": MODES[mode], "speed_setpoint": v_set, "avoid_dir": a_dir,
                "V_applied": V_app, "accel": accel, "failsafe_verified": bool(fs_ok),
                "failsafe_clearance": fs_clear, "failsafe_kind": RISK_KINDS[fs_kind] or "",
                "failsafe_obstacle": fs_slot,
                "n_obstacles": len(obs), "nearest_obstacle": near,
                "collision": bool(ev.collisions), "world_time": ev.time})
            modes[MODES[mode]] += 1
            poses.append((k, pose[0], pose[1], pose[2]))
            for c in ev.collisions:
                events.append({"step": k, "t": t, "event": "collision", "with": c})
            for tp in ev.teleports:
                events.append({"step": k, "t": t, "event": "teleport", "vehicle": tp})
            if ev.collisions:
                reason = "collision"
                error = f"collision with {', '.join(ev.collisions)} at t = {t:.2f} s"
                break
            if done:
                reason, finish = "done", t
                break
            unverified = V == 0.0 and r_status == 2 and mode == 0  # the FMU will not drive on
            held = mode in (3, 4, 5) or unverified
            if len(recent) == blocked_n:
                held_n -= recent[0][2]  # the sample leaving the window
            recent.append((pose[0], pose[1], held))
            held_n += held
            stuck = (len(recent) == blocked_n and 2 * held_n >= blocked_n
                     and math.hypot(pose[0] - recent[0][0], pose[1] - recent[0][1])
                     < BLOCKED_PROGRESS)
            if stuck and unverified:
                reason = "unverified"
                error = (f"standing still for {scn.failsafe.blocked_after:g} s at t = {t:.2f} s: "
                         f"the segment to waypoint {target} ({scn.waypoints[target].name}) is "
                         "not verified, and NSbSWR.fmu does not drive an unverified segment "
                         "(fmu.log says why)")
                events.append({"step": k, "t": t, "event": "unverified", "target": target})
                break
            if stuck:
                near_obs = nearest_obstacles(obs, pose[0], pose[1])
                slot = fs_slot if fs_slot >= 0 else a_slot  # met, or not verified around
                who = (near_obs[slot].id if 0 <= slot < len(near_obs)
                       else f"the {RISK_KINDS[fs_kind]} border" if fs_kind else "the road")
                reason = "blocked"
                error = (f"no progress for {scn.failsafe.blocked_after:g} s at t = {t:.2f} s "
                         f"(held by the fail-safe or a stop): no verified way on past {who} (the "
                         f"fail-safe's last check met {RISK_KINDS[fs_kind] or 'nothing'})")
                events.append({"step": k, "t": t, "event": "blocked", "by": who})
                break
            if k == n_steps:
                break
            cmd_in.set([V, gamma])
            veh.do_step(t, scn.dt)
            pose = pose_out.get()
            V_app, accel = veh_out.get()
            max_brake, max_accel = max(max_brake, -accel), max(max_accel, accel)
            world.place_ego(*pose, V)  # seen by the world at its next step
            bar.update(1)
        bar.set_postfix_str(reason, refresh=False)
        bar.update(bar.total - bar.n)  # a run that stops early is finished, not at 34 %
        bar.close()
    except FMUError as exc:
        reason, error = "fmu_error", str(exc)
    except OSError as exc:  # disk full, folder removed: keep what can be kept
        reason, error = "io_error", f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # SUMO or network failures: keep what was logged
        from .sumo.network import NetworkError
        from .sumo.session import SumoError

        if not isinstance(exc, (SumoError, NetworkError)):
            raise
        reason, error = "sumo_error", str(exc)
    finally:
        closing = [log.close, obs_log.close, *(f.close for f in (ctrl, veh) if f is not None),
                   *([world.close] if world is not None else []), sink.close]
        for close in closing:  # each one, whatever the others do
            try:
                close()
            except OSError as exc:
                if reason not in ("io_error",):
                    reason, error = "io_error", f"{type(exc).__name__}: {exc}"
    result = RunResult(scn.id, str(out_dir), reason, k, t, len(scn.waypoints), switches, finish,
                       time.perf_counter() - t_wall, error)
    try:
        _finish(scn, out_dir, result, analyses, events, poses, obs_rows, geom, world, sumo,
                modes, speed_changes, max_brake, max_accel)
    except OSError as exc:  # the disk filled up at the end: say so in what can be written
        result.stop_reason, result.error = "io_error", f"{type(exc).__name__}: {exc}"
        with contextlib.suppress(OSError):
            write_summary(out_dir, result)
    return result


def _finish(scn: Scenario, out_dir: Path, result: RunResult, analyses: list[dict[str, Any]],
            events: list[dict[str, Any]], poses: list[tuple[int, float, float, float]],
            obs_rows: list[tuple[int, float, float, float, float, float]],
            geom: RoadGeometry | None, world: World | None, sumo: bool,
            modes: Counter[str], speed_changes: int, max_brake: float, max_accel: float
            ) -> None:
    """The run's closing files: reach.json, events.json, then summary.json (last)."""
    # compact: the C encoder (indent makes json use its Python one, 3x slower)
    (out_dir / "reach.json").write_text(json.dumps(analyses) + "\n")
    (out_dir / "events.json").write_text(json.dumps(events, indent=1) + "\n")
    result.extra = _clearances(scn, poses, obs_rows, geom)
    result.extra["world"] = world.name if world is not None else ("sumo" if sumo else "scenario")
    result.extra["scenario_file"] = str(scn.path)  # which copy a name resolved to
    result.extra["collisions"] = sum(e["event"] == "collision" for e in events)
    session = getattr(world, "session", None)
    if session is not None:  # SUMO's seed is the run's (the .sumocfg's is overridden)
        result.extra["sumo_seed"] = session.seed
        result.extra["ego_inserted"] = session.inserted  # by the tool, not the routes
    result.extra["speed_changes"] = speed_changes
    result.extra["failsafe_samples"] = modes.get("failsafe", 0)
    result.extra["emergency_samples"] = modes.get("emergency", 0)
    result.extra["max_braking"] = round(max_brake, 4)  # m/s^2, the plant's largest
    result.extra["max_acceleration"] = round(max_accel, 4)
    if analyses:
        cpu = [a["cpu_us"] for a in analyses]
        result.extra.update({
            "reach_analyses": len(analyses),
            "reach_verified": sum(a["status"] == "VERIFIED" for a in analyses),
            "reach_cpu_us_mean": round(sum(cpu) / len(cpu), 1),
            "reach_cpu_us_max": round(max(cpu), 1),
            "predicted_intersections": sum(a["predicted"] for a in analyses),
            "gain_changes": sum(a["K_theta"] != scn.gains.K_theta for a in analyses),
            "mitigated": sum(a["mitigated"] for a in analyses),
            "unmitigated": sum(a["predicted"] and not a["mitigated"] for a in analyses),
            "predicted_in_periods": [a["target"] for a in analyses if a["predicted"]]})
    if modes:
        result.extra["samples_by_mode"] = dict(modes.most_common())
    write_summary(out_dir, result)


_FROZEN = False


def freeze_long_lived() -> None:
    """For a process that runs many scenarios (a batch worker): after its first run, which
    imports SUMO, Arrow, shapely and the FMU machinery, collect once and move every
    surviving object to the cyclic GC's permanent generation (idempotent). The ~90 000
    objects of the loaded libraries then no longer go through every full collection of the
    runs that follow (one cost ~35-50 ms, about one run in five). Frozen objects still die
    by reference counting; only cycles among them would stay, which is why run() does not
    do it for an application that imports it."""
    global _FROZEN
    if not _FROZEN:
        _FROZEN = True
        gc.collect()
        gc.freeze()


def _corners(x, y, th, u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Corners (n, 4, 2) of rectangles (corner offsets u along, w across the heading)."""
    c, s_ = np.cos(th)[:, None], np.sin(th)[:, None]
    return np.stack([x[:, None] + c * u - s_ * w, y[:, None] + s_ * u + c * w], axis=2)


def _rectangles(x, y, th, u: np.ndarray, w: np.ndarray):
    """Shapely polygons of rectangles (corner offsets u along, w across the heading)."""
    import shapely

    return shapely.polygons(_corners(x, y, th, u, w))


def _road_clearance(geom: road.RoadGeometry, corners: np.ndarray, stride: int = 8) -> float:
    """Smallest signed distance of the footprints (corners (n, 4, 2)) to the road borders
    (negative outside), measured exactly only where it can be the minimum. The signed figure
    of a rectangle moves by at most the largest displacement of its corners (a rigid motion
    moves a convex polygon's points most at a vertex, and the figure is continuous through
    the border), so every stride-th footprint is measured and another one needs measuring
    only if that bound from its measured neighbours does not put it above their minimum
    (631 two_bends footprints: 26 -> ~5 ms, the same figure)."""
    import shapely

    borders = shapely.MultiLineString([geom.left, geom.right])
    area = geom.area

    def signed(rows: np.ndarray) -> np.ndarray:
        polys = shapely.polygons(corners[rows])
        d = shapely.distance(polys, borders)
        return np.where(shapely.contains(area, polys), d, -d)

    n = len(corners)
    probe = np.unique(np.append(np.arange(0, n, stride), n - 1))
    s = np.full(n, np.nan)
    s[probe] = signed(probe)
    best = float(np.min(s[probe]))
    # each row's lower bound from the measured row before and after it
    k = np.searchsorted(probe, np.arange(n))
    lower = np.full(n, -np.inf)
    for j in (np.maximum(k - 1, 0), np.minimum(k, len(probe) - 1)):
        shift = np.linalg.norm(corners - corners[probe[j]], axis=2).max(axis=1)
        lower = np.maximum(lower, s[probe[j]] - shift)
    rest = np.flatnonzero(np.isnan(s) & (lower < best))
    return min(best, float(np.min(signed(rest)))) if len(rest) else best


def _clearances(scn: Scenario, poses: list[tuple[int, float, float, float]],
                obs_rows: list[tuple[int, float, float, float, float, float]],
                geom: road.RoadGeometry | None = None) -> dict[str, Any]:
    """Post-run figures of the driven trajectory (vectorised shapely over all logged
    footprints; poses are the logged (step, x, y, theta), obs_rows the obstacles.csv rows
    (step, x, y, theta, length, width)): clearance to the world's road borders (SUMO's lanes
    of the route, or the scenario's [road]; negative outside) and to the
    obstacles, each compared at the step it was logged at, so moving traffic counts where it
    was."""
    import shapely

    if not poses:
        return {}
    P = np.array(poses, dtype=float)
    steps, px, py, pth = P[:, 0].astype(np.int64), P[:, 1], P[:, 2], P[:, 3]
    v = scn.vehicle
    corners = _corners(px, py, pth,
                       np.array([-v.rear_overhang, v.length - v.rear_overhang,
                                 v.length - v.rear_overhang, -v.rear_overhang]),
                       np.array([-0.5, -0.5, 0.5, 0.5]) * v.width)
    out: dict[str, Any] = {}
    # the world's road: SUMO's lanes of the route against SUMO, the [road] table without it
    # (a [road] table in a SUMO scenario no longer stands in for SUMO's borders)
    if geom is not None:
        out["min_road_clearance"] = _road_clearance(geom, corners)
    if obs_rows:
        rows = np.array(obs_rows, dtype=float)
        ostep = rows[:, 0].astype(np.int64)
        i = np.searchsorted(steps, ostep)
        ok = (i < len(steps)) & (steps[np.minimum(i, len(steps) - 1)] == ostep)
        o, k = rows[ok], i[ok]
        ox, oy, oth, ol, ow = o[:, 1], o[:, 2], o[:, 3], o[:, 4], o[:, 5]
        # only rows that can hold the minimum: a footprint's distance lies within the sum of
        # the two circumradii of the distance between their reference points, each inside
        # its own rectangle, so the smallest reference distance bounds the minimum
        ref = np.hypot(ox - px[k], oy - py[k])
        r_ego = math.hypot(max(v.rear_overhang, v.length - v.rear_overhang), v.width / 2)
        r_obs = 0.5 * np.hypot(ol, ow)
        near = ref - (r_ego + r_obs) <= (ref.min() if len(ref) else 0.0)
        k = k[near]
        half = np.array([-0.5, 0.5, 0.5, -0.5])
        rect = _rectangles(ox[near], oy[near], oth[near], half[None, :] * ol[near][:, None],
                           np.array([-0.5, -0.5, 0.5, 0.5])[None, :] * ow[near][:, None])
        if len(rect):
            out["min_obstacle_clearance"] = float(np.min(shapely.distance(
                shapely.polygons(corners[k]), rect)))
    elif scn.obstacles:
        static = shapely.union_all([road.obstacle_polygon(o) for o in scn.obstacles])
        out["min_obstacle_clearance"] = float(np.min(shapely.distance(
            shapely.polygons(corners), static)))
    return {k: (round(val, 4) if isinstance(val, float) and math.isfinite(val) else val)
            for k, val in out.items()}
