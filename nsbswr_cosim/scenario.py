"""Scenario files: ``sumo_nets/<id>/scenario.toml`` read into typed dataclasses.

A scenario is layered: the file, then ``--set key=value`` overrides (dotted keys, TOML
values). Every malformed file fails with a :class:`ScenarioError` that names the file,
the key and the reason, before anything runs. The folder name is the scenario id.
Units in the file are m, s and deg; the dataclasses hold SI with angles in radians.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import tomllib

DEG = math.pi / 180.0


class ScenarioError(ValueError):
    """A scenario file (or an override) is malformed: the message names file, key, reason."""


class NetworkLookupError(ValueError):
    """A road network cannot answer a query: an edge, lane or route it does not have.
    ``key``: the [waypoints.generate] key at fault when it is not the route itself."""

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.key = key


class Network(Protocol):
    """What the parser asks of a scenario's road network. The SUMO adapter answers it
    (``nsbswr_cosim.sumo.network``, handed in by :mod:`nsbswr_cosim.loader`), so this
    module, the bottom layer, imports nothing of SUMO. Every query raises a
    :class:`NetworkLookupError` naming the net file and what it lacks."""

    def check_route(self, net_file: Path, edges: list[str]) -> None:
        """Every edge in the net, each connected to the next."""

    def route_points(self, net_file: Path, edges: list[str], lane: str | int, start: float,
                     end: float, spacing: float, offset: float
                     ) -> tuple[list[tuple[float, float]], float]:
        """Points along the route's lane chain, and the chain's length [m]."""

    def route_start(self, net_file: Path, edges: list[str], lane: str | int, at: float
                    ) -> tuple[float, float, float]:
        """The pose (x, y, heading [rad]) ``at`` metres along the route's lane chain."""

    def lane_points(self, net_file: Path, lane: str, start: float, end: float,
                    spacing: float, offset: float) -> list[tuple[float, float]]:
        """Points along one lane's centre line."""


@dataclass(frozen=True)
class Vehicle:
    """Vehicle geometry and limits: ``wheelbase`` [m], footprint [m], ``gamma_max`` [rad],
    ``V_max`` [m/s]; longitudinal limits [m/s^2] (``inf``: none, the paper's instantaneous
    speed): ``a_max`` accelerating, ``b_max`` the comfortable braking the controller and its
    fail-safe use, ``b_emergency`` the hardest braking (only when the fail-safe cannot be
    verified)."""

    wheelbase: float
    length: float
    width: float
    rear_overhang: float
    gamma_max: float
    V_max: float
    a_max: float = math.inf
    b_max: float = math.inf
    b_emergency: float = math.inf


@dataclass(frozen=True)
class Gains:
    """Control-law gains (SPEC section 3)."""

    K_d: float
    K_l: float
    K_o: float
    K_x: float
    K_VT: float
    K_theta: float
    eps: float
    literal_law: bool


