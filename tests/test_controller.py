"""The control law and the assignment through the C core: convergence, Lyapunov
decrease, the parallel lock of the literal law, the exact-arc plant."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nsbswr_cosim import core

DEG = math.pi / 180.0
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
LIMITS = core.CLimits(2.5, 20 * DEG, 3.0)  # Section 3.2: V_max = 3 m/s


def start_for(d0: float, e_VT: float, e_th: float, target=(0.0, 0.0, 0.0)) -> tuple:
    """A vehicle pose at distance d0 from the target with the given errors (SPEC 2)."""
    xt, yt, tht = target
    th_VT = tht - e_VT  # direction vehicle -> target
    return (xt - d0 * math.cos(th_VT), yt - d0 * math.sin(th_VT), tht - e_th)


GRID = [(evt, eth) for evt in range(-30, 31, 10) for eth in range(-60, 61, 20)]


@pytest.mark.parametrize(("e_VT_deg", "e_th_deg"), GRID)
def test_convergence_to_the_error_circle(e_VT_deg: int, e_th_deg: int) -> None:
    """From d0 = 40 m and starts inside Eq. 4 every run ends inside the error circle (not
    by the perpendicular-line rule), and V_L never increases on an unsaturated step."""
    E_d = 1.0
    wps = core.waypoint_array([(0.0, 0.0, 0.0, 1.0, E_d, 15 * DEG)])
    start = start_for(40.0, e_VT_deg * DEG, e_th_deg * DEG)
    r = core.simulate(GAINS, LIMITS, wps, start, max_steps=6000, fixed_headings=True)
    f = int(r.finish[0])
    assert f > 0, "never reached the waypoint"
    x, y, th = r.states[0, f]
    assert math.hypot(x, y) <= E_d
    assert abs(math.remainder(th, 2 * math.pi)) <= 15 * DEG
    vl, sat = r.V_L[0, : f + 1], r.steer_sat[0, : f + 1]
    dv = np.diff(vl)
    unsat = sat[:-1] == 0
    assert unsat.sum() > 0.5 * f
    assert np.all(dv[unsat] <= 1e-12 * vl[:-1][unsat]), dv[unsat].max()


def test_saturation_is_the_only_cause_of_increases() -> None:
    """A sharp start saturates the steering; increases, if any, are all at saturated steps
    (so the check above is not vacuous: saturated steps do exist)."""
    wps = core.waypoint_array([(0.0, 0.0, 0.0, 1.0, 1.0, 15 * DEG)])
    r = core.simulate(GAINS, LIMITS, wps, start_for(10.0, 30 * DEG, 80 * DEG), max_steps=4000,
                      fixed_headings=True)
    f = int(r.finish[0])
    sat = r.steer_sat[0, :f]
    dv = np.diff(r.V_L[0, : f + 1])
    assert sat.sum() > 10
    assert np.all(dv[sat == 0] <= 1e-12 * r.V_L[0, :f][sat == 0])


def parallel_lock(literal: int) -> tuple[float, np.ndarray]:
    """SPEC section 3: V_T = 1 m/s, d = 20 m, e_VT = 30 deg, e_th = 0; E_d = 0 so only the
    perpendicular line ends the run. Returns the closest approach and the states."""
    g = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, literal)
    target = (20.0, 0.0, 0.0)
    wps = core.waypoint_array([(*target, 1.0, 0.0, 15 * DEG)])
    r = core.simulate(g, LIMITS, wps, start_for(20.0, 30 * DEG, 0.0, target), max_steps=5000,
                      fixed_headings=True)
    f = int(r.finish[0])
    assert f > 0
    s = r.states[0, : f + 1]
    return float(np.hypot(s[:, 0] - target[0], s[:, 1] - target[1]).min()), r.states


def test_parallel_lock_regularised_passes_the_waypoint() -> None:
    closest, states = parallel_lock(0)
    assert closest < 0.1
    assert np.isfinite(states).all()


def test_parallel_lock_literal_law_passes_to_the_side_without_nan() -> None:
    closest, states = parallel_lock(1)
    assert closest > 5.0  # SPEC: ~10 m to the side
    assert np.isfinite(states).all()


def test_literal_law_at_zero_errors_is_finite() -> None:
    g = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 1)
    out = core.control(g, LIMITS, core.CWaypoint(10, 0, 0, 1, 0, 1, 0.2), (0.0, 0.0, 0.0))
    assert math.isfinite(out.V) and math.isfinite(out.gamma) and math.isfinite(out.c_c)


def test_control_law_matches_spec_formulas() -> None:
    """An independent evaluation of SPEC section 3 at a generic pose."""
    t = core.CWaypoint(12.0, 5.0, 0.4, 2.0, 0.0, 1.0, 0.26)
    pose = (1.0, 2.0, 0.2)
    out = core.control(GAINS, LIMITS, t, pose)
    K_d, K_l, K_o, K_x, K_VT, K_th, eps = 0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05
    dx, dy = t.x - pose[0], t.y - pose[1]
    d = math.hypot(dx, dy)
    e_VT = math.remainder(t.th - math.atan2(dy, dx), 2 * math.pi)
    e_th = math.remainder(t.th - pose[2], 2 * math.pi)
    e_y = -math.sin(pose[2]) * dx + math.cos(pose[2]) * dy
    s, co = math.sin(e_th), math.cos(e_th)
    g = s / (s * s + eps * eps)
    c_c = (K_th * math.tan(e_th) + (K_d * e_y - K_l * d * math.sin(e_VT) * co) / (K_o * co)
           + K_VT * math.sin(e_VT) ** 2 * g / co)
    B = (K_d * d * math.cos(e_VT) + K_o * K_th * s * s + K_o * K_VT * math.sin(e_VT) ** 2 * s * g
         ) / co
    V = min(max(t.V_T * co + K_x * B, 0.0), LIMITS.V_max)
    c_max = math.tan(LIMITS.gamma_max) / LIMITS.l_b
    gamma = math.atan(LIMITS.l_b * min(max(c_c, -c_max), c_max))
    V_L = 0.5 * d * d * (K_d + K_l * math.sin(e_VT) ** 2) + K_o * (1 - co)
    assert out.c_c == pytest.approx(c_c, rel=1e-12)
    assert out.B == pytest.approx(B, rel=1e-12)
    assert out.V == pytest.approx(V, rel=1e-12)
    assert out.gamma == pytest.approx(gamma, rel=1e-12)
    assert out.V_L == pytest.approx(V_L, rel=1e-12)
    assert out.xP == pytest.approx(-d * math.cos(e_VT), rel=1e-12)


def test_plant_exact_arc_against_fine_integration() -> None:
    """One 0.02 s step of the exact arc equals a 10^5-substep RK4 of Eq. 1 (with w)."""
    pose, V, gam, w, h = (1.0, -2.0, 0.3), 8.0, 0.3, (0.05, -0.04, 0.01), 0.02
    got = core.plant_step(core.CLimits(2.5, 0.35, 10.0), pose, V, gam, w, h)
    c = math.tan(gam) / 2.5

    def f(s):
        return np.array([V * math.cos(s[2]) + w[0], V * math.sin(s[2]) + w[1], V * c + w[2]])

    s = np.array(pose, dtype=float)
    n = 2000
    dt = h / n
    for _ in range(n):
        k1 = f(s)
        k2 = f(s + dt / 2 * k1)
        k3 = f(s + dt / 2 * k2)
        k4 = f(s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(got, s, atol=1e-12)


def test_plant_saturates_speed_and_steering() -> None:
    lim = core.CLimits(2.5, 20 * DEG, 3.0)
    a = core.plant_step(lim, (0, 0, 0), 50.0, 1.0)
    b = core.plant_step(lim, (0, 0, 0), 3.0, 20 * DEG)
    assert a == pytest.approx(b, abs=1e-15)
    assert core.plant_step(lim, (0, 0, 0), -2.0, 0.0) == (0.0, 0.0, 0.0)


def test_bad_arguments_are_refused() -> None:
    bad = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, -0.19, 0.05, 0)
    with pytest.raises(core.CoreError, match="out of range"):
        core.control(bad, LIMITS, core.CWaypoint(1, 0, 0, 1, 0, 1, 0.2), (0, 0, 0))
    with pytest.raises(core.CoreError, match="out of range"):
        core.control(GAINS, LIMITS, core.CWaypoint(1, 0, 0, 1, 0, 1, 0.2), (math.nan, 0, 0))
    with pytest.raises(core.CoreError, match="waypoint"):
        core.headings(core.waypoint_array([(1, 1, 0, 1, 1, 0.2), (1, 1, 0, 1, 1, 0.2)]))


def test_eq9_headings_and_last_keeps_previous() -> None:
    th = core.headings(core.waypoint_array([(0, 0, 0, 1, 1, 0.2), (1, 1, 0, 1, 1, 0.2),
                                            (1, 3, 0, 1, 1, 0.2)]))
    assert th == pytest.approx([math.pi / 4, math.pi / 2, math.pi / 2])


def test_runs_are_reproducible_per_seed() -> None:
    wps = core.waypoint_array([(20.0, 3.0, 15 * DEG, 1.0, 1.0, 15 * DEG)])
    kw = dict(runs=3, max_steps=700, x0_half=(0.05, 0.05, 0.5 * DEG),
              w_bound=(0.05, 0.05, 0.5 * DEG), fixed_headings=True)
    a = core.simulate(GAINS, LIMITS, wps, (0, 0, 0), seed=5, **kw)
    b = core.simulate(GAINS, LIMITS, wps, (0, 0, 0), seed=5, **kw)
    c = core.simulate(GAINS, LIMITS, wps, (0, 0, 0), seed=6, **kw)
    assert np.array_equal(a.states, b.states)
    assert not np.array_equal(a.states, c.states)
    # run r of seed s is run 0 of seed s + r
    d = core.simulate(GAINS, LIMITS, wps, (0, 0, 0), seed=6, **{**kw, "runs": 1})
    assert np.array_equal(a.states[1], d.states[0])
