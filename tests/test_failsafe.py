"""The verified fail-safe (fmu/src/policy/failsafe.h) through the C API, and the longitudinal limits
of the FMUs: the braking plan's swept space holds every state its open-loop execution can
reach (sampled at the box's corners and inside, with extreme and random disturbances, and
between samples), it stops where physics says, and it is not verified exactly where an
obstacle or a border lies in the way."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import contains_xy
from shapely.geometry import Polygon

from nsbswr_cosim import core, road

DEG = math.pi / 180.0
LIM = core.CLimits(2.5, 20 * DEG, 10.0)
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
LEFT = np.array([[-20.0, 12.0], [120.0, 12.0]])
RIGHT = np.array([[-20.0, -3.5], [120.0, -3.5]])


def waypoints(*pts: tuple[float, float]):
    wps = core.waypoint_array([(x, y, 0.0, 8.0, 1.0, 15 * DEG) for x, y in pts])
    core.headings(wps)
    return wps


def swept(plan: np.ndarray, start: np.ndarray, w: np.ndarray, sub: int = 4) -> np.ndarray:
    """Footprint corners of one open-loop execution of the plan from start with per-sample
    disturbances w (n, 3), at sub points within every sample (exact arcs)."""
    p = tuple(start)
    corners = []
    for (V, tg), wk in zip(plan, w):
        for _ in range(sub):
            p = core.plant_step(LIM, p, V, math.atan(tg), wk, 0.02 / sub)
            corners.append(road.rectangle_corners(p[0], p[1], p[2], 4.0, 1.8, 0.7))
    return np.array(corners).reshape(-1, 2)


def outside(res, plan: np.ndarray, centre, half, wb, runs: int = 120, seed: int = 3) -> int:
    """Footprint corners of Monte Carlo executions (every fourth run from a corner of the
    box with bang-bang disturbances) outside the fail-safe's hull."""
    rng = np.random.default_rng(seed)
    hull = Polygon([(h.x, h.y) for h in res.hull[: res.hull_n]])
    bad = 0
    for r in range(runs):
        n = len(plan)
        if r % 4 == 0:
            start = np.asarray(centre) + rng.choice([-1.0, 1.0], 3) * half
            w = rng.choice([-1.0, 1.0], (n, 3)) * wb
        else:
            start = np.asarray(centre) + rng.uniform(-1, 1, 3) * half
            w = rng.uniform(-1, 1, (n, 3)) * wb
        c = swept(plan, start, w)
        bad += int((~contains_xy(hull.buffer(1e-9), c[:, 0], c[:, 1])).sum())
    return bad


@pytest.mark.parametrize("target", [(60.0, 0.0), (22.0, 9.0)])
def test_failsafe_hull_holds_every_execution(target) -> None:
    """Straight on and turning: no footprint of 120 executions (corners of the box with
    bang-bang w among them) leaves the swept space; with the disturbance left out of the
    enclosure, footprints do (the check has teeth)."""
    half, wb = np.array([0.1, 0.1, 1.0 * DEG]), np.array([0.1, 0.1, 1.0 * DEG])
    wps = waypoints(target)
    res, plan = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), half, 8.0, b=4.5,
                              w_bound=wb, left=LEFT, right=RIGHT)
    assert res.verified == 1 and len(plan) == res.samples
    if target[1] > 0:
        assert plan[:, 1].max() > 0.05, "the plan steers as the law does"
    assert outside(res, plan, (0.0, 0.0, 0.0), half, wb) == 0
    loose, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), half, 8.0, b=4.5,
                             w_bound=(0.0, 0.0, 0.0), left=LEFT, right=RIGHT)
    assert outside(loose, plan, (0.0, 0.0, 0.0), half, wb) > 0