@dataclass(frozen=True)
class Pose:
    """Pose of the rear-axle midpoint [m, m, rad]."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class Waypoint:
    """A waypoint: position [m], set-point speed [m/s], error circle [m, rad]."""

    name: str
    x: float
    y: float
    V_T: float
    E_d: float
    E_angle: float


@dataclass(frozen=True)
class Piece:
    """A centreline piece: ``straight`` of ``length`` [m] or ``arc`` of ``radius`` [m] and
    signed ``angle`` [rad] (+ = left turn)."""

    type: str
    length: float = 0.0
    radius: float = 0.0
    angle: float = 0.0


@dataclass(frozen=True)
class Road:
    """A road described by centreline pieces from a start pose; carriageway centred."""

    lanes: int
    lane_width: float
    LD: float
    start: Pose
    pieces: tuple[Piece, ...]

    @property
    def half_width(self) -> float:
        return 0.5 * self.lanes * self.lane_width


@dataclass(frozen=True)
class Obstacle:
    """An obstacle footprint: centre pose [m, m, rad] and size [m]."""

    kind: str
    x: float
    y: float
    heading: float
    length: float
    width: float


@dataclass(frozen=True)
class Disturbance:
    """Bounds of the derivative disturbance injected by Vehicle.fmu [m/s, m/s, rad/s]."""

    w_x: float
    w_y: float
    w_theta: float
    seed: int


# Zonotope generators the enhanced mode keeps by default (the FMU's reach.generators and
# defaults.toml say the same; a test checks). 40 rather than 20 costs ~20 % on the Section
# 3.2 segment and ~4 % on two_bends, and brings the step-250 widths there from 1.13 / 1.14 /
# 1.22 to 1.07 / 1.08 / 1.13 times the adversarial inner bound.
DEFAULT_GENERATORS = 40
# Zonotopes the enhanced mode may split its set into where the heading range straddles the
# law's regularisation band |e_theta| < eps (the FMU's reach.pieces; defaults.toml too):
# with 8, two_bends' hulls are 1.4 % smaller and 263 instead of 258 of 300 stress segments
# verify, for 1.6x the time on co-simulation-like segments (before the guard step sliced
# headings, two_bends' fifth segment verified only split).
DEFAULT_PIECES = 8
MAX_PIECES = 16


@dataclass(frozen=True)
class Monitor:
    """Reachability monitor settings (SPEC section 6): ``mode`` off | paper | enhanced,
    ``adapt`` off | table | online (K_theta adaptation, Algorithm 3; ``table`` uses the
    offline table of the CSV file ``table`` as written by ``nsbswr-cosim gain-table``,
    averaged over its segments),
    Taylor ``order`` (paper), zonotope ``generators`` and ``pieces`` (enhanced: how many
    zonotopes the set may be split into), ``horizon`` [samples],
    ``rerun`` every N samples (0: at each waypoint assignment only), default initial-box
    half-widths ``x0`` and disturbance bounds ``w`` (used where the scenario has no
    [uncertainty] period), perception-error bounds ``n`` [m, m, rad], ``early_stop``: a
    re-verification of a K_theta candidate ends once it can no longer be chosen,
    ``speed_lever``: a prediction that acts (an obstacle grown by LD, a border itself) and
    that K_theta does not clear is re-verified at 0.75, 0.5 and 0.25 of the set-point speed."""

    mode: str = "enhanced"
    adapt: str = "online"
    table: Path | None = None
    order: int = 2
    generators: int = DEFAULT_GENERATORS
    pieces: int = DEFAULT_PIECES
    horizon: int = 1500
    rerun: int = 0
    x0: tuple[float, float, float] = (0.05, 0.05, 0.5 * DEG)
    w: tuple[float, float, float] = (0.05, 0.05, 0.5 * DEG)
    n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    early_stop: bool = True
    speed_lever: bool = True


MONITOR_MODES = {"off": 0, "paper": 1, "enhanced": 2}
ADAPT_MODES = {"off": 0, "table": 1, "online": 2}  # the values of adapt.mode in NSbSWR.fmu


@dataclass(frozen=True)
class Avoidance:
    """Limit-cycle obstacle avoidance of NSbSWR.fmu (fmu/src/avoid.h): ``enabled``, the
    radial gain ``mu`` [1/s], the clearance ``margin`` beyond LD and half the footprint width [m],
    the ``activation`` distance [m] and the heading-tracking gain ``K_h`` [1/s]. Static
    obstacles only; off by default. The monitor verifies each orbit before it is driven."""

    enabled: bool = False
    mu: float = 1.0
    margin: float = 0.3
    activation: float = 15.0
    K_h: float = 3.0


def _avoidance(t: _Table | None) -> Avoidance:
    if t is None:
        return Avoidance()
    d = Avoidance()
    return Avoidance(t.boolean("enabled", d.enabled), t.num("mu", d.mu, lo=1e-6, hi=100.0),
                     t.num("margin", d.margin, lo=0.0, hi=100.0),
                     t.num("activation", d.activation, lo=0.0, hi=1000.0),
                     t.num("K_h", d.K_h, lo=1e-3, hi=100.0))


@dataclass(frozen=True)
class Failsafe:
    """The verified fail-safe of NSbSWR.fmu (fmu/src/failsafe.h): ``enabled``; the
    clearance ``margin`` [m] its braking manoeuvre keeps from obstacles and road borders,
    and ``static_margin`` [m] from static obstacles (parked cars, whose doors may open; below
    ``margin``, ``margin`` holds); ``hold`` [s]: how long the stand-still after a command's
    stop must stay clear of the moving vehicles' predicted occupancy (those following the
    ego aside); a run whose ego makes less than 0.5 m of progress in ``blocked_after`` [s],
    held by the fail-safe or a stop, ends ``blocked``."""

    enabled: bool = True
    margin: float = 0.2
    blocked_after: float = 10.0
    hold: float = 3.0
    static_margin: float = 0.2


def _failsafe(t: _Table | None) -> Failsafe:
    if t is None:
        return Failsafe()
    d = Failsafe()
    return Failsafe(t.boolean("enabled", d.enabled), t.num("margin", d.margin, lo=0.0, hi=100.0),
                    t.num("blocked_after", d.blocked_after, lo=0.0, strict=True),
                    t.num("hold", d.hold, lo=0.0, hi=30.0),
                    t.num("static_margin", d.static_margin, lo=0.0, hi=100.0))


@dataclass(frozen=True)
class SumoSetup:
    """How the scenario runs in SUMO: the configuration (and its net file), the ego
    vehicle id, the edges of its route (for the road boundaries), the radius within which
    vehicles are fed to the FMU as obstacles [m], the sublane resolution [m]."""

    config: Path
    net: Path
    ego: str
    route: tuple[str, ...]
    radius: float
    lateral_resolution: float


@dataclass(frozen=True)
class Expected:
    """Regression outcome of the run (None: not checked)."""

    waypoints_reached: int | None
    time_min: float | None
    time_max: float | None


@dataclass(frozen=True)
class Scenario:
    """A complete scenario; ``raw`` is the merged TOML data (for effective_config.toml)."""

    id: str
    path: Path
    description: str
    duration: float
    dt: float
    vehicle: Vehicle
    gains: Gains
    start: Pose
    road: Road | None
    obstacles: tuple[Obstacle, ...]
    waypoints: tuple[Waypoint, ...]
    uncertainty: tuple[tuple[float, float, float], ...]
    disturbance: Disturbance
    expected: Expected
    monitor: Monitor
    sumo: SumoSetup | None
    raw: dict[str, Any] = field(repr=False, compare=False)
    avoidance: Avoidance = Avoidance()
    failsafe: Failsafe = Failsafe()
    LD: float = 1.0  # m, the safety distance ([risk] LD, else [road] LD)


@dataclass
class _Reading:
    """What one parse shares between its tables: the dotted keys read (so that any other key
    is reported as unknown) and where an overridden key's value came from (``--set ...``,
    so that an error names the option rather than the file)."""

    seen: set[str] = field(default_factory=set)
    sources: dict[str, str] = field(default_factory=dict)

    def origin(self, name: str, path: Path) -> str:
        """The --set option that gave this key (or a table above or below it), else the
        file."""
        parts = name.replace("[", ".[").split(".")
        for i in range(len(parts), 0, -1):
            src = self.sources.get(".".join(parts[:i]).replace(".[", "["))
            if src:
                return src
        below = [v for k, v in self.sources.items() if k.startswith(name + ".")]
        return below[0] if below else str(path)  # a table an option made


class _Table:
    """Typed access to one TOML table; errors name the file (or the ``--set`` option) and
    the dotted key. Every key read is recorded, for the unknown-key check."""

    def __init__(self, path: Path, key: str, data: Any, reading: _Reading | None = None):
        self.path, self.key, self.data = path, key, data
        self.reading = reading if reading is not None else _Reading()
        if key:
            self.reading.seen.add(key)
        if not isinstance(data, dict):
            raise ScenarioError(f"{self._origin(key)}: [{key}]: expected a table, got "
                                f"{type(data).__name__}")

    def _name(self, k: str) -> str:
        return f"{self.key}.{k}" if self.key else k

    def _origin(self, name: str) -> str:
        return self.reading.origin(name, self.path)

    def fail(self, k: str, reason: str) -> ScenarioError:
        return ScenarioError(f"{self._origin(self._name(k))}: {self._name(k)}: {reason}")

    def read(self, k: str) -> Any:
        """The raw value of key k (None when absent), recorded as read."""
        self.reading.seen.add(self._name(k))
        return self.data.get(k)

    def child(self, k: str, data: Any) -> _Table:
        """A table inside this one (``k``: its key, or ``name[i]`` for an array item)."""
        return _Table(self.path, self._name(k), data, self.reading)

    def table(self, k: str, optional: bool = False) -> _Table | None:
        self.reading.seen.add(self._name(k))  # a table the parser knows, given or not
        if k not in self.data:
            if optional:
                return None
            raise self.fail(k, "missing table")
        return self.child(k, self.data[k])

    def num(self, k: str, default: float | None = None, lo: float | None = None,
            hi: float | None = None, strict: bool = False, allow_inf: bool = False) -> float:
        self.read(k)
        if k not in self.data:
            if default is None:
                raise self.fail(k, "missing number")
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(k, f"expected a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v) and not (allow_inf and v == math.inf):
            raise self.fail(k, f"expected a finite number, got {v}")
        if lo is not None and (v < lo or (strict and v <= lo)):
            raise self.fail(k, f"expected a value {'>' if strict else '>='} {lo}, got {v}")
        if hi is not None and v > hi:
            raise self.fail(k, f"expected a value <= {hi}, got {v}")
        return v

    def opt_num(self, k: str) -> float | None:
        return self.num(k) if k in self.data else None

    def integer(self, k: str, default: int | None = None, lo: int | None = None) -> int:
        self.read(k)
        if k not in self.data:
            if default is None:
                raise self.fail(k, "missing integer")
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(k, f"expected an integer, got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(k, f"expected an integer >= {lo}, got {v}")
        return v

    def boolean(self, k: str, default: bool) -> bool:
        self.read(k)
        v = self.data.get(k, default)
        if not isinstance(v, bool):
            raise self.fail(k, f"expected true or false, got {v!r}")
        return v

    def string(self, k: str, default: str | None = None) -> str:
        self.read(k)
        v = self.data.get(k, default)
        if not isinstance(v, str):
            raise self.fail(k, f"expected a string, got {v!r}")
        return v

    def array(self, k: str, optional: bool = False) -> list[Any]:
        self.read(k)
        if k not in self.data:
            if optional:
                return []
            raise self.fail(k, "missing array")
        v = self.data[k]
        if not isinstance(v, list):
            raise self.fail(k, f"expected an array, got {type(v).__name__}")
        return v


def _pose(t: _Table, heading_key: str = "theta_deg") -> Pose:
    return Pose(t.num("x"), t.num("y"), t.num(heading_key) * DEG)


def _road(t: _Table) -> Road:
    start = t.child("start", t.read("start"))
    pieces = []
    for i, item in enumerate(t.array("pieces")):
        p = t.child(f"pieces[{i}]", item)
        kind = p.string("type")
        if kind == "straight":
            pieces.append(Piece("straight", length=p.num("length", lo=0.0, strict=True)))
        elif kind == "arc":
            r = p.num("radius", lo=0.0, strict=True)
            a = p.num("angle_deg") * DEG
            if a == 0.0:
                raise p.fail("angle_deg", "expected a non-zero angle")
            pieces.append(Piece("arc", length=r * abs(a), radius=r, angle=a))
        else:
            raise p.fail("type", f"expected 'straight' or 'arc', got {kind!r}")
    if not pieces:
        raise t.fail("pieces", "expected at least one piece")
    road = Road(t.integer("lanes", lo=1), t.num("lane_width", lo=0.0, strict=True),
                t.num("LD", 1.0, lo=0.0), _pose(start, "heading_deg"), tuple(pieces))
    for i, p in enumerate(road.pieces):
        if p.type == "arc" and p.radius <= road.half_width:
            raise t.fail(f"pieces[{i}].radius",
                         f"expected a radius > half the carriageway ({road.half_width} m)")
    return road


def _route_lane(gen: _Table) -> str | int:
    """``lane`` of a route-based generation: "right", "left" or an index from the right."""
    v = gen.read("lane") if "lane" in gen.data else "right"
    if v in ("right", "left") or (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
        return v
    raise gen.fail("lane", f"expected \"right\", \"left\" or a lane index >= 0, got {v!r}")


def _need(net: Network | None, t: _Table, k: str) -> Network:
    """The network reader, or an error saying how to load a SUMO scenario."""
    if net is None:
        raise t.fail(k, "a SUMO scenario is loaded with its network reader "
                     "(nsbswr_cosim.loader.load, not scenario.load alone)")
    return net


def _generate(gen: _Table, sumo: SumoSetup | None, net: Network | None
              ) -> list[tuple[float, float]]:
    """Waypoint positions along a lane, or (``route = true``) along the [sumo] route's lane
    chain through its junctions, from ``start`` + ``spacing`` (``start``: the ego's place
    when [start] is not given) to ``end`` [m]; an ``end`` past the lane is an error."""
    if sumo is None:
        raise gen.fail("lane", "generating waypoints needs the [sumo] table (its network)")
    reader = _need(net, gen, "route" if gen.data.get("route") else "lane")
    start = gen.num("start", 0.0, lo=0.0)
    spacing = gen.num("spacing", lo=0.0, strict=True)
    offset = gen.num("offset", 0.0)
    end = gen.num("end", math.inf, lo=0.0, allow_inf=True)
    try:
        if gen.boolean("route", False):
            xy, length = reader.route_points(sumo.net, list(sumo.route), _route_lane(gen),
                                      start + spacing, end, spacing, offset)
        else:
            xy = reader.lane_points(sumo.net, gen.string("lane"), start, min(end, 1e9), spacing,
                             offset)
            length = math.inf
    except NetworkLookupError as exc:
        raise gen.fail(exc.key or ("route" if gen.data.get("route") else
                                   ("end" if "lies past" in str(exc) else "lane")),
                       str(exc)) from None
    if math.isfinite(end) and math.isfinite(length) and end > length + 1e-6:
        raise gen.fail("end", f"{end:g} m lies past the end of the route's lane chain "
                       f"({length:.1f} m)")
    if not xy:
        raise gen.fail("spacing", "no waypoint between start and end")
    return xy


def _waypoints(t: _Table, sumo: SumoSetup | None, net: Network | None
               ) -> tuple[Waypoint, ...]:
    V_T = t.num("V_T", lo=0.0, strict=True)
    E_d = t.num("E_d", 1.0, lo=0.0)
    E_a = t.num("E_angle_deg", 15.0, lo=0.0, hi=180.0)
    gen = t.table("generate", optional=True)
    if gen is not None:
        xy = _generate(gen, sumo, net)
        pts = [{"name": f"P{i + 1}", "x": x, "y": y} for i, (x, y) in enumerate(xy)]
        if "points" in t.data:
            raise t.fail("points", "give either points or generate, not both")
    else:
        pts = t.array("points")
    if not pts:
        raise t.fail("points", "expected at least one waypoint")
    out = []
    for i, item in enumerate(pts):
        p = t.child(f"points[{i}]", item)
        out.append(Waypoint(p.string("name", f"P{i + 1}"), p.num("x"), p.num("y"),
                            p.num("V_T", V_T, lo=0.0, strict=True), p.num("E_d", E_d, lo=0.0),
                            p.num("E_angle_deg", E_a, lo=0.0, hi=180.0) * DEG))
    for i in range(len(out) - 1):
        a, b = out[i], out[i + 1]
        if math.hypot(b.x - a.x, b.y - a.y) <= 1e-9:
            raise t.fail(f"points[{i + 1}]", f"coincides with points[{i}]: Eq. 9 heading undefined")
    return tuple(out)


def _triple(t: _Table, k: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
    """[x m, y m, theta deg] as SI (theta in rad)."""
    if k not in t.data:
        return default
    v = t.data[k]
    if (not isinstance(v, list) or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                       and math.isfinite(x) and x >= 0 for x in v)):
        raise t.fail(k, f"expected [x m, y m, theta deg] of non-negative numbers, got {v!r}")
    return (float(v[0]), float(v[1]), float(v[2]) * DEG)


def _monitor(t: _Table | None) -> Monitor:
    if t is None:
        return Monitor()
    d = Monitor()
    mode = t.string("mode", d.mode)
    if mode not in MONITOR_MODES:
        raise t.fail("mode", f"expected one of {sorted(MONITOR_MODES)}, got {mode!r}")
    adapt = t.string("adapt", d.adapt)
    if adapt not in ADAPT_MODES:
        raise t.fail("adapt", f"expected one of {sorted(ADAPT_MODES)}, got {adapt!r}")
    table = None
    if "table" in t.data:
        table = t.path.parent / t.string("table")
        if not table.is_file():
            raise t.fail("table", f"file {table} not found")
    if adapt == "table" and table is None:
        raise t.fail("table", "adapt = \"table\" needs the gain-table CSV (nsbswr-cosim "
                     "gain-table)")
    m = Monitor(mode, adapt, table, t.integer("order", d.order, lo=1),
                t.integer("generators", d.generators, lo=7),
                t.integer("pieces", d.pieces, lo=1),
                t.integer("horizon", d.horizon, lo=1), t.integer("rerun", d.rerun, lo=0),
                _triple(t, "x0", d.x0), _triple(t, "w", d.w), _triple(t, "n", d.n),
                t.boolean("early_stop", d.early_stop), t.boolean("speed_lever", d.speed_lever))
    if m.order > 8:
        raise t.fail("order", f"expected an integer <= 8, got {m.order}")
    if m.generators > 64:
        raise t.fail("generators", f"expected an integer <= 64, got {m.generators}")
    if m.pieces > MAX_PIECES:
        raise t.fail("pieces", f"expected an integer <= {MAX_PIECES}, got {m.pieces}")
    return m


def _sumo(t: _Table | None, net: Network | None) -> SumoSetup | None:
    if t is None:
        return None
    cfg = t.path.parent / t.string("config")
    if not cfg.is_file():
        raise t.fail("config", f"file {cfg} not found")
    import xml.etree.ElementTree as ET

    try:
        net_el = ET.parse(cfg).getroot().find("./input/net-file")
    except ET.ParseError as exc:
        raise t.fail("config", f"{cfg} is not valid XML: {exc}") from None
    if net_el is None or not net_el.get("value"):
        raise t.fail("config", f"{cfg} names no net-file")
    net_file = cfg.parent / net_el.get("value")
    if not net_file.is_file():
        raise t.fail("config", f"the net file {net_file} named by {cfg.name} is not found")
    route = t.array("route")
    if not route or not all(isinstance(e, str) for e in route):
        raise t.fail("route", f"expected a non-empty array of edge ids, got {route!r}")
    try:  # edges in the net, each connected to the next
        _need(net, t, "route").check_route(net_file, list(route))
    except NetworkLookupError as exc:
        raise t.fail("route", str(exc)) from None
    return SumoSetup(cfg, net_file, t.string("ego", "ego"), tuple(route),
                     t.num("radius", 60.0, lo=0.0, strict=True),
                     t.num("lateral_resolution", 0.1, lo=0.0, strict=True))


def parse(data: dict[str, Any], path: Path, scenario_id: str, network: Network | None = None,
          reading: _Reading | None = None) -> Scenario:
    """Build a :class:`Scenario` from TOML data; raise ScenarioError on any problem.
    ``network`` answers the [sumo] table's queries (route checks, generated waypoints);
    ``reading`` collects the keys read (and names the --set options behind keys)."""
    top = _Table(path, "", data, reading)
    s = top.table("scenario")
    v = top.table("vehicle")
    vehicle = Vehicle(v.num("wheelbase", lo=0.0, strict=True), v.num("length", lo=0.0, strict=True),
                      v.num("width", lo=0.0, strict=True), v.num("rear_overhang", lo=0.0),
                      v.num("gamma_max_deg", lo=0.0, hi=89.0, strict=True) * DEG,
                      v.num("V_max", lo=0.0, strict=True),
                      *(v.num(k, math.inf, lo=0.0, strict=True, allow_inf=True)
                        for k in ("a_max", "b_max", "b_emergency")))
    if vehicle.b_emergency < vehicle.b_max:
        raise v.fail("b_emergency", f"expected at least b_max = {vehicle.b_max}, got "
                     f"{vehicle.b_emergency}")
    if vehicle.rear_overhang >= vehicle.length:
        raise v.fail("rear_overhang", f"expected less than length = {vehicle.length}")
    g = top.table("gains")
    gains = Gains(*(g.num(k, lo=0.0, strict=True) for k in ("K_d", "K_l", "K_o", "K_x", "K_VT",
                                                            "K_theta")),
                  g.num("eps", 0.05, lo=0.0, hi=1.0), g.boolean("literal_law", False))
    road_t = top.table("road", optional=True)
    if road_t is not None and set(road_t.data) <= {"LD"}:
        raise road_t.fail("LD", "the [road] table describes a road for runs without SUMO; "
                          "the safety distance of any scenario is risk.LD")
    LD = _risk_LD(top, road_t)
    obstacles = []
    for i, item in enumerate(top.array("obstacles", optional=True)):
        o = top.child(f"obstacles[{i}]", item)
        obstacles.append(Obstacle(o.string("kind", "parked"), o.num("x"), o.num("y"),
                                  o.num("heading_deg") * DEG, o.num("length", lo=0.0, strict=True),
                                  o.num("width", lo=0.0, strict=True)))
    sumo = _sumo(top.table("sumo", optional=True), network)
    waypoints = _waypoints(top.table("waypoints"), sumo, network)
    unc_t = top.table("uncertainty", optional=True)
    periods = []
    for i, item in enumerate(unc_t.array("periods", optional=True) if unc_t else []):
        if (not isinstance(item, list) or len(item) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                           and math.isfinite(x) and x >= 0 for x in item)):
            raise unc_t.fail(f"periods[{i}]", "expected [x m, y m, theta deg] of "
                             f"non-negative numbers, got {item!r}")
        periods.append((float(item[0]), float(item[1]), float(item[2]) * DEG))
    if periods and len(periods) != len(waypoints):
        raise unc_t.fail("periods", f"expected one entry per period ({len(waypoints)}), got "
                         f"{len(periods)}")
    d = top.table("disturbance", optional=True) or top.child("disturbance", {})
    dist = Disturbance(d.num("w_x", 0.0, lo=0.0), d.num("w_y", 0.0, lo=0.0),
                       d.num("w_theta_deg", 0.0, lo=0.0) * DEG, d.integer("seed", 1, lo=0))
    e = top.table("expected", optional=True) or top.child("expected", {})
    expected = Expected(e.integer("waypoints_reached") if "waypoints_reached" in e.data else None,
                        e.opt_num("time_min"), e.opt_num("time_max"))
    return Scenario(
        id=scenario_id, path=path, description=s.string("description", ""),
        duration=s.num("duration", lo=0.0, strict=True), dt=s.num("dt", 0.02, lo=0.0, strict=True),
        vehicle=vehicle, gains=gains, start=_start(top, sumo, network),
        road=replace(_road(road_t), LD=LD) if road_t else None, obstacles=tuple(obstacles),
        waypoints=waypoints, uncertainty=tuple(periods), disturbance=dist, expected=expected,
        monitor=_monitor(top.table("monitor", optional=True)),
        sumo=sumo, raw=data, avoidance=_avoidance(top.table("avoidance", optional=True)),
        failsafe=_failsafe(top.table("failsafe", optional=True)), LD=LD)


def _risk_LD(top: _Table, road_t: _Table | None) -> float:
    """The safety distance LD [m] of every scenario: ``[risk] LD`` (also ``--set
    risk.LD=...``), else a ``[road]`` table's ``LD`` (runs without SUMO), else 1.0. Both,
    different, is an error naming both."""
    risk = top.table("risk", optional=True)
    road_LD = road_t.num("LD", 1.0, lo=0.0) if road_t is not None else None
    if risk is None:
        return road_LD if road_LD is not None else 1.0
    for k in list(risk.data):
        risk.read(k)
        if k != "LD":
            raise risk.fail(k, "unknown key (the [risk] table has LD)")
    LD = risk.num("LD", 1.0, lo=0.0)
    if road_LD is not None and "LD" in road_t.data and road_LD != LD:
        raise risk.fail("LD", f"{LD} differs from road.LD = {road_LD}: give it in one place")
    return LD


def _start(top: _Table, sumo: SumoSetup | None, net: Network | None) -> Pose:
    """[start], or without it for waypoints generated along the route: the route's lane
    chain at generate.start (the rear axle there, heading along the lane)."""
    if "start" in top.data:
        return _pose(top.table("start"))
    wt = top.table("waypoints")
    gen = wt.table("generate", optional=True)
    if gen is None or not gen.boolean("route", False) or sumo is None:
        raise top.fail("start", "missing table (needed unless waypoints are generated along "
                       "the [sumo] route: generate = { route = true, ... })")
    try:
        x, y, th = _need(net, gen, "route").route_start(
            sumo.net, list(sumo.route), _route_lane(gen), gen.num("start", 0.0, lo=0.0))
    except NetworkLookupError as exc:
        raise gen.fail(exc.key or "route", str(exc)) from None
    return Pose(x, y, th)


def apply_overrides(data: dict[str, Any], overrides: list[str], path: Path,
                    sources: dict[str, str] | None = None) -> dict[str, Any]:
    """Return a copy of ``data`` with ``key.sub=value`` overrides (TOML values) applied;
    ``sources`` gets each overridden key's option (``--set key=value``)."""
    out = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected key=value")
        key, text = (x.strip() for x in item.split("=", 1))
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text  # a bare word is a string
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ScenarioError(f"--set {item}: {p} is not a table")
        node[parts[-1]] = value
        if sources is not None:
            sources[key] = f"--set {item}"
    return out


