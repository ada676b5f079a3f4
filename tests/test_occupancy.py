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
    x, y, th, _, _, v0, klo, khi = o[:8]
    t_lo, t_hi = (o[9], o[10]) if len(o) > 9 and (o[9] or o[10]) else (-math.inf, math.inf)
    th0 = th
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
        k_now = kappa
        dev = th - th0
        if dev + k_now * ds > t_hi or dev + k_now * ds < t_lo:  # its lanes turn it no further
            k_now = (min(max(dev + k_now * ds, t_lo), t_hi) - dev) / ds if ds > 0 else 0.0
        if abs(k_now) < 1e-12:
            x, y = x + ds * math.cos(th), y + ds * math.sin(th)
        else:  # an arc of curvature k_now, exactly
            nth = th + k_now * ds
            x += (math.sin(nth) - math.sin(th)) / k_now
            y -= (math.cos(nth) - math.cos(th)) / k_now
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
    """kappa 0, 0 is the footprint swept along the heading: its area is exact (braking at up
    to 9 m/s^2, an emergency stop, accelerating at up to a_max)."""
    r = Polygon(core.occupancy((0.0, 0.0, 0.0, 4.0, 2.0, 5.0, 0.0, 0.0), 1.0, 2.0, 1.0))
    s0, s1 = 5.0 ** 2 / (2 * 9.0) - 0.005, 10.0 + 2.0  # it may have stopped by t0 = 1 s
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
    assert one_way.area < 0.95 * widened.area  # (the braking spread is the same in both)


def _arc(R: float, s: np.ndarray) -> np.ndarray:
    """Points of a left curve of radius R from the origin, heading +x, at arc lengths s."""
    return np.c_[R * np.sin(s / R), R * (1.0 - np.cos(s / R))]


def test_lane_model_follows_the_curve_and_drops_the_straight_path() -> None:
    """A car on a lane curving left (R = 50 m), its path given: every sampled drive along
    the lane (its centre within lat of the centre line, its heading the lane's) stays in
    the union of its rectangles, and the straight-on path off the curve does not."""
    from shapely import union_all

    R, v, lat = 50.0, 14.0, 0.4
    path = [tuple(p) for p in _arc(R, np.linspace(0.0, 80.0, 12))]
    o = (0.0, 0.0, 0.0, 4.5, 1.8, v, 0.0, 1.0 / R, 0.0, 0.0, 0.0, lat, lat, 0.35)
    rng = np.random.default_rng(5)
    for t0, t1 in ((0.0, 0.5), (1.0, 1.5), (2.0, 2.5), (3.0, 3.5)):
        occ = union_all([Polygon(p) for p in core.occupancy_pieces(o, t0, t1, 2.0,
                                                                   path=path)])
        for _ in range(40):
            t = rng.uniform(t0, t1)
            a = rng.uniform(-9.0, 2.0)
            s = v * v / (2 * -a) if a < 0 and t > v / -a else v * t + 0.5 * a * t * t
            d = rng.uniform(-lat, lat)  # its offset from the centre line (left +)
            x, y = _arc(R - d, np.array([s * (R - d) / R]))[0] if d < R else (0.0, 0.0)
            th = s / R + rng.uniform(-0.3, 0.3)
            fp = road.rectangle(x, y, th, 4.5, 1.8)
            assert occ.buffer(1e-9).contains(fp), (t0, t, s, d)
    occ = union_all([Polygon(p) for p in core.occupancy_pieces(o, 2.0, 2.5, 2.0, path=path)])
    straight_on = road.rectangle(v * 2.25, 0.0, 0.0, 4.5, 1.8)  # had it not turned
    assert not occ.intersects(straight_on)
    assert occ.area < 0.5 * Polygon(core.occupancy(o[:8], 2.0, 2.5, 2.0)).area


