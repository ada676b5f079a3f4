"""Post-run figures of the driven trajectory: the exact footprints' clearance to the
world's road borders and to every logged obstacle (vectorised shapely over all samples)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .. import road
from ..scenario import Scenario


def footprint_corners(x, y, th, u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Corners (n, 4, 2) of rectangles (corner offsets u along, w across the heading)."""
    c, s_ = np.cos(th)[:, None], np.sin(th)[:, None]
    return np.stack([x[:, None] + c * u - s_ * w, y[:, None] + s_ * u + c * w], axis=2)


def rectangles(x, y, th, u: np.ndarray, w: np.ndarray):
    """Shapely polygons of rectangles (corner offsets u along, w across the heading)."""
    import shapely

    return shapely.polygons(footprint_corners(x, y, th, u, w))


def road_clearance(geom: road.RoadGeometry, corners: np.ndarray, stride: int = 8) -> float:
    """Smallest signed distance of the footprints (corners (n, 4, 2)) to the road borders
    (negative outside), measured exactly only where it can be the minimum. The signed figure
    of a rectangle moves by at most the largest displacement of its corners (a rigid motion
    moves a convex polygon's points most at a vertex, and the figure is continuous through
    the border), so every stride-th footprint is measured and another one needs measuring
    only if that bound from its measured neighbours does not put it above their minimum
    (631 two_bends footprints: 26 -> ~5 ms, the same figure)."""
    import shapely

    borders = shapely.MultiLineString([geom.left, geom.right])
    area = geom.area

    def signed(rows: np.ndarray) -> np.ndarray:
        polys = shapely.polygons(corners[rows])
        d = shapely.distance(polys, borders)
        return np.where(shapely.contains(area, polys), d, -d)

    n = len(corners)
    probe = np.unique(np.append(np.arange(0, n, stride), n - 1))
    s = np.full(n, np.nan)
    s[probe] = signed(probe)
    best = float(np.min(s[probe]))
    # each row's lower bound from the measured row before and after it
    k = np.searchsorted(probe, np.arange(n))
    lower = np.full(n, -np.inf)
    for j in (np.maximum(k - 1, 0), np.minimum(k, len(probe) - 1)):
        shift = np.linalg.norm(corners - corners[probe[j]], axis=2).max(axis=1)
        lower = np.maximum(lower, s[probe[j]] - shift)
    rest = np.flatnonzero(np.isnan(s) & (lower < best))
    return min(best, float(np.min(signed(rest)))) if len(rest) else best


def clearances(scn: Scenario, poses: list[tuple[int, float, float, float]],
                obs_rows: list[tuple[int, float, float, float, float, float]],
                geom: road.RoadGeometry | None = None) -> dict[str, Any]:
    """Post-run figures of the driven trajectory (vectorised shapely over all logged
    footprints; poses are the logged (step, x, y, theta), obs_rows the obstacles.csv rows
    (step, x, y, theta, length, width)): clearance to the world's road borders (SUMO's lanes
    of the route, or the scenario's [road]; negative outside) and to the
    obstacles, each compared at the step it was logged at, so moving traffic counts where it
    was."""
    import shapely

    if not poses:
        return {}
    P = np.array(poses, dtype=float)
    steps, px, py, pth = P[:, 0].astype(np.int64), P[:, 1], P[:, 2], P[:, 3]
    v = scn.vehicle
    corners = footprint_corners(px, py, pth,
                               np.array([-v.rear_overhang, v.length - v.rear_overhang,
                                         v.length - v.rear_overhang, -v.rear_overhang]),
                               np.array([-0.5, -0.5, 0.5, 0.5]) * v.width)
    out: dict[str, Any] = {}
    # the world's road: SUMO's lanes of the route against SUMO, the [road] table without it
    # (a [road] table in a SUMO scenario no longer stands in for SUMO's borders)
    if geom is not None:
        out["min_road_clearance"] = road_clearance(geom, corners)
    if obs_rows:
        rows = np.array(obs_rows, dtype=float)
        ostep = rows[:, 0].astype(np.int64)
        i = np.searchsorted(steps, ostep)
        ok = (i < len(steps)) & (steps[np.minimum(i, len(steps) - 1)] == ostep)
        o, k = rows[ok], i[ok]
        ox, oy, oth, ol, ow = o[:, 1], o[:, 2], o[:, 3], o[:, 4], o[:, 5]
        # only rows that can hold the minimum: a footprint's distance lies within the sum of
        # the two circumradii of the distance between their reference points, each inside
        # its own rectangle, so the smallest reference distance bounds the minimum
        ref = np.hypot(ox - px[k], oy - py[k])
        r_ego = math.hypot(max(v.rear_overhang, v.length - v.rear_overhang), v.width / 2)
        r_obs = 0.5 * np.hypot(ol, ow)
        near = ref - (r_ego + r_obs) <= (ref.min() if len(ref) else 0.0)
        k = k[near]
        half = np.array([-0.5, 0.5, 0.5, -0.5])
        rect = rectangles(ox[near], oy[near], oth[near], half[None, :] * ol[near][:, None],
                           np.array([-0.5, -0.5, 0.5, 0.5])[None, :] * ow[near][:, None])
        if len(rect):
            out["min_obstacle_clearance"] = float(np.min(shapely.distance(
                shapely.polygons(corners[k]), rect)))
    elif scn.obstacles:
        static = shapely.union_all([road.obstacle_polygon(o) for o in scn.obstacles])
        out["min_obstacle_clearance"] = float(np.min(shapely.distance(
            shapely.polygons(corners), static)))
    return {k: (round(val, 4) if isinstance(val, float) and math.isfinite(val) else val)
            for k, val in out.items()}