def _keys(data: dict[str, Any], prefix: str = "") -> list[str]:
    """Every dotted key of a TOML document, tables and array-of-table items included
    (``obstacles[0].x``); arrays of values are one key."""
    out = []
    for k, v in data.items():
        name = f"{prefix}.{k}" if prefix else k
        out.append(name)
        if isinstance(v, dict):
            out += _keys(v, name)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                out += _keys(x, f"{name}[{i}]")
    return out


def _generic(name: str) -> str:
    """A key with its array indices dropped: obstacles[3].x -> obstacles.x."""
    import re

    return re.sub(r"\[\d+\]", "", name)


def check_unknown(data: dict[str, Any], reading: _Reading, path: Path) -> None:
    """A ScenarioError for the first key of ``data`` that the parse did not read: a typo
    or a key of no table (named with the file or its --set option, and the closest valid
    keys), instead of a run with the default silently in its place."""
    import difflib

    known = {_generic(k) for k in reading.seen} | {_generic(k) for k in _keys(defaults())}
    for name in _keys(data):
        if name in reading.seen or _generic(name) in known:
            continue
        leaf = name.rsplit(".", 1)[-1]
        parent = name.rsplit(".", 1)[0] if "." in name else ""
        same_leaf = sorted(k for k in known if k.rsplit(".", 1)[-1] == leaf and k != name)
        siblings = [k.rsplit(".", 1)[-1] for k in known
                    if (k.rsplit(".", 1)[0] if "." in k else "") == _generic(parent)]
        close = difflib.get_close_matches(leaf, siblings, n=3, cutoff=0.6)
        hint = same_leaf[:3] or [f"{_generic(parent)}.{c}" if parent else c for c in close]
        src = reading.origin(name, path)
        raise ScenarioError(f"{src}: {name}: unknown key" +
                            (f" (did you mean {' or '.join(hint)}?)" if hint else
                             f" (the keys of {'[' + parent + ']' if parent else 'the file'} "
                             f"are {', '.join(sorted(siblings)) or 'none'})"))


