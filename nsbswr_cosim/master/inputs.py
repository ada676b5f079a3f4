"""NSbSWR.fmu's obstacle, road-boundary and junction-box inputs: the nearest obstacles into
the FMU's slots, the boundary windows around the ego and the junction box ahead, each
written only when it changed."""

from __future__ import annotations

import math

import numpy as np

from .. import road
from ..core.geometry import OBS_PATH
from ..fmu import FMU, Channel
from ..road import RoadGeometry
from ..world import Obstacle

NSB_MAX_OBS = 16
NSB_MAX_BND = 32
NSB_MAX_BOX = 32  # vertices of the junction-box input (sizes.h)
BOUNDARY_EVERY = 25  # samples between boundary-window updates (the window reaches 60 m ahead)


class ControllerInputs:
    """The obstacle and road-boundary inputs of NSbSWR.fmu, resolved once."""

    OBS_FIELDS = ("x", "y", "theta", "length", "width", "speed", "kappa_lo", "kappa_hi",
                  "s_max", "turn_lo", "turn_hi", "lat", "lat_max", "head",
                  *[f"p{a}{k}" for a in ("x", "y") for k in range(OBS_PATH)])

    def __init__(self, ctrl: FMU):
        # one channel per slot count in use (only the used slots are written each step)
        self._ctrl = ctrl
        self._obs_real: dict[int, Channel] = {}
        self._obs_int: dict[int, Channel] = {}  # the paths' point counts
        self.obs_valid = ctrl.channel([f"obs[{j}].valid" for j in range(NSB_MAX_OBS)])
        self._last: list[tuple[float, ...]] | None = None
        self.counts = ctrl.channel(["obs.count", "bnd_left.count", "bnd_right.count"])
        self.bnd = ctrl.channel([f"bnd_{side}[{k}].{a}" for side in ("left", "right")
                                 for a in ("x", "y") for k in range(NSB_MAX_BND)])
        self.n_bnd = (0, 0)
        self.n_obs = 0
        self.box_count = ctrl.channel(["box.count"])
        self.box_xy = ctrl.channel([f"box[{k}].{a}" for a in ("x", "y")
                                    for k in range(NSB_MAX_BOX)])
        self._box: int | None = None  # id of the box last written (None: none yet)
        self._geom: RoadGeometry | None = None
        self._windows: tuple[road.Windows, road.Windows] | None = None
        self._bnd_key: tuple[int, ...] | None = None

    def set_obstacles(self, obs: list[Obstacle], x: float, y: float) -> None:
        """Write the used slots with the obstacles nearest (x, y) (nothing when they did not
        change: parked cars)."""
        obs = nearest_obstacles(obs, x, y)
        rows = [(o.x, o.y, o.theta, o.length, o.width, o.speed, o.kappa_lo, o.kappa_hi,
                 o.s_max, o.turn_lo, o.turn_hi, o.lat, o.lat_max, o.head, o.path) for o in obs]
        if rows == self._last:
            return
        n = len(rows)
        if n:
            ch = self._obs_real.get(n)
            if ch is None:
                ch = self._obs_real[n] = self._ctrl.channel(
                    [f"obs[{j}].{f}" for j in range(n) for f in self.OBS_FIELDS])
                self._obs_int[n] = self._ctrl.channel([f"obs[{j}].path_n" for j in range(n)])
            vals: list[float] = []
            for r in rows:
                pts = r[14]
                pad = [0.0] * (OBS_PATH - len(pts))
                vals += [*r[:14], *[p[0] for p in pts], *pad, *[p[1] for p in pts], *pad]
            ch.set(vals)
            self._obs_int[n].set([len(r[14]) for r in rows])
        if self._last is None or len(self._last) != n:
            self.obs_valid.set([j < n for j in range(NSB_MAX_OBS)])
            self.n_obs = n
            self.counts.set([self.n_obs, *self.n_bnd])
        self._last = rows

    def set_boundaries(self, geom: RoadGeometry, x: float, y: float) -> None:
        """Write the boundary windows around (x, y) (nothing when they did not change)."""
        windows = self._windows
        if geom is not self._geom or windows is None:
            self._geom = geom
            windows = self._windows = (road.Windows(geom.left, -1.0, NSB_MAX_BND),
                                       road.Windows(geom.right, 1.0, NSB_MAX_BND))
            self._bnd_key = None
        key = tuple(ws.nearest(x, y) for ws in windows)
        if key == self._bnd_key:
            return
        vals, counts = [], []
        for ws, i in zip(windows, key):
            w = ws.at(i)
            pad = [0.0] * (NSB_MAX_BND - len(w))
            vals += w[:, 0].tolist() + pad + w[:, 1].tolist() + pad
            counts.append(len(w))
        self.bnd.set(vals)
        self.n_bnd = (counts[0], counts[1])
        self.counts.set([self.n_obs, *self.n_bnd])
        self._bnd_key = key

    def set_box(self, box: np.ndarray | None) -> None:
        """Write the junction box (None: none; nothing when it did not change)."""
        key = id(box) if box is not None else 0
        if key == self._box:
            return
        if box is None:
            self.box_count.set([0])
        else:
            pad = [0.0] * (NSB_MAX_BOX - len(box))
            self.box_xy.set(box[:, 0].tolist() + pad + box[:, 1].tolist() + pad)
            self.box_count.set([len(box)])
        self._box = key

    def windows_cover(self, hull: list[list[float]]) -> bool:
        """Whether the boundary windows last written reach every part of the borders nearest
        the hull (True without borders)."""
        if self._windows is None or self._bnd_key is None:
            return True
        return all(ws.covers(np.asarray(hull), i) for ws, i in zip(self._windows, self._bnd_key))


