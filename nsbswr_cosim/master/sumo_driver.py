"""SUMO's own driver on the ego's route: the yardstick a run is measured against.

The same ``.sumocfg``, seed and step as the ego's run, the same traffic; the ego is a plain
SUMO vehicle of the ego's size and limits (length, width, ``a_max``, ``b_max``,
``b_emergency``, ``V_max``) driven by SUMO's default car-following and lane-changing
models on the scenario's route. It is judged as the ego is: the exact footprints against
every vehicle each step (:class:`~.contacts.ContactJudge`) and SUMO's own collision check;
``done`` when it passes the last waypoint (the line through it across the last segment) or
arrives at its route's end, ``blocked`` after ``[failsafe] blocked_after`` seconds with
less than 0.5 m of progress, ``timeout`` at the scenario's duration. Nothing of this run
reaches the ego's controller."""

from __future__ import annotations

import json
import math
from collections import deque
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ..scenario import Scenario
from .contacts import ContactJudge
from .judge import BLOCKED_PROGRESS
from .stages import Ride

FILE = "sumo_driver.json"  # in the ego's run folder


@dataclass
class DriverResult:
    """How SUMO's driver did on the ego's route (also ``sumo_driver.json``)."""

    stop_reason: str  # done, blocked, timeout, collision, ego_removed, sumo_error
    finish_time: float | None  # s, when done
    sim_time: float  # s
    contacts: int = 0  # steps with an exact-footprint contact (the run stops at the first)
    sumo_collisions: int = 0
    time_stopped: float = 0.0  # s below STOPPED
    accel_sign_changes: int = 0
    max_braking: float = 0.0  # m/s^2
    error: str | None = None
    peak_jerk: float = 0.0  # m/s^3


def _past_last_waypoint(scn: Scenario, x: float, y: float) -> bool:
    """Past the line through the last waypoint across the last segment, within a lane or
    so of it (a vehicle on another road crossing that line does not count)."""
    wps = scn.waypoints
    w = wps[-1]
    a = wps[-2] if len(wps) > 1 else scn.start
    dx, dy = w.x - a.x, w.y - a.y
    n = math.hypot(dx, dy) or 1.0
    along = ((x - w.x) * dx + (y - w.y) * dy) / n
    across = abs(-(x - w.x) * dy + (y - w.y) * dx) / n
    return along >= 0.0 and across <= 4.0


def drive(scn: Scenario, seed: int, out_dir: Path | None = None) -> DriverResult:
    """Run SUMO's driver on the scenario's route (``out_dir``: where ``sumo_driver.json``
    and SUMO's log of this run go)."""
    from ..sumo.session import SumoError, SumoSession
    from ..world import ego_spec

    cfg, v = scn.sumo, scn.vehicle
    if cfg is None:
        return DriverResult("sumo_error", None, 0.0, error="the scenario has no [sumo] table")
    spec = replace(ego_spec(scn), max_speed=v.V_max)
    log = Path(out_dir) / "sumo_driver.log" if out_dir is not None else None
    session = SumoSession(cfg.config, cfg.ego, seed=seed, step_length=scn.dt,
                          lateral_resolution=cfg.lateral_resolution, log_file=log,
                          ego_spec=spec, driven=True)
    try:
        session.start()
        res = _drive(scn, session)
    except SumoError as exc:
        res = DriverResult("sumo_error", None, 0.0, error=str(exc))
    finally:
        session.close()
    if out_dir is not None:
        (Path(out_dir) / FILE).write_text(json.dumps(asdict(res), indent=1) + "\n")
    return res


def _drive(scn: Scenario, session) -> DriverResult:  # session: sumo.session.SumoSession
    v, dt = scn.vehicle, scn.dt
    judge = ContactJudge(v)
    n_steps = int(round(scn.duration / dt))
    window: deque[tuple[float, float]] = deque(
        maxlen=max(1, int(round(scn.failsafe.blocked_after / dt))))
    res = DriverResult("timeout", None, 0.0)
    ride, prev_v = Ride(dt), None
    for k in range(n_steps + 1):
        t = k * dt
        res.sim_time = t
        ev = session.step()
        if not ev.ego_present:
            arrived = session.ego in ev.arrived
            res.stop_reason, res.finish_time = ("done", t) if arrived else ("ego_removed", None)
            return _rode(res, ride)
        x, y, th, speed = session.ego_state(v.length, v.rear_overhang)
        hits = judge.contacts((x, y, th), session.obstacles(x, y, scn.sumo.radius))
        if hits or ev.collisions:
            res.contacts, res.sumo_collisions = len(hits), len(ev.collisions)
            res.stop_reason = "collision"
            res.error = "; ".join([f"contact with {c.other}" for c in hits] +
                                  [f"SUMO collision with {c}" for c in ev.collisions])
            return _rode(res, ride)
        if _past_last_waypoint(scn, x, y):
            res.stop_reason, res.finish_time = "done", t
            return _rode(res, ride)
        a = 0.0 if prev_v is None else (speed - prev_v) / dt
        ride.add(speed, a)
        res.max_braking = max(res.max_braking, -a)
        prev_v = speed
        window.append((x, y))
        if len(window) == window.maxlen and math.hypot(
                x - window[0][0], y - window[0][1]) < BLOCKED_PROGRESS:
            res.stop_reason = "blocked"
            res.error = (f"no progress for {scn.failsafe.blocked_after:g} s at "
                         f"t = {t:.2f} s")
            return _rode(res, ride)
    return _rode(res, ride)


def _rode(res: DriverResult, ride: Ride) -> DriverResult:
    """The result with how smoothly the driver drove."""
    res.time_stopped = round(ride.stopped, 4)
    res.accel_sign_changes, res.peak_jerk = ride.sign_changes, round(ride.peak_jerk, 3)
    return res


def versus(ego_done: bool, driver: DriverResult | None) -> str:
    """The ego's outcome beside SUMO's driver's: both done, ego blocked where SUMO's
    driver got through, ego done where it did not, neither ("" without a driver run)."""
    if driver is None:
        return ""
    d = driver.stop_reason == "done"
    return {(True, True): "both done", (False, True): "only SUMO's driver done",
            (True, False): "only the ego done", (False, False): "neither done"}[(ego_done, d)]


def read(run_dir: Path) -> DriverResult | None:
    """The driver's result beside a run (None: not driven)."""
    f = Path(run_dir) / FILE
    try:
        return DriverResult(**json.loads(f.read_text()))
    except (OSError, ValueError, TypeError):
        return None
