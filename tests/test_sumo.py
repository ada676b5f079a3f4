"""The SUMO co-simulation on real SUMO (libsumo): road geometry from the net, obstacles in
the FMU's inputs at SUMO's positions, full runs with no collision, and faults that end a
run with a clear stop reason and a complete log."""

from __future__ import annotations

import json
import math
import re
import shutil
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import shapely
from conftest import REPO
from shapely.geometry import LineString

from nsbswr_cosim import cli, cosim, loader, road, scenario
from nsbswr_cosim.fmu import FMU
from nsbswr_cosim.master.inputs import ControllerInputs
from nsbswr_cosim.sumo.network import route_geometry
from nsbswr_cosim.world import SumoWorld

SCENARIOS = sorted(p.parent.name for p in (REPO / "sumo_nets").glob("*/scenario.toml"))


def test_two_bends_boundaries_match_spec_geometry(two_bends) -> None:
    """The borders SUMO's lanes give are the scenario's road within 5 cm (SPEC section 8)."""
    net = route_geometry(two_bends.sumo.net, list(two_bends.sumo.route), two_bends.road.LD)
    ref = road.geometry(two_bends.road, step=0.1)
    for a, b in ((net.left, ref.left), (net.right, ref.right), (net.left_LD, ref.left_LD),
                 (net.right_LD, ref.right_LD)):
        assert LineString(a).hausdorff_distance(LineString(b)) < 0.05


@pytest.mark.parametrize("sid", SCENARIOS)
def test_every_scenario_runs_in_sumo_without_collision(sid: str, tmp_path: Path) -> None:
    scn = loader.load(str(REPO / "sumo_nets" / sid))
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done", res.error
    assert res.extra["collisions"] == 0 and res.extra["world"] == "sumo"
    events = json.loads((tmp_path / "events.json").read_text())
    # the roundabout's ring winds out of the 60 m boundary window near its exit (a known
    # limit: the border beyond a window is its last segment extended)
    assert all(sid == "roundabout" and e["event"] == "hull_beyond_window" for e in events)
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert len(df) == res.steps + 1 and not df.collision.any()
    assert res.extra["samples_by_mode"] == df["mode"].value_counts().to_dict()
    if scn.expected.waypoints_reached is not None:
        assert res.switches == scn.expected.waypoints_reached


def test_sumo_reports_the_ego_driving_into_a_stopped_car(tmp_path: Path) -> None:
    """With avoidance and the monitor off, the ego of lane_blocked drives into the car on its
    lane: SUMO's collision check (on the lane it matched the ego to) ends the run within a
    few steps of the first geometric overlap of the footprints."""
    scn = loader.load(str(REPO / "sumo_nets" / "lane_blocked"),
                        overrides=["avoidance.enabled=false", "monitor.mode=off",
                                       "failsafe.enabled=false"])
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "collision" and res.extra["collisions"] == 1
    df = pd.read_parquet(tmp_path / "steps.parquet")
    car = road.obstacle_polygon(scn.obstacles[0])
    touch = next(r.t for r in df.itertuples()
                 if road.footprint(scn.vehicle, r.x, r.y, r.theta).distance(car) <= 0.0)
    assert touch <= res.sim_time <= touch + 3 * scn.dt


def test_sumo_run_matches_the_scenario_run(two_bends, tmp_path: Path) -> None:
    """The parked car stands where the scenario says, so the loop does not change."""
    a = cosim.run(two_bends, tmp_path / "sumo", progress=False, sumo=True)
    b = cosim.run(two_bends, tmp_path / "plain", progress=False, sumo=False)
    da = pd.read_parquet(tmp_path / "sumo" / "steps.parquet")
    db = pd.read_parquet(tmp_path / "plain" / "steps.parquet")
    assert a.finish_time == b.finish_time
    assert np.abs(da[["x", "y"]].to_numpy() - db[["x", "y"]].to_numpy()).max() < 1e-9
    o = two_bends.obstacles[0]
    expect = np.hypot(da.x - o.x, da.y - o.y)
    assert np.abs(da.nearest_obstacle - expect).max() < 0.01


@contextmanager
def sumo_and_controller(scn: scenario.Scenario):
    """A started SUMO world of scn and an initialized NSbSWR.fmu with the master's input
    writer: (world, ctrl, inputs); both closed afterwards."""
    world = SumoWorld(scn, seed=1)
    try:
        with FMU(cosim.fmu_path("NSbSWR"), "c") as ctrl:
            ctrl.initialize(0.0, cosim.nsbswr_parameters(scn))
            world.start(scn.start.x, scn.start.y, scn.start.theta)
            yield world, ctrl, ControllerInputs(ctrl)
    finally:
        world.close()


