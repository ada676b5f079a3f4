"""The post-run clearance figures of summary.json against row-by-row shapely."""

from __future__ import annotations

import numpy as np
import pytest

from nsbswr_cosim import cosim, road, scenario


@pytest.mark.parametrize("closest", [0, 13, 37, 63])
def test_road_clearance_finds_a_minimum_between_the_measured_rows(closest: int) -> None:
    """Footprints drift towards the right border and away again, weaving in heading, with
    the closest one at any row (not only at the stride the exact figure starts from)."""
    scn = scenario.load("lane_blocked")  # a straight road along x, borders at y = +-3.5 m
    geom, v = road.geometry(scn.road), scn.vehicle
    i = np.arange(64)
    x = 10.0 + 0.3 * i
    y = -2.0 + 0.02 * np.abs(i - closest) + 0.05 * np.sin(i)
    th = 0.03 * np.cos(0.7 * i)
    u = np.array([-v.rear_overhang, v.length - v.rear_overhang,
                  v.length - v.rear_overhang, -v.rear_overhang])
    corners = cosim._corners(x, y, th, u, np.array([-0.5, -0.5, 0.5, 0.5]) * v.width)
    exact = min(road.clearance(road.footprint(v, a, b, c), geom) for a, b, c in zip(x, y, th))
    assert cosim._road_clearance(geom, corners) == pytest.approx(exact, abs=1e-12)
