"""Start-up of the command line: wall time from launch to exit of ``--help`` and of bad
input (an unknown option, an unknown scenario, an unknown key), best of 5, each a fresh
process. Target: each under 0.5 s (arguments and the scenario are checked before the heavy
imports). Usage: ``python benchmarks/startup.py``."""

from __future__ import annotations

import subprocess
import sys
import time

CASES = (("--help", ["--help"], 0), ("run --help", ["run", "--help"], 0),
         ("an unknown option", ["run", "--bogus"], 2),
         ("an unknown scenario", ["run", "no_such_scenario"], 2),
         ("an unknown key", ["run", "two_bends", "--set", "gains.K_thta=0.3"], 2),
         ("an unwritable --out", ["run", "two_bends", "--no-sumo", "--out", "/proc/x/y"], 2))


def main() -> None:
    print("| command | exit | best of 5 [s] | target |")
    print("|---|---:|---:|---|")
    for name, args, want in CASES:
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            rc = subprocess.run([sys.executable, "-m", "nsbswr_cosim.cli", *args],
                                capture_output=True).returncode
            best = min(best, time.perf_counter() - t0)
            assert rc == want, (name, rc)
        print(f"| `nsbswr-cosim {' '.join(args)}` ({name}) | {want} | {best:.2f} | "
              f"{'ok' if best < 0.5 else 'OVER'} (< 0.5 s) |")


if __name__ == "__main__":
    main()
