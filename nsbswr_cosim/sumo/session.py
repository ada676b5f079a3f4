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

import bisect
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import frames
from ..traffic import Obstacle
from . import paths

MOVING = 0.1  # m/s: slower is standing (the FMU's own rule: |speed| <= 0.1 is static)
TURN_AHEAD = 80.0  # m of a moving vehicle's path ahead whose turns bound its curvature
TURN_MIN = 2.0  # m: a turn closer than this counts as made over this distance
JUMP = 2.0  # m: a footprint centre this far from its lane near the last box moved away
TURN_OFFSET = 0.02  # rad: a vehicle this close to its lane's direction is along it
TURN_SLACK = 0.15  # rad: how far a vehicle's heading may stray from its lanes' (sublanes)
# SUMO link states of a vehicle that must let the ego pass: minor, stop, red
YIELD_STATES = ("m", "s", "r")
YIELD_DECEL = 9.0  # m/s^2, emergency braking: a yielding vehicle that cannot stop by then may go


# a lane's segments: headings [rad], starts [m], the lane's length [m], and each segment's
# first point and unit direction (x, y, cos, sin)
LaneShape = tuple[list[float], list[float], float, list[tuple[float, float, float, float]]]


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


def load_libsumo():  # noqa: ANN201  (the libsumo module)
    """libsumo, imported with SUMO_HOME set (also what a batch worker warms up with)."""
    os.environ.setdefault("SUMO_HOME", _sumo_home())
    import libsumo

    return libsumo


def _sumo_home() -> str:
    try:
        import sumo

        return str(sumo.SUMO_HOME)
    except Exception:  # pragma: no cover - the eclipse-sumo wheel provides it
        return ""


@dataclass(frozen=True)
class EgoSpec:
    """The ego as SUMO should know it: size [m] and longitudinal limits [m/s^2] (None:
    SUMO's default), and, for an ego the routes do not define, its route edges, lane index
    and front-bumper position on the first edge [m] (the tool inserts it)."""

    length: float
    width: float
    accel: float | None = None
    decel: float | None = None
    emergency_decel: float | None = None
    route: tuple[str, ...] = ()
    lane: int = 0
    depart_pos: float = 0.0
    max_speed: float | None = None  # m/s, for SUMO's own driver of the ego (driven)