def test_failsafe_stops_where_physics_says() -> None:
    """From 8 m/s at 4.5 m/s^2 after one sample: 8 dt + the sampled braking distance; a
    parked car just beyond the stop (and the margin) is clear, one just inside is not."""
    wps = waypoints((60.0, 0.0))
    res, plan = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0,
                              b=4.5, margin=0.2)
    dist = 0.02 * plan[:, 0].sum()
    assert dist == pytest.approx(res.dist, rel=1e-9)
    assert 8.0 ** 2 / (2 * 4.5) < dist < 8.0 ** 2 / (2 * 4.5) + 2 * 8.0 * 0.02
    assert np.all(np.diff(plan[:, 0]) < 0) and plan[-1, 0] <= 4.5 * 0.02 + 1e-12
    front = dist + 3.3  # the rear axle's travel plus the overhang ahead of it
    for gap, verified in ((0.25, 1), (0.1, 0)):
        car = (front + gap + 2.25, 0.0, 0.0, 4.5, 1.8, 0.0)
        r, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0, b=4.5,
                             margin=0.2, obstacles=[car])
        assert r.verified == verified, f"car {gap} m past the stop"
        assert r.verified or r.kind == 3


def test_static_margin_widens_the_berth_of_parked_cars_only() -> None:
    """A parked car 0.3 m beyond the stop: clear with the 0.2 m margin, not with a 0.5 m
    static_margin (parked cars get the wider berth), and a static_margin below the margin
    changes nothing. A car 0.3 m beyond the stop but driving away is no static obstacle:
    the berth does not apply to it."""
    wps = waypoints((60.0, 0.0))
    res, plan = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0,
                              b=4.5, margin=0.2)
    front = 0.02 * plan[:, 0].sum() + 3.3
    parked = (front + 0.3 + 2.25, 0.0, 0.0, 4.5, 1.8, 0.0)
    for static_margin, verified in ((0.0, 1), (0.1, 1), (0.25, 1), (0.35, 0), (0.5, 0)):
        r, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0,
                             b=4.5, margin=0.2, obstacles=[parked],
                             static_margin=static_margin)
        assert r.verified == verified, static_margin
    leaving = (front + 0.3 + 2.25, 0.0, 0.0, 4.5, 1.8, 12.0)
    r, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0, b=4.5,
                         margin=0.2, obstacles=[leaving], static_margin=0.5)
    assert r.verified == 1


def test_failsafe_sees_borders_and_moving_cars() -> None:
    """A border cutting across the way is met; a car ahead driving away faster than the ego
    is clear, the same car coming towards it is not (its occupancy over time)."""
    wps = waypoints((60.0, 0.0))
    narrow = np.array([[-20.0, 0.5], [120.0, 0.5]])
    r, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.05, 0.05, 0.0), 8.0, b=4.5,
                         left=narrow, right=RIGHT)
    assert r.verified == 0 and r.kind == 1
    away = (14.0, 0.0, 0.0, 4.5, 1.8, 10.0)
    towards = (30.0, 0.0, math.pi, 4.5, 1.8, 10.0)
    ra, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.05, 0.05, 0.0), 8.0, b=4.5,
                          obs_a_max=1.0, obstacles=[away])
    rt, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.05, 0.05, 0.0), 8.0, b=4.5,
                          obs_a_max=1.0, obstacles=[towards])
    assert ra.verified == 1 and rt.verified == 0 and rt.kind == 3


def test_failsafe_rejects_bad_input() -> None:
    wps = waypoints((60.0, 0.0))
    for kw in ({"b": 0.0}, {"b": 4.5, "margin": -1.0}, {"b": math.inf}):
        with pytest.raises(core.CoreError):
            core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0, **kw)
    with pytest.raises(core.CoreError):  # faster than V_max
        core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 12.0, b=4.5)


