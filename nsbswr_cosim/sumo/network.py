"""Road geometry from a SUMO network (offline, sumolib): the drivable area of the ego's
route and its left and right boundary polylines (the outer borders of the outermost
lanes), as the same RoadGeometry the scenario-only runs use."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
from shapely.geometry import LineString

from ..road import RoadGeometry


class NetworkError(ValueError):
    """The network file or the route does not give a usable road."""


def _offset(shape: list[tuple[float, float]], d: float) -> np.ndarray:
    """A polyline offset by d to the left (d < 0: right), in the polyline's direction."""
    line = LineString(shape)
    off = line.offset_curve(d, join_style="mitre", mitre_limit=5.0)
    pts = np.array(off.coords)
    # shapely keeps the direction for offset_curve; make sure it starts near the start
    if np.hypot(*(pts[0] - shape[0])) > np.hypot(*(pts[-1] - shape[0])):
        pts = pts[::-1]
    return pts


def route_geometry(net_file: Path, edges: list[str], LD: float) -> RoadGeometry:
    """Boundaries of the ego route's edges (concatenated in route order); parsed once per
    net file version (sumolib reads a net in tens of milliseconds)."""
    if not Path(net_file).is_file():
        raise NetworkError(f"{net_file}: network file not found")
    return _route_geometry(str(net_file), Path(net_file).stat().st_mtime_ns, tuple(edges), LD)


@functools.lru_cache(maxsize=8)
def _route_geometry(net_file: str, mtime_ns: int, edges: tuple[str, ...],
                    LD: float) -> RoadGeometry:
    import sumolib

    del mtime_ns  # part of the cache key
    net = sumolib.net.readNet(str(net_file), withInternal=True)
    left, right, centre = [], [], []
    for eid in edges:
        if not net.hasEdge(eid):
            raise NetworkError(f"{net_file}: the route edge {eid!r} is not in the network")
        lanes = net.getEdge(eid).getLanes()
        lo, hi = lanes[0], lanes[-1]  # lane 0 is the rightmost
        right.append(_offset(lo.getShape(), -0.5 * lo.getWidth()))
        left.append(_offset(hi.getShape(), 0.5 * hi.getWidth()))
        c0, c1 = np.array(lo.getShape()), np.array(hi.getShape())
        centre.append(0.5 * (c0 + c1) if len(c0) == len(c1) else c0)
    L, R, C = (np.vstack(x) for x in (left, right, centre))
    return RoadGeometry(C, L, R, _offset(list(map(tuple, L)), -LD) if LD else L,
                        _offset(list(map(tuple, R)), LD) if LD else R)


def lane_points(net_file: Path, lane: str, start: float, end: float, spacing: float,
                offset: float) -> list[tuple[float, float]]:
    """Points along a lane's centre line from ``start`` to ``end`` [m of lane length] every
    ``spacing`` metres, shifted ``offset`` metres to the left of the lane (waypoint
    generation)."""
    import sumolib

    if not Path(net_file).is_file():
        raise NetworkError(f"{net_file}: network file not found")
    net = sumolib.net.readNet(str(net_file), withInternal=True)
    try:
        ln = net.getLane(lane)
    except Exception:
        raise NetworkError(f"{net_file}: no lane {lane!r}") from None
    line = LineString(_offset(ln.getShape(), offset) if offset else ln.getShape())
    end = min(end, line.length)
    n = int(np.floor((end - start) / spacing + 1e-9)) + 1
    return [(p.x, p.y) for p in (line.interpolate(start + i * spacing) for i in range(n))]
