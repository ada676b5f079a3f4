"""Limit-cycle obstacle avoidance in NSbSWR.fmu (issue 6): a parked car on the straight line
to the waypoint is passed around on an elliptic orbit, the footprint stays outside the
LD-grown car, and the waypoint is still reached; with the monitor on, every stretch of the
orbit is verified before it is driven, and the reachable set of the avoidance law contains
Monte Carlo runs of the real controller (through the C API)."""

from __future__ import annotations

import pytest
from conftest import REPO, drive_past

from nsbswr_cosim import loader, road

CAR = {"x": 30.0, "y": 0.4, "theta": 0.0, "length": 4.5, "width": 1.8, "speed": 0.0}
LD = 1.0


def drive(nsbswr_fmu, vehicle_fmu, car: dict, avoid: bool, steps: int = 1500,
          grow: float = LD, **extra) -> dict:
    """Close the loop controller -> vehicle with one static obstacle; return the trace
    (gap: to the car grown by ``grow``)."""
    params = {"wp.count": 1, "wp[0].x": 60.0, "wp[0].y": 0.0, "wp[0].fixed_theta": True,
              "wp[0].theta": 0.0, "wp[0].V_T": 4.0, "LD": LD, "avoid.mode": avoid,
              "reach.mode": 0, **extra}
    tr = drive_past(nsbswr_fmu, vehicle_fmu, params, lambda t: car,
                    ["mode", "avoid.dir", "avoid.radius"], steps, grow=grow)
    tr["dir"], tr["R"] = tr["avoid.dir"], max(tr["avoid.radius"])
    return tr


def test_without_avoidance_the_ego_drives_into_the_parked_car(nsbswr_fmu, vehicle_fmu) -> None:
    """The baseline that makes the next tests mean something: the nominal law alone (no
    fail-safe) drives into the car itself."""
    tr = drive(nsbswr_fmu, vehicle_fmu, CAR, avoid=False, grow=0.0, **{"failsafe.mode": False})
    assert tr["gap"] < 0.0
    assert set(tr["mode"]) == {0}


@pytest.mark.parametrize("limits", [{}, {"a_max": 2.6, "b_max": 4.5, "b_emergency": 9.0}])
def test_without_avoidance_the_failsafe_stops_before_the_parked_car(nsbswr_fmu, vehicle_fmu,
                                                                    limits) -> None:
    """With the fail-safe (the default), the same run stops short of the car: braking at
    b_max (or at once, with no limit) is verified clear of the car grown by its margin, so the
    footprint never reaches the car, and the ego stands still in fail-safe mode (4)."""
    tr = drive(nsbswr_fmu, vehicle_fmu, CAR, avoid=False, grow=0.0, **limits)
    assert tr["gap"] > 0.0, "the footprint stays clear of the car itself"
    assert 4 in tr["mode"] and tr["mode"][-1] == 4 and not tr["done"]
    assert 5 not in tr["mode"], "no emergency: the stop was planned"


