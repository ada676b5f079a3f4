"""A moving vehicle's path ahead as NSbSWR.fmu's lane model of its occupancy takes it
(``obs[j].px*``, ``py*``, ``lat``): the centre line of its lanes, from its footprint centre
on, in at most OBS_PATH points; the polyline helpers the SUMO session uses to make it."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString, Point

PATH_AHEAD = 80.0  # m of a moving vehicle's lanes ahead given as its path
PATH_SLACK = 0.2  # m: how far a vehicle's centre may stray beyond its offset now
HEAD_SLACK = 0.05  # rad: how far its heading may stray beyond its offset from its lane's
CHANGE_HEAD = 0.3  # rad: and how far more while it changes lanes
CHANGE_OFFSET = 0.1  # rad: a vehicle this far off its lane's direction changes lanes
OBS_PATH = 12  # points of a path (NSbSWR.fmu's obs[j].px0..11, NSB_OBS_PATH)


def project(line: np.ndarray, cum: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """The arc length along a polyline of the point nearest (x, y), and how far that is."""
    a, d = line[:-1], np.diff(line, axis=0)
    L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    t = np.clip(((x - a[:, 0]) * d[:, 0] + (y - a[:, 1]) * d[:, 1]) / L2, 0.0, 1.0)
    gap = np.hypot(a[:, 0] + t * d[:, 0] - x, a[:, 1] + t * d[:, 1] - y)
    k = int(np.argmin(gap))
    return float(cum[k] + t[k] * math.sqrt(L2[k])), float(gap[k])


def simplified(xs: np.ndarray, ys: np.ndarray, most: int
                ) -> tuple[tuple[tuple[float, float], ...], float]:
    """A polyline in at most ``most`` points (Douglas-Peucker, its first and last points
    kept) and the tolerance that took [m]."""
    line = LineString(np.c_[xs, ys])
    tol = 0.0
    out = line
    for tol in (0.0, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2):
        out = line.simplify(tol) if tol else line
        if len(out.coords) <= most:
            break
    coords = list(out.coords)
    if len(coords) > most:  # still too many: every k-th, the last kept (a coarse path)
        k = math.ceil((len(coords) - 1) / (most - 1))
        coords = coords[::k] + ([coords[-1]] if (len(coords) - 1) % k else [])
        tol = LineString(coords).hausdorff_distance(line)
    return tuple((float(x), float(y)) for x, y in coords), tol


def yield_bound(path, conflicts: list, speed: float, length: float, decel: float,
                lane: str, junction: str, yielding: bool) -> float:  # noqa: ANN001
    """How far a vehicle that must yield to the ego at the junction where the ego has
    priority may go along its path (an s_max): up to where its front would enter the ego's
    junction box, if it can still stop there at ``decel``. It yields on its way there
    (``yielding``: its next link's state) or inside that junction already: SUMO's drivers
    creep past their stop line up to the conflict. 0 (no bound) otherwise, when its path
    meets no box, or when it is too fast to stop short of it."""
    inside = lane.startswith(":") and lane[1:].rsplit("_", 2)[0] == junction
    if not (yielding or inside) or len(path) < 2:
        return 0.0
    line = LineString(path)
    best = math.inf
    for box in conflicts:
        cut = line.intersection(box)
        if not cut.is_empty:
            parts = getattr(cut, "geoms", [cut])
            best = min(best, min(line.project(Point(c)) for g in parts for c in g.coords))
    d = best - 0.5 * length
    if not math.isfinite(best) or d <= 0.0 or speed * speed > 2.0 * decel * d:
        return 0.0
    return d


def chain_line(shapes: list, back: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Lane shapes joined into one centre line (points repeated at the joints dropped),
    reaching ``back`` metres behind its start along its first segment, and each point's arc
    length along it."""
    pts: list[tuple[float, float]] = []
    for shape in shapes:
        for p in shape:
            if not pts or math.hypot(p[0] - pts[-1][0], p[1] - pts[-1][1]) > 1e-6:
                pts.append((p[0], p[1]))
    line = np.array(pts, dtype=float)
    if back > 0.0 and len(line) >= 2:
        d = line[1] - line[0]
        line = np.vstack([line[0] - back * d / max(float(np.hypot(*d)), 1e-12), line])
    return line, np.r_[0.0, np.cumsum(np.hypot(*np.diff(line, axis=0).T))]


def heading_error(fine: np.ndarray, coarse: np.ndarray) -> float:
    """How far [rad] the direction of a polyline's segments strays from that of the segment
    of its simplified version nearest each one's midpoint (the path's own heading error)."""
    d = np.diff(fine, axis=0)
    keep = np.hypot(*d.T) > 1e-9
    if not keep.any() or len(coarse) < 2:
        return 0.0
    mids = 0.5 * (fine[:-1] + fine[1:])[keep]
    dirs = np.arctan2(d[keep, 1], d[keep, 0])
    a, e = coarse[:-1], np.diff(coarse, axis=0)
    L2 = np.maximum(np.einsum("ij,ij->i", e, e), 1e-12)
    t = np.clip(((mids[:, None, 0] - a[None, :, 0]) * e[None, :, 0]
                 + (mids[:, None, 1] - a[None, :, 1]) * e[None, :, 1]) / L2, 0.0, 1.0)
    gap = np.hypot(a[None, :, 0] + t * e[None, :, 0] - mids[:, None, 0],
                   a[None, :, 1] + t * e[None, :, 1] - mids[:, None, 1])
    seg = np.argmin(gap, axis=1)
    cdir = np.arctan2(e[seg, 1], e[seg, 0])
    return float(np.max(np.abs(np.remainder(dirs - cdir + math.pi, 2 * math.pi) - math.pi)))


def stop_line(ls, vid: str, lane: str, links, speed: float, junction: str,  # noqa: ANN001
              states: tuple[str, ...], decel: float) -> float:
    """How far a vehicle on ``lane`` whose next link (of its ``links``) is into ``junction``
    and must yield there (minor, stop, red) may go: to its stop line [m], if it can still
    stop there at decel; else 0 (no bound: in a junction, with priority, or too fast)."""
    if not lane or lane.startswith(":"):
        return 0.0
    if not links or links[0][5] not in states:
        return 0.0
    if ls.edge.getToJunction(ls.lane.getEdgeID(lane)) != junction:
        return 0.0
    dist = ls.lane.getLength(lane) - ls.vehicle.getLanePosition(vid)
    if speed * speed > 2.0 * decel * dist:
        return 0.0
    return max(dist, 1e-3)
