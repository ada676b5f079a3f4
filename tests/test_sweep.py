"""The soundness sweep over random segments: every Monte Carlo and adversarial point inside
the step boxes in both modes (one piece and split sets, with and without a perception
error), and a check with teeth: the same points leave boxes narrowed by 2 %."""

from __future__ import annotations

import numpy as np
import pytest

from nsbswr_cosim import cli, core, sweep, sweep_avoid

CASES = sweep.stress_segments(24, seed=2026)


@pytest.fixture(scope="module")
def rows() -> list[sweep.Row]:
    return sweep.run(CASES, runs=60, seed=3)


def test_stress_segments_cover_the_corners() -> None:
    """The cases are what the sweep claims: both perception settings, every speed limit,
    slow and fast approaches."""
    assert sum(any(c.n) for c in CASES) >= 8 and sum(not any(c.n) for c in CASES) >= 8
    assert {c.limits.V_max for c in CASES} == {3.0, 6.0, 10.0}
    v = [c.target.V_T for c in CASES]
    assert min(v) < 2.0 and max(v) > 4.0


def test_every_sampled_and_adversarial_point_is_inside(rows) -> None:
    s = sweep.summary(rows)
    for mode in ("enhanced", "paper"):
        assert s[mode]["cases"] == len(CASES)
        assert s[mode]["mc_outside"] == 0, s[mode]
        assert s[mode]["adversarial_outside"] == 0, s[mode]
        assert s[mode]["exit_outside"] == 0, s[mode]
        assert s[mode]["hull_outside"] == 0 and s[mode]["hull_points"] > 10_000, s[mode]
        assert s[mode]["mc_points"] > 100_000 and s[mode]["adversarial_points"] > 10_000
    assert s["enhanced"]["exit_points"] > 500
    # both enhanced settings were exercised, and the sweep reaches t_f often enough that the
    # guard steps are in it
    assert {r.pieces for r in rows if r.mode == "enhanced"} == {1, 8}
    # measured 22 and 16 of 24 (11 and 2 before the guard step sliced headings)
    assert s["enhanced"]["verified"] >= 20 and s["paper"]["verified"] >= 14
    assert s["enhanced"]["verified"] > s["paper"]["verified"]


def test_co_simulation_segments_all_verify() -> None:
    """Segments like those of a co-simulation (4-9 m at 2-6 m/s, bounds 5-20 cm and 0.3-1
    deg) verify in one piece: the guard step's heading slices let the well-aligned states
    near the waypoint leave (before them 24 of these 40 verified)."""
    cases = sweep.random_segments(40)
    rs = [core.reach(core.reach_spec(sweep.GAINS, c.limits, w_bound=c.w, horizon=400,
                                     pieces=1), c.target, c.box) for c in cases]
    assert all(r.verified for r in rs), [r.message for r in rs if not r.verified]


def test_the_check_has_teeth() -> None:
    """Boxes narrowed by 2 % of their width on either side miss adversarial points in most
    cases: the inner bound reaches the enclosure's borders, so a slightly unsound
    enclosure would fail the sweep."""
    narrowed = sweep.run(CASES[:8], runs=20, seed=3, shrink=0.02, modes=("enhanced",))
    assert sum(r.adversarial_outside > 0 for r in narrowed) >= 7


def test_sweep_command_writes_rows_and_exit_code(tmp_path, capsys) -> None:
    rc = cli.main(["sweep", "--segments", "2", "--rate", "1", "--avoid", "1", "--runs", "10",
                   "--out", str(tmp_path), "--no-progress"])
    assert rc == 0
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert lines[0].startswith("case,mode,pieces,status") and len(lines) == 1 + 3 * 2 + 1
    out = capsys.readouterr().out
    assert "| enhanced | 3 |" in out and "| avoid | 1 |" in out and "1 with rate-limited" in out


def test_scenario_segments_start_where_the_nominal_run_is_assigned(two_bends) -> None:
    """two_bends' segments carry its gains, vehicle and Table 3 bounds, and start where the
    nominal run switches to each waypoint: the first at the scenario's start, each later one
    within its predecessor's error circle or past its perpendicular line."""
    cases = sweep.scenario_segments(two_bends)
    assert len(cases) == len(two_bends.waypoints) == 12
    s = two_bends.start
    assert cases[0].start == (s.x, s.y, s.theta)
    for i, c in enumerate(cases):
        assert c.half == tuple(two_bends.uncertainty[i]) and c.w == c.half
        assert c.footprint == (two_bends.vehicle.length, two_bends.vehicle.width,
                               two_bends.vehicle.rear_overhang)
        if i:
            prev = cases[i - 1].target
            o = core.control(c.gains, c.limits, prev, c.start)
            assert (o.d <= prev.E_d and abs(o.e_th) <= prev.E_angle) or o.xP >= 0.0