def nearest_obstacles(obs: list[Obstacle], x: float, y: float) -> list[Obstacle]:
    """The obstacles the FMU's NSB_MAX_OBS slots get: all of them, or the nearest to (x, y)
    when there are more (a world need not sort them)."""
    if len(obs) <= NSB_MAX_OBS:
        return obs
    return sorted(obs, key=lambda o: math.hypot(o.x - x, o.y - y))[:NSB_MAX_OBS]


class JunctionAhead:
    """The junction box the FMU gets: of the junctions on the ego's route (in route order),
    the next one the ego has not left yet, as the convex polygon of at most NSB_MAX_BOX
    vertices that encloses SUMO's junction shape. A junction is left once the footprint
    has met it and meets it no more, or once the next one is nearer."""

    def __init__(self, junctions: list[list[tuple[float, float]]], vehicle):  # Vehicle
        from shapely import Polygon, prepare

        from .. import core

        self.boxes = [core.enclosing_hull(np.asarray(j, dtype=float), NSB_MAX_BOX)
                      for j in junctions]
        self.shapes = [Polygon(b) for b in self.boxes]
        for s in self.shapes:
            prepare(s)
        self.vehicle = vehicle
        self.cur, self.inside = 0, False

    def box(self, pose) -> np.ndarray | None:  # pose: x, y, heading
        """The box for the ego at ``pose`` (None: no junction ahead)."""
        if self.cur >= len(self.shapes):
            return None
        fp = road.footprint(self.vehicle, pose[0], pose[1], pose[2])
        while self.cur < len(self.shapes):
            meets = self.shapes[self.cur].intersects(fp)
            nxt = self.cur + 1
            if meets:
                self.inside = True
                break
            if self.inside or (nxt < len(self.shapes) and self.shapes[nxt].distance(fp)
                               < self.shapes[self.cur].distance(fp)):
                self.cur, self.inside = nxt, False  # left it, or it lies behind
                continue
            break
        return self.boxes[self.cur] if self.cur < len(self.boxes) else None