def test_limit_cycle_goes_around_the_parked_car(nsbswr_fmu, vehicle_fmu, tmp_path) -> None:
    tr = drive(nsbswr_fmu, vehicle_fmu, CAR, avoid=True)
    assert tr["done"], "the waypoint is reached after the detour"
    assert tr["gap"] > 0.0, "the footprint never enters the LD-grown car"
    assert 1 in tr["mode"] and tr["mode"][-1] == 0, "avoid mode entered and left"
    # the car sits left of the line (y = +0.4), so the ego passes it on the right
    assert {d for d in tr["dir"] if d} == {1}
    passing = [y for x, y in zip(tr["x"], tr["y"]) if abs(x - CAR["x"]) < 1.0]
    assert passing and max(passing) < CAR["y"] - CAR["width"] / 2 - LD
    assert "limit-cycle avoidance around an ellipse" in tr["log"]
    assert "no longer obstructed" in tr["log"]
    import numpy as np

    from nsbswr_cosim import core, plots

    o = core.orbit([CAR[k] for k in ("x", "y", "theta", "length", "width")], LD + 0.9 + 0.3,
                   1.0, 3.0, 4.0, 1)
    assert abs(o.b - tr["R"]) < 1e-9, "the FMU's orbit is the C API's"
    png = plots.avoidance(np.array(tr["x"]), np.array(tr["y"]), np.array(tr["mode"]) == 1, CAR,
                          LD, (o.a, o.b), [(60.0, 0.0)], tmp_path / "avoid.png")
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

    from nsbswr_cosim import cosim

    f = tmp_path / "scenario.toml"
    f.write_text(SCENARIO.replace("{enabled}", enabled))
    scn = loader.load(str(f))
    assert scn.avoidance.enabled is (enabled == "true")
    res = cosim.run(scn, tmp_path / "out", progress=False)
    assert res.stop_reason == ("done" if enabled == "true" else "blocked")
    df = pd.read_parquet(tmp_path / "out" / "steps.parquet")
    grown = road.rectangle(30.0, 0.4, 0.0, 4.5, 1.8).buffer(LD, join_style=2)
    gap = min(road.rectangle(x, y, th, 4.0, 1.8, back=0.7).distance(grown)
              for x, y, th in zip(df["x"], df["y"], df["theta"]))
    if enabled == "true":
        assert (df["mode"] == "avoid").sum() > 50
        assert set(df.loc[df["mode"] == "avoid", "avoid_dir"]) == {1}
        assert gap > 0.0 and res.switches == 2
    else:  # the nominal law would drive through the car: the fail-safe stops it before
        assert set(df["mode"]) <= {"nominal", "failsafe"} and set(df["avoid_dir"]) == {0}
        assert gap == 0.0  # it enters the LD-grown car ...
        car = road.rectangle(30.0, 0.4, 0.0, 4.5, 1.8)
        assert min(road.rectangle(x, y, th, 4.0, 1.8, back=0.7).distance(car)
                   for x, y, th in zip(df["x"], df["y"], df["theta"])) > 0.1  # ... not the car


def test_bad_avoidance_value_names_file_and_key(tmp_path) -> None:
    from nsbswr_cosim import scenario

    f = tmp_path / "scenario.toml"
    f.write_text(SCENARIO.replace("{enabled}", "true") + "mu = -1.0\n")
    with pytest.raises(scenario.ScenarioError, match=r"scenario\.toml.*avoidance\.mu"):
        loader.load(str(f))


def drive_monitored(nsbswr_fmu, vehicle_fmu, car: dict, w: float = 0.05, **extra) -> dict:
    """The detour with the enhanced monitor on (waypoints at 45 and 60 m)."""
    params = {"wp.count": 2, "wp[0].x": 45.0, "wp[0].y": 0.0, "wp[1].x": 60.0, "wp[1].y": 0.0,
              "wp[1].fixed_theta": True, "wp[1].theta": 0.0, "wp[0].V_T": 4.0,
              "wp[1].V_T": 4.0, "LD": LD, "avoid.mode": True, "reach.mode": 2,
              "unc.w.x": w, "unc.w.y": w, **extra}
    return drive_past(nsbswr_fmu, vehicle_fmu, params, lambda t: car,
                      ["mode", "avoid.dir", "reach.status"], 2500, grow=LD)


def test_monitored_detour_is_verified_stretch_by_stretch(nsbswr_fmu, vehicle_fmu) -> None:
    tr = drive_monitored(nsbswr_fmu, vehicle_fmu, CAR)
    assert tr["done"] and tr["gap"] > 0.5
    log = tr["log"]
    assert log.count("counter-clockwise at 4.00 m/s: VERIFIED: avoiding over 75 steps, clear") >= 5
    assert "enters" not in log.split("limit-cycle avoidance")[1]
    assert "the nominal law is verified clear" in log and "leaving the orbit" in log
    assert 3 not in tr["mode"], "never stopped"


