"""The master's road geometry: the boundary windows fed to the FMU (they must keep the
forbidden side covered) and the post-run clearance figures of summary.json against
row-by-row shapely."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from nsbswr_cosim import cosim, loader, road
from nsbswr_cosim.master import clearances

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("closest", [0, 13, 37, 63])
def test_road_clearance_finds_a_minimum_between_the_measured_rows(closest: int) -> None:
    """Footprints drift towards the right border and away again, weaving in heading, with
    the closest one at any row (not only at the stride the exact figure starts from)."""
    scn = loader.load("lane_blocked")  # a straight road along x, borders at y = +-3.5 m
    geom, v = road.geometry(scn.road), scn.vehicle
    i = np.arange(64)
    x = 10.0 + 0.3 * i
    y = -2.0 + 0.02 * np.abs(i - closest) + 0.05 * np.sin(i)
    th = 0.03 * np.cos(0.7 * i)
    u = np.array([-v.rear_overhang, v.length - v.rear_overhang,
                  v.length - v.rear_overhang, -v.rear_overhang])
    corners = clearances.footprint_corners(x, y, th, u, np.array([-0.5, -0.5, 0.5, 0.5]) * v.width)
    exact = min(road.clearance(road.footprint(v, a, b, c), geom) for a, b, c in zip(x, y, th))
    assert clearances.road_clearance(geom, corners) == pytest.approx(exact, abs=1e-12)


def _side(line: np.ndarray, p: np.ndarray) -> float:
    """Signed distance of p to a polyline by its nearest segment (> 0: on its left)."""
    best, side = np.inf, 0.0
    for a, b in zip(line[:-1], line[1:]):
        ab, ap = b - a, p - a
        t = np.clip(ap @ ab / (ab @ ab), 0.0, 1.0)
        d = float(np.hypot(*(ap - t * ab)))
        if d < best:
            best, side = d, float(np.sign(ab[0] * ap[1] - ab[1] * ap[0]))
    return side * best


@pytest.mark.parametrize("at", [0.0, 15.0, 30.0, 45.0, 60.0])
def test_boundary_window_keeps_the_border_on_its_forbidden_side(at: float) -> None:
    """Along two_bends (bends of radius 10 m), the 32-point window of each border (10 m
    back, 60 m ahead), shifted inward by the chords' deviation, leaves every original border
    point it spans on the forbidden side: left of the left window, right of the right one."""
    g = road.geometry(loader.load("two_bends").road)
    x, y = g.centre[int(at / 0.25)]  # the centre line is sampled every 0.25 m
    cut = []
    for line, inward, sign in ((g.left, -1.0, 1.0), (g.right, 1.0, -1.0)):
        w = road.window(line, x, y, n=32, inward=inward)
        seg = np.diff(line, axis=0)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        i = int(np.argmin(np.hypot(line[:, 0] - x, line[:, 1] - y)))
        spanned = line[(s >= s[i] - 10.0) & (s <= s[i] + 60.0)]
        assert min(sign * _side(w, p) for p in spanned) >= 0.0
        cut.append(min(sign * _side(road.window(line, x, y, n=32), p) for p in spanned))
    assert min(cut) < -0.02  # every window spans a bend, where the chords alone cut in


def test_two_bends_edge_shape_is_road_edge_shape_within_its_sagitta() -> None:
    """two_bends.edg.xml's shape is road.edge_shape of the scenario's pieces (so it can be
    regenerated), and its chords stay within 5 mm of the exact borders while using a third
    of the points of a 0.5 m sampling (moveToXY's cost follows the point count)."""
    import xml.etree.ElementTree as ET

    from shapely.geometry import LineString, Point

    scn = loader.load("two_bends")
    edge = ET.parse(REPO / "sumo_nets" / "two_bends" / "two_bends.edg.xml").find("edge")
    shape = np.array([[float(c) for c in p.split(",")] for p in edge.get("shape").split()])
    want = road.edge_shape(scn.road)
    assert shape.shape == want.shape and np.abs(shape - want).max() < 1e-4
    assert len(shape) < 173 / 2.5
    exact = road.geometry(scn.road, step=0.02)
    hw = scn.road.half_width
    for side, sign in ((exact.left, 1.0), (exact.right, -1.0)):
        # the chord polyline's border: each chord moved sideways by hw (a mitred offset)
        chords = LineString(want).offset_curve(sign * hw, join_style="mitre")
        dev = max(chords.distance(Point(p)) for p in side[::5])
        assert dev <= 0.005 + 1e-9


def test_window_arc_lengths_match_geos() -> None:
    """Windows.arc (every segment's projection at once) gives GEOS's line_locate_point on
    the two_bends border, for points on both sides, beyond the ends and near the bends."""
    import shapely
    from shapely.geometry import LineString

    geom = road.geometry(loader.load("two_bends").road)
    rng = np.random.default_rng(5)
    for line in (geom.left, geom.right):
        ws = road.Windows(line, -1.0, 32)
        pts = line[rng.integers(0, len(line), 300)] + rng.normal(0.0, 4.0, (300, 2))
        pts = np.vstack([pts, line[0] - (line[1] - line[0]) * 3, line[-1] + 5.0])
        want = shapely.line_locate_point(LineString(line), shapely.points(pts))
        np.testing.assert_allclose(ws.arc(pts), want, atol=1e-9)


def test_window_follows_the_ego_along_a_long_segment() -> None:
    """A 120 m straight border of 2 points (SUMO's straight lanes): with the ego at 70 m,
    the window spans 10 m behind to 60 m ahead of it, not of the nearest vertex (the end,
    50 m ahead, which left the border beside the ego out); a hull beyond the window's end
    is reported as not covered."""
    line = np.array([[0.0, 3.5], [120.0, 3.5]])
    ws = road.Windows(line, -1.0, 32)
    lo, hi = ws.span(ws.nearest(70.0, 0.0))
    assert lo <= 60.0 and hi >= 120.0
    w = ws.at(ws.nearest(70.0, 0.0))
    assert w[0, 0] <= 60.0 + 1e-9 and w[-1, 0] == pytest.approx(120.0)
    near = road.Windows(np.array([[0.0, 3.5], [300.0, 3.5]]), -1.0, 32)
    key = near.nearest(70.0, 0.0)
    assert near.covers(np.array([[65.0, 1.0], [120.0, -1.0]]), key)
    assert not near.covers(np.array([[65.0, 1.0], [140.0, -1.0]]), key)  # past 70 + 60 m
    assert not near.covers(np.array([[55.0, 1.0], [80.0, -1.0]]), key)   # 10 m behind


def test_every_analysis_of_a_straight_sumo_road_is_covered_by_its_windows(tmp_path) -> None:
    """straight_parked's SUMO lanes are single 2-point segments: every reachable-space hull
    lies within the boundary windows it was checked against (13 of 18 did not when the
    window was anchored at the nearest vertex)."""
    import json

    scn = loader.load("straight_parked")
    res = cosim.run(scn, tmp_path, progress=False, sumo=True)
    assert res.stop_reason == "done"
    analyses = json.loads((tmp_path / "reach.json").read_text())
    assert len(analyses) > 10 and all(a["window_covered"] for a in analyses)
    events = json.loads((tmp_path / "events.json").read_text())
    assert not [e for e in events if e["event"] == "hull_beyond_window"]