def routes_define(config: Path, vehicle: str) -> bool:
    """Whether a route file of a .sumocfg defines a vehicle (or flow) with this id."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(config).getroot()
    except (ET.ParseError, OSError):
        return False
    el = root.find("./input/route-files")
    for name in (el.get("value", "").split(",") if el is not None else []):
        path = Path(config).parent / name.strip()
        try:
            for _, node in ET.iterparse(path):
                if node.tag in ("vehicle", "trip", "flow") and node.get("id") == vehicle:
                    return True
        except (ET.ParseError, OSError):
            continue
    return False


class SumoSession:
    """One running SUMO simulation (use as a context manager)."""

    _active = False  # libsumo allows one simulation per process

    def __init__(self, config: Path, ego: str, seed: int = 1, step_length: float = 0.02,
                 lateral_resolution: float = 0.1, gui: bool = False,
                 log_file: Path | None = None, ego_spec: EgoSpec | None = None,
                 collision_file: Path | None = None, driven: bool = False,
                 fcd: tuple[Path, float] | None = None, lane_paths: bool = True):
        self.config, self.ego = Path(config), ego
        self.driven = driven  # SUMO's own driver drives the ego (no placement by the master)
        self.log_file, self.collision_file = log_file, collision_file
        self.fcd = fcd  # (file, period [s]): SUMO's fcd output, for a replay in sumo-gui
        self.ego_spec = ego_spec
        self.inserted = False  # the ego was inserted by the tool (not in the routes)
        self._edge = ""
        self._lane, self._lane_pos = "", 0.0  # where SUMO has the ego (its box's lane)
        self.seed, self.dt, self.lat_res, self.gui = seed, step_length, lateral_resolution, gui
        self.ls = None
        self._placed = False  # a moveToXY waits for the next step
        self._dims: dict[str, tuple[float, float]] = {}  # vehicle id -> (length, width)
        self._shapes: dict[str, LaneShape] = {}  # lane polylines
        self._chains: dict[tuple[str, ...], tuple[list[float], list[float], list[float],
                                                  list[float]]] = {}  # lane chains ahead
        self._lines: dict[tuple[tuple[str, ...], float], tuple[np.ndarray, np.ndarray]] = {}
        self.lane_paths = lane_paths  # moving vehicles' occupancy follows their lanes
        self.conflicts: list = []  # the ego's junction boxes (shapely), set by the world
        # the vehicle ids after the last step (they change only there): the step's presence
        # check and the obstacle reading share one getIDList; None: ask SUMO
        self._ids: tuple[str, ...] | None = None

    def start(self) -> None:
        if not self.config.is_file():
            raise SumoError(f"{self.config}: SUMO configuration not found")
        if SumoSession._active:
            raise SumoError("a SUMO simulation is already running in this process (libsumo "
                            "runs one per process)")
        ls = load_libsumo()
        args = ["sumo-gui" if self.gui else "sumo", "-c", str(self.config),
                "--step-length", repr(self.dt), "--seed", str(self.seed),
                "--collision.action", "warn", "--collision.check-junctions", "true",
                "--collision.mingap-factor", "0", "--lateral-resolution", repr(self.lat_res),
                "--no-step-log", "true", "--duration-log.disable", "true",
                # SUMO judges the remote-controlled ego's braking by its own model and calls
                # every stop of it an "emergency braking": not a warning about the run
                "--emergencydecel.warning-threshold", "1.1", "--aggregate-warnings", "5",
                # a routed vehicle that cannot depart does not hold back the others on its
                # edge (the ego, added after the routes, would wait behind it)
                "--eager-insert", "true"]
        if self.log_file:
            # warnings and errors (SUMO's own collision warnings too) go to the run's log
            args += ["--log", str(self.log_file)]
        if self.collision_file:
            args += ["--collision-output", str(self.collision_file)]
        if self.fcd:
            args += ["--fcd-output", str(self.fcd[0]), "--device.fcd.period", repr(self.fcd[1]),
                     "--fcd-output.geo", "false"]
        self._quiet()
        try:
            ls.start(args)
        except Exception as exc:
            self._loud()
            raise SumoError(f"{self.config}: SUMO did not start: {exc}") from None
        SumoSession._active = True
        self.ls = ls
        spec = self.ego_spec
        if spec is not None and spec.route and not routes_define(self.config, self.ego):
            self._insert_ego(spec)
        try:
            ls.simulationStep()  # inserts the vehicles departing at t = 0
        except Exception as exc:  # e.g. a vehicle of the routes with no valid route
            self.close()
            raise SumoError(f"{self.config}: SUMO failed at its first step: {exc}") from None
        if self.ego not in ls.vehicle.getIDList():
            self.close()
            raise SumoError(f"{self.config}: the ego vehicle {self.ego!r} was not inserted "
                            "at t = 0 (check its route and depart time)")
        if not self.driven:  # the master places the ego: SUMO's own control off
            ls.vehicle.setSpeedMode(self.ego, 0)
            ls.vehicle.setLaneChangeMode(self.ego, 0)
        if spec is not None:  # what other drivers expect of the ego (and its own driver)
            setters = [(ls.vehicle.setAccel, spec.accel), (ls.vehicle.setDecel, spec.decel),
                       (ls.vehicle.setEmergencyDecel, spec.emergency_decel)]
            if self.driven:
                setters += [(ls.vehicle.setLength, spec.length),
                            (ls.vehicle.setWidth, spec.width),
                            (ls.vehicle.setMaxSpeed, spec.max_speed)]
            for setter, v in setters:
                if v is not None and math.isfinite(v):
                    setter(self.ego, v)

    def _insert_ego(self, spec: EgoSpec) -> None:
        """Add the ego with a route and a vType of its own, departing at t = 0."""
        ls = self.ls
        rid, tid = f"{self.ego}__route", f"{self.ego}__type"
        try:
            ls.route.add(rid, list(spec.route))
            ls.vehicletype.copy("DEFAULT_VEHTYPE", tid)
            ls.vehicletype.setLength(tid, spec.length)
            ls.vehicletype.setWidth(tid, spec.width)
            ls.vehicletype.setMinGap(tid, 0.5)
            ls.vehicletype.setColor(tid, (0, 102, 255, 255))
            ls.vehicle.add(self.ego, rid, typeID=tid, depart="0", departLane=str(spec.lane),
                           departPos=f"{max(spec.depart_pos, spec.length):.3f}",
                           departSpeed="0")
        except Exception as exc:
            self.close()
            raise SumoError(f"{self.config}: the ego {self.ego!r} could not be added on route "
                            f"{list(spec.route)}: {exc}") from None
        self.inserted = True

    def _box_front(self, fx: float, fy: float, theta: float, length: float
                   ) -> tuple[float, float]:
        """The point to give SUMO for an ego whose front bumper is (fx, fy): the one whose
        box along the ego's lane is centred on its footprint. The footprint's centre is
        projected onto the lane (near the middle of the box SUMO had last step) and the
        point given is half a length further along the lane's curve at the same lateral
        offset. The front bumper itself before the first step."""
        if not self._lane:
            return fx, fy
        cx, cy = frames.centre_from_front(fx, fy, theta, length)
        lane, mid = self._lane, self._lane_pos - 0.5 * length
        if lane.startswith(":"):
            # a junction's internal lanes cross: the lane SUMO chose for the last point
            # given would choose the next point (and the next lane), so there the lane is
            # the one nearest the footprint's centre, which does not depend on it
            try:
                edge, mid, index = self.ls.simulation.convertRoad(cx, cy)
                lane = f"{edge}_{index}"
            except Exception:  # noqa: BLE001  (no lane near: SUMO's own mapping)
                return fx, fy
        _, starts, total, origins = self._lane_shape(lane)
        n = len(starts)
        if n == 0:
            return fx, fy
        lo = max(0, bisect.bisect_right(starts, mid - length) - 1)
        hi = min(n, bisect.bisect_right(starts, mid + length) + 1)
        best, s_c, lat = math.inf, 0.0, 0.0
        for seg_range in (range(lo, hi), range(n)):
            for i in seg_range:
                ox, oy, c, sn = origins[i]
                seg = (starts[i + 1] if i + 1 < n else total) - starts[i]
                u = (cx - ox) * c + (cy - oy) * sn
                if not ((i == 0 and u < 0.0) or (i == n - 1 and u > seg)):
                    u = min(max(u, 0.0), seg)
                d2 = (cx - ox - u * c) ** 2 + (cy - oy - u * sn) ** 2
                if d2 < best:
                    best, s_c, lat = d2, starts[i] + u, -(cx - ox) * sn + (cy - oy) * c
            if best <= JUMP * JUMP:
                break  # else the ego jumped since the last step: the whole lane
        target = s_c + 0.5 * length
        j = min(max(bisect.bisect_right(starts, target) - 1, 0), n - 1)
        ox, oy, c, sn = origins[j]
        u = target - starts[j]
        return ox + u * c - lat * sn, oy + u * sn + lat * c

    def place_ego(self, x: float, y: float, theta: float, length: float,
                  rear_overhang: float, speed: float | None = None) -> None:
        """Put the ego where the vehicle model says (rear-axle pose) and, when given, tell
        SUMO its speed (other drivers react to it); applies at the next step.

        SUMO judges a vehicle (collisions, and what other drivers see) by a strip along its
        lane in lane coordinates: from the point it is given back one length along the
        lane's curve, at that point's lateral offset, whatever the angle given. Given the
        front bumper, an ego 10 degrees off its lane would have that strip's rear
        L sin(10 deg) = 0.7 m beside its real rear, and an ego standing across a junction's
        internal lane a strip pointing another way; so the point given is the one whose
        strip is centred on the footprint (``_box_front``), which halves the worst error
        on a straight lane."""
        fx, fy = self._box_front(*frames.front_from_rear(x, y, theta, length, rear_overhang),
                                 theta, length)
        # the ego's current edge as a hint makes the search ~1.5x faster; mode 2 still
        # places it exactly (and anywhere) if another edge is closer
        self.ls.vehicle.moveToXY(self.ego, self._edge, -1, fx, fy, frames.sumo_angle(theta), 2)
        self._placed = True
        if speed is not None:
            self.ls.vehicle.setSpeed(self.ego, max(0.0, speed))

    def ego_state(self, length: float, rear_overhang: float
                  ) -> tuple[float, float, float, float]:
        """The ego as SUMO has it: its rear-axle pose (x, y, heading [rad]) and speed [m/s]
        (what SUMO's own driver did, for a driven ego)."""
        fx, fy = self.ls.vehicle.getPosition(self.ego)
        th = frames.heading(self.ls.vehicle.getAngle(self.ego))
        x, y = frames.rear_from_front(fx, fy, th, length, rear_overhang)
        return x, y, th, self.ls.vehicle.getSpeed(self.ego)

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
        if ev.ego_present:
            self._lane = ls.vehicle.getLaneID(self.ego)
            self._edge = self._lane.rsplit("_", 1)[0]  # a lane's id is its edge's + _index
            self._lane_pos = ls.vehicle.getLanePosition(self.ego)
        else:
            self._lane, self._edge = "", ""
        for c in ls.simulation.getCollisions():
            if self.ego in (c.collider, c.victim):
                ev.collisions.append(c.victim if c.collider == self.ego else c.collider)
        ev.teleports = list(ls.simulation.getStartingTeleportIDList())
        ev.arrived = list(ls.simulation.getArrivedIDList())
        for vid in ev.arrived:  # an id may come back as another vehicle
            self._dims.pop(vid, None)
        return ev

    def obstacles(self, x: float, y: float, radius: float, priority_at: str | None = None
                  ) -> list[Obstacle]:
        """Vehicles but the ego with their centre within radius of (x, y), nearest first.
        ``priority_at``: the junction the ego enters with priority, where a vehicle that must
        yield gets its stop line, or its path's entry into the ego's box, as s_max."""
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
                v = ls.vehicle.getSpeed(vid)
                lane = ls.vehicle.getLaneID(vid)  # each read once a vehicle and step
                links = ls.vehicle.getNextLinks(vid) if v > MOVING or priority_at else ()
                ahead = self._lanes_ahead(lane, links) if v > MOVING and lane else ()
                k_lo, k_hi, t_lo, t_hi = (self._turning(vid, th, ahead) if ahead
                                          else (0.0, 0.0, 0.0, 0.0))
                path, lat, lat_max, head = (self._path(ahead, cx, cy, th, dims,
                                                       max(-k_lo, k_hi))
                                            if ahead and self.lane_paths
                                            else ((), 0.0, 0.0, 0.0))
                s_max = (paths.stop_line(ls, vid, lane, links, v, priority_at, YIELD_STATES,
                                         YIELD_DECEL) if priority_at else 0.0)
                if priority_at and path and self.conflicts:  # SUMO's drivers creep past it
                    s_max = paths.yield_bound(path, self.conflicts, v, dims[0], YIELD_DECEL,
                                              lane, priority_at, s_max > 0.0) or s_max
                out.append(Obstacle(vid, cx, cy, th, dims[0], dims[1], v, k_lo, k_hi, s_max,
                                    t_lo, t_hi, lat, lat_max, head, path, lane))
        out.sort(key=lambda o: math.hypot(o.x - x, o.y - y))
        return out

    def ego_junction(self) -> str:
        """The junction the ego is in or heading for on its lane ("" when unknown)."""
        lane = self._lane
        if not lane:
            return ""
        if lane.startswith(":"):
            return lane[1:].rsplit("_", 2)[0]
        try:
            return self.ls.edge.getToJunction(self._edge)
        except Exception:  # noqa: BLE001  (an edge SUMO does not know)
            return ""

    def _lane_shape(self, lane: str) -> LaneShape:
        """A lane's polyline as each segment's heading, where it starts [m], its first point
        and direction, and the lane's length (read once per lane)."""
        got = self._shapes.get(lane)
        if got is None:
            pts = self.ls.lane.getShape(lane)
            heads, starts, origins, s = [], [], [], 0.0
            for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
                d = math.hypot(x1 - x0, y1 - y0)
                if d > 1e-6:
                    heads.append(math.atan2(y1 - y0, x1 - x0))
                    starts.append(s)
                    origins.append((x0, y0, (x1 - x0) / d, (y1 - y0) / d))
                    s += d
            got = self._shapes[lane] = (heads, starts, s, origins)
        return got

    def _chain(self, lanes: tuple[str, ...]
               ) -> tuple[list[float], list[float], list[float], list[float]]:
        """A lane chain's segments (heading, start and end [m from the chain's start]) and
        the curvature of each joint (the heading turned over the mean of the two segments
        beside it; the first segment has none, its entry is 0 and unused), read once per
        chain: a vehicle's path ahead is a slice of it."""
        got = self._chains.get(lanes)
        if got is None:
            heads: list[float] = []
            starts: list[float] = []
            ends: list[float] = []
            joints: list[float] = []
            base = 0.0
            for ln in lanes:
                hs, ss, length, _ = self._lane_shape(ln)
                for h, s0, s1 in zip(hs, ss, ss[1:] + [length]):
                    if heads:
                        joints.append(math.remainder(h - heads[-1], math.tau)
                                      / max(0.5 * (ends[-1] - starts[-1] + s1 - s0),
                                            0.5 * TURN_MIN))
                    else:
                        joints.append(0.0)
                    heads.append(h)
                    starts.append(base + s0)
                    ends.append(base + s1)
                base += length
            got = self._chains[lanes] = (heads, starts, ends, joints)
        return got

    def _turning(self, vid: str, theta: float, ahead: tuple[str, ...]
                 ) -> tuple[float, float, float, float]:
        """Curvature bounds [1/m] of a moving vehicle's path ahead in SUMO (its lane from its
        place on, the junction's internal lane, the next lanes of its route, TURN_AHEAD m):
        each joint's turn over the mean of the segments beside it; a vehicle more than
        TURN_OFFSET off its lane's direction turns by the difference over TURN_MIN metres.
        0, 0 on a straight road, one sign on a curve, both through a junction that may turn
        either way. The turn bounds [rad]: how far that polyline turns it right and left,
        widened by TURN_SLACK (0, 0: none, when nearly pi either way), so that a car on a
        roundabout's ring is not predicted to curl off it into the road that leads in."""
        heads, starts, ends, joints = self._chain(ahead)
        pos = self.ls.vehicle.getLanePosition(vid)
        first = bisect.bisect_right(ends, pos)  # the segment the vehicle is on
        stop = bisect.bisect_right(starts, pos + TURN_AHEAD)  # the last one within reach
        if first >= stop:
            return 0.0, 0.0, 0.0, 0.0
        off = math.remainder(heads[first] - theta, math.tau)  # its heading against its lane's
        kappas = joints[first + 1:stop]
        if abs(off) > TURN_OFFSET:  # not along its lane: it turns onto it
            kappas = [off / TURN_MIN, *kappas]
        if not kappas:
            return 0.0, 0.0, 0.0, 0.0
        turn = lo = hi = off  # the lanes' heading from here, against the vehicle's
        for a, b in zip(heads[first:stop], heads[first + 1:stop]):
            turn += math.remainder(b - a, math.tau)
            lo, hi = min(lo, turn), max(hi, turn)
        t_lo, t_hi = min(lo, 0.0) - TURN_SLACK, max(hi, 0.0) + TURN_SLACK
        if t_lo < -math.pi or t_hi > math.pi:  # nearly round: not bounded but by curvature
            t_lo = t_hi = 0.0
        return max(min(kappas), -1.0), min(max(kappas), 1.0), t_lo, t_hi

    def _path(self, ahead: tuple[str, ...], cx: float, cy: float, theta: float,
              dims: tuple[float, float], kappa: float
              ) -> tuple[tuple[tuple[float, float], ...], float, float, float]:
        """A moving vehicle's path ahead for the lane model of its occupancy: the centre line
        of its lanes (its lane from its footprint centre's place on, then the junction's
        internal lane and the next lanes of its route, PATH_AHEAD metres), from its centre,
        in at most OBS_PATH points (simplified: the tolerance counts into lat). ``lat``: its
        centre's offset from its lane's centre line now, with that tolerance and
        PATH_SLACK. It keeps its lane (a lane change is its own to make safely), so
        ``lat_max`` is lat, or a lane's width more while it changes lanes (its heading off
        its lane's by TURN_OFFSET); ``head``: that offset, the path's own heading error,
        HEAD_SLACK and CHANGE_HEAD while it changes lanes (``ahead``: its lanes, its own
        first)."""
        line, cum = self._chain_line(ahead, dims[0])
        u0, gap = paths.project(line, cum, cx, cy)  # its centre's place along its lanes
        u1 = min(cum[-1], u0 + paths.PATH_AHEAD)
        if u1 - u0 < 1.0:
            return (), 0.0, 0.0, 0.0
        inner = (cum > u0) & (cum < u1)
        xs = np.r_[cx, line[inner, 0], np.interp(u1, cum, line[:, 0])]
        ys = np.r_[cy, line[inner, 1], np.interp(u1, cum, line[:, 1])]
        pts, tol = paths.simplified(xs, ys, paths.OBS_PATH)
        lat = gap + tol + paths.PATH_SLACK + dims[0] ** 2 * kappa / 8.0  # cuts inside a curve
        # its lane's direction at its front (SUMO's angle of a vehicle is its lane's there)
        k = max(0, int(np.searchsorted(cum, u0 + 0.5 * dims[0], side="right")) - 1)
        k = min(k, len(line) - 2)
        along = math.atan2(line[k + 1, 1] - line[k, 1], line[k + 1, 0] - line[k, 0])
        off = abs(math.remainder(along - theta, math.tau))
        changing = off > paths.CHANGE_OFFSET
        head = (paths.heading_error(np.c_[xs, ys], np.asarray(pts)) + off + paths.HEAD_SLACK
                + (paths.CHANGE_HEAD if changing else 0.0))
        lat_max = lat + (self.ls.lane.getWidth(ahead[0]) if changing else 0.0)
        return pts, lat, lat_max, min(head, 1.5)

    def _lanes_ahead(self, lane: str, links) -> tuple[str, ...]:  # noqa: ANN001
        """A vehicle's lane, the lane an internal one leads to, then the junctions' internal
        lanes and the next lanes of its route (three of its next ``links``)."""
        lanes = [lane]
        if lane.startswith(":"):  # its next links start after the lane it leads to
            lanes += [ln[0] for ln in self.ls.lane.getLinks(lane)[:1]]
        for link in links[:3]:
            lanes += [ln for ln in (link[4], link[0]) if ln and ln not in lanes]
        return tuple(lanes)

    def _chain_line(self, lanes: tuple[str, ...], back: float
                    ) -> tuple[np.ndarray, np.ndarray]:
        """:func:`paths.chain_line` of a lane chain, read once."""
        got = self._lines.get((lanes, back))
        if got is None:
            shapes = [self.ls.lane.getShape(ln) for ln in lanes]
            got = self._lines[(lanes, back)] = paths.chain_line(shapes, back)
        return got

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

    def _quiet(self) -> None:
        """With a log file, SUMO's console messages (it prints every warning to the process's
        standard error as well as to --log) go to the log alone: the C-level stderr is sent
        to the null device while SUMO runs, and Python's sys.stderr keeps the terminal."""
        self._saved = None
        if not self.log_file:
            return
        import sys

        try:
            sys.stderr.flush()
            saved = os.dup(2)
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 2)
            os.close(null)
        except OSError:
            return
        self._saved = (saved, sys.stderr)
        sys.stderr = os.fdopen(os.dup(saved), "w", buffering=1)

    def _loud(self) -> None:
        """Undo :meth:`_quiet`."""
        if getattr(self, "_saved", None) is None:
            return
        import sys

        saved, old = self._saved
        self._saved = None
        try:
            sys.stderr.flush()
            sys.stderr.close()
        finally:
            sys.stderr = old
            os.dup2(saved, 2)
            os.close(saved)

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
                self._loud()

    def __enter__(self) -> SumoSession:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()
