"""The only module that imports libsumo: one SUMO simulation in this process.

SUMO starts from the scenario's ``.sumocfg`` with step length dt, a fixed seed,
``--collision.action warn`` (a teleport would hide collisions), junction collision checks,
``--collision.mingap-factor 0`` (only physical overlaps count) and the sublane model (so a
parked car keeps its lateral offset). The ego is a routed vehicle of its own vType that
the master places every step with ``vehicle.moveToXY(..., keepRoute=2)``: mode 2 places
it exactly where the vehicle model says, even off the lanes, and must be repeated every
step (the route collapses to the current edge), with speed and lane-change control off.
Its cost is the lane matching, which walks the shape points of the candidate lanes: with
two_bends' 0.5 m sampled edge (173 points) it was ~55 us a call, with the 62 points of
``road.edge_shape`` (chords within 5 mm) ~28 us. A smaller search radius than SUMO's 100 m
default only helps off the road (measured), so the default stays.

libsumo runs one simulation per process: parallel runs need processes, not threads.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from .. import frames
from ..world import Obstacle


class SumoError(RuntimeError):
    """SUMO could not start or went wrong: the run cannot go on."""


@dataclass
class StepEvents:
    """What happened in one SUMO step."""

    time: float
    collisions: list[str] = field(default_factory=list)  # vehicles colliding with the ego
    teleports: list[str] = field(default_factory=list)
    arrived: list[str] = field(default_factory=list)
    ego_present: bool = True


def _libsumo():
    os.environ.setdefault("SUMO_HOME", _sumo_home())
    import libsumo

    return libsumo


def _sumo_home() -> str:
    try:
        import sumo

        return str(sumo.SUMO_HOME)
    except Exception:  # pragma: no cover - the eclipse-sumo wheel provides it
        return ""


class SumoSession:
    """One running SUMO simulation (use as a context manager)."""

    _active = False  # libsumo allows one simulation per process

    def __init__(self, config: Path, ego: str, seed: int = 1, step_length: float = 0.02,
                 lateral_resolution: float = 0.1, gui: bool = False,
                 log_file: Path | None = None):
        self.config, self.ego = Path(config), ego
        self.log_file = log_file
        self._edge = ""
        self.seed, self.dt, self.lat_res, self.gui = seed, step_length, lateral_resolution, gui
        self.ls = None
        self._placed = False  # a moveToXY waits for the next step
        self._dims: dict[str, tuple[float, float]] = {}  # vehicle id -> (length, width)
        # the vehicle ids after the last step (they change only there): the step's presence
        # check and the obstacle reading share one getIDList; None: ask SUMO
        self._ids: tuple[str, ...] | None = None

    def start(self) -> None:
        if not self.config.is_file():
            raise SumoError(f"{self.config}: SUMO configuration not found")
        if SumoSession._active:
            raise SumoError("a SUMO simulation is already running in this process (libsumo "
                            "runs one per process)")
        ls = _libsumo()
        args = ["sumo-gui" if self.gui else "sumo", "-c", str(self.config),
                "--step-length", repr(self.dt), "--seed", str(self.seed),
                "--collision.action", "warn", "--collision.check-junctions", "true",
                "--collision.mingap-factor", "0", "--lateral-resolution", repr(self.lat_res),
                "--no-step-log", "true", "--duration-log.disable", "true",
                # SUMO's warnings are about its own model of the remote-controlled ego
                # (implied speeds, "emergency braking"), not about the run: off
                "--no-warnings", "true"]
        if self.log_file:
            args += ["--log", str(self.log_file)]
        try:
            ls.start(args)
        except Exception as exc:
            raise SumoError(f"{self.config}: SUMO did not start: {exc}") from None
        SumoSession._active = True
        self.ls = ls
        ls.simulationStep()  # inserts the vehicles departing at t = 0
        if self.ego not in ls.vehicle.getIDList():
            self.close()
            raise SumoError(f"{self.config}: the ego vehicle {self.ego!r} was not inserted "
                            "at t = 0 (check its route and depart time)")
        ls.vehicle.setSpeedMode(self.ego, 0)
        ls.vehicle.setLaneChangeMode(self.ego, 0)

    def place_ego(self, x: float, y: float, theta: float, length: float,
                  rear_overhang: float, speed: float | None = None) -> None:
        """Put the ego where the vehicle model says (rear-axle pose) and, when given, tell
        SUMO its speed (other drivers react to it); applies at the next step."""
        fx, fy = frames.front_from_rear(x, y, theta, length, rear_overhang)
        # the ego's current edge as a hint makes the search ~1.5x faster; mode 2 still
        # places it exactly (and anywhere) if another edge is closer
        self.ls.vehicle.moveToXY(self.ego, self._edge, -1, fx, fy, frames.sumo_angle(theta), 2)
        self._placed = True
        if speed is not None:
            self.ls.vehicle.setSpeed(self.ego, max(0.0, speed))

    def step(self) -> StepEvents:
        """Advance one step, then report collisions, teleports and the ego's presence.
        SUMO's clock runs 2 dt ahead of the master's t (the insertion step at start, then
        the step that applies the first placement); the offset is constant."""
        ls = self.ls
        self._ids = None
        try:
            ls.simulationStep()
        except Exception as exc:
            raise SumoError(f"SUMO step failed: {exc}") from None
        self._placed = False
        ev = StepEvents(ls.simulation.getTime())
        self._ids = ids = ls.vehicle.getIDList()
        ev.ego_present = self.ego in ids
        self._edge = ls.vehicle.getRoadID(self.ego) if ev.ego_present else ""
        for c in ls.simulation.getCollisions():
            if self.ego in (c.collider, c.victim):
                ev.collisions.append(c.victim if c.collider == self.ego else c.collider)
        ev.teleports = list(ls.simulation.getStartingTeleportIDList())
        ev.arrived = list(ls.simulation.getArrivedIDList())
        for vid in ev.arrived:  # an id may come back as another vehicle
            self._dims.pop(vid, None)
        return ev

    def obstacles(self, x: float, y: float, radius: float) -> list[Obstacle]:
        """Vehicles other than the ego whose centre is within radius of (x, y), nearest
        first."""
        ls = self.ls
        out = []
        ids = self._ids if self._ids is not None else ls.vehicle.getIDList()
        for vid in ids:
            if vid == self.ego:
                continue
            fx, fy = ls.vehicle.getPosition(vid)
            th = frames.heading(ls.vehicle.getAngle(vid))
            dims = self._dims.get(vid)
            if dims is None:  # a vehicle's size is fixed: read once
                dims = self._dims[vid] = (ls.vehicle.getLength(vid), ls.vehicle.getWidth(vid))
            cx, cy = frames.centre_from_front(fx, fy, th, dims[0])
            if math.hypot(cx - x, cy - y) <= radius:
                out.append(Obstacle(vid, cx, cy, th, dims[0], dims[1],
                                    ls.vehicle.getSpeed(vid)))
        out.sort(key=lambda o: math.hypot(o.x - x, o.y - y))
        return out

    def draw_polygon(self, pid: str, points: list[tuple[float, float]], red: bool) -> None:
        """Show a reachable-space hull in SUMO (sumo-gui draws it; headless keeps it)."""
        color = (220, 40, 40, 255) if red else (120, 60, 200, 255)
        shape = [tuple(p) for p in points] + [tuple(points[0])]
        self.ls.polygon.add(pid, shape, color, False, "reach", 10, 0.1)

    def remove(self, vid: str) -> None:
        """Remove a vehicle (fault injection and scenario scripting)."""
        self.ls.vehicle.remove(vid)
        self._dims.pop(vid, None)
        self._ids = None

    def close(self) -> None:
        if self.ls is not None and SumoSession._active:
            try:
                if self._placed:
                    # libsumo keeps a placement that no step applied past close() and
                    # applies it to the next simulation's ego (measured: the ego of the
                    # next run vanished at its insertion step): apply it here
                    try:
                        self.ls.simulationStep()
                    except Exception:  # noqa: BLE001  (closing anyway)
                        pass
                self.ls.close()
            finally:
                SumoSession._active = False
                self.ls = None

    def __enter__(self) -> SumoSession:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()
