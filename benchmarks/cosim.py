"""Real-time factor of the co-simulation on two_bends (simulated s per wall s), side by side
in one run:

* the whole loop with SUMO and logging (``cosim.run(..., sumo=True)``), monitor on,
* the same with SUMO's passenger-car limits (a_max 2.6, b_max 4.5, b_emergency 9 m/s^2),
  where the fail-safe plans and checks a real stop every sample (a longer run: its own
  simulated time),
* the same with the monitor off (what the loop itself costs),
* the loop without SUMO (scenario world), monitor on,
* SUMO stepping alone (libsumo, the ego moved by moveToXY every step along the path of
  the run),
* the two FMUs stepping alone (fmpy, no logs, monitor off).

Target (issue): >= 100x real time for the whole loop with logging on one core.
Usage: ``python benchmarks/cosim.py [--repeat N]`` after ``pip install .``.
"""

from __future__ import annotations

import argparse
import platform
import tempfile
from dataclasses import replace
from pathlib import Path

import pandas as pd
from _timing import interleaved

from nsbswr_cosim import cosim, loader, scenario
from nsbswr_cosim.binaries import fmu_path
from nsbswr_cosim.fmu import FMU
from nsbswr_cosim.sumo.session import SumoSession

REPO = Path(__file__).resolve().parent.parent




def sumo_alone(scn: scenario.Scenario, path: list[tuple[float, float, float, float]]) -> None:
    """SUMO's part of the loop: the ego placed along a logged run's path (x, y, theta, V)
    every step (on the road, where moveToXY's lane matching costs what it costs in the
    loop; a path off the road is ~3x cheaper), the obstacles read around it."""
    import os

    v = scn.vehicle
    # SUMO's warnings go to a log file, as in a run (its view of the instantaneous-speed
    # ego's braking and jumps is no news here)
    with SumoSession(scn.sumo.config, scn.sumo.ego, log_file=Path(os.devnull)) as s:
        for x, y, th, V in path:
            s.place_ego(x, y, th, v.length, v.rear_overhang, V)
            s.step()
            s.obstacles(x, y, scn.sumo.radius)


def fmus_alone(scn: scenario.Scenario, steps: int) -> None:
    with FMU(fmu_path("NSbSWR"), "c") as c, FMU(fmu_path("Vehicle"), "v") as v:
        v.initialize(0.0, cosim.vehicle_parameters(scn))
        pose_out = v.channel(cosim.POSE)
        pose = pose_out.get()
        p = cosim.nsbswr_parameters(scn)
        p["reach.mode"] = 0
        c.initialize(0.0, p, dict(zip(cosim.POSE, pose)))
        pose_in, cmd_out, cmd_in = c.channel(cosim.POSE), c.channel(["V", "gamma"]), v.channel(
            ["V", "gamma"])
        for k in range(steps):
            pose_in.set(pose)
            c.do_step(k * scn.dt, scn.dt)
            cmd_in.set(cmd_out.get())
            v.do_step(k * scn.dt, scn.dt)
            pose = pose_out.get()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    scn = loader.load(str(REPO / "sumo_nets" / "two_bends"))
    off = replace(scn, monitor=replace(scn.monitor, mode="off"))
    car = replace(scn, vehicle=replace(scn.vehicle, a_max=2.6, b_max=4.5, b_emergency=9.0))
    with tempfile.TemporaryDirectory() as tmp:
        res = cosim.run(scn, Path(tmp) / "warm", progress=False, sumo=True)
        cosim.freeze_long_lived()  # as a batch worker does after its first run
        steps = res.steps
        log = pd.read_parquet(Path(tmp) / "warm" / "steps.parquet")
        path = list(zip(log.x, log.y, log.theta, log.V))[:steps]
        sim = steps * scn.dt
        sim_car = cosim.run(car, Path(tmp) / "warm_car", progress=False, sumo=True).steps * scn.dt
        runs = [("whole loop: SUMO + FMUs + logs, monitor on", scn, True),
                ("whole loop, passenger-car limits: the fail-safe plans a real stop each sample",
                 car, True),
                ("whole loop: SUMO + FMUs + logs, monitor off", off, True),
                ("loop without SUMO (scenario world), monitor on", scn, False)]
        fns = [lambda s=s, sumo=sumo: cosim.run(s, Path(tmp) / "r", progress=False, sumo=sumo)
               for _, s, sumo in runs]
        fns += [lambda: sumo_alone(scn, path), lambda: fmus_alone(scn, steps)]
        names = [r[0] for r in runs] + [
            "SUMO alone (libsumo, moveToXY along the run's path + obstacles)",
            "FMUs alone (fmpy, no logs, monitor off)"]
        rows = list(zip(names, interleaved(fns, args.repeat)))
    print(f"two_bends, {steps} samples ({sim:.2f} s simulated); {platform.machine()}, "
          f"Python {platform.python_version()}, {args.repeat} interleaved rounds")
    print("| loop | best wall [ms] | median [ms] | real-time factor (best / median) | "
          "share of the whole loop |")
    print("|---|---:|---:|---:|---:|")
    whole = rows[0][1][0]
    for i, (name, (t, med)) in enumerate(rows):
        s = sim_car if i == 1 else sim
        print(f"| {name} | {t * 1e3:.1f} | {med * 1e3:.1f} | {s / t:,.0f}x / {s / med:,.0f}x"
              f" | {t / whole:.2f} |")
    print(f"(the passenger-car run simulates {sim_car:.2f} s)")


if __name__ == "__main__":
    main()