def test_obstacles_reach_the_fmu_inputs_at_sumo_positions(two_bends) -> None:
    with sumo_and_controller(two_bends) as (world, ctrl, inputs):
        s = two_bends.start
        for _ in range(3):
            world.step()
        obs = world.obstacles(s.x, s.y)
        inputs.set_obstacles(obs, s.x, s.y)
        inputs.set_boundaries(world.road(), s.x, s.y)
        got = ctrl.get(["obs.count", "obs[0].x", "obs[0].y", "obs[0].theta",
                        "obs[0].length", "obs[0].valid", "obs[1].valid",
                        "bnd_left.count", "bnd_right.count"])
        ls = world.session.ls
        fx, fy = ls.vehicle.getPosition("parked0")
        th = math.radians(90.0 - ls.vehicle.getAngle("parked0"))
        assert got["obs.count"] == 1 and got["obs[0].valid"] and not got["obs[1].valid"]
        # the centre is 2.25 m behind SUMO's front bumper along the heading
        assert got["obs[0].x"] == pytest.approx(fx - 2.25 * math.cos(th), abs=1e-9)
        assert got["obs[0].y"] == pytest.approx(fy - 2.25 * math.sin(th), abs=1e-9)
        assert got["obs[0].length"] == 4.5
        assert math.hypot(got["obs[0].x"] - 16.449, got["obs[0].y"] - 6.876) < 0.01
        assert got["bnd_left.count"] == 32 and got["bnd_right.count"] == 32


