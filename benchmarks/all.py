"""Every figure of docs/benchmarks.md, regenerated in one run: each benchmark with the
arguments the page gives, one after the other, its tables printed under its command. The
full run takes about 45 minutes on 2 cores (the stress run and the soundness sweep are most
of it); ``--quick`` skips those two. Usage: ``python benchmarks/all.py [--quick]``."""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CLI = [sys.executable, "-m", "nsbswr_cosim.cli"]
# (the command as docs/benchmarks.md names it, the argv, long)
RUNS = (
    ("python benchmarks/cosim.py --repeat 5", [sys.executable, HERE / "cosim.py", "--repeat", "5"],
     False),
    ("python benchmarks/loop.py", [sys.executable, HERE / "loop.py"], False),
    ("python benchmarks/reach.py", [sys.executable, HERE / "reach.py"], False),
    ("python benchmarks/batch.py", [sys.executable, HERE / "batch.py"], False),
    ("python benchmarks/fuzz.py --cases 2000 --seed 3",
     [sys.executable, HERE / "fuzz.py", "--cases", "2000", "--seed", "3"], False),
    ("python benchmarks/startup.py", [sys.executable, HERE / "startup.py"], False),
    ("python benchmarks/stress.py --count 300 --seeds 1-2",
     [sys.executable, HERE / "stress.py", "--count", "300", "--seeds", "1-2"], True),
    ("nsbswr-cosim sweep --segments 300 --rate 200 --avoid 100 --runs 100 --seed 7",
     [*CLI, "sweep", "--segments", "300", "--rate", "200", "--avoid", "100", "--runs", "100",
      "--seed", "7", "--no-progress"], True),
)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the stress run and the sweep")
    args = ap.parse_args()
    failed = 0
    for name, argv, long in RUNS:
        if long and args.quick:
            continue
        print(f"\n## `{name}`\n", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.run([str(a) for a in argv]).returncode
        print(f"\n({time.perf_counter() - t0:.0f} s, exit {rc})", flush=True)
        failed += rc != 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
