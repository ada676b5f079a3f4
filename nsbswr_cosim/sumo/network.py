"""Road geometry from a SUMO network (offline, sumolib): the drivable area of the ego's
route and its left and right boundary polylines (the outer borders of the outermost
lanes), as the same RoadGeometry the scenario-only runs use."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
from shapely.geometry import LineString, Point
from shapely.ops import substring

from ..road import RoadGeometry
from ..scenario import NetworkLookupError


class NetworkError(NetworkLookupError):
    """The network file or the route does not give a usable road."""


def _offset(shape: list[tuple[float, float]], d: float) -> np.ndarray:
    """A polyline offset by d to the left (d < 0: right), in the polyline's direction."""
    line = LineString(shape)
    off = line.offset_curve(d, join_style="mitre", mitre_limit=5.0)
    if off.geom_type == "MultiLineString":  # a tight bend: the parts in their order
        parts = sorted(off.geoms, key=lambda g: line.project(g.interpolate(0.0)))
        pts = np.vstack([np.array(g.coords) for g in parts])
    else:
        pts = np.array(off.coords)
    if len(pts) == 0:  # a piece shorter than the offset folds away: none
        return np.zeros((0, 2))
    # shapely keeps the direction for offset_curve; make sure it starts near the start
    if np.hypot(*(pts[0] - shape[0])) > np.hypot(*(pts[-1] - shape[0])):
        pts = pts[::-1]
    return pts


@functools.lru_cache(maxsize=8)
def _read(net_file: str, mtime_ns: int):  # noqa: ANN202  (a sumolib Net)
    import sumolib

    del mtime_ns  # part of the cache key
    try:
        return sumolib.net.readNet(net_file, withInternal=True)
    except Exception as exc:  # a truncated or foreign file: expat or sumolib errors
        raise NetworkError(f"{net_file}: not a readable SUMO network: {exc}") from None


def read_net(net_file: Path):  # noqa: ANN201
    """The sumolib network of a file (with internal lanes), parsed once per file version."""
    p = Path(net_file)
    if not p.is_file():
        raise NetworkError(f"{net_file}: network file not found")
    return _read(str(p), p.stat().st_mtime_ns)


def _edges(net, net_file: Path, edges: list[str]) -> list:  # noqa: ANN001
    """The route's edges, each connected to the next (else a NetworkError naming the pair)."""
    out = []
    for eid in edges:
        if not net.hasEdge(eid):
            raise NetworkError(f"{net_file}: the route edge {eid!r} is not in the network")
        out.append(net.getEdge(eid))
    for a, b in zip(out, out[1:]):
        if not a.getConnections(b):
            raise NetworkError(f"{net_file}: the route edges {a.getID()!r} and {b.getID()!r} "
                               "are not connected (a route must list consecutive edges)")
    return out


def check_route(net_file: Path, edges: list[str]) -> None:
    """A NetworkError naming what is wrong when an edge of the route is not in the net or
    not connected to the next one (or the net cannot be read)."""
    _edges(read_net(net_file), net_file, edges)


def _lane_index(edge, lane: str | int) -> int:  # noqa: ANN001
    n = edge.getLaneNumber()
    if lane == "right":
        return 0
    if lane == "left":
        return n - 1
    return max(0, min(int(lane), n - 1))


def _substring(shape: list, a: float, b: float) -> list[tuple[float, float]]:
    """The part of a polyline between arc lengths a and b (clipped to it)."""
    from shapely.ops import substring

    line = LineString(shape)
    part = substring(line, max(0.0, a), min(b, line.length))
    return [tuple(p) for p in part.coords] if part.length > 0 else [tuple(part.coords[0])]


LANE_CHANGE = 30.0  # m over which the chain moves to the lane a connection leaves from


