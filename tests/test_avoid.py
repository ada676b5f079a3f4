"""Limit-cycle obstacle avoidance in NSbSWR.fmu (issue 6): a parked car on the straight line
to the waypoint is passed around on an orbit, the footprint stays outside the LD-grown car,
and the waypoint is still reached."""

from __future__ import annotations

import pytest
from conftest import drive_past

from nsbswr_cosim import road

CAR = {"x": 30.0, "y": 0.4, "theta": 0.0, "length": 4.5, "width": 1.8, "speed": 0.0}
LD = 1.0


def drive(nsbswr_fmu, vehicle_fmu, car: dict, avoid: bool, steps: int = 1500) -> dict:
    """Close the loop controller -> vehicle with one static obstacle; return the trace."""
    params = {"wp.count": 1, "wp[0].x": 60.0, "wp[0].y": 0.0, "wp[0].fixed_theta": True,
              "wp[0].theta": 0.0, "wp[0].V_T": 4.0, "LD": LD, "avoid.mode": avoid,
              "reach.mode": 0}
    tr = drive_past(nsbswr_fmu, vehicle_fmu, params, lambda t: car,
                    ["mode", "avoid.dir", "avoid.radius"], steps, grow=LD)
    tr["dir"], tr["R"] = tr["avoid.dir"], max(tr["avoid.radius"])
    return tr


def test_without_avoidance_the_ego_drives_into_the_parked_car(nsbswr_fmu, vehicle_fmu) -> None:
    """The baseline that makes the next test mean something: the nominal law alone hits it."""
    tr = drive(nsbswr_fmu, vehicle_fmu, CAR, avoid=False)
    assert tr["gap"] < 0.0
    assert set(tr["mode"]) == {0}


def test_limit_cycle_goes_around_the_parked_car(nsbswr_fmu, vehicle_fmu, tmp_path) -> None:
    tr = drive(nsbswr_fmu, vehicle_fmu, CAR, avoid=True)
    assert tr["done"], "the waypoint is reached after the detour"
    assert tr["gap"] > 0.0, "the footprint never enters the LD-grown car"
    assert 1 in tr["mode"] and tr["mode"][-1] == 0, "avoid mode entered and left"
    # the car sits left of the line (y = +0.4), so the ego passes it on the right
    assert {d for d in tr["dir"] if d} == {1}
    passing = [y for x, y in zip(tr["x"], tr["y"]) if abs(x - CAR["x"]) < 1.0]
    assert passing and max(passing) < CAR["y"] - CAR["width"] / 2 - LD
    assert "limit-cycle avoidance, counter-clockwise orbit" in tr["log"]
    assert "no longer obstructed" in tr["log"]
    import numpy as np

    from nsbswr_cosim import plots

    png = plots.avoidance(np.array(tr["x"]), np.array(tr["y"]), np.array(tr["mode"]) == 1, CAR,
                          LD, tr["R"], (60.0, 0.0), tmp_path / "avoid.png")
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize("y", [-0.4, 0.4])
def test_orbit_side_follows_the_obstacle_side(nsbswr_fmu, vehicle_fmu, y: float) -> None:
    tr = drive(nsbswr_fmu, vehicle_fmu, dict(CAR, y=y), avoid=True)
    assert tr["done"] and tr["gap"] > 0.0
    assert {d for d in tr["dir"] if d} == ({1} if y > 0 else {-1})


def test_a_car_beside_the_line_does_not_trigger_avoidance(nsbswr_fmu, vehicle_fmu) -> None:
    tr = drive(nsbswr_fmu, vehicle_fmu, dict(CAR, y=9.0), avoid=True)
    assert tr["done"] and set(tr["mode"]) == {0}


SCENARIO = """
[scenario]
description = "A parked car on the line between two waypoints"
duration = 30.0
[start]
x = 0.0
y = 0.0
theta_deg = 0.0
[[obstacles]]
x = 30.0
y = 0.4
heading_deg = 0.0
length = 4.5
width = 1.8
[waypoints]
V_T = 4.0
points = [ { x = 20.0, y = 0.0 }, { x = 60.0, y = 0.0 } ]
[monitor]
mode = "off"
[avoidance]
enabled = {enabled}
"""


@pytest.mark.parametrize("enabled", ["true", "false"])
def test_scenario_avoidance_through_the_master(tmp_path, enabled: str) -> None:
    """[avoidance] reaches NSbSWR.fmu through the scenario file, and the per-step log
    records the avoid mode and orbit direction."""
    import pandas as pd

    from nsbswr_cosim import cosim, scenario

    f = tmp_path / "scenario.toml"
    f.write_text(SCENARIO.replace("{enabled}", enabled))
    scn = scenario.load(str(f))
    assert scn.avoidance.enabled is (enabled == "true")
    res = cosim.run(scn, tmp_path / "out", progress=False)
    assert res.stop_reason == "done"
    df = pd.read_parquet(tmp_path / "out" / "steps.parquet")
    grown = road.rectangle(30.0, 0.4, 0.0, 4.5, 1.8).buffer(LD, join_style=2)
    gap = min(road.rectangle(x, y, th, 4.0, 1.8, back=0.7).distance(grown)
              for x, y, th in zip(df["x"], df["y"], df["theta"]))
    if enabled == "true":
        assert (df["mode"] == "avoid").sum() > 50
        assert set(df.loc[df["mode"] == "avoid", "avoid_dir"]) == {1}
        assert gap > 0.0 and res.switches == 2
    else:
        assert set(df["mode"]) == {"nominal"} and set(df["avoid_dir"]) == {0}
        assert gap == 0.0  # the nominal law drives through the LD-grown car


def test_bad_avoidance_value_names_file_and_key(tmp_path) -> None:
    from nsbswr_cosim import scenario

    f = tmp_path / "scenario.toml"
    f.write_text(SCENARIO.replace("{enabled}", "true") + "mu = -1.0\n")
    with pytest.raises(scenario.ScenarioError, match=r"scenario\.toml.*avoidance\.mu"):
        scenario.load(str(f))
