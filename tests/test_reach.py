"""The reachability monitor: soundness (every Monte Carlo and adversarial state inside the
enclosure, both modes), the swept footprint inside the hull, tightness against the
adversarial inner bound, and bad input that gives an ERROR status, never a crash."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from nsbswr_cosim import core, road, sweep

DEG = math.pi / 180.0
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
LIM32 = core.CLimits(2.5, 20 * DEG, 3.0)
# Section 3.2 segment (SPEC section 6)
T32 = core.CWaypoint(18.0, 3.0, 15 * DEG, 1.0, 0.0, 1.0, 15 * DEG)
HALF = (0.05, 0.05, 0.5 * DEG)
W32 = (0.05, 0.05, 0.5 * DEG)
X0 = [[-h, h] for h in HALF]
TOL = 1e-9


def inside(states: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """states (n, 3) against boxes (n, 3, 2): a boolean per step."""
    lo, hi = boxes[:, :, 0] - TOL, boxes[:, :, 1] + TOL
    return np.all((states >= lo) & (states <= hi), axis=1)


@pytest.fixture(scope="module")
def section32() -> dict[str, core.ReachResult]:
    return {m: core.reach(core.reach_spec(GAINS, LIM32, mode=m, w_bound=W32, horizon=750), T32,
                          X0) for m in ("enhanced", "paper")}


def monte_carlo(target: core.CWaypoint, lim: core.CLimits, centre, half, w, steps: int,
                runs: int, seed: int) -> core.SimResult:
    wps = core.waypoint_array([(target.x, target.y, target.th, target.V_T, target.E_d,
                                target.E_angle)])
    return core.simulate(GAINS, lim, wps, centre, runs=runs, max_steps=steps, x0_half=half,
                         w_bound=w, seed=seed, fixed_headings=True)


@pytest.mark.parametrize("mode", ["enhanced", "paper"])
def test_section32_monte_carlo_inside(section32, mode: str) -> None:
    r = section32[mode]
    assert r.steps > 100
    mc = monte_carlo(T32, LIM32, (0, 0, 0), HALF, W32, r.steps, 200, 11)
    for k in range(200):
        n = r.steps + 1 if mc.finish[k] < 0 else min(r.steps, int(mc.finish[k])) + 1
        st = mc.states[k, :n].copy()
        st[:, 2] = np.unwrap(st[:, 2])
        ok = inside(st, r.boxes[:n])
        assert ok.all(), f"{mode}: run {k} leaves the enclosure at step {np.argmin(ok)}"


@pytest.mark.parametrize("mode", ["enhanced", "paper"])
def test_section32_adversarial_inside(section32, mode: str) -> None:
    r = section32[mode]
    for K in (50, min(250, r.steps)):
        for i in range(3):
            for sign in (1, -1):
                d = [0.0, 0.0, 0.0]
                d[i] = sign
                traj, _, _ = core.adversarial(GAINS, LIM32, T32, (0, 0, 0), K, d, HALF, W32)
                ok = inside(traj, r.boxes[: K + 1])
                assert ok.all(), f"{mode}: direction {d} leaves at step {np.argmin(ok)}"


def inner_widths(K: int) -> np.ndarray:
    w = []
    for i in range(3):
        d = [0.0, 0.0, 0.0]
        d[i] = 1.0
        _, hi, _ = core.adversarial(GAINS, LIM32, T32, (0, 0, 0), K, d, HALF, W32)
        d[i] = -1.0
        _, lo, _ = core.adversarial(GAINS, LIM32, T32, (0, 0, 0), K, d, HALF, W32)
        w.append(hi + lo)
    return np.array(w)


def test_adversarial_inner_bound_matches_spec_reference() -> None:
    """SPEC section 6: inner widths 0.246 / 0.236 / 1.85 deg at step 50, 0.828 / 0.680 /
    4.63 deg at step 250."""
    w50, w250 = inner_widths(50), inner_widths(250)
    assert w50 == pytest.approx([0.246, 0.236, 1.85 * DEG], rel=0.02)
    assert w250 == pytest.approx([0.828, 0.680, 4.63 * DEG], rel=0.02)


@pytest.mark.parametrize("K", [50, 250])
def test_adversarial_search_uses_the_perception_error(K: int) -> None:
    """With a perception-error bound the adversary has more freedom (n = 0 is one choice),
    so in each of the six axis directions its objective is at least the one without n.
    (The costate read n's Jacobian from the relaxation columns of the AD; then 7 of these
    12 came out lower.)"""
    n_half = (0.03, 0.03, 0.4 * DEG)
    for a in range(3):
        for sign in (1.0, -1.0):
            d = [0.0, 0.0, 0.0]
            d[a] = sign
            _, without, _ = core.adversarial(GAINS, LIM32, T32, (0, 0, 0), K, d, HALF, W32)
            _, with_n, _ = core.adversarial(GAINS, LIM32, T32, (0, 0, 0), K, d, HALF, W32,
                                            n_bound=n_half)
            assert with_n >= without, (K, d, with_n, without)


def test_tightness_enhanced_and_paper(section32) -> None:
    """Enhanced (default 40 generators) within 5 % of the inner bound at step 50 (measured:
    1.007/1.005/1.013) and within the issue's 1.15 at step 250 (measured:
    1.065/1.077/1.131; 20 generators: 1.13/1.14/1.22); paper mode wider on every axis."""
    enh, pap = section32["enhanced"], section32["paper"]
    w50 = inner_widths(50)
    ratio_e = (enh.boxes[50, :, 1] - enh.boxes[50, :, 0]) / w50
    ratio_p = (pap.boxes[50, :, 1] - pap.boxes[50, :, 0]) / w50
    assert np.all(ratio_e >= 1.0) and np.all(ratio_e <= 1.05), ratio_e
    assert np.all(ratio_p > ratio_e), (ratio_p, ratio_e)
    w250 = inner_widths(250)
    r250 = (enh.boxes[250, :, 1] - enh.boxes[250, :, 0]) / w250
    assert np.all(r250 >= 1.0) and np.all(r250 <= 1.15), r250


def test_section32_status_is_explicit(section32) -> None:
    """The analysis never returns a silent box: the status says what it proved."""
    for r in section32.values():
        assert r.status in ("VERIFIED", "UNVERIFIED")
        if r.status == "UNVERIFIED":
            assert "UNVERIFIED at step" in r.message and r.t_f == -1
        assert len(r.boxes) == r.steps + 1


def two_bends_segments(two_bends):
    """(index, start centre, Table 3 half-widths, target) of each segment
    (sweep.scenario_segments)."""
    for i, c in enumerate(sweep.scenario_segments(two_bends)):
        yield i, np.array(c.start), c.half, c.target


def runs_in_boxes(r: core.ReachResult, mc: core.SimResult, centre, what: str
                  ) -> list[np.ndarray]:
    """Assert that every Monte Carlo run stays in the boxes up to its switch (or the
    analysis' end); returns the runs' states over that stretch, headings unwrapped."""
    out = []
    for k in range(len(mc.finish)):
        f = int(mc.finish[k])
        n = (r.steps if f < 0 else min(r.steps, f)) + 1
        st = mc.states[k, :n].copy()
        st[:, 2] = centre[2] + np.unwrap(st[:, 2] - centre[2])
        ok = inside(st, r.boxes[:n])
        assert ok.all(), f"{what}, run {k}: outside at step {np.argmin(ok)}"
        out.append(st)
    return out


@pytest.mark.parametrize("mode", ["enhanced", "paper"])
def test_two_bends_segments_sound(two_bends, mode: str) -> None:
    """Each segment of the Section 4.2 scenario with its Table 3 bounds: 60 Monte Carlo
    runs stay inside the boxes and their footprints inside the reachable-space hull."""
    lim = core.limits_struct(two_bends.vehicle)
    v = two_bends.vehicle
    verified = 0
    for i, centre, unc, t in two_bends_segments(two_bends):
        x0 = [[centre[j] - unc[j], centre[j] + unc[j]] for j in range(3)]
        spec = core.reach_spec(GAINS, lim, mode=mode, w_bound=unc, horizon=400,
                               footprint=(v.length, v.width, v.rear_overhang))
        r = core.reach(spec, t, x0)
        verified += r.verified
        mc = monte_carlo(t, lim, tuple(centre), unc, unc, r.steps, 60, 100 + i)
        hull = Polygon(r.hull).buffer(1e-7)
        for k, st in enumerate(runs_in_boxes(r, mc, centre, f"segment {i}")):
            if r.verified:
                for x, y, th in st[:: max(1, len(st) // 10)]:
                    assert hull.contains(road.footprint(v, x, y, th)), (i, k)
    # measured: enhanced 12 (also in one piece; 4 without the guard cells' natural
    # extension), paper 11 (1 before the guard cells' heading slices)
    assert verified == (12 if mode == "enhanced" else 11)


def worst_cases(lim: core.CLimits, t: core.CWaypoint, centre, unc, K: int):
    """The six bang-bang trajectories that push x, y and theta furthest either way at step
    K (headings unwrapped), with their directions."""
    for a in range(3):
        for sign in (1.0, -1.0):
            d = [0.0, 0.0, 0.0]
            d[a] = sign
            traj, _, _ = core.adversarial(GAINS, lim, t, tuple(centre), K, d, unc, unc)
            traj[:, 2] = centre[2] + np.unwrap(traj[:, 2] - centre[2])
            yield d, traj


@pytest.mark.parametrize("mode", ["enhanced", "paper"])
def test_two_bends_segments_hold_the_adversarial_trajectories(two_bends, mode: str) -> None:
    """Each segment of the Section 4.2 scenario with its Table 3 bounds: the bang-bang
    trajectories that push x, y and theta furthest either way (the inner bound's) stay in
    the boxes over the first half of the analysis (before any state can switch)."""
    lim = core.limits_struct(two_bends.vehicle)
    for i, centre, unc, t in two_bends_segments(two_bends):
        x0 = [[centre[j] - unc[j], centre[j] + unc[j]] for j in range(3)]
        r = core.reach(core.reach_spec(GAINS, lim, mode=mode, w_bound=unc, horizon=400), t, x0)
        K = max(5, r.steps // 2)
        for d, traj in worst_cases(lim, t, centre, unc, K):
            ok = inside(traj, r.boxes[: K + 1])
            assert ok.all(), f"segment {i}, direction {d}: outside at step {np.argmin(ok)}"


def test_pieces_narrow_two_bends_segment_5_and_hold_its_worst_cases(two_bends) -> None:
    """Segment 5 (towards wp[4] at 5 m/s, Table 3 bounds 15 cm / 0.5 deg) nears its waypoint
    with the heading error in the regularisation band |e_theta| < eps, where the law's
    s / (s^2 + eps^2) is steep: as one zonotope the enclosed heading grows to 0.37 rad by
    step 50 (it ended UNVERIFIED at step 79 before the guard step sliced headings); split
    into up to 8 pieces it stays within 0.26 rad and switches sooner. The split set holds
    200 Monte Carlo runs and the bang-bang trajectories that push x, y and theta furthest
    either way at steps 20-60, each up to the step at which it switches."""
    lim = core.limits_struct(two_bends.vehicle)
    i, centre, unc, t = list(two_bends_segments(two_bends))[4]
    x0 = [[centre[j] - unc[j], centre[j] + unc[j]] for j in range(3)]
    one = core.reach(core.reach_spec(GAINS, lim, w_bound=unc, horizon=400, pieces=1), t, x0)
    r = core.reach(core.reach_spec(GAINS, lim, w_bound=unc, horizon=400, pieces=8), t, x0)
    assert one.verified and r.verified, (one.message, r.message)
    assert one.pieces == 1 and r.pieces == 8
    w1, w8 = (x.boxes[50, 2, 1] - x.boxes[50, 2, 0] for x in (one, r))
    assert w8 < 0.75 * w1, (w8, w1)  # measured 0.254 and 0.374 rad
    assert r.t_f < one.t_f  # measured 68 and 70
    runs_in_boxes(r, monte_carlo(t, lim, tuple(centre), unc, unc, r.steps, 200, 55), centre,
                  "segment 5")
    for K in (20, 30, 40, 50, 60):
        for d, traj in worst_cases(lim, t, centre, unc, K):
            n = K + 1
            for k in range(K + 1):  # up to its switch (it leaves the set there)
                c = core.control(GAINS, lim, t, tuple(traj[k]))
                if c.xP >= 0 or (c.d <= t.E_d and abs(c.e_th) <= t.E_angle):
                    n = k + 1
                    break
            ok = inside(traj[:n], r.boxes[:n])
            assert ok.all(), f"K {K}, direction {d}: outside at step {np.argmin(ok)}"


def test_footprint_hull_encloses_every_heading_in_the_box() -> None:
    """The hull of one short analysis contains the rectangle at many poses sampled in the
    initial box (corner-arc bulge included)."""
    spec = core.reach_spec(GAINS, LIM32, w_bound=W32, horizon=5)
    x0 = [[-0.3, 0.3], [-0.2, 0.2], [-20 * DEG, 20 * DEG]]
    r = core.reach(spec, core.CWaypoint(30.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.26), x0)
    hull = Polygon(r.hull)
    v = type("V", (), {"length": 4.0, "width": 1.8, "rear_overhang": 0.7})
    rng = np.random.default_rng(3)
    for _ in range(300):
        x, y, th = (rng.uniform(*x0[0]), rng.uniform(*x0[1]), rng.uniform(*x0[2]))
        assert hull.contains(road.footprint(v, x, y, th))
    assert 3 <= len(r.hull) <= core.NSB_MAX_HULL


def one_sample(pose: np.ndarray) -> np.ndarray:
    """The double controller and plant over one sample (the map the AD encloses)."""
    o = core.control(GAINS, LIM32, T32, tuple(pose))
    return np.array(core.plant_step(LIM32, tuple(pose), o.V, o.gamma, h=0.02))


@pytest.mark.parametrize("centre", [(0.0, 0.0, 0.0), (6.0, 1.5, 10.0), (16.0, 2.5, 14.0)])
def test_second_order_ad_encloses_values_slopes_and_curvatures(centre) -> None:
    """The Lagrange remainder's Hessians (second-order AD): over a box on the
    Section 3.2 segment, each component's value, first differences and second differences
    of the double map (equal to a derivative at some point of the stencil's span, by the
    mean-value theorem) lie inside the enclosures."""
    c = np.array([centre[0], centre[1], centre[2] * DEG])
    r = np.array([0.4, 0.4, 4 * DEG])
    v, J, H, kink = core.step_ad2(GAINS, LIM32, T32, np.column_stack([c - r, c + r]), 0.02)
    assert not kink
    rng = np.random.default_rng(11)
    h = r / 8
    E = np.diag(h)
    tol = 1e-10
    hit = np.zeros((3, 3, 3), dtype=bool)  # entries whose differences were non-zero
    for _ in range(40):
        x = c + rng.uniform(-1, 1, 3) * (r - 2 * h)
        f = one_sample(x)
        assert np.all((f >= v[:, 0] - tol) & (f <= v[:, 1] + tol))
        for j in range(3):
            d1 = (one_sample(x + E[j]) - f) / h[j]
            assert np.all((d1 >= J[:, j, 0] - tol) & (d1 <= J[:, j, 1] + tol)), (j, d1)
            for k in range(j, 3):
                if j == k:
                    d2 = (one_sample(x + E[j]) - 2 * f + one_sample(x - E[j])) / h[j] ** 2
                else:
                    d2 = (one_sample(x + E[j] + E[k]) - one_sample(x + E[j])
                          - one_sample(x + E[k]) + f) / (h[j] * h[k])
                lo, hi = H[:, j, k, 0], H[:, j, k, 1]
                assert np.all((d2 >= lo - tol) & (d2 <= hi + tol)), (j, k, d2, lo, hi)
                hit[:, j, k] |= np.abs(d2) > 1e-8
    assert hit[:, 2, 2].all() and hit.sum() >= 12  # the test sees real curvature


BAD = [
    ("nan box", dict(), [[math.nan, 0.0], [0, 0], [0, 0]], "finite, non-empty initial box"),
    ("empty box", dict(), [[1.0, 0.0], [0, 0], [0, 0]], "finite, non-empty initial box"),
    ("zero horizon", dict(horizon=0), X0, "horizon >= 1"),
    ("too many generators", dict(generators=100), X0, "generators in [4, 64]"),
    ("no pieces", dict(pieces=0), X0, "pieces in [1, 16]"),
    ("too many pieces", dict(pieces=17), X0, "pieces in [1, 16]"),
    ("negative noise", dict(w_bound=(-1, 0, 0)), X0, "non-negative w and n"),
]


@pytest.mark.parametrize(("name", "kw", "x0", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_gives_an_error_status(name: str, kw: dict, x0, message: str) -> None:
    r = core.reach(core.reach_spec(GAINS, LIM32, **{"w_bound": W32, **kw}), T32, x0)
    assert r.status == "ERROR" and message in r.message and not r.verified


def test_most_generators_with_every_fresh_input_stay_sound() -> None:
    """The largest generator count allowed (64) with perception noise as well as w: 100
    Monte Carlo runs stay inside. (One step's image holds the kept generators, a fresh one
    per AD column and the 3 box generators; reach.c asserts at compile time that the
    zonotope has room for all of them, since dropping the box generators would shrink the
    set. This configuration had no test before.)"""
    n_half = (0.03, 0.03, 0.4 * DEG)
    spec = core.reach_spec(GAINS, LIM32, mode="enhanced", w_bound=W32, n_bound=n_half,
                           horizon=300, generators=64)
    r = core.reach(spec, T32, X0)
    assert r.steps >= 150
    wps = core.waypoint_array([(T32.x, T32.y, T32.th, T32.V_T, T32.E_d, T32.E_angle)])
    mc = core.simulate(GAINS, LIM32, wps, (0, 0, 0), runs=100, max_steps=r.steps,
                       x0_half=HALF, w_bound=W32, n_bound=n_half, seed=5, fixed_headings=True)
    for k in range(100):
        f = int(mc.finish[k])
        n = r.steps + 1 if f < 0 else min(r.steps, f) + 1
        ok = inside(mc.states[k, :n], r.boxes[:n])
        assert ok.all(), f"run {k}: outside at step {np.argmin(ok)}"
