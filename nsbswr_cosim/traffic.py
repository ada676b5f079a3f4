"""What a world reports of the traffic around the ego (its own module, so that the worlds
and the SUMO session both use it without importing each other)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Obstacle:
    """An obstacle footprint: centre [m], heading [rad], size [m], speed [m/s]; a moving
    one's path curvature bounds [1/m] (its heading turns by between ``kappa_lo`` s and
    ``kappa_hi`` s after s metres; 0, 0: it keeps its heading); ``s_max`` [m], the furthest
    it may travel along its path (the stop line where it must yield to the ego; 0: no
    bound)."""

    id: str
    x: float
    y: float
    theta: float
    length: float
    width: float
    speed: float
    kappa_lo: float = 0.0
    kappa_hi: float = 0.0
    s_max: float = 0.0