def lane_chain(net_file: Path, edges: list[str], lane: str | int = "right"
               ) -> tuple[np.ndarray, list[float]]:
    """The centre line along the route in one lane (``right``, ``left`` or an index from
    the right, clipped to each edge's lanes; an index no edge has is an error), through the
    junctions' internal lanes of the connections between consecutive edges: an (N, 2)
    polyline and the lane widths met.
    Where a connection leaves from another lane of an edge (a left turn from the left lane),
    the chain changes lane along that edge over up to LANE_CHANGE metres before it."""
    net = read_net(net_file)
    es = _edges(net, net_file, edges)
    most = max(e.getLaneNumber() for e in es)
    if not isinstance(lane, str) and int(lane) >= most:
        raise NetworkError(f"{net_file}: lane {lane} does not exist on the route (its edges "
                           f"have at most {most} lane{'s' * (most > 1)}, indices from 0 on "
                           "the right)", key="lane")
    # per edge the lane to leave it by: the wanted one if it connects to the next edge,
    # else the connection's lane nearest the wanted one
    leave: list[int] = []
    conn = []
    for k, e in enumerate(es):
        want = _lane_index(e, lane)
        if k + 1 == len(es):
            leave.append(want)
            conn.append(None)
            continue
        nxt = es[k + 1]
        wnext = _lane_index(nxt, lane)
        c = min(e.getConnections(nxt), key=lambda c: (abs(c.getFromLane().getIndex() - want),
                                                       abs(c.getToLane().getIndex() - wnext)))
        leave.append(c.getFromLane().getIndex())
        conn.append(c)
    pts: list[tuple[float, float]] = []
    widths: list[float] = []
    enter = leave[0]  # the start: in the lane the first edge is left by
    for k, e in enumerate(es):
        out_lane = e.getLane(leave[k])
        widths.append(out_lane.getWidth())
        if enter == leave[k]:
            pts += [tuple(p) for p in out_lane.getShape()]
        else:  # change lanes: the entering lane first, then the leaving one
            L = out_lane.getLength()
            a = 0.2 * L
            b = min(L, a + LANE_CHANGE) if L > 1.0 else L
            pts += _substring(e.getLane(enter).getShape(), 0.0, a)
            pts += _substring(out_lane.getShape(), b, L)
        c = conn[k]
        if c is None:
            break
        via = c.getViaLaneID()
        if via:
            pts += [tuple(p) for p in net.getLane(via).getShape()]
        enter = c.getToLane().getIndex()
    line = np.array(pts, dtype=float)
    keep = np.r_[True, np.hypot(*np.diff(line, axis=0).T) > 1e-6]  # joints repeat points
    return line[keep], widths


def _junction_arc(shape: list, a: np.ndarray, b: np.ndarray, avoid: list[np.ndarray]
                  ) -> np.ndarray:
    """The part of a junction's outline from a to b (a border's end on the incoming edge,
    its start on the outgoing one, each projected onto the outline) that keeps to that
    border's side: of the two ways round, the one that passes neither point of ``avoid``
    (the other border's end and start: the way past them crosses the road's mouths). Empty
    (a chord) when the outline is degenerate or neither way qualifies."""
    ring = np.array(shape, dtype=float)
    if len(ring) < 3:
        return np.zeros((0, 2))
    if np.hypot(*(ring[0] - ring[-1])) > 1e-9:
        ring = np.vstack([ring, ring[:1]])
    seg = np.diff(ring, axis=0)
    slen = np.hypot(*seg.T)
    cum = np.r_[0.0, np.cumsum(slen)]
    P = cum[-1]
    if P <= 0.0:
        return np.zeros((0, 2))

    def u(p: np.ndarray) -> float:  # the arc length of p's projection on the outline
        t = np.clip(np.einsum("ij,ij->i", p - ring[:-1], seg) / np.maximum(slen ** 2, 1e-12),
                    0.0, 1.0)
        q = ring[:-1] + t[:, None] * seg
        k = int(np.argmin(np.hypot(*(q - p).T)))
        return float(cum[k] + t[k] * slen[k])

    ua, ub = u(a), u(b)
    bad = [u(p) for p in avoid]

    def inside(x: float, lo: float, length: float) -> bool:
        return 1e-6 < (x - lo) % P < length - 1e-6

    fwd_len, bwd_len = (ub - ua) % P, (ua - ub) % P
    fwd_ok = not any(inside(x, ua, fwd_len) for x in bad)
    bwd_ok = not any(inside(x, ub, bwd_len) for x in bad)
    if fwd_ok == bwd_ok:
        return np.zeros((0, 2))
    verts = cum[:-1]
    if fwd_ok:
        mid = [ring[k] for k in sorted(range(len(verts)), key=lambda k: (verts[k] - ua) % P)
               if inside(verts[k], ua, fwd_len)]
    else:
        mid = [ring[k] for k in sorted(range(len(verts)), key=lambda k: (ua - verts[k]) % P)
               if inside(verts[k], ub, bwd_len)]
    return np.array([a, *mid, b], dtype=float)


def route_geometry(net_file: Path, edges: list[str], LD: float) -> RoadGeometry:
    """Boundaries of the ego route: the outer borders of its edges' outermost lanes and,
    where edges meet, the outline of the junction between them on each side of the path
    the route takes through it (SUMO's junction shape), so that the borders follow the
    drivable area rather than a chord; parsed once per net file version."""
    if not Path(net_file).is_file():
        raise NetworkError(f"{net_file}: network file not found")
    return _route_geometry(str(net_file), Path(net_file).stat().st_mtime_ns, tuple(edges), LD)