def test_ego_removed_mid_run_keeps_the_log(two_bends, tmp_path: Path, monkeypatch) -> None:
    real_step = SumoWorld.step
    calls = {"n": 0}

    def step(self):
        calls["n"] += 1
        if calls["n"] == 150:
            self.session.remove(self.cfg.ego)
        return real_step(self)

    monkeypatch.setattr(SumoWorld, "step", step)
    res = cosim.run(two_bends, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "ego_removed" and "removed the ego" in res.error
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert len(df) == 149 and len(pd.read_csv(tmp_path / "steps.csv")) == 149
    assert json.loads((tmp_path / "summary.json").read_text())["stop_reason"] == "ego_removed"


def test_obstacle_removed_mid_run_is_not_a_failure(two_bends, tmp_path: Path,
                                                   monkeypatch) -> None:
    real_step = SumoWorld.step
    calls = {"n": 0}

    def step(self):
        calls["n"] += 1
        if calls["n"] == 100:
            self.session.remove("parked0")
        return real_step(self)

    monkeypatch.setattr(SumoWorld, "step", step)
    res = cosim.run(two_bends, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done"
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert df.n_obstacles.iloc[50] == 1 and df.n_obstacles.iloc[200] == 0


def copy_scenario(tmp_path: Path, sid: str = "two_bends") -> Path:
    dst = tmp_path / sid
    shutil.copytree(REPO / "sumo_nets" / sid, dst)
    return dst


def test_missing_net_file_fails_at_load_naming_it(tmp_path: Path, capsys) -> None:
    folder = copy_scenario(tmp_path)
    (folder / "two_bends.net.xml").unlink()
    with pytest.raises(scenario.ScenarioError, match=r"two_bends\.net\.xml.*not found"):
        loader.load(str(folder))
    assert cli.main(["run", str(folder)]) == 2
    assert "sumo.config" in capsys.readouterr().err


def test_net_file_lost_after_loading_ends_with_sumo_error(tmp_path: Path) -> None:
    folder = copy_scenario(tmp_path)
    scn = loader.load(str(folder))
    (folder / "two_bends.net.xml").unlink()
    res = cosim.run(scn, tmp_path / "out", progress=False, sumo=True)
    assert res.stop_reason == "sumo_error" and "not found" in res.error
    assert (tmp_path / "out" / "summary.json").is_file()


def test_build_net_regenerates_the_same_network(tmp_path: Path) -> None:
    folder = copy_scenario(tmp_path)
    old = route_geometry(folder / "two_bends.net.xml", ["road"], 1.0)
    (folder / "two_bends.net.xml").unlink()
    assert cli.main(["build-net", str(folder)]) == 0
    new = route_geometry(folder / "two_bends.net.xml", ["road"], 1.0)
    assert np.abs(old.left - new.left).max() < 1e-6


@pytest.mark.parametrize("sid", [s for s in SCENARIOS if s in ("curve_traffic", "junction")])
def test_moving_vehicles_in_the_fmu_inputs(sid: str) -> None:
    """Over a few steps, every moving SUMO vehicle within the radius is in the obstacle
    slots at the position and heading SUMO reports (front bumper -> centre)."""
    scn = loader.load(str(REPO / "sumo_nets" / sid))
    with sumo_and_controller(scn) as (world, ctrl, inputs):
        s = scn.start
        ls = world.session.ls
        moving = 0
        for k in range(200):
            world.step()
            if k % 50:
                continue
            obs = world.obstacles(s.x, s.y)
            inputs.set_obstacles(obs, s.x, s.y)
            n = ctrl.get(["obs.count"])["obs.count"]
            assert n == min(len(obs), cosim.NSB_MAX_OBS) and n > 0
            for j in range(n):
                got = ctrl.get([f"obs[{j}].{f}" for f in ("x", "y", "theta", "speed")])
                vid = obs[j].id
                fx, fy = ls.vehicle.getPosition(vid)
                th = math.radians(90.0 - ls.vehicle.getAngle(vid))
                L = ls.vehicle.getLength(vid)
                assert got[f"obs[{j}].x"] == pytest.approx(fx - L / 2 * math.cos(th), abs=1e-9)
                assert got[f"obs[{j}].y"] == pytest.approx(fy - L / 2 * math.sin(th), abs=1e-9)
                assert math.cos(got[f"obs[{j}].theta"] - th) == pytest.approx(1.0, abs=1e-12)
                assert got[f"obs[{j}].speed"] == pytest.approx(ls.vehicle.getSpeed(vid))
                moving += ls.vehicle.getSpeed(vid) > 1.0
        assert moving >= 3


def test_hulls_can_be_drawn_as_sumo_polygons(two_bends) -> None:
    """What --gui draws: each analysis' hull as a SUMO polygon (checked headless)."""
    world = SumoWorld(two_bends, seed=1)
    try:
        world.start(two_bends.start.x, two_bends.start.y, two_bends.start.theta)
        world.draw_hull("hull1", [[0, 0], [5, 0], [5, 5], [0, 5]], True)
        ls = world.session.ls
        assert "hull1" in ls.polygon.getIDList()
        assert len(ls.polygon.getShape("hull1")) == 5
    finally:
        world.close()


def test_lane_blocked_goes_around_the_car_on_the_waypoints_line(tmp_path: Path) -> None:
    """A car stopped on the waypoints' line in SUMO: the ego orbits it through the left lane
    on stretches the monitor verified, never stops, and keeps the footprint outside the
    LD-grown car and inside the LD-offset road."""
    scn = loader.load(str(REPO / "sumo_nets" / "lane_blocked"))
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done" and res.switches == 13, res.error
    df = pd.read_parquet(tmp_path / "steps.parquet")
    avoid = df[df["mode"] == "avoid"]
    assert len(avoid) > 100 and "stop" not in set(df["mode"])
    assert set(avoid["avoid_dir"]) == {-1}, "clockwise: passed on its left, in the left lane"
    car = scn.obstacles[0]
    beside = df[(df.x > car.x - car.length / 2) & (df.x < car.x + car.length / 2)]
    assert len(beside) and beside.y.min() > 0.0, "beside the car the ego is in the left lane"
    grown = road.rectangle(car.x, car.y, car.heading, car.length, car.width).buffer(
        scn.road.LD, join_style=2)
    ego = [road.rectangle(x, y, th, 4.0, 1.8, back=0.7) for x, y, th in
           zip(df.x, df.y, df.theta)]
    assert min(e.distance(grown) for e in ego) > 0.3
    assert max(abs(y) for e in ego for _, y in e.exterior.coords) < 3.5 - scn.road.LD
    log = (tmp_path / "fmu.log").read_text()
    assert re.search(r"clockwise at [0-9.]+ m/s: VERIFIED: avoiding over 75 steps, clear", log)
    assert "enters" not in log and "leaving the orbit" in log
    assert "mode nominal -> avoid (speed set-point 4.00 m/s)" in log
    assert "mode avoid -> nominal" in log  # every mode change is a logger event
    from nsbswr_cosim import plots

    png = plots.avoidance_run(scn, df, pd.read_csv(tmp_path / "obstacles.csv"),
                              tmp_path / "avoidance.png")
    assert png is not None and png.stat().st_size > 10_000


def test_a_placement_left_at_close_does_not_leak_into_the_next_run(two_bends) -> None:
    """libsumo applies a moveToXY no step consumed to the next simulation's ego: a session
    closed right after placing the ego must not make the next scenario's ego vanish."""
    world = SumoWorld(two_bends, seed=1)
    world.start(two_bends.start.x, two_bends.start.y, two_bends.start.theta)  # places the ego
    world.close()
    other = loader.load(str(REPO / "sumo_nets" / "lane_blocked"))
    nxt = SumoWorld(other, seed=1)
    try:
        nxt.start(other.start.x, other.start.y, other.start.theta)
        assert nxt.step().ego_present
    finally:
        nxt.close()


def test_clearance_to_moving_traffic_is_taken_step_by_step(tmp_path: Path) -> None:
    """curve_traffic: summary.json's clearances, for a SUMO-only road (the route's lanes),
    are the smallest footprint-to-border and ego-to-vehicle distances at equal steps
    (recomputed here row by row with shapely)."""
    scn = loader.load(str(REPO / "sumo_nets" / "curve_traffic"))
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    df = pd.read_parquet(tmp_path / "steps.parquet").set_index("step")
    obs = pd.read_csv(tmp_path / "obstacles.csv")
    v = scn.vehicle
    geom = route_geometry(scn.sumo.net, list(scn.sumo.route), 0.5)
    border = min(road.clearance(road.footprint(v, r.x, r.y, r.theta), geom)
                 for r in df.itertuples())
    assert res.extra["min_road_clearance"] == round(border, 4)
    best = min(
        road.rectangle(df.x[r.step], df.y[r.step], df.theta[r.step], v.length, v.width,
                       back=v.rear_overhang).distance(
            road.rectangle(r.x, r.y, r.theta, r.length, r.width))
        for r in obs.itertuples())
    assert abs(res.extra["min_obstacle_clearance"] - best) < 1e-3
    assert best < 5.0, "the slower car ahead comes close: the figure is about moving traffic"


@pytest.mark.parametrize("sid, s_along, yaw_deg", [("straight_parked", 20.0, 0.0),
                                                     ("straight_parked", 20.0, 10.0),
                                                     ("two_bends", 30.0, -15.0),
                                                     ("two_bends", 55.0, 25.0)])
def test_a_yawed_egos_sumo_box_is_centred_on_its_footprint(sid: str, s_along: float,
                                                           yaw_deg: float) -> None:
    """SUMO judges a vehicle by a strip along its lane, from the point it is given back one
    length along the lane's curve at that point's lateral offset: for an ego yawed off its
    lane, on a straight lane or in a bend, that strip's middle is the footprint's centre
    (SUMO's lane position and lateral offset against shapely's projection of the centre),
    not 0.35 m or more beside it as with the front bumper given."""
    scn = loader.load(str(REPO / "sumo_nets" / sid))
    v = scn.vehicle
    world = SumoWorld(scn, seed=1)
    try:
        world.start(scn.start.x, scn.start.y, scn.start.theta)
        world.step()
        ls = world.session.ls
        lane = ls.vehicle.getLaneID("ego")
        line = LineString(ls.lane.getShape(lane))
        p, q = line.interpolate(s_along), line.interpolate(s_along + 0.01)
        lane_th = math.atan2(q.y - p.y, q.x - p.x)
        th = lane_th + math.radians(yaw_deg)
        # a rear axle that puts the footprint's centre 0.3 m left of the lane at s_along
        a = v.length / 2 - v.rear_overhang
        cx, cy = p.x - 0.3 * math.sin(lane_th), p.y + 0.3 * math.cos(lane_th)
        x, y = cx - a * math.cos(th), cy - a * math.sin(th)
        for _ in range(2):  # the second placement knows where SUMO has the box
            world.place_ego(x, y, th, 0.0)
            world.step()
        assert ls.vehicle.getLaneID("ego") == lane
        mid = ls.vehicle.getLanePosition("ego") - v.length / 2
        assert mid == pytest.approx(line.project(shapely.Point(cx, cy)), abs=0.02)
        assert ls.vehicle.getLateralLanePosition("ego") == pytest.approx(0.3, abs=0.02)
    finally:
        world.close()
