"""Road geometry of a scenario's ``[road]`` table: centreline, borders, LD lines (shapely).

Used without SUMO (the SUMO adapter reads the same geometry from the network). The
pieces are integrated exactly: straights and circular arcs sampled every ``step`` metres
along the centreline, borders offset along the exact normal.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from shapely.geometry import LineString, Polygon

if TYPE_CHECKING:  # the scenario's types, for annotations only: no import cycle
    from .scenario import Obstacle, Road, Vehicle



@dataclass(frozen=True)
class RoadGeometry:
    """Polylines as (N, 2) arrays: centre, left and right borders, and the LD lines."""

    centre: np.ndarray
    left: np.ndarray
    right: np.ndarray
    left_LD: np.ndarray
    right_LD: np.ndarray

    @property
    def area(self) -> Polygon:
        """The drivable carriageway."""
        return Polygon(np.vstack([self.left, self.right[::-1]]))

    @property
    def safe_area(self) -> Polygon:
        """The carriageway shrunk by LD on both sides."""
        return Polygon(np.vstack([self.left_LD, self.right_LD[::-1]]))


def _walk(road: Road, samples: Callable[[Any], int]) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 2) and headings (N,) along the pieces, each piece cut into samples(piece)
    equal parts (straights along their length, arcs by equal angles)."""
    x, y, h = road.start.x, road.start.y, road.start.theta
    pts, hs = [(x, y)], [h]
    for p in road.pieces:
        n = samples(p)
        if p.type == "straight":
            for k in range(1, n + 1):
                s = p.length * k / n
                pts.append((x + s * math.cos(h), y + s * math.sin(h)))
                hs.append(h)
            x, y = pts[-1]
        else:
            sign = 1.0 if p.angle > 0 else -1.0
            cx, cy = x - sign * p.radius * math.sin(h), y + sign * p.radius * math.cos(h)
            for k in range(1, n + 1):
                hk = h + p.angle * k / n
                pts.append((cx + sign * p.radius * math.sin(hk),
                            cy - sign * p.radius * math.cos(hk)))
                hs.append(hk)
            x, y = pts[-1]
            h += p.angle
    return np.array(pts), np.array(hs)


