"""Throughput of a regression batch (every scenario of sumo_nets/ x 4 seeds, with SUMO), side
by side in one run: one local worker process, one per core, and a Dask LocalCluster with one
per core, and a Dask LocalCluster with one worker and one per core (what ``nsbswr-cosim batch``
does with and without ``--scheduler local``; the Dask workers warm up before the clock runs
and scenarios travel to them zipped). Figures:
wall time, runs per minute, simulated seconds per wall second, and the speed-up over one
worker. Usage: ``python benchmarks/batch.py`` after ``pip install '.[dask]'``.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

from nsbswr_cosim import batch

REPO = Path(__file__).resolve().parent.parent


def main() -> None:
    names = sorted(str(p.parent) for p in (REPO / "sumo_nets").glob("*/scenario.toml"))
    tasks = [batch.Task(n, s) for n in names for s in (1, 2, 3, 4)]
    cores = os.cpu_count() or 1
    rows = []
    for label, workers, sched in (("local pool, 1 worker", 1, None),
                                  (f"local pool, {cores} workers", cores, None),
                                  ("Dask LocalCluster, 1 worker", 1, "local"),
                                  (f"Dask LocalCluster, {cores} workers", cores, "local")):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            res = batch.run_batch(tasks, Path(d), workers=workers, scheduler=sched)
            wall = time.perf_counter() - t0
        assert all(o.passed for o in res), [o.failure for o in res if not o.passed]
        rows.append((label, wall, sum(o.sim_time for o in res)))
    print(f"{len(tasks)} runs ({len(names)} scenarios x 4 seeds, SUMO); {platform.machine()}, "
          f"{cores} cores, Python {platform.python_version()}")
    print("| batch | wall [s] | runs/min | simulated s per wall s | speed-up over its 1 worker |")
    print("|---|---:|---:|---:|---:|")
    for i, (label, wall, sim) in enumerate(rows):
        one = rows[0][1] if i < 2 else rows[2][1]  # the same kind of batch on one worker
        print(f"| {label} | {wall:.1f} | {60 * len(tasks) / wall:.0f} | {sim / wall:.0f} | "
              f"{one / wall:.2f}x |")


if __name__ == "__main__":
    main()
