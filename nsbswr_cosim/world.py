"""What surrounds the ego in a run: road geometry and obstacles, stepped with the loop.

Two worlds behind one interface: :class:`ScenarioWorld` (road pieces and static obstacles
of the scenario file, no SUMO) and :class:`SumoWorld` (a real SUMO simulation: road
geometry from the net, obstacle vehicles read each step, the ego mirrored into SUMO).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from . import road
from .road import RoadGeometry
from .scenario import Scenario
from .traffic import Obstacle  # noqa: F401  (what a world reports; re-exported here)


@dataclass
class Events:
    """What happened in the world during one step."""

    time: float
    collisions: list[str] = field(default_factory=list)
    teleports: list[str] = field(default_factory=list)
    ego_present: bool = True


class World(Protocol):
    name: str

    def start(self, x: float, y: float, theta: float) -> None: ...
    def step(self) -> Events: ...
    def obstacles(self, x: float, y: float) -> list[Obstacle]: ...
    def road(self) -> RoadGeometry | None: ...
    def place_ego(self, x: float, y: float, theta: float, speed: float) -> None: ...
    def draw_hull(self, name: str, hull: list[list[float]], risk: bool) -> None: ...
    def junctions(self) -> list[list[tuple[float, float]]]: ...
    def conflict_areas(self) -> list[list[tuple[float, float]]]: ...
    def lane_offsets(self, points: list[tuple[float, float]]
                     ) -> list[tuple[float, float]]: ...
    def close(self) -> None: ...


class ScenarioWorld:
    """The scenario file's road and static obstacles; time only advances."""

    name = "scenario"

    def __init__(self, scn: Scenario):
        self.scn = scn
        self.t = 0.0
        # straights by their end points: the same borders, fewer points to search
        self._road = (road.geometry(scn.road, sample_straights=False) if scn.road is not None
                      else None)
        self._obs = [Obstacle(f"obstacle{i}", o.x, o.y, o.heading, o.length, o.width, 0.0)
                     for i, o in enumerate(scn.obstacles)]

    def start(self, x: float, y: float, theta: float) -> None:
        self.t = 0.0

    def step(self) -> Events:
        ev = Events(self.t)
        self.t += self.scn.dt
        return ev

    def obstacles(self, x: float, y: float) -> list[Obstacle]:
        return list(self._obs)

    def road(self) -> RoadGeometry | None:
        return self._road

    def place_ego(self, x: float, y: float, theta: float, speed: float = 0.0) -> None:
        pass

    def draw_hull(self, name: str, hull: list[list[float]], risk: bool) -> None:
        pass

    def junctions(self) -> list[list[tuple[float, float]]]:
        return []

    def conflict_areas(self) -> list[list[tuple[float, float]]]:
        return []

    def lane_offsets(self, points: list[tuple[float, float]]
                     ) -> list[tuple[float, float]]:
        """No lanes to change to on the scenario's own road (its obstacles are static: the
        limit-cycle avoidance passes them)."""
        return [(0.0, 0.0)] * len(points)  # a road of pieces has no junctions

    def close(self) -> None:
        pass


def ego_spec(scn: Scenario):  # noqa: ANN201  (a sumo.session.EgoSpec)
    """The ego as SUMO should know it: the scenario's footprint and longitudinal limits,
    and, should the routes not define it, its route (the [sumo] route) with the lane and
    front-bumper position of the start pose on the first edge."""
    from . import frames
    from .sumo.network import read_net
    from .sumo.session import EgoSpec

    v, cfg = scn.vehicle, scn.sumo
    assert cfg is not None
    fx, fy = frames.front_from_rear(scn.start.x, scn.start.y, scn.start.theta, v.length,
                                    v.rear_overhang)
    edge = read_net(cfg.net).getEdge(cfg.route[0])
    best = min(((ln.getIndex(), *ln.getClosestLanePosAndDist((fx, fy))) for ln in edge.getLanes()),
               key=lambda r: r[2])

    def lim(a: float) -> float | None:
        return a if math.isfinite(a) else None

    return EgoSpec(v.length, v.width, lim(v.a_max), lim(v.b_max), lim(v.b_emergency),
                   tuple(cfg.route), int(best[0]), float(best[1]))