def test_vehicle_fmu_follows_the_speed_within_its_limits(vehicle_fmu) -> None:
    """Vehicle.fmu's speed is a state: a jump of the command becomes a ramp of a_max up and
    b_emergency down; its accel output says what it applied; 0 means no limit."""
    from nsbswr_cosim.fmu import FMU

    with FMU(vehicle_fmu, "v") as v:
        v.initialize(0.0, {"a_max": 2.0, "b_emergency": 6.0})
        V = []
        for k in range(300):
            v.set({"V": 8.0 if k < 200 else 0.0, "gamma": 0.0})
            v.do_step(k * 0.02, 0.02)
            out = v.get(["V_applied", "accel"])
            V.append(out["V_applied"])
            assert -6.0 - 1e-9 <= out["accel"] <= 2.0 + 1e-9
        dV = np.diff(V)
        assert V[0] == pytest.approx(0.04) and V[199] == pytest.approx(8.0)
        assert dV.max() == pytest.approx(0.04) and dV.min() == pytest.approx(-0.12)
    with FMU(vehicle_fmu, "v2") as v:
        v.initialize(0.0, {})
        v.set({"V": 8.0, "gamma": 0.0})
        v.do_step(0.0, 0.02)
        assert v.get(["V_applied"])["V_applied"] == 8.0


def test_decision_sequence_brakes_in_time_and_reports_emergencies() -> None:
    """nsb_fs_decide sample by sample (what NSbSWR.fmu does each sample), closing the loop
    with the plant: approaching a parked car at 8 m/s, the commands go (nominal) until a
    stop after one would reach the car's margin, then the ego brakes at b_max (never
    harder) and stands still short of the car, never in emergency; a car that cuts in
    just ahead of a fast ego leaves no verified stop: emergency braking, reported."""
    wps = waypoints((80.0, 0.0))
    car = (40.0, 0.0, 0.0, 4.5, 1.8, 0.0)
    fs = core.FailSafe(GAINS, LIM, wps, b=4.5, b_emergency=9.0)
    fs.state.V_prev = 8.0
    p, modes, V_prev = (0.0, 0.0, 0.0), [], 8.0
    for _ in range(400):
        mode, V, tg = fs.decide(0, p, (0.0, 0.0, 0.0), 8.0, 0.0, obstacles=[car])
        modes.append(mode)
        assert V >= V_prev - 4.5 * 0.02 - 1e-12 and V <= 8.0
        p, V_prev = core.plant_step(LIM, p, V, math.atan(tg)), V
    assert modes[0] == "nominal" and "brake" in modes and "emergency" not in modes
    assert V_prev == 0.0 and modes[-1] == "brake"
    front = p[0] + 3.3
    assert 0.2 <= (40.0 - 2.25) - front < 1.0  # stopped at the margin of the car
    fs2 = core.FailSafe(GAINS, LIM, wps, b=4.5, b_emergency=9.0)
    fs2.state.V_prev = 8.0
    mode, V, _ = fs2.decide(0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 8.0, 0.0,
                            obstacles=[(9.0, 0.0, 0.0, 4.5, 1.8, 0.0)])
    assert mode == "emergency" and V == pytest.approx(8.0 - 9.0 * 0.02)
    assert fs2.last.last.kind == 3


def test_inside_the_margin_it_may_move_no_closer() -> None:
    """Standing 0.1 m from a border (inside the 0.2 m margin): driving on along it comes no
    closer and is allowed (the ego is not stuck for ever); turning towards it is not."""
    left = np.array([[-20.0, 1.0], [120.0, 1.0]])  # 0.1 m beside the footprint's left side
    for target, allowed in (((60.0, 0.0), True), ((20.0, 4.0), False)):
        fs = core.FailSafe(GAINS, LIM, waypoints(target), b=4.5, b_emergency=9.0)
        mode, V, _ = fs.decide(0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2.6 * 0.02, 0.0 if allowed
                               else 0.1, left=left, right=RIGHT)
        assert (mode == "nominal") == allowed, (target, mode)
        assert mode != "emergency"


