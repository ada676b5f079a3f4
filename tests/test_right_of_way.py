"""Right of way and the junction box, through the C API and on SUMO: a vehicle that must
yield is predicted no further than its stop line; the fail-safe with the junction box
refuses a command whose stop would end inside the junction unless a plan through it to a
stop beyond verifies against the traffic; the master reads SUMO's link states."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import REPO
from shapely.geometry import Polygon

from nsbswr_cosim import core, loader
from nsbswr_cosim.sumo.network import priority_junctions, route_junctions

DEG = math.pi / 180.0
LIM = core.CLimits(2.5, 20 * DEG, 10.0)
GAINS = core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0)
BOX = np.array([[20.0, -6.0], [30.0, -6.0], [30.0, 4.0], [20.0, 4.0]])  # the junction


def _wps():
    wps = core.waypoint_array([(x, 0.0, 0.0, 5.0, 1.0, 15 * DEG) for x in (40.0, 60.0)])
    core.headings(wps)
    return wps


def test_a_vehicle_that_must_yield_is_predicted_to_stop_at_its_line() -> None:
    """A car 3 m before its stop line, coming at 3 m/s: with the bound its occupancy over the
    next 4 s ends 3 m ahead (its footprint grown by nothing else); without it, it runs on."""
    car = [0.0, -12.0, math.pi / 2, 4.5, 1.8, 3.0, 0.0, 0.0]
    free = Polygon(core.occupancy(car, 0.0, 4.0, a_max=3.0))
    bound = Polygon(core.occupancy(car + [3.0], 0.0, 4.0, a_max=3.0))
    assert free.bounds[3] > -12.0 + 2.25 + 3.0 * 4.0  # v t and more
    assert bound.bounds[3] == pytest.approx(-12.0 + 2.25 + 3.0, abs=1e-6)  # its front at the line
    assert bound.within(free.buffer(1e-9))


def _decide(junction, obstacles, V=5.0, x=15.0):
    fs = core.FailSafe(GAINS, LIM, _wps(), b=4.5, b_emergency=9.0, margin=0.2, a=2.6,
                       hold=3.0, junction=junction)
    fs.state.V_prev = V
    return fs.decide(0, (x, 0.0, 0.0), (0.05, 0.05, 0.5 * DEG), V, 0.0, obstacles=obstacles)


def test_a_stop_that_would_end_inside_the_junction_is_refused() -> None:
    """At 5 m/s, its front 1.7 m before the junction (the stop at 4.5 m/s^2 ends in it): with a car
    crossing the junction soon, the command goes without the box rule, and with it the ego
    brakes (it stops before the junction); with the crossing clear, it goes through."""
    crossing = [[25.0, -22.0, math.pi / 2, 4.5, 1.8, 8.0]]  # at the ego's path in < 2 s
    far = [[25.0, -200.0, math.pi / 2, 4.5, 1.8, 8.0]]
    assert _decide(None, crossing)[0] == "nominal"  # its stop alone is clear of the car
    mode, V, _ = _decide(BOX, crossing)
    assert mode == "brake" and V < 5.0
    assert _decide(BOX, far)[0] == "nominal"  # the way through is clear: it goes
    # far before the junction the box changes nothing
    assert _decide(BOX, crossing, x=-20.0)[0] == "nominal"


def test_the_way_through_needs_the_exit_clear() -> None:
    """A car standing just past the junction on the ego's lane: the stop through the
    junction would end in it, so the ego does not enter (it stops before the box)."""
    queue = [[33.0, 0.0, 0.0, 4.5, 1.8, 0.0]]
    mode, _, _ = _decide(BOX, queue)
    assert mode == "brake"


def test_the_master_reads_priority_and_junction_shapes() -> None:
    scn = loader.load(str(REPO / "sumo_nets" / "junction"))
    route = list(scn.sumo.route)
    assert priority_junctions(scn.sumo.net, route) == {"C"}  # the ego's road has priority
    shapes = route_junctions(scn.sumo.net, route)
    assert len(shapes) == 1 and Polygon(shapes[0]).contains(Polygon(
        [(-1, -1), (1, -1), (1, 1), (-1, 1)]))
    box = core.enclosing_hull(np.array(shapes[0]), 8)
    assert len(box) <= 8 and Polygon(box).buffer(1e-9).contains(Polygon(shapes[0]).convex_hull)
