"""A moving obstacle's occupancy (nsb_occupancy, the FMU's own rectangle) holds its
footprint on every path it may drive: sampled speed profiles within |acceleration| <= a_max
that do not reverse, and sampled paths whose curvature stays within [kappa_lo, kappa_hi]
(integrated exactly, arc by arc). Straight occupancy misses turning cars: the check has
teeth."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from nsbswr_cosim import core, road


def _drive(rng: np.random.Generator, o: tuple, a_max: float, T: float, n: int = 400):
    """One sampled drive: times and poses (x, y, heading) of the footprint centre."""
    x, y, th, _, _, v0, klo, khi = o
    dt = T / n
    ts, poses = [0.0], [(x, y, th)]
    v = v0
    acc = rng.uniform(-a_max, a_max)
    kappa = rng.uniform(klo, khi)
    for i in range(n):
        if rng.random() < 0.05:
            acc = rng.choice([-a_max, a_max, rng.uniform(-a_max, a_max)])
        if rng.random() < 0.05:
            kappa = rng.choice([klo, khi, rng.uniform(klo, khi)])
        v1 = max(0.0, v + acc * dt)
        ds = 0.5 * (v + v1) * dt  # exact for the clamped linear speed (to within a stop)
        if v + acc * dt < 0.0:
            ds = 0.5 * v * (v / -acc) if acc < 0 else 0.0
        if abs(kappa) < 1e-12:
            x, y = x + ds * math.cos(th), y + ds * math.sin(th)
        else:  # an arc of curvature kappa, exactly
            nth = th + kappa * ds
            x += (math.sin(nth) - math.sin(th)) / kappa
            y -= (math.cos(nth) - math.cos(th)) / kappa
            th = nth
        v = v1
        ts.append((i + 1) * dt)
        poses.append((x, y, th))
    return np.array(ts), poses


def _beyond(rect: np.ndarray, pts: np.ndarray) -> float:
    """How far the points lie outside a counter-clockwise convex polygon [m] (<= 0: in)."""
    worst = -math.inf
    for i in range(len(rect)):
        a, b = rect[i], rect[(i + 1) % len(rect)]
        n = np.array([b[1] - a[1], a[0] - b[0]]) / math.hypot(*(b - a))  # outward normal
        worst = max(worst, float(np.max((pts - a) @ n)))
    return worst


def _outside(o: tuple, a_max: float, T: float, rng: np.random.Generator, blocks: int,
             straight: bool = False) -> float:
    """The furthest a sampled footprint corner lies outside its block's occupancy [m]."""
    ts, poses = _drive(rng, o, a_max, T)
    oo = (*o[:6], 0.0, 0.0) if straight else o
    worst = -math.inf
    for k in range(blocks):
        t0, t1 = k * T / blocks, (k + 1) * T / blocks
        rect = core.occupancy(oo, t0, t1, a_max, 0.0)
        assert Polygon(rect).is_valid and Polygon(rect).exterior.is_ccw
        for t, (x, y, th) in zip(ts, poses):
            if t0 <= t <= t1:
                corners = road.rectangle_corners(x, y, np.float64(th), o[3], o[4])
                worst = max(worst, _beyond(rect, corners))
    return worst


def test_occupancy_holds_every_sampled_drive() -> None:
    rng = np.random.default_rng(20261220)
    for _ in range(300):
        klo, khi = sorted(rng.choice([0.0, rng.uniform(-0.25, 0.25)], size=2)
                          if rng.random() < 0.5 else rng.uniform(-0.25, 0.25, size=2))
        o = (rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-math.pi, math.pi),
             rng.uniform(3.0, 12.0), rng.uniform(1.5, 2.6), rng.uniform(0.0, 15.0), klo, khi)
        a_max = rng.uniform(0.0, 4.0)
        T = rng.uniform(0.5, 6.0)
        assert _outside(o, a_max, T, rng, blocks=int(rng.integers(1, 8))) <= 1e-9, o


def test_straight_occupancy_misses_a_turning_car() -> None:
    """The same drives against the occupancy that ignores the curvature bounds: the cars
    that turn leave it (the test above would fail without the bounds)."""
    rng = np.random.default_rng(7)
    o = (0.0, 0.0, 0.3, 4.5, 1.8, 8.0, 0.0, 0.15)  # a car that may turn left, R >= 6.7 m
    missed = sum(_outside(o, 2.0, 3.0, rng, blocks=6, straight=True) > 1e-3
                 for _ in range(20))
    assert missed >= 10
    assert all(_outside(o, 2.0, 3.0, rng, blocks=6) <= 1e-9 for _ in range(20))


def test_straight_bounds_give_the_swept_footprint() -> None:
    """kappa 0, 0 is the footprint swept along the heading: its area is exact."""
    r = Polygon(core.occupancy((0.0, 0.0, 0.0, 4.0, 2.0, 5.0, 0.0, 0.0), 1.0, 2.0, 1.0))
    s0, s1 = 5.0 - 0.5, 10.0 + 2.0
    assert math.isclose(r.area, (s1 - s0 + 4.0) * 2.0, rel_tol=1e-12)


def test_one_way_turn_holds_its_drives_and_drops_the_straight_path() -> None:
    """A car on a left curve (curvature within [0.015, 0.025], so it turns less than pi/2
    in the time): its sampled drives stay inside, and the occupancy no longer holds the
    straight-on path off the curve (it is smaller than the one widened to hold 0)."""
    rng = np.random.default_rng(11)
    for _ in range(60):
        o = (rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-math.pi, math.pi), 4.5,
             1.8, rng.uniform(5.0, 15.0), 0.015, 0.025)
        assert _outside(o, 2.0, 3.0, rng, blocks=6) <= 1e-9, o
        mirrored = (*o[:6], -0.025, -0.015)
        assert _outside(mirrored, 2.0, 3.0, rng, blocks=6) <= 1e-9, mirrored
    o = (0.0, 0.0, 0.0, 4.5, 1.8, 14.0, 0.015, 0.025)
    one_way = Polygon(core.occupancy(o, 2.0, 2.5, 2.0))
    widened = Polygon(core.occupancy((*o[:6], 0.0, 0.025), 2.0, 2.5, 2.0))
    assert one_way.area < 0.8 * widened.area
    straight_on = road.rectangle(14.0 * 2.25, 0.0, 0.0, 4.5, 1.8)  # had it not turned
    assert not one_way.contains(straight_on)
