"""Risk assessment: the C geometry kernels against shapely on a zoo of hand-made cases
(degenerate ones included), the risk check on known geometry, and in the Section 4.2
scenario: intersections predicted exactly where an independent shapely check of the
hulls against the LD lines and the inflated parked car finds them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import drive_past
from shapely.geometry import LineString, MultiPoint, Point, Polygon
from shapely.geometry.polygon import orient

from nsbswr_cosim import core, cosim, road

ZOO_POINTS = {
    "square": [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)],
    "collinear": [(0, 0), (1, 1), (2, 2), (3, 3)],
    "one point": [(2.0, 3.0)],
    "two points": [(0, 0), (4, 1)],
    "duplicates": [(0, 0), (0, 0), (1, 0), (1, 0), (0, 1)],
    "random": [tuple(p) for p in np.random.default_rng(4).normal(size=(60, 2))],
    "circle": [(math.cos(a), math.sin(a)) for a in np.linspace(0, 2 * math.pi, 50)],
}


@pytest.mark.parametrize("name", ZOO_POINTS)
def test_convex_hull_matches_shapely(name: str) -> None:
    pts = ZOO_POINTS[name]
    h = core.convex_hull(pts)
    ref = MultiPoint(pts).convex_hull
    if ref.geom_type == "Polygon":
        assert Polygon(h).symmetric_difference(ref).area < 1e-12
        assert Polygon(h).exterior.is_ccw
    else:  # a point or a segment
        assert MultiPoint([tuple(p) for p in h]).convex_hull.equals(ref)


SEGMENTS = [
    ((0, 0, 1, 0), (0, 1, 1, 1)),          # parallel
    ((0, 0, 2, 2), (0, 2, 2, 0)),          # crossing
    ((0, 0, 1, 0), (1, 0, 2, 1)),          # touching at an end
    ((0, 0, 1, 0), (2, 0, 3, 0)),          # collinear, apart
    ((0, 0, 0, 0), (1, 1, 2, 1)),          # a point
    ((0, 0, 4, 0), (2, 1, 2, 3)),          # T-shaped, apart
]


@pytest.mark.parametrize(("s1", "s2"), SEGMENTS)
def test_segment_distance_matches_shapely(s1, s2) -> None:
    d, c = core.segment_distance([s1[:2], s1[2:]], [s2[:2], s2[2:]])
    L1, L2 = LineString([s1[:2], s1[2:]]), LineString([s2[:2], s2[2:]])
    assert d == pytest.approx(L1.distance(L2), abs=1e-12)
    assert Point(c[0]).distance(L1) < 1e-12 and Point(c[1]).distance(L2) < 1e-12


def rect(x, y, th, L, W):
    return list(road.rectangle(x, y, th, L, W).exterior.coords)[:4]


POLYS = [
    (rect(0, 0, 0, 4, 2), rect(5, 0, 0.3, 4, 2)),
    (rect(0, 0, 0, 4, 2), rect(3.9, 0, 0.0, 4, 2)),      # overlapping
    (rect(0, 0, 0, 4, 2), rect(4.0, 0, 0.0, 4, 2)),      # touching edges
    (rect(0, 0, 0.7, 4, 2), rect(2.5, 2.5, -0.4, 3, 1)),
    ([(0, 0), (2, 0), (1, 1.5)], rect(1, 3, 0, 1, 1)),
    (rect(0, 0, 0, 10, 10), rect(0, 0, 0.3, 1, 1)),       # one inside the other
]


@pytest.mark.parametrize(("P", "Q"), POLYS)
def test_convex_polygons_match_shapely(P, Q) -> None:
    A, B = Polygon(P), Polygon(Q)
    Pc = list(A.exterior.coords)[:-1] if A.exterior.is_ccw else list(A.exterior.coords)[:-1][::-1]
    Qc = list(B.exterior.coords)[:-1] if B.exterior.is_ccw else list(B.exterior.coords)[:-1][::-1]
    assert core.convex_intersect(Pc, Qc) == A.intersects(B)
    d, _ = core.convex_distance(Pc, Qc)
    assert d == pytest.approx(A.distance(B), abs=1e-12)


def test_polyline_side_sign_and_distance() -> None:
    line = [(0, 0), (10, 0), (20, 5)]
    for p in [(5, 2), (5, -3), (15, 0), (12, 6), (25, 4), (10, 0)]:
        s = core.polyline_side(line, p)
        assert abs(s) == pytest.approx(LineString(line).distance(Point(p)), abs=1e-12)
    assert core.polyline_side(line, (5, 2)) > 0 and core.polyline_side(line, (5, -3)) < 0


def test_risk_check_known_geometry() -> None:
    """A 2 m square hull between borders at y = +-3 with LD = 1: clear by 1 m each side;
    moved up by 1.5 m it enters the left LD band by 0.5 m; an inflated car hits it."""
    hull = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    left, right = [(-20, 3), (20, 3)], [(-20, -3), (20, -3)]
    r = core.risk_check(hull, left, right, LD=1.0)
    assert not r.risk and r.clear[0] == pytest.approx(1.0) and r.clear[1] == pytest.approx(1.0)
    up = [(x, y + 1.5) for x, y in hull]
    r = core.risk_check(up, left, right, LD=1.0)
    assert r.risk and core.RISK_KINDS[r.kind] == "left" and r.depth == pytest.approx(0.5)
    r = core.risk_check(hull, left, right, [(3.2, 0.0, 0.0, 4.0, 1.8, 0.0)], LD=1.0)
    assert r.risk and core.RISK_KINDS[r.kind] == "obstacle" and r.obstacle == 0
    assert math.isnan(core.risk_check(hull).clear[0])  # no boundary given: no claim
    touching = core.risk_check(hull, [(-20, 2), (20, 2)], right, LD=1.0)
    assert touching.risk  # a hull touching the LD line counts


@pytest.mark.parametrize("seed", range(6))
def test_clearance_to_long_wavy_borders_matches_shapely(seed: int) -> None:
    """A random convex hull between two 70 m, 32-point wavy borders (the FMU's window): the
    clearance to each is shapely's polygon-to-line distance, so the scan that skips border
    segments by their bounding boxes skips none that holds the closest pair."""
    rng = np.random.default_rng(seed)
    x = np.linspace(-30.0, 40.0, 32)
    left = np.column_stack([x, 3.0 + 0.6 * np.sin(0.4 * x + seed)])
    right = np.column_stack([x, -3.0 + 0.6 * np.cos(0.3 * x - seed)])
    pts = rng.uniform([-4.0, -1.5], [6.0, 1.5], size=(12, 2)) + [rng.uniform(-10, 20), 0.0]
    hull = orient(MultiPoint([tuple(p) for p in pts]).convex_hull, 1.0)  # counter-clockwise
    h = list(hull.exterior.coords)[:-1]
    r = core.risk_check(h, [tuple(p) for p in left], [tuple(p) for p in right], LD=0.0)
    assert not r.risk
    assert r.clear[0] == pytest.approx(LineString(left).distance(hull), abs=1e-9)
    assert r.clear[1] == pytest.approx(LineString(right).distance(hull), abs=1e-9)


@pytest.fixture(scope="module")
def predicted(two_bends, tmp_path_factory) -> list[dict]:
    out = tmp_path_factory.mktemp("risk")
    cosim.run(two_bends, out, progress=False, sumo=False)
    return json.loads(Path(out / "reach.json").read_text())


def test_predictions_match_an_independent_shapely_check(predicted, two_bends) -> None:
    """Per period: the FMU predicts an intersection iff the hull crosses the LD lines of the
    scenario road or the parked car grown by LD (shapely on the exact geometry; a margin of
    3 cm covers the FMU's chorded boundary window)."""
    g = road.geometry(two_bends.road, step=0.1)
    safe = g.safe_area
    o = two_bends.obstacles[0]
    car = road.rectangle(o.x, o.y, o.heading, o.length + 2 * two_bends.road.LD,
                         o.width + 2 * two_bends.road.LD)
    periods, agree = [], 0
    for a in predicted:
        hull = Polygon(a["hull"])
        hits_car = hull.intersects(car)
        margin_out = not safe.buffer(0.03).contains(hull)  # clearly outside
        margin_in = safe.buffer(-0.03).contains(hull)      # clearly inside
        if a["risk"]:
            periods.append(a["target"])
        if margin_out or hits_car:
            assert a["risk"], f"period {a['target']}: shapely finds an entry the FMU missed"
            agree += 1
        elif margin_in and not hits_car:
            assert not a["risk"], f"period {a['target']}: an entry shapely does not see"
            agree += 1
    assert agree >= len(predicted) - 1
    assert len(periods) >= 4  # intersections are predicted (the paper found 4 periods)
    assert any(a["risk_kind"] == "obstacle" for a in predicted)


def test_disabled_obstacle_slot_is_ignored(nsbswr_fmu, two_bends) -> None:
    from nsbswr_cosim.fmu import FMU

    with FMU(nsbswr_fmu, "r") as f:
        f.enter_initialization(0.0, cosim.nsbswr_parameters(two_bends))
        s = two_bends.start
        f.set({"pose.x": s.x, "pose.y": s.y, "pose.theta": s.theta, "obs.count": 1,
               "obs[0].x": s.x + 3.0, "obs[0].y": s.y, "obs[0].valid": False})
        f.exit_initialization()
        assert f.get(["risk", "clear.obs"]) == {"risk": False, "clear.obs": 1e9}
    with FMU(nsbswr_fmu, "r2") as f:
        f.enter_initialization(0.0, cosim.nsbswr_parameters(two_bends))
        f.set({"pose.x": s.x, "pose.y": s.y, "pose.theta": s.theta, "obs.count": 1,
               "obs[0].x": s.x + 3.0, "obs[0].y": s.y, "obs[0].valid": True})
        f.exit_initialization()
        got = f.get(["risk", "risk.kind", "risk.obstacle"])
        assert got == {"risk": True, "risk.kind": 3, "risk.obstacle": 0}


@pytest.mark.parametrize(("name", "value", "message"), [
    ("obs.count", 17, r"expected 'obs.count' in \[0, 16\]"),
    ("bnd_left.count", 33, r"expected 'bnd_left.count' in \[0, 32\]"),
    ("obs[3].x", math.nan, r"expected a finite value for 'obs\[3\].x'"),
])
def test_bad_risk_inputs(nsbswr_fmu, name, value, message) -> None:
    from nsbswr_cosim.fmu import FMU, FMUError

    with FMU(nsbswr_fmu, "b") as f, pytest.raises(FMUError, match=message):
        f.set({name: value})


def test_boundary_with_one_point_gives_no_claim() -> None:
    r = core.risk_check([(0, 0), (1, 0), (0, 1)], [(0, 5)], [], LD=1.0)
    assert not r.risk and math.isnan(r.clear[0])


@pytest.fixture(scope="module")
def adapted(two_bends, tmp_path_factory):
    import pandas as pd

    out = tmp_path_factory.mktemp("adapt")
    res = cosim.run(two_bends, out, progress=False, sumo=False)
    return (res, json.loads((out / "reach.json").read_text()),
            pd.read_parquet(out / "steps.parquet"), (out / "fmu.log").read_text())


def test_every_prediction_is_cleared_or_reported(adapted) -> None:
    """Algorithm 3 online: each predicted intersection ends either mitigated (a re-verified,
    VERIFIED hull free of every forbidden region) or unmitigated with its reason logged."""
    res, analyses, _, log = adapted
    assert res.extra["predicted_intersections"] >= 4
    assert res.extra["mitigated"] >= 1
    for a in analyses:
        if not a["predicted"]:
            continue
        if a["mitigated"]:
            assert not a["risk"] and a["status"] == "VERIFIED" and a["K_theta"] != 0.19
        else:
            assert f"wp[{a['target']}]: unmitigated" in log
    assert res.extra["mitigated"] + res.extra["unmitigated"] == res.extra[
        "predicted_intersections"]


def test_adapted_run_still_reaches_all_waypoints_stably(adapted) -> None:
    res, _, df, _ = adapted
    assert res.reached_all and res.switches == 12
    assert (df.K_theta > 0).all()  # stability needs K_theta > 0
    same = df.target.diff().fillna(1).to_numpy()[1:] == 0
    unsat = ~df.steer_saturated.to_numpy()[:-1]
    dv = np.diff(df.V_L.to_numpy())
    m = same & unsat
    assert m.sum() > 300 and np.all(dv[m] <= 1e-9 * np.abs(df.V_L.to_numpy()[:-1][m]) + 1e-12)
    assert df.gain_changes.iloc[-1] >= 1


def test_adaptation_off_changes_no_gain(two_bends, tmp_path) -> None:
    from dataclasses import replace

    scn = replace(two_bends, monitor=replace(two_bends.monitor, adapt="off"))
    res = cosim.run(scn, tmp_path, progress=False, sumo=False)
    analyses = json.loads((tmp_path / "reach.json").read_text())
    assert res.extra["gain_changes"] == 0 and res.extra["mitigated"] == 0
    periods = [a["target"] for a in analyses if a["predicted"]]
    assert len(periods) >= 4 and all(a["K_theta"] == 0.19 for a in analyses)


def test_early_stop_of_re_verifications_changes_no_decision(adapted, two_bends,
                                                            tmp_path) -> None:
    """A re-verification that already enters as deep as the best result stops early, and the
    run keeps every decision: the same analyses, K_theta, mitigations and trajectory as with
    adapt.early_stop off."""
    from dataclasses import replace

    import pandas as pd

    _, analyses, df, log = adapted
    assert log.count("stopped: the reachable space so far enters") >= 3
    scn = replace(two_bends, monitor=replace(two_bends.monitor, early_stop=False))
    cosim.run(scn, tmp_path, progress=False, sumo=False)
    full = json.loads((tmp_path / "reach.json").read_text())
    keys = ("target", "status", "t_f", "hull", "risk", "risk_kind", "risk_depth", "tried",
            "mitigated", "K_theta", "predicted")
    assert [{k: a[k] for k in keys} for a in analyses] == [{k: a[k] for k in keys} for a in full]
    assert df.equals(pd.read_parquet(tmp_path / "steps.parquet"))
    assert "stopped:" not in (tmp_path / "fmu.log").read_text()


def test_moving_obstacle_predicted_only_where_occupancies_overlap() -> None:
    """An ego going east to (40, 0) at 5 m/s and a car crossing northwards at x = 20 m
    (5 m/s, from y = -20 m) meet about 4 s in: the overlap is predicted in samples around
    that time only, not over the whole sweep; a car that has crossed long before is not."""
    g = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
    lim = core.CLimits(2.5, 20 * math.pi / 180, 10.0)
    t = core.CWaypoint(40.0, 0.0, 0.0, 5.0, 0.0, 1.0, 0.26)
    spec = core.reach_spec(g, lim, w_bound=(0.05, 0.05, 0.01), horizon=600)
    r = core.reach(spec, t, [[-0.05, 0.05], [-0.05, 0.05], [-0.01, 0.01]])
    assert r.verified
    crossing = (20.0, -20.0, math.pi / 2, 4.5, 1.8, 5.0)
    rk = core.risk_check(r.hull, obstacles=[crossing], apriori=r.apriori, a_max=0.5)
    assert rk.risk and core.RISK_KINDS[rk.kind] == "obstacle"
    # independent: when do the nominal footprints (grown by LD) overlap?
    sim = core.simulate(g, lim, core.waypoint_array([(40.0, 0.0, 0.0, 5.0, 1.0, 0.26)]),
                        (0.0, 0.0, 0.0), max_steps=r.steps, fixed_headings=True)
    hits = []
    for k in range(r.steps):
        x, y, th = sim.states[0, k]
        ego = road.rectangle(x, y, th, 4.0, 1.8, back=0.7)
        car = road.rectangle(20.0, -20.0 + 5.0 * k * 0.02, math.pi / 2, 4.5 + 2, 1.8 + 2)
        if ego.intersects(car):
            hits.append(k)
    assert hits, "the nominal paths must meet"
    assert rk.first_step <= hits[0] and rk.last_step >= hits[-1]
    assert rk.first_step > 60 and rk.last_step < r.steps - 10  # a window, not the sweep
    gone = (20.0, -20.0 + 5.0 * 8.0, math.pi / 2, 4.5, 1.8, 5.0)  # already 20 m north
    assert not core.risk_check(r.hull, obstacles=[gone], apriori=r.apriori, a_max=0.5).risk
    # as a static obstacle at its start the same car is not on the path either
    assert not core.risk_check(r.hull, obstacles=[(20.0, -20.0, math.pi / 2, 4.5, 1.8, 0.0)]).risk


def test_offline_table_mode_is_the_papers_comparison(two_bends, tmp_path) -> None:
    """adapt = "table": one offline table for every segment (the paper's); each prediction
    still ends cleared or reported, and the log says which table was used."""
    from dataclasses import replace

    scn = replace(two_bends, monitor=replace(two_bends.monitor, adapt="table"))
    res = cosim.run(scn, tmp_path, progress=False, sumo=False)
    log = (tmp_path / "fmu.log").read_text()
    assert res.reached_all
    assert res.extra["mitigated"] + res.extra["unmitigated"] == res.extra[
        "predicted_intersections"] >= 4
    assert "offline table" in log


def test_table_mode_without_entries_is_refused(nsbswr_fmu, two_bends) -> None:
    from nsbswr_cosim.fmu import FMU, FMUError

    p = cosim.nsbswr_parameters(two_bends)
    p["adapt.mode"] = 1
    with FMU(nsbswr_fmu, "t") as f, pytest.raises(FMUError, match=r"adapt.table.count >= 1"):
        f.initialize(0.0, p)


def test_speed_fallback_for_a_crossing_vehicle(nsbswr_fmu, vehicle_fmu) -> None:
    """A car crossing the ego's straight path ahead: K_theta cannot turn the reachable space
    away from its occupancy, so the ego slows (or stops) with a re-verified result, lets it
    pass, and recovers the nominal speed; the ego never overlaps the car."""
    D = math.pi / 180
    params = {"wp.count": 1, "wp[0].x": 40.0, "wp[0].y": 0.0, "wp[0].fixed_theta": True,
              "wp[0].theta": 0.0, "wp[0].V_T": 5.0, "reach.horizon": 600,
              "unc.x0.x": 0.05, "unc.x0.y": 0.05, "unc.x0.theta": 0.5 * D,
              "unc.w.x": 0.05, "unc.w.y": 0.05, "unc.w.theta": 0.5 * D, "obs.a_max": 0.5}
    car = {"x": 20.0, "y": -20.0, "theta": math.pi / 2, "length": 4.5, "width": 1.8,
           "speed": 5.0}
    tr = drive_past(nsbswr_fmu, vehicle_fmu, params,
                    lambda t: dict(car, y=car["y"] + car["speed"] * t), ["mode"], 700)
    modes, gap, log = tr["mode"], tr["gap"], tr["log"]
    assert any(m in (2, 3) for m in modes), "the ego slowed or stopped"
    assert modes[-1] == 0, "and recovered the nominal speed"
    assert "speed x0.50" in log or "stop for obstacle" in log
    assert gap > 0.5  # never close to the crossing car


def test_hull_past_the_border_ends_is_flagged() -> None:
    """A hull reaching past the end of a short border input is flagged (bit 0 left, bit 1
    right); the same hull with borders that reach past it is not."""
    hull = [(-1.0, -1.0), (12.0, -1.0), (12.0, 1.0), (-1.0, 1.0)]
    long_l, long_r = [(-20.0, 3.0), (40.0, 3.0)], [(-20.0, -3.0), (40.0, -3.0)]
    short_l = [(-20.0, 3.0), (5.0, 3.0)]
    assert core.risk_check(hull, long_l, long_r, LD=1.0).beyond == 0
    assert core.risk_check(hull, short_l, long_r, LD=1.0).beyond == 1
    assert core.risk_check(hull, long_l, [(0.0, -3.0), (40.0, -3.0)], LD=1.0).beyond == 2
    r = core.risk_check(hull, long_l, long_r, LD=1.0)
    assert not r.risk and r.clear[0] == pytest.approx(1.0)


def test_shipped_runs_never_reach_past_their_border_inputs(predicted) -> None:
    """two_bends: the FMU's own check agrees with the master's window check."""
    assert all(a["border_beyond"] == 0 and a["window_covered"] for a in predicted)


def _footprints_along_a_path(seed: int, n: int) -> np.ndarray:
    """What the monitor streams: 12-point footprint-like polygons along a curving path."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 30.0, n)
    centres = np.c_[s, 3.0 * np.sin(s / 6.0)] + rng.normal(scale=0.01, size=(n, 2))
    ang = np.linspace(0.0, 2 * math.pi, 12, endpoint=False)
    ring = np.c_[2.4 * np.cos(ang), 1.1 * np.sin(ang)]
    return (centres[:, None, :] + ring[None, :, :]).reshape(-1, 2)


STREAMS = {
    "footprints along a path (4 compactions)": _footprints_along_a_path(1, 1500),
    "uniform disk": np.random.default_rng(2).uniform(-1, 1, size=(9000, 2)),
    # 3000 hull vertices (an accumulator holds at most 4096 points; a hull of more is
    # replaced by an enclosing one) among 4000 interior points, shuffled
    "3000 points on a circle among 4000 inside": np.random.default_rng(6).permutation(
        np.r_[np.c_[np.cos(np.linspace(0, 6.28, 3000)), np.sin(np.linspace(0, 6.28, 3000))],
              0.999 * np.random.default_rng(7).uniform(-0.7, 0.7, size=(4000, 2))]),
    "thin strip": np.c_[np.random.default_rng(3).uniform(0, 100, 8000),
                        np.random.default_rng(4).uniform(0, 1e-6, 8000)],
    "far from the origin": 1e6 + np.random.default_rng(5).normal(size=(7000, 2)),
}


@pytest.mark.parametrize("name", STREAMS)
def test_streamed_hull_is_the_exact_hull(name: str) -> None:
    """The monitor's accumulator compacts its buffer whenever it fills, after dropping the
    points well inside the octagon of its extreme points: the hull is vertex for vertex the
    one of all points at once, and covers them all (shapely)."""
    pts = STREAMS[name]
    h = core.streamed_hull(pts)
    assert np.array_equal(h, core.convex_hull(pts))
    poly = Polygon(h)
    assert poly.buffer(1e-9 * (1 + np.abs(pts).max())).contains(MultiPoint(pts))


@pytest.mark.parametrize("turn_deg", [100.0, -100.0, 150.0, -150.0, 60.0])
def test_polyline_side_at_sharp_joints(turn_deg: float) -> None:
    """Points around a joint, against the exact side (the left region of the polyline with
    its end segments extended far, by shapely): where a point is nearest the joint itself
    and left of one segment but right of the other, the joint's normal cone decides (the
    outer side of the turn). A junction outline turning sharply off a border made the
    left border's joint count every point round the corner as beyond it."""
    a = math.radians(turn_deg)
    line = [(0.0, 0.0), (10.0, 0.0), (10.0 + 10.0 * math.cos(a), 10.0 * math.sin(a))]
    far = 1e4
    d0 = np.subtract(line[1], line[0]) / 10.0
    d1 = np.subtract(line[2], line[1]) / 10.0
    ext = [tuple(np.asarray(line[0]) - far * d0), *line, tuple(np.asarray(line[2]) + far * d1)]
    ln = LineString(ext)
    left_side = ln.buffer(far, single_sided=True)  # positive distance: the left side
    rng = np.random.default_rng(1)
    pts = np.asarray(line[1]) + rng.uniform(-6, 6, (400, 2))
    wrong = 0
    for p in pts:
        if ln.distance(Point(p)) < 1e-6:
            continue
        s = core.polyline_side(line, tuple(p))
        wrong += (s > 0) != left_side.contains(Point(p))
    assert wrong == 0


def test_which_predictions_act() -> None:
    """The rule of docs/method.md through the C API: a hull entering only the road's LD
    margin is reported but does not act; crossing the border itself, or entering an
    obstacle grown by LD, acts."""
    left, right = [(-10.0, 3.5), (100.0, 3.5)], [(-10.0, -3.5), (100.0, -3.5)]

    def box(y_hi: float) -> list[tuple[float, float]]:
        return [(0.0, -1.0), (20.0, -1.0), (20.0, y_hi), (0.0, y_hi)]

    acts, rk = core.policy_acts(box(3.0), left, right, LD=1.0)  # 0.5 m into the margin
    assert rk.risk == 1 and rk.kind == 1 and not acts
    acts, rk = core.policy_acts(box(3.7), left, right, LD=1.0)  # past the border itself
    assert rk.risk == 1 and acts
    car = (26.0, 0.0, 0.0, 4.5, 1.8, 0.0)  # its LD-grown rectangle starts at x = 22.75
    acts, rk = core.policy_acts(box(2.0), left, right, [car], LD=1.0)
    assert rk.risk == 0 and not acts
    near = (23.0, 0.0, 0.0, 4.5, 1.8, 0.0)  # grown by LD it starts at x = 19.75
    acts, rk = core.policy_acts(box(2.0), left, right, [near], LD=1.0)
    assert rk.risk == 1 and rk.kind == 3 and acts
