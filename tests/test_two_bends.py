"""The Section 4.2 scenario through the real FMUs (no SUMO): every waypoint switched in
order in about 12-13 s without disturbance, the footprint inside the road."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from nsbswr_cosim import core, cosim, road


@pytest.fixture(scope="module")
def nominal(two_bends, tmp_path_factory) -> tuple[cosim.RunResult, pd.DataFrame]:
    """The nominal run of SPEC section 8: nominal gains (no K_theta adaptation)."""
    from dataclasses import replace

    out = tmp_path_factory.mktemp("two_bends")
    scn = replace(two_bends, monitor=replace(two_bends.monitor, adapt="off"))
    res = cosim.run(scn, out, progress=False)
    return res, pd.read_parquet(out / "steps.parquet")


def test_all_waypoints_switched_in_order(nominal, two_bends) -> None:
    res, df = nominal
    assert res.stop_reason == "done" and res.switches == len(two_bends.waypoints) == 12
    targets = df.target.to_numpy()
    steps = np.diff(targets)
    assert set(np.unique(steps)) <= {0, 1}  # one at a time, never skipped or back
    assert list(np.unique(targets)) == list(range(13))
    # each switch happened inside the error circle or past the perpendicular line of the
    # waypoint it left (Algorithm 1), checked independently from the logged poses
    th = core.headings(core.waypoint_array(two_bends.waypoints))
    for k in np.nonzero(steps)[0] + 1:
        i = targets[k - 1]
        w = two_bends.waypoints[i]
        x, y, theta = df.x[k], df.y[k], df.theta[k]
        d = np.hypot(w.x - x, w.y - y)
        e_th = np.remainder(th[i] - theta + np.pi, 2 * np.pi) - np.pi
        xP = np.cos(th[i]) * (x - w.x) + np.sin(th[i]) * (y - w.y)
        assert (d <= w.E_d and abs(e_th) <= w.E_angle) or xP >= 0


def test_mission_time(nominal, two_bends) -> None:
    res, _ = nominal
    lo, hi = two_bends.expected.time_min, two_bends.expected.time_max
    assert lo <= res.finish_time <= hi
    assert 12.0 <= res.finish_time <= 13.0


def test_footprint_inside_the_road(nominal, two_bends) -> None:
    res, df = nominal
    area = road.geometry(two_bends.road).area
    for x, y, th in zip(df.x, df.y, df.theta):
        assert area.contains(road.footprint(two_bends.vehicle, x, y, th))
    assert res.extra["min_road_clearance"] > 1.0  # SPEC section 8: 1.23 m
    assert res.extra["min_obstacle_clearance"] > 0.5  # SPEC section 8: 0.71 m


def test_fmu_loop_equals_the_c_api_simulation(two_bends, tmp_path: Path) -> None:
    """The FMUs and the C API run the same kernels: same trajectory to 1e-9 m (K_theta
    adaptation off, so the FMU keeps the nominal gains)."""
    from dataclasses import replace

    scn = replace(two_bends, monitor=replace(two_bends.monitor, adapt="off"))
    cosim.run(scn, tmp_path, progress=False)
    df = pd.read_parquet(tmp_path / "steps.parquet")
    sim = core.scenario_sim(two_bends, max_steps=len(df) - 1)
    xy = sim.states[0, : len(df), :2]
    assert np.abs(xy - df[["x", "y"]].to_numpy()).max() < 1e-9
    assert int(sim.finish[0]) == len(df) - 1


def test_disturbed_run_still_reaches_all_waypoints(two_bends, tmp_path: Path) -> None:
    """With the Table 3 noise of P0|P1 injected by Vehicle.fmu the mission completes, and
    the same seed gives the same log."""
    from dataclasses import replace

    d = replace(two_bends.disturbance, w_x=0.15, w_y=0.15, w_theta=0.8 * np.pi / 180)
    scn = replace(two_bends, disturbance=d)
    a = cosim.run(scn, tmp_path / "a", seed=3, progress=False)
    b = cosim.run(scn, tmp_path / "b", seed=3, progress=False)
    assert a.reached_all and b.reached_all
    da = pd.read_parquet(tmp_path / "a" / "steps.parquet")
    db = pd.read_parquet(tmp_path / "b" / "steps.parquet")
    pd.testing.assert_frame_equal(da, db)
    nominal = core.scenario_sim(two_bends).states[0, : len(da), :2]
    n = min(len(da), len(nominal))
    assert np.abs(da[["x", "y"]].to_numpy()[:n] - nominal[:n]).max() > 1e-3  # noise acted