@functools.lru_cache(maxsize=8)
def _route_geometry(net_file: str, mtime_ns: int, edges: tuple[str, ...],
                    LD: float) -> RoadGeometry:
    del mtime_ns  # part of the cache key (read_net checks it again)
    net = read_net(Path(net_file))
    es = _edges(net, Path(net_file), list(edges))
    left, right, centre = [], [], []
    for k, e in enumerate(es):
        lanes = e.getLanes()
        lo, hi = lanes[0], lanes[-1]  # lane 0 is the rightmost
        R = _offset(lo.getShape(), -0.5 * lo.getWidth())
        L = _offset(hi.getShape(), 0.5 * hi.getWidth())
        if k > 0:  # through the junction from the previous edge
            J = e.getFromNode().getShape()
            r_end, l_end = right[-1][-1], left[-1][-1]
            r_arc = _junction_arc(J, r_end, R[0], [l_end, L[0]])
            l_arc = _junction_arc(J, l_end, L[0], [r_end, R[0]])
            right.append(_lane_kept(r_arc, _via_border(net, es[k - 1], e, -1), r_end, R[0]))
            left.append(_lane_kept(l_arc, _via_border(net, es[k - 1], e, 1), l_end, L[0]))
        right.append(R)
        left.append(L)
        c0, c1 = np.array(lo.getShape()), np.array(hi.getShape())
        centre.append(0.5 * (c0 + c1) if len(c0) == len(c1) else c0)
    def join(parts: list[np.ndarray], d: float) -> np.ndarray:
        parts = [x for x in parts if len(x) >= 2]
        offs = [_offset(list(map(tuple, x)), d) if d else x for x in parts]
        line = np.vstack([x for x in offs if len(x)])
        keep = np.r_[True, np.hypot(*np.diff(line, axis=0).T) > 1e-6]  # joints repeat
        return line[keep]

    L, R, C = join(left, 0.0), join(right, 0.0), np.vstack(centre)
    return RoadGeometry(C, L, R, join(left, -LD), join(right, LD))


def _via_border(net, a, b, side: int):  # noqa: ANN001, ANN202  (sumolib edges)
    """The border on one side (-1: right, 1: left) of the internal lanes of the connection
    from edge a to edge b by its rightmost (right) or leftmost (left) lane: its centre line
    and that centre line offset by half the lane's width; None without internal lanes."""
    conns = a.getConnections(b)
    if not conns:
        return None
    c = (min if side < 0 else max)(conns, key=lambda c: c.getFromLane().getIndex())
    via = c.getViaLaneID()
    if not via:
        return None
    pts: list[tuple[float, float]] = []
    lane = net.getLane(via)
    for _ in range(4):  # a connection through an internal junction has two internal lanes
        pts += [tuple(p) for p in lane.getShape()]
        nxt = [o.getToLane() for o in lane.getOutgoing()]
        if not nxt or not nxt[0].getID().startswith(":"):
            break
        lane = nxt[0]
    centre = np.array(pts, dtype=float)
    keep = np.r_[True, np.hypot(*np.diff(centre, axis=0).T) > 1e-6]
    centre = centre[keep]
    if len(centre) < 2:
        return None
    half = 0.5 * lane.getWidth()
    return centre, _offset(list(map(tuple, centre)), side * half), half


VIA_TOLERANCE = 0.05  # m: an outline this much inside a connection's lane cuts into it


def _lane_kept(arc: np.ndarray, via, a: np.ndarray, b: np.ndarray) -> np.ndarray:  # noqa: ANN001
    """A junction border: SUMO's junction outline between the two edges, unless it cuts into
    the lane of the connection the route takes (a tight corner whose outline runs inside
    the internal lane, where SUMO's own vehicles drive); then that lane's border between the
    projections of the incoming edge's border end a and the outgoing one's start b, joined
    to a and b themselves (no step back or sideways where they meet)."""
    if via is None:
        return arc
    centre, border, half = via
    if len(arc) >= 2 and LineString(arc).distance(LineString(centre)) >= half - VIA_TOLERANCE:
        return arc
    line = LineString(border)
    u0, u1 = line.project(Point(a)), line.project(Point(b))
    if u1 - u0 < 1e-6:
        return arc
    pts = np.asarray(substring(line, u0, u1).coords, dtype=float)
    pts[0], pts[-1] = a, b  # joined to the edges' own borders, without a step sideways
    return pts


