"""Each FMU's default experiment, simulated alone by an importer that sets nothing (fmpy's
simulate_fmu), shows something a user recognises: NSbSWR.fmu commands a drive towards its
four default waypoints with the monitor's first analysis verified; Vehicle.fmu drives a
circle of the radius its wheelbase and steering give."""

from __future__ import annotations

import math

import numpy as np
from fmpy import simulate_fmu


def test_nsbswr_alone_drives_towards_its_default_waypoints(nsbswr_fmu) -> None:
    r = simulate_fmu(str(nsbswr_fmu), output=["V", "gamma", "reach.status", "target", "e_d"])
    assert r["time"][-1] == 20.0
    assert np.all(r["V"] > 1.0) and np.all(r["reach.status"] == 1) and np.all(r["target"] == 0)
    assert math.isclose(r["e_d"][0], 10.0)  # the first waypoint, 10 m ahead


def test_vehicle_alone_drives_a_circle(vehicle_fmu) -> None:
    r = simulate_fmu(str(vehicle_fmu), output=["pose.x", "pose.y", "V_applied"])
    radius = 2.5 / math.tan(0.1)  # l_b / tan(gamma) of the start values: ~24.9 m
    d = np.hypot(r["pose.x"] - 0.0, r["pose.y"] - radius)  # the circle's centre is (0, R)
    assert np.allclose(d, radius, atol=1e-6) and np.all(r["V_applied"][1:] == 5.0)
    assert math.hypot(r["pose.x"][-1], r["pose.y"][-1]) > 10.0  # it went somewhere
