"""The exact contact judge: each sample, the ego's footprint (its rectangle at its true pose)
against the footprint of every obstacle the world reports, on any lane and inside
junctions. An overlap is a contact, whatever the world says: SUMO judges a vehicle by a
strip along the lane it was put on, so it can miss a car that drives through an ego
standing across a junction, and the scenario world reports no collisions at all.

It sits outside the controller (nothing here feeds back into the FMU), and it is plain
Python and shapely, not the C core's geometry, so that the judge does not share the ego's
code."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .. import road
from ..scenario import Vehicle
from ..traffic import Obstacle


@dataclass(frozen=True)
class Contact:
    """One obstacle whose footprint overlaps the ego's."""

    other: str  # the world's id of the obstacle
    area: float  # overlap [m^2] (0: the outlines touch)
    pose: tuple[float, float, float]  # the obstacle's centre and heading [m, m, rad]


class ContactJudge:
    """The ego's footprint against the obstacles' footprints, sample by sample."""

    def __init__(self, vehicle: Vehicle):
        self.vehicle = vehicle
        self.length, self.width, self.rear = vehicle.length, vehicle.width, vehicle.rear_overhang
        # the farthest footprint point from the rear-axle reference point
        self.reach = math.hypot(max(self.rear, self.length - self.rear), 0.5 * self.width)

    def contacts(self, pose: Sequence[float], obstacles: list[Obstacle]) -> list[Contact]:
        """The obstacles whose footprint overlaps the ego's at ``pose`` (rear axle x, y,
        heading). An obstacle farther than the two footprints' circumradii is skipped, and
        one the separating-axis test parts from the ego (two rectangles meet unless one of
        their four edge directions separates them); shapely measures the overlap of the
        rest."""
        x, y, th = pose[0], pose[1], pose[2]
        ego_c = None
        out = []
        for o in obstacles:
            if math.hypot(o.x - x, o.y - y) > self.reach + 0.5 * math.hypot(o.length, o.width):
                continue
            if ego_c is None:
                back = self.rear
                ego_c = _corners(x, y, th, -back, self.length - back, self.width)
            other_c = _corners(o.x, o.y, o.theta, -0.5 * o.length, 0.5 * o.length, o.width)
            if _separated(ego_c, other_c, th) or _separated(other_c, ego_c, o.theta):
                continue
            ego = road.footprint(self.vehicle, x, y, th)
            other = road.rectangle(o.x, o.y, o.theta, o.length, o.width)
            if ego.intersects(other):
                out.append(Contact(o.id, float(f"{ego.intersection(other).area:.3g}"),
                                   (o.x, o.y, o.theta)))
        return out


def _corners(x: float, y: float, th: float, u0: float, u1: float, w: float
             ) -> list[tuple[float, float]]:
    """A rectangle's corners: from u0 to u1 along heading th from (x, y), w wide."""
    c, s, h = math.cos(th), math.sin(th), 0.5 * w
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in
            ((u0, -h), (u1, -h), (u1, h), (u0, h))]


def _separated(a: list[tuple[float, float]], b: list[tuple[float, float]], th: float) -> bool:
    """Whether an edge direction of rectangle a (heading th) separates b from it, with a
    hair of slack (touching is left to shapely)."""
    for ax, ay in ((math.cos(th), math.sin(th)), (-math.sin(th), math.cos(th))):
        pa = [px * ax + py * ay for px, py in a]
        pb = [px * ax + py * ay for px, py in b]
        if max(pa) < min(pb) - 1e-9 or max(pb) < min(pa) - 1e-9:
            return True
    return False
