"""Verified lane changes (fmu/src/policy/lanes.h) and the follower rule of the fail-safe: the
gap acceptance refuses a change while a car comes in the target lane and takes it once the
gap is wide enough for that car to react and stop; the network gives each waypoint the
lanes beside it; in SUMO the ego passes parked cars in its lane by changing lanes through
real traffic, with no contact."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
from conftest import REPO

from nsbswr_cosim import core, cosim, loader
from nsbswr_cosim.sumo.network import lane_offsets

DEG = math.pi / 180.0
LIM = core.CLimits(2.5, 20 * DEG, 10.0)
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
HALF = (0.05, 0.05, 0.5 * DEG)
RSS = (1.0, 4.0)  # a follower's reaction [s] and braking [m/s^2]: the FMU's defaults


def left_lane(y: float = 3.2):
    """Waypoints of a lane change to the lane 3.2 m to the left of an ego at the origin."""
    wps = core.waypoint_array([(x, y, 0.0, 7.0, 1.0, 15 * DEG) for x in (12.0, 20.0, 28.0,
                                                                          36.0, 44.0)])
    core.headings(wps)
    return wps


def change(obstacles=(), follow=RSS, V0: float = 5.0) -> bool:
    ok, _ = core.lane_change(GAINS, LIM, left_lane(), 0, (0.0, 0.0, 0.0), HALF, V0, 15.0,
                             b=4.5, a=2.6, w_bound=(0.05, 0.05, 0.5 * DEG),
                             obstacles=obstacles, follow=follow, hold=3.0)
    return ok


def car(x: float, y: float = 3.2, speed: float = 12.0) -> tuple[float, ...]:
    return (x, y, 0.0, 4.5, 1.8, speed)


def test_a_lane_change_waits_for_the_car_coming_in_the_target_lane() -> None:
    """Free target lane: the change verifies. A car 15 m behind in it at 12 m/s: refused.
    A car parked in the target lane 14 m ahead: refused; one in the ego's own lane, which it
    leaves: no bar."""
    assert change()
    assert not change([car(-15.0)])
    assert not change([car(14.0, speed=0.0)])
    assert change([car(30.0, y=0.0, speed=0.0)])


def test_a_cut_in_leaves_the_follower_room_to_react_and_stop() -> None:
    """From a stand-still behind a parked car, with a car 70 m behind in the target lane at
    12 m/s: a follower that reacts within 1 s and brakes at 4 m/s^2 stops 41.6 m on, short
    of the ego, so the change verifies; with any behaviour (speeding up at 3 m/s^2 all the
    5 s the change and its stop take) it does not; 30 m behind, neither."""
    assert change([car(-70.0)], V0=0.0)
    assert not change([car(-70.0)], follow=(0.0, 0.0), V0=0.0)
    assert not change([car(-30.0)], V0=0.0)


def test_a_follower_keeps_its_distance_the_ego_does_not_brake_for_it() -> None:
    """An ego at 8 m/s with a car 9 m behind it at 10 m/s: under the follower rule the
    command goes (the car answers for closing in); with any behaviour no stop verifies."""
    wps = core.waypoint_array([(60.0, 0.0, 0.0, 8.0, 1.0, 15 * DEG)])
    follower = [car(-9.0, y=0.0, speed=10.0)]
    modes = {}
    for follow in (RSS, (0.0, 0.0)):
        fs = core.FailSafe(GAINS, LIM, wps, b=4.5, b_emergency=9.0, follow=follow, hold=3.0)
        fs.state.V_prev = 8.0
        modes[follow] = fs.decide(0, (0.0, 0.0, 0.0), HALF, 8.0, 0.0, obstacles=follower)[0]
    assert modes[RSS] == "nominal" and modes[(0.0, 0.0)] != "nominal", modes


def test_each_waypoint_gets_the_lanes_beside_it() -> None:
    """On the three 3.2 m lanes of lane_change: the right lane has a lane on its left only,
    the middle one both, the left one on its right only; past the road's end, none."""
    net = REPO / "sumo_nets" / "lane_change" / "lane_change.net.xml"
    got = lane_offsets(net, ["road"], [(100.0, -3.2), (100.0, 0.0), (100.0, 3.2),
                                       (265.0, -3.2)])
    want = [(3.2, 0.0), (3.2, 3.2), (0.0, 3.2), (0.0, 0.0)]
    assert np.allclose(got, want, atol=1e-6), got


def test_the_ego_passes_parked_cars_by_lane_changes_through_traffic(tmp_path: Path) -> None:
    """lane_change: two cars parked in the ego's lane, a flow in the middle lane. The ego
    changes lanes round each and back (four changes), reaches every waypoint, and no
    footprint of it ever touches another vehicle's (the exact judge)."""
    scn = loader.load(str(REPO / "sumo_nets" / "lane_change"))
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done" and res.switches == 30, res.error
    extra = json.loads((tmp_path / "summary.json").read_text())["extra"]
    assert extra["lane_changes"] == 4 and extra["contacts"] == 0, extra
    df = pd.read_parquet(tmp_path / "steps.parquet")
    for x in (62.0, 160.0):  # beside each parked car the ego is in the middle lane
        beside = df[(df.x > x - 2.25) & (df.x < x + 2.25)]
        assert len(beside) and beside.y.min() > -1.6, x
    assert "emergency" not in set(df["mode"])


def test_without_avoidance_a_lane_change_passes_the_blocking_car(tmp_path: Path) -> None:
    """lane_blocked with the limit cycle off and lane changes on: through the left lane
    and back, all 13 waypoints, never standing."""
    scn = loader.load(str(REPO / "sumo_nets" / "lane_blocked"),
                      ["avoidance.enabled=false", "lanes.change=true"])
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done" and res.switches == 13, res.error
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert set(df["lane"]) == {0, 1} and "stop" not in set(df["mode"])
    assert (df["V_applied"] > 0.5).iloc[200:].all()


def test_new_fits_LD_to_the_lanes(tmp_path: Path) -> None:
    """LD is what an ego at its lane's centre keeps to the lane's edges less 0.2 m, within
    [0.2, 1]: 0.5 m for 3.2 m lanes, the paper's 1 m for wide ones; `new` writes it for the
    route's narrowest lane."""
    from nsbswr_cosim import cli
    from nsbswr_cosim.sumo.network import fitted_LD

    assert [fitted_LD(w) for w in (2.5, 3.2, 3.5, 5.0, math.inf)] == [0.2, 0.5, 0.65, 1.0,
                                                                        1.0]
    net = REPO / "sumo_nets" / "lane_change" / "lane_change.net.xml"
    folder = tmp_path / "mine"
    assert cli.main(["new", str(folder), "--net", str(net), "--from", "road", "--to",
                     "road"]) == 0
    assert loader.load(str(folder)).LD == 0.5
