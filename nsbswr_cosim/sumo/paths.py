"""A moving vehicle's path ahead as NSbSWR.fmu's lane model of its occupancy takes it
(``obs[j].px*``, ``py*``, ``lat``): the centre line of its lanes, from its footprint centre
on, in at most OBS_PATH points; the polyline helpers the SUMO session uses to make it."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString

PATH_AHEAD = 80.0  # m of a moving vehicle's lanes ahead given as its path
PATH_SLACK = 0.2  # m: how far a vehicle's centre may stray beyond its offset now
HEAD_SLACK = 0.05  # rad: how far its heading may stray beyond its offset from its lane's
CHANGE_HEAD = 0.3  # rad: and how far more while it changes lanes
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


def chain_line(shapes: list) -> tuple[np.ndarray, np.ndarray]:
    """Lane shapes joined into one centre line (points repeated at the joints dropped), and
    each point's arc length along it."""
    pts: list[tuple[float, float]] = []
    for shape in shapes:
        for p in shape:
            if not pts or math.hypot(p[0] - pts[-1][0], p[1] - pts[-1][1]) > 1e-6:
                pts.append((p[0], p[1]))
    line = np.array(pts, dtype=float)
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
