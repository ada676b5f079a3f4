"""Speed of the closed loop on two_bends, side by side in one run:

* the full master (``cosim.run``: two FMUs through fmpy, streaming Parquet/CSV logs),
* the bare FMU loop (same FMI calls, no logging),
* the C API point simulation (same kernels, no FMI), one run and 200 runs.

Figures: steps per second and real-time factor (simulated s per wall s), and the ratios.
Usage: ``python benchmarks/loop.py [--repeat N]`` after ``pip install .``.
"""

from __future__ import annotations

import argparse
import platform
import tempfile
from pathlib import Path

from _timing import best

from nsbswr_cosim import core, cosim, loader, scenario
from nsbswr_cosim.binaries import fmu_path
from nsbswr_cosim.fmu import FMU

REPO = Path(__file__).resolve().parent.parent




def bare_loop(scn: scenario.Scenario) -> int:
    with FMU(fmu_path("NSbSWR"), "c") as c, FMU(fmu_path("Vehicle"), "v") as v:
        v.initialize(0.0, cosim.vehicle_parameters(scn))
        pose_out = v.channel(cosim.POSE)
        pose = pose_out.get()
        c.initialize(0.0, cosim.nsbswr_parameters(scn), dict(zip(cosim.POSE, pose)))
        pose_in, cmd_out = c.channel(cosim.POSE), c.channel(["V", "gamma"])
        done_out, cmd_in = c.channel(["done"]), v.channel(["V", "gamma"])
        k = 0
        while True:
            pose_in.set(pose)
            c.do_step(k * scn.dt, scn.dt)
            if done_out.get()[0]:
                return k
            cmd_in.set(cmd_out.get())
            v.do_step(k * scn.dt, scn.dt)
            pose = pose_out.get()
            k += 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    scn = loader.load(str(REPO / "sumo_nets" / "two_bends"))
    with tempfile.TemporaryDirectory() as tmp:
        res = cosim.run(scn, Path(tmp) / "warm", progress=False)
        steps = res.steps
        t_full = best(lambda: cosim.run(scn, Path(tmp) / "r", progress=False), args.repeat)
    t_bare = best(lambda: bare_loop(scn), args.repeat)
    t_c1 = best(lambda: core.scenario_sim(scn, max_steps=steps), args.repeat)
    t_c200 = best(lambda: core.scenario_sim(scn, runs=200, max_steps=steps,
                                            w_bound=(0.05, 0.05, 0.0087)), args.repeat)
    sim_s = steps * scn.dt
    rows = [("master with logging (cosim.run)", t_full, steps),
            ("bare FMU loop (fmpy, no logs)", t_bare, steps),
            ("C API, 1 run", t_c1, steps),
            ("C API, 200 runs with noise", t_c200, 200 * steps)]
    print(f"two_bends, {steps} samples of {scn.dt} s ({sim_s:.2f} s simulated); "
          f"{platform.machine()}, Python {platform.python_version()}, best of {args.repeat}")
    print("| loop | wall [ms] | steps/s | real-time factor | vs master |")
    print("|---|---:|---:|---:|---:|")
    for name, t, n in rows:
        print(f"| {name} | {t * 1e3:.2f} | {n / t:,.0f} | {n * scn.dt / t:,.0f}x | "
              f"{t_full / t * n / steps:,.1f}x |")


if __name__ == "__main__":
    main()
