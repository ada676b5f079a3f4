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
6. the exact contact judge compares the ego's footprint at t_k with every obstacle's, and
   one log row for sample k is streamed to disk.

Stop reasons: ``done`` (last waypoint switched), ``timeout``, ``collision`` (the exact
footprints of the ego and an obstacle overlap, or SUMO reported a collision), ``blocked``
(no progress, held by the fail-safe or a stop), ``unverified`` (standing still because the
current segment's reachability is not verified), ``ego_removed`` (SUMO removed the ego),
``sumo_error`` (SUMO failed or the net file is unusable), ``fmu_error`` (an FMI call
failed; the message is kept). Whatever happens, the rows logged so far, ``summary.json``,
``reach.json``, ``events.json``, ``fmu.log`` and ``effective_config.toml`` are written.
"""

from __future__ import annotations

import contextlib
import gc
import math
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import tomli_w
from tqdm import tqdm

from .binaries import fmu_path
from .fmu import FMU, FMUError, LogRecord
from .logs import ObstacleLog, StepLog
from .master.inputs import (
    NSB_MAX_BND,
    NSB_MAX_OBS,
    ControllerInputs,
    JunctionAhead,
    nearest_obstacles,
)
from .master.judge import Judge
from .master.params import POSE, nsbswr_parameters, vehicle_parameters
from .master.stages import (
    CTRL_OUT_INT,
    CTRL_OUT_REAL,
    Channels,
    Ride,
    Trace,
    feed_controller,
    log_sample,
    mirror,
    read_world,
    record_analysis,
    step_controller,
    step_plant,
)
from .master.summary import RunResult, finish, write_summary
from .road import RoadGeometry
from .scenario import Scenario
from .world import ScenarioWorld, SumoWorld, World

# the names the master's users reach through it (their owners are in master/)
__all__ = ["CTRL_OUT_INT", "CTRL_OUT_REAL", "NSB_MAX_BND", "NSB_MAX_OBS", "POSE", "RunResult",
           "freeze_long_lived", "nearest_obstacles", "nsbswr_parameters", "run",
           "vehicle_parameters", "write_summary"]


class _LogFile:
    """fmu.log: every FMU logger message, one line each, written as it arrives."""

    def __init__(self, path: Path):
        self.f = open(path, "w")

    def __call__(self, r: LogRecord) -> None:
        self.f.write(f"[{r.status}] {r.instance} {r.category}: {r.message}\n")
        self.f.flush()

    def close(self) -> None:
        self.f.close()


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
    """The run as its stages: open the world and the FMUs, then per sample read the world,
    feed and step the controller, keep a new analysis, find the exact contacts, log, judge,
    step the plant and mirror the ego; close everything, whatever happened; write the
    closing files."""
    (out_dir / "effective_config.toml").write_text(tomli_w.dumps(scn.raw))
    t_wall = time.perf_counter()
    n_steps = int(round(scn.duration / scn.dt)) if max_steps is None else max_steps
    sink = _LogFile(out_dir / "fmu.log")
    log, obs_log = StepLog(out_dir), ObstacleLog(out_dir / "obstacles.csv")
    fmus: list[FMU] = []
    trace = Trace(ride=Ride(scn.dt))
    k, t, geom = 0, 0.0, None
    try:
        if world is None:
            world = (SumoWorld(scn, _seed(scn, seed), gui, out_dir / "sumo.log",
                               out_dir / "collisions.xml", out_dir / "fcd.xml.gz")
                     if sumo else ScenarioWorld(scn))
        _fit_warning(scn, world, trace)
        _model_warning(scn, trace)
        # where the ego's path crosses each junction of its route: the box the FMU must not
        # stop in (given only for its rule), and where the judge times its standing
        boxes = getattr(world, "conflict_areas", list)()
        ahead = JunctionAhead(boxes if scn.failsafe.junction_box else [], scn.vehicle)
        ch, inputs, geom, pose, plant = _start(scn, seed, world, sink, fmus, ahead)
        referee = Judge(scn, boxes)
        bar = tqdm(total=n_steps, desc=scn.id, unit="step", disable=not progress, leave=False)
        for k in range(n_steps + 1):
            t = k * scn.dt
            if _halted(stop, wall_budget, t_wall, k, t, trace):
                break
            seen = read_world(world, pose, k, t, trace, obs_log)
            if seen is None:
                break
            ev, obs = seen
            meas = feed_controller(ch, inputs, obs, geom, ahead, pose, k)
            out = step_controller(ch, t, scn.dt, trace)
            analysis = record_analysis(ch, out, inputs, trace, k, t,
                                       nearest_obstacles(obs, pose[0], pose[1]))
            if gui and analysis is not None:
                world.draw_hull(f"hull{len(trace.analyses)}", analysis["hull"],
                                analysis["risk"])
            hits = referee.touching(pose, obs, plant[0], trace)
            log_sample(log, trace, k, t, pose, meas, out, ev, obs, plant,
                       bool(hits or ev.collisions))
            if referee.sample(out, ev, hits, obs, pose, k, t, trace) or k == n_steps:
                break
            pose, plant = step_plant(ch, out, t, scn.dt, trace)
            mirror(world, pose, out)
            bar.update(1)
        bar.set_postfix_str(trace.reason, refresh=False)
        bar.update(bar.total - bar.n)  # a run that stops early is finished, not at 34 %
        bar.close()
    except FMUError as exc:
        trace.reason, trace.error = "fmu_error", str(exc)
    except OSError as exc:  # disk full, folder removed: keep what can be kept
        trace.reason, trace.error = "io_error", f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # SUMO or network failures: keep what was logged
        from .sumo.network import NetworkError
        from .sumo.session import SumoError

        if not isinstance(exc, (SumoError, NetworkError)):
            raise
        trace.reason, trace.error = "sumo_error", str(exc)
    finally:
        _close([log.close, obs_log.close, *(f.close for f in fmus),
                *([world.close] if world is not None else []), sink.close], trace)
    result = RunResult(scn.id, str(out_dir), trace.reason, k, t, len(scn.waypoints),
                       trace.switches, trace.finish, time.perf_counter() - t_wall, trace.error)
    try:
        finish(scn, out_dir, result, trace, geom, world, sumo)
    except OSError as exc:  # the disk filled up at the end: say so in what can be written
        result.stop_reason, result.error = "io_error", f"{type(exc).__name__}: {exc}"
        with contextlib.suppress(OSError):
            write_summary(out_dir, result)
    return result


def _fit_warning(scn: Scenario, world: World, trace: Trace) -> None:
    """A warning at the start (an event, and the summary's ``warnings``) when the ego cannot
    fit the narrowest lane of its route with the fail-safe's margin on both sides and its
    initial uncertainty: it would then be held at every border."""
    width = getattr(world, "lane_width", None)
    if width is None:
        return
    lane = width()
    need = scn.vehicle.width + 2.0 * scn.failsafe.margin + 2.0 * scn.monitor.x0[1]
    if lane < need:
        msg = (f"the narrowest lane of the route is {lane:.2f} m wide, less than the ego's "
               f"{scn.vehicle.width:g} m with the fail-safe's margin and the initial "
               f"uncertainty on both sides ({need:.2f} m): expect it held at the borders")
        trace.events.append({"step": 0, "t": 0.0, "event": "lane_too_narrow", "lane": lane,
                             "needed": need})
        trace.warnings.append(msg)


def _model_warning(scn: Scenario, trace: Trace) -> None:
    """A warning when the vehicle has no speed limits (the paper's instantaneous model, as
    two_bends keeps it to reproduce Section 4.2): its accelerations are then steps of the
    command, not what a car does, and SUMO sees them too."""
    if math.isinf(scn.vehicle.a_max) or math.isinf(scn.vehicle.b_max):
        trace.warnings.append(
            "the vehicle has no acceleration limits ([vehicle] a_max/b_max = inf: the paper's "
            "instantaneous speed model, kept to reproduce its results): max_acceleration and "
            "max_braking are steps of the speed command, not a car's; set a_max = 2.6 and "
            "b_max = 4.5 for a passenger car")


def _seed(scn: Scenario, seed: int | None) -> int:
    """The run's seed: given, or the scenario's disturbance seed."""
    return scn.disturbance.seed if seed is None else seed


def _start(scn: Scenario, seed: int | None, world: World, sink: _LogFile, fmus: list[FMU],
           ahead: JunctionAhead
           ) -> tuple[Channels, ControllerInputs, RoadGeometry | None, list[float],
                      tuple[float, float]]:
    """Both FMUs instantiated (into ``fmus`` as each opens, so a failure closes those
    already open) and initialized: the plant first, the ego started in the world at its
    pose, the first analysis given the surroundings. Returns the channels, the inputs, the
    world's road, the start pose and the plant's applied speed and acceleration."""
    ctrl = FMU(fmu_path("NSbSWR"), "nsbswr", sink, debug_logging=True)
    fmus.append(ctrl)
    veh = FMU(fmu_path("Vehicle"), "vehicle", sink)
    fmus.append(veh)
    veh.initialize(0.0, vehicle_parameters(scn, seed))
    pose = veh.channel(POSE).get()
    world.start(*pose)
    inputs = ControllerInputs(ctrl)
    geom = world.road()
    # the first analysis runs when initialization ends: give it the surroundings
    lanes = (world.lane_offsets([(w.x, w.y) for w in scn.waypoints]) if scn.lanes.change
             else None)
    ctrl.enter_initialization(0.0, nsbswr_parameters(scn, lanes))
    ch = Channels.of(ctrl, veh)
    ch.pose_in.set(pose)
    inputs.set_obstacles(world.obstacles(pose[0], pose[1]), pose[0], pose[1])
    if geom is not None:
        inputs.set_boundaries(geom, pose[0], pose[1])
    inputs.set_box(ahead.box(pose))
    ctrl.exit_initialization()
    V_app, accel = ch.plant.get()
    return ch, inputs, geom, pose, (V_app, accel)


def _halted(stop: dict[str, str], wall_budget: float | None, t_wall: float, k: int, t: float,
            trace: Trace) -> bool:
    """A signal, or the wall budget spent: the run ends here, after the last whole step."""
    if stop:
        return trace.stop("interrupted", f"{stop['signal']} at t = {t:.2f} s",
                          {"step": k, "t": t, "event": "interrupted", **stop})
    if wall_budget is not None and time.perf_counter() - t_wall > wall_budget:
        return trace.stop("wall_timeout",
                          f"over its time budget of {wall_budget:g} s wall at t = {t:.2f} s",
                          {"step": k, "t": t, "event": "wall_timeout"})
    return False


def _close(closing: list, trace: Trace) -> None:
    """Close each one, whatever the others do; the first OS error is the run's io_error."""
    for close in closing:
        try:
            close()
        except OSError as exc:
            if trace.reason not in ("io_error",):
                trace.reason, trace.error = "io_error", f"{type(exc).__name__}: {exc}"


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
