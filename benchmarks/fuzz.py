"""The FMI fuzzers' long run (fmu/tests/fuzz_fmi.c and, for the FMI 3.0 FMUs, fuzz_fmi3.c,
under AddressSanitizer and UndefinedBehaviorSanitizer, over each FMU's shipped sources):
cases, FMI calls, error
returns, steps done and findings per FMU, with the wall time. Target: 0 findings, 0
sanitizer reports. Usage: ``python benchmarks/fuzz.py [--cases 2000] [--seed 1]``."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_fuzz import build_fuzzer, run_fuzzer  # noqa: E402

from nsbswr_cosim.binaries import fmu_path  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000, help="cases per FMU (Vehicle: 5x)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    print("| FMU | cases | FMI calls | error returns | steps done | findings | wall s |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for fmi in (2, 3):
        for model, cases in (("NSbSWR", args.cases), ("Vehicle", 5 * args.cases)):
            path = fmu_path(model, fmi)
            with tempfile.TemporaryDirectory() as work:
                exe = build_fuzzer(path, Path(work), fmi)
                t0 = time.perf_counter()
                got = run_fuzzer(exe, args.seed, cases, timeout=24 * 3600)
                wall = time.perf_counter() - t0
            print(f"| {path.name} | {got['cases']} | {got['calls']} | {got['errors']} | "
                  f"{got['steps']} | {got['findings']} | {wall:.0f} |")


if __name__ == "__main__":
    main()