def test_reach_and_sweep_commands_take_a_scenario(tmp_path, capsys) -> None:
    rc = cli.main(["reach", "--scenario", "two_bends", "--segment", "4", "--runs", "20",
                   "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and "VERIFIED" in out and "outside: 0 of 20 runs" in out
    assert (tmp_path / "reach_two_bends_4_enhanced.png").stat().st_size > 10_000
    assert cli.main(["reach", "--scenario", "two_bends", "--segment", "12",
                     "--out", str(tmp_path)]) == 2
    assert "--segment: expected 0..11" in capsys.readouterr().err
    rc = cli.main(["sweep", "--scenario", "two_bends", "--runs", "10", "--out",
                   str(tmp_path / "sw"), "--no-progress"])
    assert rc == 0
    assert len((tmp_path / "sw" / "sweep.csv").read_text().splitlines()) == 1 + 2 * 12
    assert "two_bends's segments" in capsys.readouterr().out


def test_detours_hold_every_monte_carlo_run() -> None:
    """Random limit-cycle detours (nsb_reach_avoid, fixed stretches and the exit rule into
    the nominal law): 30 runs each, extreme disturbances in every other one, stay in the step
    boxes and their footprints in the hull. Case 12 goes on to no switch after avoidance
    (UNVERIFIED): its rows then end where the second chunk of leaving states would follow
    the nominal law unanalysed (410; before, they ran to 600 and 6480 of 36 060 points of
    60 runs lay outside)."""
    cases = sweep_avoid.avoid_segments(40)
    rows = list(sweep_avoid.iter_avoid_rows(cases[:16], runs=30))
    s = sweep.summary(rows)["avoid"]
    assert s["mc_outside"] == 0 and s["hull_outside"] == 0, s
    assert s["verified"] >= 12 and s["mc_points"] > 20_000  # measured 14 of 16
    r = sweep_avoid.check_avoid(cases[12], runs=30)
    assert r.status == "UNVERIFIED" and r.steps == 410 and r.mc_outside == 0, r
    # the avoidance phase itself fails (heading error, step 375) after states began to leave
    # at step 278: the rows end there (before, they ran to 375: 1636 of 11 280 points out)
    r = sweep_avoid.check_avoid(sweep_avoid.avoid_segments(500, 8)[59], runs=30)
    assert r.status == "UNVERIFIED" and r.steps == 278 and r.mc_outside == 0, r
    assert r.hull_outside == 0


def test_rate_limited_segments_are_enclosed() -> None:
    """With a rate-limited speed command (a_max 1-4, b_max 2-8 m/s^2, the previous command
    anywhere in [0, V_max]: starting from a stand-still, slowing from speed) no Monte Carlo
    point, switching state or footprint leaves the enclosure in either mode; the same runs
    leave the enclosure of the instantaneous-speed model in most segments, so the model the
    monitor carries (the speed command's interval through the steps) is what holds them."""
    cases = sweep.rate_segments(30, seed=11)
    assert {c.v0 for c in cases} >= {0.0} and any(c.v0 == c.limits.V_max for c in cases)
    s = sweep.summary(sweep.run(cases, runs=60, seed=5))
    for mode in ("enhanced", "paper"):
        assert s[mode]["mc_outside"] == 0 and s[mode]["exit_outside"] == 0, s[mode]
        assert s[mode]["hull_outside"] == 0 and s[mode]["mc_points"] > 100_000, s[mode]
    assert s["enhanced"]["verified"] >= 15, s["enhanced"]  # measured 39 of 60
    missed = 0
    for c in cases:
        spec = core.reach_spec(c.gains, c.limits, w_bound=c.w, n_bound=c.n, horizon=600,
                               footprint=c.footprint)  # no speed limits
        r = core.reach(spec, c.target, c.box)
        st, _ = c.monte_carlo(40, r.steps, 1)
        live = ~np.isnan(st).any(axis=2)
        ok = np.all((st >= r.boxes[None, :, :, 0] - 1e-9) & (st <= r.boxes[None, :, :, 1] + 1e-9),
                    axis=2)
        missed += bool((live & ~ok).any())
    assert missed >= 20, missed  # measured 57 of 60
