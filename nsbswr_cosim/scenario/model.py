"""The scenario model: typed, frozen dataclasses of a scenario (SI units, angles in
radians), its errors, and the :class:`Network` protocol through which the parser asks a
road network (the SUMO adapter answers it, so this package imports nothing of SUMO)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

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
    """Limit-cycle obstacle avoidance of NSbSWR.fmu (fmu/src/law/avoid.h): ``enabled``, the
    radial gain ``mu`` [1/s], the clearance ``margin`` beyond LD and half the footprint width [m],
    the ``activation`` distance [m] and the heading-tracking gain ``K_h`` [1/s]. Static
    obstacles only; off by default. The monitor verifies each orbit before it is driven."""

    enabled: bool = False
    mu: float = 1.0
    margin: float = 0.3
    activation: float = 15.0
    K_h: float = 3.0


@dataclass(frozen=True)
class Lanes:
    """Verified lane changes of NSbSWR.fmu (fmu/src/policy/lanes.h), SUMO runs only:
    ``change``: when a static obstacle obstructs the waypoints' lane within ``lookahead``
    [m] ahead, move the waypoints to an adjacent lane of their direction if the manoeuvre
    verifies against the traffic there, and back once past it."""

    change: bool = True
    lookahead: float = 30.0


@dataclass(frozen=True)
class Failsafe:
    """The verified fail-safe of NSbSWR.fmu (fmu/src/policy/failsafe.h): ``enabled``; the
    clearance ``margin`` [m] its braking manoeuvre keeps from obstacles and road borders,
    and ``static_margin`` [m] from static obstacles (parked cars, whose doors may open; below
    ``margin``, ``margin`` holds); ``hold`` [s]: how long the stand-still after a command's
    stop must stay clear of the moving vehicles' predicted occupancy (those following the
    ego aside); a run whose ego makes less than 0.5 m of progress in ``blocked_after`` [s],
    held by the fail-safe or a stop, ends ``blocked``; ``junction_box``: no stand-still in
    a junction of the route, entered only when a plan through it verifies (experimental);
    ``follower_reaction`` [s] and ``follower_braking`` [m/s^2]: a vehicle behind the ego
    driving its way reacts within that time and then brakes at least that hard, so its
    predicted occupancy ends where it would stop (the RSS rear distance; 0 braking: any
    behaviour)."""

    enabled: bool = True
    margin: float = 0.2
    blocked_after: float = 10.0
    hold: float = 3.0
    static_margin: float = 0.2
    junction_box: bool = False
    follower_reaction: float = 1.0
    follower_braking: float = 4.0


@dataclass(frozen=True)
class SumoSetup:
    """How the scenario runs in SUMO: the configuration (and its net file), the ego
    vehicle id, the edges of its route (for the road boundaries), the radius within which
    vehicles are fed to the FMU as obstacles [m], the sublane resolution [m], the period of
    SUMO's fcd output kept in the run folder [s] (0: none), whether moving vehicles are
    predicted along their lanes (the lane model; else the kinematic one)."""

    config: Path
    net: Path
    ego: str
    route: tuple[str, ...]
    radius: float
    lateral_resolution: float
    fcd_period: float = 0.1
    lane_model: bool = False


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
    lanes: Lanes = Lanes()
    LD: float = 1.0  # m, the safety distance ([risk] LD, else [road] LD)
    LD_moving: float = 1.0  # m, to moving vehicles' predicted occupancy ([risk] LD_moving)