def route_points(net_file: Path, edges: list[str], lane: str | int, start: float, end: float,
                 spacing: float, offset: float) -> tuple[list[tuple[float, float]], float]:
    """Points along the route's lane chain (:func:`lane_chain`) from ``start`` to ``end`` [m
    along it] every ``spacing`` metres, shifted ``offset`` metres to the left: waypoint
    generation along a route. Also returns the chain's length (so a caller can say when
    ``end`` lies past it)."""
    line_xy, _ = lane_chain(net_file, edges, lane)
    line = LineString(_offset(list(map(tuple, line_xy)), offset) if offset else line_xy)
    stop = min(end, line.length)
    n = int(np.floor((stop - start) / spacing + 1e-9)) + 1 if stop >= start else 0
    return [(p.x, p.y) for p in (line.interpolate(start + i * spacing) for i in range(n))], \
        line.length


def route_start(net_file: Path, edges: list[str], lane: str | int, at: float
                ) -> tuple[float, float, float]:
    """The pose (x, y, heading [rad]) at ``at`` metres along the route's lane chain."""
    line_xy, _ = lane_chain(net_file, edges, lane)
    line = LineString(line_xy)
    a = line.interpolate(max(0.0, min(at, line.length)))
    b = line.interpolate(max(0.0, min(at + 0.5, line.length)))
    if a.distance(b) < 1e-9:
        b, a = a, line.interpolate(max(0.0, at - 0.5))
    return a.x, a.y, float(np.arctan2(b.y - a.y, b.x - a.x))


def lane_points(net_file: Path, lane: str, start: float, end: float, spacing: float,
                offset: float) -> list[tuple[float, float]]:
    """Points along a lane's centre line from ``start`` to ``end`` [m of lane length] every
    ``spacing`` metres, shifted ``offset`` metres to the left of the lane (waypoint
    generation)."""
    net = read_net(net_file)
    try:
        ln = net.getLane(lane)
    except Exception:
        raise NetworkError(f"{net_file}: no lane {lane!r}") from None
    line = LineString(_offset(ln.getShape(), offset) if offset else ln.getShape())
    if end < 1e9 and end > line.length + 1e-6:
        raise NetworkError(f"{net_file}: end = {end:g} m lies past the end of lane {lane!r} "
                           f"({line.length:.1f} m)")
    end = min(end, line.length)
    n = int(np.floor((end - start) / spacing + 1e-9)) + 1
    return [(p.x, p.y) for p in (line.interpolate(start + i * spacing) for i in range(n))]


CORRIDOR = 1.0  # m: the ego's corridor through a junction reaches this far past its lane
ROUND_ENTRY = 12.0  # m of the path into a roundabout's junction that its box covers


def route_conflict_areas(net_file: Path, edges: list[str]) -> list[list[tuple[float, float]]]:
    """Where the route's path crosses each junction it passes through: the junction's
    shape within the route's corridor (its lane chain, as wide as its widest lane and
    CORRIDOR more a side), as the convex hull of that (the junction box the ego must not
    stop in). A roundabout's junctions follow one another round the ring: there the box
    covers the first ROUND_ENTRY metres of the path into the junction (where it meets the
    ring's traffic), so that the ego may stop on the ring beyond it, as in a queue."""
    from shapely.geometry import Polygon

    net = read_net(net_file)
    line, widths = lane_chain(net_file, edges, "right")
    path = LineString(line)
    half = 0.5 * max(widths) + CORRIDOR
    ring = {n for r in net.getRoundabouts() for n in r.getNodes()}  # node ids
    out = []
    for e in _edges(net, net_file, edges)[:-1]:
        node = e.getToNode()
        shape = node.getShape()
        if len(shape) < 3:
            continue
        junction = Polygon([(x, y) for x, y, *_ in shape]).buffer(0)
        inside = path.intersection(junction)
        if inside.is_empty:
            continue
        u0 = min(path.project(Point(p)) for p in _coords(inside))
        u1 = max(path.project(Point(p)) for p in _coords(inside))
        if node.getID() in ring:  # a roundabout's: its entry, not the ring round to the next
            u1 = min(u1, u0 + ROUND_ENTRY)
        area = substring(path, u0, u1).buffer(half, cap_style="flat").intersection(junction)
        if area.is_empty or area.area < 1e-6:
            continue
        out.append([(float(x), float(y)) for x, y in area.convex_hull.exterior.coords[:-1]])
    return out


