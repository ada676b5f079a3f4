"""The reachability monitor inside NSbSWR.fmu: it runs at every waypoint assignment with
the scenario's Table 3 bounds, reports status, t_f and hull through the FMI outputs, and
its parameters are checked like every other."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from nsbswr_cosim import core, cosim
from nsbswr_cosim.fmu import FMU, FMUError


@pytest.fixture(scope="module")
def run_dir(two_bends, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("monitor")
    cosim.run(two_bends, out, progress=False)
    return out


def test_one_analysis_per_assignment(run_dir: Path, two_bends) -> None:
    a = json.loads((run_dir / "reach.json").read_text())
    assert [x["target"] for x in a] == list(range(len(two_bends.waypoints)))
    assert all(x["status"] in ("VERIFIED", "UNVERIFIED") for x in a)
    assert sum(x["status"] == "VERIFIED" for x in a) >= 9
    # the fifth segment's set is split (the FMU's reach.pieces_used), most are not
    assert a[4]["pieces"] > 1 and sum(x["pieces"] == 1 for x in a) >= 6
    for x in a:
        if x["status"] == "VERIFIED":
            assert x["t_f"] > 0 and len(x["hull"]) >= 3


def test_fmu_hull_equals_the_c_api_and_contains_the_run(run_dir: Path, two_bends) -> None:
    """The FMU's first analysis is the C API's on the same box, and the driven ego (no
    disturbance) stays inside each verified hull until the next assignment."""
    import pandas as pd

    a = json.loads((run_dir / "reach.json").read_text())
    df = pd.read_parquet(run_dir / "steps.parquet")
    v = two_bends.vehicle
    unc = two_bends.uncertainty[0]
    s = two_bends.start
    th = core.headings(core.waypoint_array(two_bends.waypoints))
    w = two_bends.waypoints[0]
    spec = core.reach_spec(core.gains_struct(two_bends.gains), core.limits_struct(v),
                           w_bound=unc, horizon=1500,
                           footprint=(v.length, v.width, v.rear_overhang))
    r = core.reach(spec, core.CWaypoint(w.x, w.y, th[0], w.V_T, 0.0, w.E_d, w.E_angle),
                   [[s.x - unc[0], s.x + unc[0]], [s.y - unc[1], s.y + unc[1]],
                    [s.theta - unc[2], s.theta + unc[2]]])
    assert np.allclose(np.array(a[0]["hull"]), r.hull, atol=1e-12)
    for i, x in enumerate(a):
        if x["status"] != "VERIFIED":
            continue
        end = a[i + 1]["step"] if i + 1 < len(a) else len(df)
        hull = Polygon(x["hull"]).buffer(1e-9)
        seg = df.iloc[x["step"]:end]
        assert all(hull.contains(Point(px, py)) for px, py in zip(seg.x, seg.y)), i


def test_monitor_off_runs_nothing(two_bends, tmp_path: Path) -> None:
    from dataclasses import replace

    scn = replace(two_bends, monitor=replace(two_bends.monitor, mode="off"))
    res = cosim.run(scn, tmp_path, progress=False)
    assert res.reached_all
    assert json.loads((tmp_path / "reach.json").read_text()) == []


@pytest.mark.parametrize(("name", "value", "message"), [
    ("reach.generators", 65, r"expected 'reach.generators' in \[4, 64\]"),
    ("reach.mode", 3, r"expected 'reach.mode' in \[0, 2\]"),
    ("reach.horizon", 0, r"expected 'reach.horizon' in \[1,"),
    ("reach.pieces", 0, r"expected 'reach.pieces' in \[1, 16\]"),
])
def test_monitor_parameters_are_checked(nsbswr_fmu: Path, name: str, value: int,
                                        message: str) -> None:
    with FMU(nsbswr_fmu, "m") as f, pytest.raises(FMUError, match=message):
        f.set({name: value})


def test_negative_bounds_are_refused(nsbswr_fmu: Path) -> None:
    with FMU(nsbswr_fmu, "m") as f:
        with pytest.raises(FMUError, match=r"expected 'unc.w.x' in \[0"):
            f.set({"unc.w.x": -0.1})
        with pytest.raises(FMUError, match=r"expected 'wp\[2\].unc.y' in \[-1"):
            f.set({"wp[2].unc.y": -2.0})
