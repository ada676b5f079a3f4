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
    bound); ``turn_lo``, ``turn_hi`` [rad], how far its heading may turn right and left from
    now along its path (its lanes ahead turn it no further; 0, 0: not given); ``path``, the
    centre line of the lanes it may use ahead, from its footprint centre on (at most 12
    points; empty: none), its centre within ``lat`` [m] of it now and ``lat_max`` at the
    most, its heading within ``head`` [rad] of the path's (its occupancy then follows the
    path)."""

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
    turn_lo: float = 0.0
    turn_hi: float = 0.0
    lat: float = 0.0
    lat_max: float = 0.0
    head: float = 0.0  # rad: how far its heading may stray from its path's
    path: tuple[tuple[float, float], ...] = ()
    lane: str = ""  # the world's lane it is on (SUMO's lane id; empty: not known)