def _coords(geom) -> list[tuple[float, float]]:  # noqa: ANN001  (a shapely geometry)
    """Every vertex of a (multi-part) geometry."""
    parts = getattr(geom, "geoms", [geom])
    return [c for g in parts for c in g.coords]


def route_junctions(net_file: Path, edges: list[str]) -> list[list[tuple[float, float]]]:
    """The shapes of the junctions the route passes through (between consecutive edges):
    where the ego must not come to a stop. Junctions without a shape are left out."""
    net = read_net(net_file)
    out = []
    for e in _edges(net, net_file, edges)[:-1]:
        shape = e.getToNode().getShape()
        if len(shape) >= 3:
            out.append([(float(x), float(y)) for x, y, *_ in shape])
    return out


MAJOR = ("M", "G", "O")  # link states with priority: major, green major, off-blinking


def priority_junctions(net_file: Path, edges: list[str]) -> frozenset[str]:
    """The junctions the route passes through on a link with priority (its connection's
    state major or green): there the vehicles on minor links must yield to the ego."""
    net = read_net(net_file)
    es = _edges(net, net_file, edges)
    out = set()
    for a, b in zip(es, es[1:]):
        conns = a.getConnections(b)
        if conns and all(c.getState() in MAJOR for c in conns):
            out.add(a.getToNode().getID())
    return frozenset(out)


def fitted_LD(lane_width: float, vehicle_width: float = 1.8) -> float:
    """The safety distance LD [m] for a route whose narrowest lane is ``lane_width`` wide:
    what an ego of ``vehicle_width`` at the lane's centre keeps to the lane's edges, less
    0.2 m of play (the law's overshoot as it turns into a lane, the localisation error), in
    [0.2, 1.0] (the paper's 1 m where lanes allow it), rounded down to 5 cm. With 3.2 m
    lanes: 0.5 m; LD = 1 m there would put a lane change to the leftmost lane, and a car
    parked in the next lane, inside every prediction."""
    import math

    if not math.isfinite(lane_width):
        return 1.0
    ld = min(1.0, max(0.2, 0.5 * (lane_width - vehicle_width) - 0.2))
    return math.floor(ld * 20.0 + 1e-9) / 20.0


def route_lane_width(net_file: Path, edges: list[str]) -> float:
    """The narrowest lane of the route's edges [m] (inf without lanes)."""
    net = read_net(net_file)
    widths = [ln.getWidth() for e in _edges(net, net_file, edges) for ln in e.getLanes()]
    return min(widths, default=float("inf"))


LANE_KEEP = 10.0  # m before an edge's end where only a lane that leads on along the route counts


def lane_offsets(net_file: Path, edges: list[str], points: list[tuple[float, float]]
                 ) -> list[tuple[float, float]]:
    """Per waypoint, how far [m] the centres of the adjacent lanes of its direction lie to its
    left and right (0: none): the lanes a verified lane change may move it to. A waypoint is
    on the lane of the route's edges nearest it (none within half its width: in a junction,
    (0, 0)); a neighbour lane counts where passenger cars may use it and, in the last
    LANE_KEEP metres of an edge, only if it connects to the route's next edge."""
    net = read_net(net_file)
    es = _edges(net, net_file, edges)
    lanes = [(k, ln, LineString(ln.getShape())) for k, e in enumerate(es) for ln in e.getLanes()]
    out: list[tuple[float, float]] = []
    for x, y in points:
        p = Point(x, y)
        k, ln, line = min(lanes, key=lambda t: t[2].distance(p))
        s = line.project(p)
        if line.distance(p) > 0.5 * ln.getWidth() + 0.05 or not 0.0 < s < line.length:
            out.append((0.0, 0.0))  # in a junction (past the lane's end)
            continue
        e, i = es[k], ln.getIndex()
        near_end = k + 1 < len(es) and line.length - s < LANE_KEEP
        a, b = line.interpolate(max(0.0, s - 0.5)), line.interpolate(min(line.length, s + 0.5))
        left = right = 0.0
        for j in (i - 1, i + 1):
            if not 0 <= j < e.getLaneNumber():
                continue
            nb = e.getLane(j)
            if not nb.allows("passenger") or (near_end and not any(
                    c.getTo() == es[k + 1] for c in nb.getOutgoing())):
                continue
            nl = LineString(nb.getShape())
            q = nl.interpolate(nl.project(p))
            side = (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)  # > 0: on the left
            if side > 0:
                left = float(q.distance(p))
            else:
                right = float(q.distance(p))
        out.append((left, right))
    return out