def test_hold_keeps_the_ego_out_of_a_crossing_cars_way() -> None:
    """A parked car blocks the ego's lane at 33 m; a car crosses at x = 27 m, coming from
    60 m to the right at 6 m/s. Every stop alone is clear of it while the ego brakes, so
    without a hold the ego drives up to the parked car and stands across the crossing,
    where the car then hits it (what a heading-only fail-safe did in SUMO). With hold = 3 s
    the ego stands short of the crossing until the car has passed, then moves up to the
    parked car. A car following the ego in its lane is not the ego's to wait for."""
    wps = waypoints((80.0, 0.0))
    parked = (33.0, 0.0, 0.0, 4.5, 1.8, 0.0)

    def drive(hold: float, car) -> tuple[list[str], float, float]:
        fs = core.FailSafe(GAINS, LIM, wps, b=4.5, b_emergency=9.0, hold=hold)
        fs.state.V_prev = 6.0
        p, modes, gap = (0.0, 0.0, 0.0), [], math.inf
        x0, y0, h, v = car
        for k in range(800):
            t = k * 0.02
            o = (x0 + v * t * math.cos(h), y0 + v * t * math.sin(h), h, 4.5, 1.8, v)
            mode, V, tg = fs.decide(0, p, (0.0, 0.0, 0.0), 6.0, 0.0, obstacles=[o, parked])
            modes.append(mode)
            gap = min(gap, road.rectangle(p[0], p[1], p[2], 4.0, 1.8, 0.7)
                      .distance(road.rectangle(o[0], o[1], o[2], 4.5, 1.8)))
            p = core.plant_step(LIM, p, V, math.atan(tg))
        return modes, p[0], gap

    crossing = (27.0, -60.0, math.pi / 2, 6.0)
    modes, x, gap = drive(0.0, crossing)
    assert gap == 0.0 and "emergency" not in modes  # it stood in the car's way
    modes, x_hold, gap = drive(3.0, crossing)
    assert gap > 0.2 and "emergency" not in modes
    assert modes.index("brake") < 194  # it braked earlier than without the hold
    assert abs(x_hold - x) < 0.1  # and still got up to the parked car once the car had gone
    follower = (-12.0, 0.0, 0.0, 6.0)
    assert drive(3.0, follower)[0] == drive(0.0, follower)[0]


def test_a_speed_that_does_not_verify_is_held_not_sawn() -> None:
    """At 5 m/s with a parked car placed where a stop after one more sample at 5 m/s is
    clear but one after speeding up to 5.052 m/s is not, the law's wish to speed up is
    answered with the speed already reached (nominal, 5 m/s), not with braking; a command
    that slows down goes as it is; a car too close for holding the speed means braking."""
    wps = waypoints((80.0, 0.0))
    up, V0 = 5.0 + 2.6 * 0.02, 5.0

    def clear(x: float, V: float) -> bool:
        res, _ = core.failsafe(GAINS, LIM, wps, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), V, 0.0,
                               b=4.5, obstacles=[(x, 0.0, 0.0, 4.5, 1.8, 0.0)])
        return bool(res.verified)

    lo, hi = 5.0, 30.0  # the car's nearest clear position for the held speed
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if clear(mid, V0) else (mid, hi)
    x = hi + 1e-4
    assert clear(x, V0) and not clear(x, up)

    def decide(V: float, at: float = x) -> tuple[str, float]:
        fs = core.FailSafe(GAINS, LIM, wps, b=4.5, b_emergency=9.0)
        fs.state.V_prev = V0
        mode, Vs, _ = fs.decide(0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), V, 0.0,
                                obstacles=[(at, 0.0, 0.0, 4.5, 1.8, 0.0)])
        return mode, Vs

    assert decide(up) == ("nominal", V0)
    assert decide(4.95) == ("nominal", 4.95)
    mode, Vs = decide(up, x - 0.05)
    assert mode == "brake" and Vs == pytest.approx(V0 - 4.5 * 0.02)
