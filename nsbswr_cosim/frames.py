"""The only unit and frame conversions between SUMO and the method's conventions.

SUMO: a vehicle's position is the centre of its front bumper; its angle is navigational,
degrees clockwise from north (+y). Here: the ego pose is the rear-axle midpoint with the
heading in radians counter-clockwise from +x; obstacle footprints are given by their
centre. ``front = rear + (length - rear_overhang)`` along the heading.
"""

from __future__ import annotations

import math


def sumo_angle(theta: float) -> float:
    """Heading [rad, CCW from +x] -> SUMO angle [deg, clockwise from north] in [0, 360)."""
    return (90.0 - math.degrees(theta)) % 360.0


def heading(sumo_angle_deg: float) -> float:
    """SUMO angle [deg, clockwise from north] -> heading [rad, CCW from +x] in (-pi, pi]."""
    return math.remainder(math.radians(90.0 - sumo_angle_deg), 2.0 * math.pi)


def front_from_rear(x: float, y: float, theta: float, length: float,
                    rear_overhang: float) -> tuple[float, float]:
    """Front-bumper centre of a vehicle whose rear-axle midpoint is (x, y)."""
    a = length - rear_overhang
    return x + a * math.cos(theta), y + a * math.sin(theta)


def rear_from_front(x: float, y: float, theta: float, length: float,
                    rear_overhang: float) -> tuple[float, float]:
    """Rear-axle midpoint of a vehicle whose front-bumper centre is (x, y)."""
    a = length - rear_overhang
    return x - a * math.cos(theta), y - a * math.sin(theta)


def centre_from_front(x: float, y: float, theta: float, length: float) -> tuple[float, float]:
    """Footprint centre of a vehicle whose front-bumper centre is (x, y)."""
    return x - 0.5 * length * math.cos(theta), y - 0.5 * length * math.sin(theta)


def front_from_centre(x: float, y: float, theta: float, length: float) -> tuple[float, float]:
    return x + 0.5 * length * math.cos(theta), y + 0.5 * length * math.sin(theta)