def test_turn_bounds_hold_every_drive_that_keeps_to_them_and_shrink_the_occupancy() -> None:
    """Drives whose heading also stays within turn bounds (a car on a roundabout's ring:
    its lanes turn it left by up to 1.5 rad, right by 0.15 at most) stay inside; and the
    occupancy with the bounds is smaller than without, on the side they cut."""
    rng = np.random.default_rng(20261224)
    for _ in range(300):
        klo, khi = sorted(rng.uniform(-0.25, 0.25, size=2))
        klo, khi = min(klo, 0.0), max(khi, 0.0)
        t_lo, t_hi = -rng.uniform(0.01, math.pi), rng.uniform(0.01, math.pi)
        o = (rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-math.pi, math.pi),
             rng.uniform(3.0, 12.0), rng.uniform(1.5, 2.6), rng.uniform(0.0, 15.0), klo, khi,
             0.0, t_lo, t_hi)
        a_max = rng.uniform(0.0, 4.0)
        T = rng.uniform(0.5, 6.0)
        assert _outside(o, a_max, T, rng, blocks=int(rng.integers(1, 8))) <= 1e-9, o
    ring = (0.0, 0.0, 0.0, 4.5, 1.8, 8.0, -0.083, 0.076)
    free = Polygon(core.occupancy(ring, 3.0, 3.5, 3.0))
    bounded = Polygon(core.occupancy((*ring, 0.0, -0.15, 1.5), 3.0, 3.5, 3.0))
    assert bounded.area < 0.8 * free.area
    assert free.bounds[1] < bounded.bounds[1] - 2.0  # the right-hand spiral is cut off


def test_lane_model_holds_random_drives_along_random_lanes() -> None:
    """Random lanes (arcs of random curvature joined smoothly, 12 points given), random
    lateral bounds growing at 1 m/s up to lat_max, random speeds: a footprint anywhere the
    model allows (its distance along the lane within the kinematic range, its centre within
    the lateral bound of the centre line, its heading within 0.35 rad of the lane's) lies in
    the union of the rectangles."""
    from shapely import union_all
    from shapely.geometry import LineString

    rng = np.random.default_rng(20261224)
    for case in range(120):
        ks = rng.uniform(-0.06, 0.06, size=4)
        s_fine = np.linspace(0.0, 90.0, 361)
        th = np.cumsum(np.r_[0.0, np.repeat(ks, 90)] * 0.25)[: len(s_fine)]
        xy = np.c_[np.cumsum(np.cos(th)) * 0.25, np.cumsum(np.sin(th)) * 0.25]
        fine = LineString(xy)
        idx = np.linspace(0, len(xy) - 1, 12).astype(int)
        coarse = LineString(xy[idx])
        tol = coarse.hausdorff_distance(fine)
        v, a_max = rng.uniform(1.0, 14.0), rng.uniform(0.5, 3.0)
        lat0 = rng.uniform(0.2, 1.0) + tol
        lat_max = lat0 + rng.choice([0.0, rng.uniform(0.0, 3.0)])
        e = np.diff(xy[idx], axis=0)  # the coarse path's heading error, brute force
        coarse_dir = np.arctan2(e[:, 1], e[:, 0])
        err = max(min(abs(math.remainder(h - c, math.tau)) for c in coarse_dir[
            max(0, k // 33 - 1): k // 33 + 2]) for k, h in enumerate(th[:-1]))
        head = 0.3
        o = (float(xy[0, 0]), float(xy[0, 1]), float(th[0]), 4.5, 1.8, v, -0.06, 0.06, 0.0,
             0.0, 0.0, lat0, lat_max, head + err)
        t0 = rng.uniform(0.0, 3.0)
        t1 = t0 + rng.uniform(0.05, 0.5)
        pieces = core.occupancy_pieces(o, t0, t1, a_max, 0.0, path=[tuple(p) for p in
                                                                    xy[idx]])
        occ = union_all([Polygon(p) for p in pieces]).buffer(1e-9)
        for _ in range(30):
            t = rng.uniform(t0, t1)
            a = rng.uniform(-9.0, a_max)
            s = v * v / (2 * -a) if a < 0 and t > v / -a else v * t + 0.5 * a * t * t
            if s > 85.0:
                continue  # past the lane given: the kinematic model's, checked elsewhere
            lat = min(lat0 + 1.0 * t, max(lat_max, lat0)) - tol
            p = fine.interpolate(s)
            q = fine.interpolate(min(s + 0.25, fine.length))
            hd = math.atan2(q.y - p.y, q.x - p.x)
            d = rng.uniform(-lat, lat)
            x, y = p.x - d * math.sin(hd), p.y + d * math.cos(hd)
            fp = road.rectangle(x, y, hd + rng.uniform(-head, head), 4.5, 1.8)
            assert occ.contains(fp), (case, t, s, d)