def resolve(name_or_path: str) -> Path:
    """Find a scenario: a ``scenario.toml`` path, a scenario folder, or an id looked up in
    ``./sumo_nets/`` and then in the scenarios installed with the package."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.is_dir() and (p / "scenario.toml").is_file():
        return p / "scenario.toml"
    for base in (Path("sumo_nets"), Path(str(resources.files("nsbswr_cosim") / "sumo_nets"))):
        cand = base / name_or_path / "scenario.toml"
        if cand.is_file():
            return cand
    raise ScenarioError(f"{name_or_path}: no such scenario (expected a scenario.toml, a folder "
                        "holding one, or the id of a folder under sumo_nets/)")


def defaults() -> dict[str, Any]:
    """The packaged, commented defaults (defaults.toml): the first layer."""
    text = (resources.files("nsbswr_cosim") / "defaults.toml").read_text()
    return tomllib.loads(text)


def merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``: tables merge key by key, everything else replaces."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load(name_or_path: str, overrides: list[str] | None = None,
         network: Network | None = None, sumo: bool = True) -> Scenario:
    """Load a scenario by id or path on top of the defaults, apply overrides, validate.
    A SUMO scenario needs ``network`` (:func:`nsbswr_cosim.loader.load` hands it in).
    ``sumo=False`` (a run without SUMO): a scenario with its own [road] and waypoints not
    generated from the network is read without its [sumo] table, so its SUMO files need
    not exist."""
    path = resolve(name_or_path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    base = defaults()
    wps = data.get("waypoints", {})
    if not sumo and "road" in data and not (isinstance(wps, dict) and "generate" in wps):
        data.pop("sumo", None)  # not needed by a run on the scenario's own road
    if "sumo" not in data or "config" not in data.get("sumo", {}):
        base.pop("sumo")  # a scenario without SUMO has no [sumo] table at all
    reading = _Reading()
    data = apply_overrides(merge(base, data), overrides or [], path, reading.sources)
    scn = parse(data, path, path.parent.name, network, reading)
    check_unknown(data, reading, path)
    return scn
