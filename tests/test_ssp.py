"""The SSP 1.0 system (NSbSWR-system.ssp, from `nsbswr-cosim build-fmu`): valid against
the SSP schemas, and run by an independent SSP master (fmpy's, which knows nothing of this
package) to the same outcome as `nsbswr-cosim run --no-sumo` on two_bends."""

from __future__ import annotations

import json
import math
import zipfile
from pathlib import Path

import numpy as np
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd, read_ssv

from nsbswr_cosim import cli, loader, ssp

REPO = Path(__file__).resolve().parents[1]


def test_build_fmu_exports_a_system_that_fmpy_runs_like_run(tmp_path, capsys) -> None:
    assert cli.main(["build-fmu", "--out", str(tmp_path)]) == 0
    archive = tmp_path / "NSbSWR-system.ssp"
    assert str(archive) in capsys.readouterr().out
    read_ssd(str(archive), validate=True)  # the SSP 1.0 XSD
    with zipfile.ZipFile(archive) as z:
        assert {"SystemStructure.ssd", "resources/NSbSWR.fmu", "resources/Vehicle.fmu",
                "resources/two_bends.ssv"} <= set(z.namelist())
        z.extract("resources/two_bends.ssv", tmp_path)
    params = read_ssv(str(tmp_path / "resources" / "two_bends.ssv"), validate=True)
    for p in params.parameters:  # fmpy's master sets a Boolean as value != 0.0 (its TODO)
        if p.type == "Boolean":
            p.value = p.value == "true"
    r = simulate_ssp(str(archive), stop_time=16.0, step_size=0.02, parameter_set=params)
    assert r["controller.done"].any()
    i = int(np.argmax(r["controller.done"]))
    scn = loader.load("two_bends")
    x, y, th = ssp.to_scenario_frame(scn, r["vehicle.pose.x"][i], r["vehicle.pose.y"][i],
                                     r["vehicle.pose.theta"][i])
    out = tmp_path / "run"
    assert cli.main(["run", "two_bends", "--no-sumo", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    import pandas as pd

    last = pd.read_parquet(out / "steps.parquet").iloc[-1]
    # fmpy's master is Jacobi (one step of delay, where run is Gauss-Seidel): the same
    # waypoints, the finish within 0.2 s, the final pose within 0.5 m and 0.05 rad
    assert r["controller.switches"][i] == s["switches"] == 12
    assert abs(r["time"][i] - s["finish_time"]) <= 0.2
    assert math.hypot(x - last.x, y - last.y) <= 0.5
    assert abs(math.remainder(th - last.theta, math.tau)) <= 0.05
    assert r["controller.reach.count"][i] >= 12  # the monitor ran for every segment