class SumoWorld:
    """A SUMO simulation of the scenario's ``.sumocfg`` (see sumo/session.py)."""

    name = "sumo"

    def __init__(self, scn: Scenario, seed: int, gui: bool = False,
                 log_file: Path | None = None, collision_file: Path | None = None,
                 fcd_file: Path | None = None):
        from .sumo.network import route_geometry
        from .sumo.session import SumoSession

        if scn.sumo is None:
            from .scenario import ScenarioError

            raise ScenarioError(f"{scn.path}: [sumo]: missing table (needed to run with SUMO;"
                                " use --no-sumo for the scenario's own road)")
        self.scn, self.cfg = scn, scn.sumo
        self.session = SumoSession(self.cfg.config, self.cfg.ego, seed=seed, step_length=scn.dt,
                                   lateral_resolution=self.cfg.lateral_resolution, gui=gui,
                                   log_file=log_file, ego_spec=ego_spec(scn),
                                   collision_file=collision_file,
                                   fcd=(fcd_file, self.cfg.fcd_period)
                                   if fcd_file and self.cfg.fcd_period > 0 else None,
                                   lane_paths=self.cfg.lane_model)
        self._road = route_geometry(self.cfg.net, list(self.cfg.route),
                                    scn.LD)
        from .sumo.network import priority_junctions

        # the junctions of the route the ego enters with priority (others there yield)
        self._priority = priority_junctions(self.cfg.net, list(self.cfg.route))
        from shapely.geometry import Polygon

        # a vehicle creeping into the ego's junction box there yields short of it
        self.session.conflicts = [Polygon(b) for b in self.conflict_areas()]

    def start(self, x: float, y: float, theta: float) -> None:
        self.session.start()
        self.place_ego(x, y, theta, 0.0)

    def step(self) -> Events:
        ev = self.session.step()
        return Events(ev.time, ev.collisions, ev.teleports, ev.ego_present)

    def obstacles(self, x: float, y: float) -> list[Obstacle]:
        j = self.session.ego_junction() if self._priority else ""  # no call without any
        return self.session.obstacles(x, y, self.cfg.radius,
                                      j if j in self._priority else None)

    def road(self) -> RoadGeometry | None:
        return self._road

    def place_ego(self, x: float, y: float, theta: float, speed: float = 0.0) -> None:
        v = self.scn.vehicle
        self.session.place_ego(x, y, theta, v.length, v.rear_overhang, speed)

    def draw_hull(self, name: str, hull: list[list[float]], risk: bool) -> None:
        if len(hull) >= 3:
            self.session.draw_polygon(name, [tuple(p) for p in hull], risk)

    def lane_width(self) -> float:
        """The narrowest lane of the ego's route [m]."""
        from .sumo.network import route_lane_width

        return route_lane_width(self.cfg.net, list(self.cfg.route))

    def junctions(self) -> list[list[tuple[float, float]]]:
        """The shapes of the junctions on the ego's route."""
        from .sumo.network import route_junctions

        return route_junctions(self.cfg.net, list(self.cfg.route))

    def conflict_areas(self) -> list[list[tuple[float, float]]]:
        """Where the ego's path crosses each junction of its route (the junction box)."""
        from .sumo.network import route_conflict_areas

        return route_conflict_areas(self.cfg.net, list(self.cfg.route))

    def lane_offsets(self, points: list[tuple[float, float]]
                     ) -> list[tuple[float, float]]:
        """Per waypoint, the distances to the adjacent lanes of its direction, left and right
        (0: none; sumo.network.lane_offsets)."""
        from .sumo.network import lane_offsets

        return lane_offsets(self.cfg.net, list(self.cfg.route), points)

    def close(self) -> None:
        self.session.close()
