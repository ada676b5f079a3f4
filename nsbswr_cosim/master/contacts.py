"""The exact contact judge: each sample, the ego's footprint (its rectangle at its true pose)
against the footprint of every obstacle the world reports, on any lane and inside
junctions. An overlap is a contact, whatever the world says: SUMO judges a vehicle by a
strip along the lane it was put on, so it can miss a car that drives through an ego
standing across a junction, and the scenario world reports no collisions at all.

It sits outside the controller (nothing here feeds back into the FMU), and it uses
shapely, not the C core's geometry, so that the judge does not share the ego's code."""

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
        self.length, self.width, self.rear = vehicle.length, vehicle.width, vehicle.rear_overhang
        # the farthest footprint point from the rear-axle reference point
        self.reach = math.hypot(max(self.rear, self.length - self.rear), 0.5 * self.width)

    def contacts(self, pose: Sequence[float], obstacles: list[Obstacle]) -> list[Contact]:
        """The obstacles whose footprint overlaps the ego's at ``pose`` (rear axle x, y,
        heading). An obstacle farther than the two footprints' circumradii is skipped:
        its footprint cannot reach the ego's."""
        x, y, th = pose[0], pose[1], pose[2]
        ego = None
        out = []
        for o in obstacles:
            if math.hypot(o.x - x, o.y - y) > self.reach + 0.5 * math.hypot(o.length, o.width):
                continue
            if ego is None:
                ego = road.rectangle(x, y, th, self.length, self.width, back=self.rear)
            other = road.rectangle(o.x, o.y, o.theta, o.length, o.width)
            if ego.intersects(other):
                out.append(Contact(o.id, float(f"{ego.intersection(other).area:.3g}"),
                                   (o.x, o.y, o.theta)))
        return out
