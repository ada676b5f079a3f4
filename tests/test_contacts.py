"""The exact contact judge (nsbswr_cosim/master/contacts.py): the ego's footprint against
every obstacle's each sample. Checked against the C core's separating-axis test on random
rectangles, and on real runs where the ego touches a parked car: SUMO reports nothing (it
does not compare vehicles side by side), the scenario world reports no collisions at all,
and the judge stops the run with a collision all the same."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest
from conftest import REPO
from hypothesis import given, settings
from hypothesis import strategies as st

from nsbswr_cosim import batch, cli, core, loader, logs, road
from nsbswr_cosim.master import sumo_driver
from nsbswr_cosim.master.contacts import ContactJudge
from nsbswr_cosim.sumo.collisions import ego_collisions
from nsbswr_cosim.traffic import Obstacle

VEH = loader.load(str(REPO / "sumo_nets" / "two_bends")).vehicle
coord = st.floats(-6.0, 6.0)
angle = st.floats(-math.pi, math.pi)
size = st.floats(0.5, 12.0)


@settings(max_examples=400, derandomize=True, deadline=None)
@given(coord, coord, angle, coord, coord, angle, size, size)
def test_contact_iff_the_rectangles_intersect(x, y, th, ox, oy, oth, ol, ow) -> None:
    """A contact exactly where the C core's separating-axis test finds the two rectangles
    intersecting (the circle pre-filter never drops one); touching within 1e-9 m aside."""
    judge = ContactJudge(VEH)
    got = judge.contacts((x, y, th), [Obstacle("o", ox, oy, oth, ol, ow, 0.0)])
    ego = road.rectangle_corners(x, y, np.float64(th), VEH.length, VEH.width, VEH.rear_overhang)
    other = road.rectangle_corners(ox, oy, np.float64(oth), ol, ow)
    gap = road.rectangle(x, y, th, VEH.length, VEH.width, VEH.rear_overhang).distance(
        road.rectangle(ox, oy, oth, ol, ow))
    if 0.0 < gap < 1e-9:
        return
    assert bool(got) == core.convex_intersect(ego, other)
    if got:
        assert got[0].other == "o" and got[0].area >= 0.0


def _touching(tmp_path, sumo: bool):
    """two_bends with the ego 3.4 m wide, its monitor and fail-safe off: on its nominal path
    it passes the parked car 0.73 m away, so its widened side touches it."""
    out = tmp_path / ("sumo" if sumo else "scenario")
    args = ["run", "two_bends", "--out", str(out), "--no-progress", "--set",
            "vehicle.width=3.4", "--set", 'monitor.mode="off"', "--set",
            "failsafe.enabled=false"] + ([] if sumo else ["--no-sumo"])
    return cli.main(args), out


@pytest.mark.parametrize("sumo", [True, False])
def test_a_contact_the_world_misses_stops_the_run(tmp_path, capsys, sumo) -> None:
    rc, out = _touching(tmp_path, sumo)
    assert rc == 1
    s = json.loads((out / "summary.json").read_text())
    assert s["stop_reason"] == "collision" and "contact with " in s["error"]
    assert s["extra"]["contacts"] == 1 and s["extra"]["collisions"] == 1
    assert s["extra"]["sumo_collisions"] == 0  # the world said nothing
    assert s["extra"]["verdict"] == "fail" and any(  # the summary carries the verdict
        r.startswith("stopped by collision") for r in s["extra"]["verdict_reasons"])
    if sumo:
        assert ego_collisions(out, "ego") == 0  # nor did SUMO's own collision output
    contact = [e for e in json.loads((out / "events.json").read_text())
               if e["event"] == "contact"]
    assert len(contact) == 1 and contact[0]["with"] in ("parked0", "obstacle0")
    # the footprints really overlap there (shapely on the logged poses, rebuilt)
    ex, ey, eth = contact[0]["ego"]
    ox, oy, oth = contact[0]["other"]
    assert road.rectangle(ex, ey, eth, 4.0, 3.4, 0.7).intersects(
        road.rectangle(ox, oy, oth, 4.5, 1.8))
    steps = logs.read_steps(out)
    assert steps["collision"].iloc[-1] and not steps["collision"].iloc[:-1].any()
    scn = loader.load("two_bends", ["vehicle.width=3.4"], sumo=sumo)
    assert "by the exact footprints" in batch.judge(scn, s)
    assert "FAIL: stopped by collision" in capsys.readouterr().err


def test_the_bundled_run_has_no_contact(tmp_path) -> None:
    scn_dir = tmp_path / "two_bends"
    shutil.copytree(REPO / "sumo_nets" / "two_bends", scn_dir)
    assert cli.main(["run", str(scn_dir), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["extra"]["contacts"] == 0 and s["extra"]["min_obstacle_clearance"] > 0.5
    assert s["extra"]["verdict"] == "pass" and s["extra"]["verdict_reasons"] == []
    # reach.json names a predicted obstacle by SUMO's id, beside its FMU slot
    named = [(a["risk_obstacle"], a["risk_slot"])
             for a in json.loads((tmp_path / "o" / "reach.json").read_text())
             if a["risk_kind"] == "obstacle"]
    assert named and all(n == ("parked0", 0) for n in named)


def test_sumo_driver_beside_the_ego(tmp_path) -> None:
    """batch --sumo-driver: SUMO's own driver drives the same route in the same traffic
    (a plain SUMO vehicle of the ego's size and limits); its outcome and the ego's beside
    it are in the results, and a resumed batch keeps them."""
    task = batch.Task("junction", 1, sumo_driver=True)
    row = batch.run_batch([task], tmp_path / "b")[0]
    assert row.passed and row.driver_stop_reason == "done" and row.driver_contacts == 0
    assert row.versus == "both done" and row.time_ratio > 1.0  # the ego is the slower
    assert row.driver_finish_time == pytest.approx(row.finish_time / row.time_ratio)
    # how smoothly each drove: the ego stands at the junction, SUMO's driver does not
    assert row.time_stopped_s > 1.0 and row.driver_time_stopped_s == 0.0
    assert row.accel_sign_changes > 0 and row.driver_accel_sign_changes > 0
    assert row.peak_jerk > 0.0 and row.driver_peak_jerk > 0.0
    d = json.loads((batch.run_dir(tmp_path / "b", task) / "sumo_driver.json").read_text())
    assert d["stop_reason"] == "done" and d["finish_time"] == row.driver_finish_time
    again = batch.run_batch([task], tmp_path / "b", resume=True)[0]
    assert again.resumed and again.versus == "both done"
    assert sumo_driver.versus(False, sumo_driver.DriverResult("done", 9.0, 9.0)) == \
        "only SUMO's driver done"


def test_the_steps_carry_the_active_prediction(tmp_path) -> None:
    """steps.*: each sample names what the last analysis still predicts and with what, and
    whether a prediction was cleared; on two_bends the parked car is predicted by its id."""
    assert cli.main(["run", "two_bends", "--out", str(tmp_path), "--no-progress"]) == 0
    s = logs.read_steps(tmp_path)
    assert set(s["prediction"]) <= {"", "left", "right", "obstacle"}
    assert set(s.loc[s["prediction"] == "obstacle", "prediction_with"]) == {"parked0"}
    assert (s.loc[s["prediction"] != "obstacle", "prediction_with"] == "").all()
    assert s["prediction_mitigated"].any() and not (
        s["prediction_mitigated"] & (s["prediction"] != "")).any()


def test_a_run_warns_when_the_ego_cannot_fit_its_lane(tmp_path) -> None:
    """A 3.2 m wide ego in junction's 3.5 m lanes with 0.2 m margins: warned at the start
    (summary warnings, a lane_too_narrow event); the bundled run is not warned."""
    assert cli.main(["run", "junction", "--out", str(tmp_path / "wide"), "--no-progress",
                     "--set", "vehicle.width=3.2"]) == 1
    s = json.loads((tmp_path / "wide" / "summary.json").read_text())
    assert "3.50 m wide" in s["extra"]["warnings"][0]
    ev = json.loads((tmp_path / "wide" / "events.json").read_text())
    assert ev[0]["event"] == "lane_too_narrow" and ev[0]["needed"] == pytest.approx(3.7)
    assert cli.main(["run", "junction", "--out", str(tmp_path / "ok"), "--no-progress"]) == 0
    assert "warnings" not in json.loads((tmp_path / "ok" / "summary.json").read_text())["extra"]
