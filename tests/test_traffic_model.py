"""Traffic that keeps the rules, against SUMO's own drivers, with the lane model on
(``[sumo] lane_model = true``; the kinematic model is the default): the lane model of a
moving vehicle's occupancy (its path along its lanes, its stop where it must yield) holds every
logged SUMO vehicle of real runs, but for lane changes begun after the prediction (a lane
change is the changer's to make safely); and it is what lets the ego drive: a car creeping
up to a junction where the ego has priority no longer holds it."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from nsbswr_cosim import cosim, loader, traffic_check
from nsbswr_cosim.sumo.network import route_conflict_areas

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, tuple]:
    base = tmp_path_factory.mktemp("traffic")
    out = {}
    for sid in ("junction", "curve_traffic", "lane_change", "roundabout"):
        scn = loader.load(str(REPO / "sumo_nets" / sid), ["sumo.lane_model=true"])
        out[sid] = (scn, cosim.run(scn, base / sid, progress=False, sumo=True), base / sid)
    return out


def test_every_logged_vehicle_stays_in_its_predicted_occupancy(runs) -> None:
    results = {sid: traffic_check.check_run(folder) for sid, (_, _, folder) in runs.items()}
    assert sum(r.checked for r in results.values()) > 2000  # really checked
    for sid, r in results.items():
        outside = [b for b in r.breaches if not b.lane_change]
        assert outside == [], (sid, outside[:3])
    # the lane model is what was checked: SUMO's moving vehicles had their paths
    obs = pd.read_csv(runs["roundabout"][2] / "obstacles.csv", keep_default_na=False,
                      dtype={"path": str})
    moving = obs[obs.speed > 0.1]
    assert (moving.path != "").mean() > 0.9


def test_a_lane_change_after_the_prediction_is_the_one_thing_it_leaves_out(runs) -> None:
    """lane_change's middle flow changes lanes: those footprints leave the occupancy
    predicted before the change (and are counted as such), nothing else does."""
    r = traffic_check.check_run(runs["lane_change"][2])
    assert r.breaches and all(b.lane_change for b in r.breaches)


def test_a_car_yielding_at_the_junction_is_bounded_short_of_the_ego_box(runs) -> None:
    """junction: the crossing cars yield to the ego on the priority road. Their occupancy
    stops where their path enters the ego's box (s_max), also once they creep past their
    stop line into the junction as SUMO's drivers do; so the ego crosses without waiting
    (it stood in the junction for 9.5 s before) and no crossing car comes into its box
    while it is bounded."""
    scn, res, folder = runs["junction"]
    assert res.stop_reason == "done" and res.extra["time_stopped_s"] < 0.5
    assert res.extra["stopped_in_junction_s"] == 0.0
    obs = pd.read_csv(folder / "obstacles.csv", keep_default_na=False, dtype={"lane": str})
    inside = obs[obs.lane.str.startswith(":C") & (obs.s_max > 0)]
    assert len(inside) > 10  # bounded inside the junction, not only at the stop line
    from shapely.geometry import Polygon

    from nsbswr_cosim import road

    box = Polygon(route_conflict_areas(scn.sumo.net, list(scn.sumo.route))[0])
    for r in inside.itertuples():
        assert not box.intersects(road.rectangle(r.x, r.y, r.theta, r.length, r.width))


def test_the_roundabout_is_entered_on_a_gap_and_left(runs) -> None:
    """roundabout: the ego yields to the ring, enters on a verified gap and leaves to the
    north, with no contact; its junction box is the entry only, so it may queue on the
    ring (a box round the whole ring would overlap the next junction's)."""
    scn, res, _ = runs["roundabout"]
    assert res.stop_reason == "done" and res.switches == len(scn.waypoints)
    assert res.extra["contacts"] == 0 and res.extra["collisions"] == 0
    boxes = route_conflict_areas(scn.sumo.net, list(scn.sumo.route))
    from shapely.geometry import Polygon

    polys = [Polygon(b) for b in boxes]
    assert len(polys) == 3 and all(not a.intersects(b) for a, b in zip(polys, polys[1:]))