@pytest.mark.parametrize("failsafe", [False, True])
def test_no_room_on_either_side_stops_before_the_car(nsbswr_fmu, vehicle_fmu, failsafe) -> None:
    """A corridor too narrow for the orbit (road borders 2.5 m from the line on both sides):
    neither direction verifies. Without the fail-safe the ego stops at once and never
    touches the grown car; with it, the nominal law drives on and the fail-safe stops the
    ego short of the car itself (its margin), where it stands still."""
    import numpy as np

    bnd = {"bnd_left.count": 2, "bnd_right.count": 2, "failsafe.mode": failsafe}
    for k, x in enumerate((-10.0, 80.0)):
        bnd |= {f"bnd_left[{k}].x": x, f"bnd_left[{k}].y": 2.5 + LD,
                f"bnd_right[{k}].x": x, f"bnd_right[{k}].y": -2.5 - LD}
    tr = drive_monitored(nsbswr_fmu, vehicle_fmu, CAR, **bnd)
    assert not tr["done"]
    assert np.ptp(tr["x"][-100:]) < 1e-9, "standing still"
    if failsafe:
        assert tr["mode"][-1] == 4 and 5 not in tr["mode"]
        assert "no verified way around obstacle slot 0: the nominal law under the fail-safe" \
            in tr["log"]
        ego = road.rectangle(tr["x"][-1], tr["y"][-1], 0.0, 4.0, 1.8, back=0.7)
        car = road.rectangle(CAR["x"], CAR["y"], CAR["theta"], CAR["length"], CAR["width"])
        assert 0.2 <= ego.distance(car) < 1.0  # at the fail-safe's margin, not before
    else:
        assert tr["gap"] > 0.5
        assert 3 in tr["mode"] and "no verified way around obstacle slot 0: stop" in tr["log"]


@pytest.mark.parametrize("exit_rule,seen", [(False, False), (True, False), (False, True)])
def test_avoidance_reach_set_contains_monte_carlo_runs(exit_rule: bool, seen: bool) -> None:
    """Soundness of nsb_reach_avoid: 200 runs of the real controller (avoidance steering
    from the C API, then the nominal law once the obstruction test ends it) with random
    initial states in the box and random disturbances within the bounds stay inside the
    step boxes, with the steps right (fixed horizon, and the exit into the nominal law);
    with ``seen`` the controller works on the pose plus a perception error within n
    (sweep_avoid.check_avoid, the soundness sweep's detour check)."""
    import math

    from nsbswr_cosim import core, sweep, sweep_avoid

    D = math.pi / 180
    g = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
    lim = core.CLimits(2.5, 20 * D, 10.0)
    tgt = core.waypoint_array([(45.0, 0.0, 0.0, 4.0, 1.0, 15 * D)])[0]
    wb = (0.01, 0.01, 0.1 * D)
    nb = (0.04, 0.04, 0.5 * D) if seen else (0.0, 0.0, 0.0)
    case = sweep.Case(tgt, lim, -0.25, (0.05, 0.05, 0.5 * D), wb, nb, start_xy=(12.0, -1.0),
                      gains=g)
    ac = sweep_avoid.AvoidCase(case, (30.0, 0.4, 0.0, 4.5, 1.8), 1, 0 if exit_rule else 150)
    r = sweep_avoid.check_avoid(ac, runs=200, seed=6, horizon=900)
    assert r.status == "VERIFIED"
    assert r.mc_outside == 0


def test_weaving_past_parked_cars_on_both_sides(tmp_path) -> None:
    """straight_parked with avoidance on: seven cars, whose input slots reorder as the ego
    passes them (the avoided car is known by where it stands), several of them close enough
    that the ego starts inside their ellipse (no orbit from there): every waypoint is
    reached without a stop."""
    import pandas as pd

    from nsbswr_cosim import cosim

    scn = loader.load(str(REPO / "sumo_nets" / "straight_parked"),
                        overrides=["avoidance.enabled=true"])
    res = cosim.run(scn, tmp_path, progress=False, sumo=False)
    assert res.stop_reason == "done" and res.switches == 18
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert (df["mode"] == "avoid").sum() > 100 and "stop" not in set(df["mode"])
