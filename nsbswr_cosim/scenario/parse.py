"""A merged scenario table (defaults <- file <- overrides) into the typed
:class:`~nsbswr_cosim.scenario.model.Scenario`: every section's keys with their ranges and
defaults, waypoints given or generated along a route, the start pose and LD."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from .model import (
    ADAPT_MODES,
    DEG,
    MAX_PIECES,
    MONITOR_MODES,
    Avoidance,
    Disturbance,
    Expected,
    Failsafe,
    Gains,
    Lanes,
    Monitor,
    Network,
    NetworkLookupError,
    Obstacle,
    Piece,
    Pose,
    Road,
    Scenario,
    SumoSetup,
    Vehicle,
    Waypoint,
)
from .tables import Reading, Table


def _avoidance(t: Table | None) -> Avoidance:
    if t is None:
        return Avoidance()
    d = Avoidance()
    return Avoidance(t.boolean("enabled", d.enabled), t.num("mu", d.mu, lo=1e-6, hi=100.0),
                     t.num("margin", d.margin, lo=0.0, hi=100.0),
                     t.num("activation", d.activation, lo=0.0, hi=1000.0),
                     t.num("K_h", d.K_h, lo=1e-3, hi=100.0))


def _failsafe(t: Table | None) -> Failsafe:
    if t is None:
        return Failsafe()
    d = Failsafe()
    return Failsafe(t.boolean("enabled", d.enabled), t.num("margin", d.margin, lo=0.0, hi=100.0),
                    t.num("blocked_after", d.blocked_after, lo=0.0, strict=True),
                    t.num("hold", d.hold, lo=0.0, hi=30.0),
                    t.num("static_margin", d.static_margin, lo=0.0, hi=100.0),
                    t.boolean("junction_box", d.junction_box),
                    t.num("follower_reaction", d.follower_reaction, lo=0.0, hi=10.0),
                    t.num("follower_braking", d.follower_braking, lo=0.0, hi=100.0))


def _lanes(t: Table | None) -> Lanes:
    if t is None:
        return Lanes()
    d = Lanes()
    return Lanes(t.boolean("change", d.change), t.num("lookahead", d.lookahead, lo=0.0,
                                                       hi=1000.0))


def _pose(t: Table, heading_key: str = "theta_deg") -> Pose:
    return Pose(t.num("x"), t.num("y"), t.num(heading_key) * DEG)


def _road(t: Table) -> Road:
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


def _route_lane(gen: Table) -> str | int:
    """``lane`` of a route-based generation: "right", "left" or an index from the right."""
    v = gen.read("lane") if "lane" in gen.data else "right"
    if v in ("right", "left") or (isinstance(v, int) and not isinstance(v, bool) and v >= 0):
        return v
    raise gen.fail("lane", f"expected \"right\", \"left\" or a lane index >= 0, got {v!r}")


def _need(net: Network | None, t: Table, k: str) -> Network:
    """The network reader, or an error saying how to load a SUMO scenario."""
    if net is None:
        raise t.fail(k, "a SUMO scenario is loaded with its network reader "
                     "(nsbswr_cosim.loader.load, not scenario.load alone)")
    return net


def _generate(gen: Table, sumo: SumoSetup | None, net: Network | None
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


MAX_WAYPOINTS = 64  # NSbSWR.fmu's waypoint slots (NSB_MAX_WP, fmu/src/base/sizes.h)


def _waypoints(t: Table, sumo: SumoSetup | None, net: Network | None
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
    if len(pts) > MAX_WAYPOINTS:
        where = "generate" if gen is not None else "points"
        raise t.fail(where, f"{len(pts)} waypoints, more than NSbSWR.fmu's {MAX_WAYPOINTS} "
                     "slots" + (" (a larger spacing, or a shorter route)" if gen else ""))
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


def _triple(t: Table, k: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
    """[x m, y m, theta deg] as SI (theta in rad)."""
    if k not in t.data:
        return default
    v = t.data[k]
    if (not isinstance(v, list) or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                       and math.isfinite(x) and x >= 0 for x in v)):
        raise t.fail(k, f"expected [x m, y m, theta deg] of non-negative numbers, got {v!r}")
    return (float(v[0]), float(v[1]), float(v[2]) * DEG)


def _monitor(t: Table | None) -> Monitor:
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


def _sumo(t: Table | None, net: Network | None) -> SumoSetup | None:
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
                     t.num("lateral_resolution", 0.1, lo=0.0, strict=True),
                     t.num("fcd_period", 0.1, lo=0.0), t.boolean("lane_model", False))


def parse(data: dict[str, Any], path: Path, scenario_id: str, network: Network | None = None,
          reading: Reading | None = None) -> Scenario:
    """Build a :class:`Scenario` from TOML data; raise ScenarioError on any problem.
    ``network`` answers the [sumo] table's queries (route checks, generated waypoints);
    ``reading`` collects the keys read (and names the --set options behind keys)."""
    top = Table(path, "", data, reading)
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
        failsafe=_failsafe(top.table("failsafe", optional=True)),
        lanes=_lanes(top.table("lanes", optional=True)), LD=LD,
        LD_moving=_risk_LD_moving(top))


def _risk_LD(top: Table, road_t: Table | None) -> float:
    """The safety distance LD [m] of every scenario: ``[risk] LD`` (also ``--set
    risk.LD=...``), else a ``[road]`` table's ``LD`` (runs without SUMO), else 1.0. Both,
    different, is an error naming both."""
    risk = top.table("risk", optional=True)
    road_LD = road_t.num("LD", 1.0, lo=0.0) if road_t is not None else None
    if risk is None:
        return road_LD if road_LD is not None else 1.0
    for k in list(risk.data):
        risk.read(k)
        if k not in ("LD", "LD_moving"):
            raise risk.fail(k, "unknown key (the [risk] table has LD and LD_moving)")
    LD = risk.num("LD", 1.0, lo=0.0)
    if road_LD is not None and "LD" in road_t.data and road_LD != LD:
        raise risk.fail("LD", f"{LD} differs from road.LD = {road_LD}: give it in one place")
    return LD


def _risk_LD_moving(top: Table) -> float:
    """``[risk] LD_moving`` [m]: the margin to moving vehicles' predicted occupancy (1.0)."""
    risk = top.table("risk", optional=True)
    return risk.num("LD_moving", 1.0, lo=0.0, hi=100.0) if risk is not None else 1.0


def _start(top: Table, sumo: SumoSetup | None, net: Network | None) -> Pose:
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