def centreline(road: Road, step: float = 0.25, sample_straights: bool = True
               ) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 2) and headings (N,) of the centreline every ``step`` metres (straights by
    their end points alone when not sample_straights: the same polyline, fewer vertices)."""
    def samples(p: Any) -> int:
        if p.type == "straight" and not sample_straights:
            return 1
        return max(1, math.ceil(p.length / step))

    return _walk(road, samples)


def edge_shape(road: Road, sagitta: float = 0.005) -> np.ndarray:
    """The fewest centreline points (N, 2) whose chords stay within ``sagitta`` of every
    lane border: a straight by its end point, an arc by equal angles small enough for its
    outer border. This is the SUMO edge shape of a scenario with ``[road]`` pieces: each
    moveToXY of the ego costs time in proportion to the lane's shape points (a 0.5 m
    sampling of two_bends, 173 points, made it twice as expensive as these 62)."""
    def samples(p: Any) -> int:
        if p.type == "straight":
            return 1
        step = 2.0 * math.acos(1.0 - sagitta / (p.radius + road.half_width))
        return max(1, math.ceil(abs(p.angle) / step))

    return _walk(road, samples)[0]


def geometry(road: Road, step: float = 0.25, sample_straights: bool = True) -> RoadGeometry:
    """Centreline, borders at +-half width and LD lines of a road (see centreline)."""
    c, h = centreline(road, step, sample_straights)
    nrm = np.column_stack([-np.sin(h), np.cos(h)])  # left normal
    hw = road.half_width
    return RoadGeometry(c, c + hw * nrm, c - hw * nrm, c + (hw - road.LD) * nrm,
                        c - (hw - road.LD) * nrm)


def rectangle_corners(cx: Any, cy: Any, heading: Any, length: float, width: float,
                      back: float | None = None) -> np.ndarray:
    """Corners (..., 4, 2), counter-clockwise, of rectangles of ``length`` x ``width`` at
    reference points (cx, cy) and headings (scalars or arrays of one shape); ``back`` is
    the distance from the reference point to the rear edge (None: the centre)."""
    b = 0.5 * length if back is None else back
    f = length - b
    hw = 0.5 * width
    u = np.array([-b, f, f, -b])
    v = np.array([-hw, -hw, hw, hw])
    c, s = np.cos(heading)[..., None], np.sin(heading)[..., None]
    x = np.asarray(cx, dtype=float)[..., None] + c * u - s * v
    y = np.asarray(cy, dtype=float)[..., None] + s * u + c * v
    return np.stack([x, y], axis=-1)


def rectangle(cx: float, cy: float, heading: float, length: float, width: float,
              back: float | None = None) -> Polygon:
    """A rectangle of ``length`` x ``width`` at heading; ``back`` is the distance from the
    reference point (cx, cy) to the rear edge (None: the reference point is the centre)."""
    return Polygon(rectangle_corners(cx, cy, np.float64(heading), length, width, back))


def footprint(v: Vehicle, x: float, y: float, theta: float) -> Polygon:
    """The vehicle rectangle at a rear-axle pose."""
    return rectangle(x, y, theta, v.length, v.width, back=v.rear_overhang)


def obstacle_polygon(o: Obstacle) -> Polygon:
    return rectangle(o.x, o.y, o.heading, o.length, o.width)


def clearance(poly: Polygon, geom: RoadGeometry) -> float:
    """Smallest distance from a polygon to either road border [m] (negative when outside)."""
    d = min(poly.distance(LineString(geom.left)), poly.distance(LineString(geom.right)))
    return d if geom.area.contains(poly) else -d


class Windows:
    """The boundary windows of one polyline (see :func:`window`), each built once.

    A window spans the polyline from ``back`` metres behind to ``ahead`` metres in front of
    the point nearest the ego (its projection, not the nearest vertex: on a long straight
    segment the nearest vertex can be tens of metres away). Windows are kept by that point's
    arc length in steps of ``quantum`` metres and each covers its whole step, so the ego
    driving along a segment reuses one window for several updates. The arc lengths are
    computed once per polyline."""

    def __init__(self, line: np.ndarray, inward: float = 0.0, n: int = 32, back: float = 10.0,
                 ahead: float = 60.0, quantum: float = 1.0):
        self.line = np.asarray(line, dtype=float)
        self.inward, self.n, self.back, self.ahead = inward, n, back, ahead
        self.quantum = quantum
        self._poly = None  # fewer than 2 points: no window
        if len(self.line) >= 2:
            from .core import Polyline

            self._poly = Polyline(self.line)
        self._built: dict[int, np.ndarray] = {}

    def arc(self, points: np.ndarray) -> np.ndarray:
        """Arc length of the polyline point nearest each of points (N, 2): the projection on
        the nearest segment (the C core's geometry; GEOS's line_locate_point gives the same)."""
        return self._poly.locate(points)

    def nearest(self, x: float, y: float) -> int:
        """The window key of (x, y): its projection's arc length in quanta (-1: fewer than 2
        points, no window)."""
        if self._poly is None:
            return -1
        return int(self.arc(np.array([[x, y]]))[0] // self.quantum)

    def span(self, i: int) -> tuple[float, float]:
        """Arc-length range [lo, hi] the window of key i covers (every ego projection in
        [i, i + 1) quanta sees back metres behind and ahead metres in front)."""
        if i < 0:
            return (0.0, -1.0)
        return (max(0.0, i * self.quantum - self.back),
                min(self._poly.s[-1], (i + 1) * self.quantum + self.ahead))

    def covers(self, points: np.ndarray, i: int) -> bool:
        """Whether the window of key i reaches every part of the polyline nearest one of the
        points (a reachable-space hull): beyond its ends the FMU's border is an
        extrapolation, so a hull reaching past them is not checked against the real one."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(pts) == 0 or self._poly is None:
            return True
        lo, hi = self.span(i)
        s = self.arc(pts)
        return bool(np.all((s >= lo - 1e-9) & (s <= hi + 1e-9)))

    def at(self, i: int) -> np.ndarray:
        """The window of key i (see nearest; empty for i = -1)."""
        w = self._built.get(i)
        if w is None:
            w = self._built[i] = self._build(i)
        return w

    def _build(self, i: int) -> np.ndarray:
        if i < 0:
            return np.zeros((0, 2))
        lo, hi = self.span(i)
        return self._poly.window(lo, hi, self.n, self.inward)


def window(line: np.ndarray, x: float, y: float, back: float = 10.0, ahead: float = 60.0,
           n: int = 32, inward: float = 0.0) -> np.ndarray:
    """The part of a polyline from ``back`` metres behind to ``ahead`` metres in front of
    its point nearest (x, y) (to the metre, see :class:`Windows`), resampled to at most n
    points (for the FMU's boundary slots). With ``inward`` = +1 (-1) the resampled polyline
    is then shifted to its left (right) by the largest distance of the original points from
    their chords (at least their distance from it), so that the forbidden side it bounds
    still contains the original one (chords of a bend otherwise cut into it). Empty when the
    polyline has fewer than 2 points. (The master keeps a :class:`Windows` per border.)"""
    ws = Windows(line, inward, n, back, ahead)
    return ws.at(ws.nearest(x, y))
