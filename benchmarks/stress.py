"""Generated SUMO scenarios as the judge of the closed loop, in one run: ``--count`` networks
from netgenerate (grid, spider, random; 1-3 lanes), a random route and random traffic each,
run per seed with avoidance off and on; the exact contact judge (the footprints, every
sample) and SUMO's own collision output count the ego's collisions. Prints the outcome
counts per avoidance setting, contacts and collisions, the hardest braking against b_max
and b_emergency, and the runs' wall time.

Target: 0 contacts by the exact footprints and 0 SUMO-judged ego collisions over >= 300
scenarios x 2 seeds, avoidance on and off; braking never above b_emergency, above b_max
only in reported emergency stops.
Usage: ``python benchmarks/stress.py [--count 300] [--seeds 1-2] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from nsbswr_cosim import batch, stress


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seeds", default="1-2")
    ap.add_argument("--first", type=int, default=1)
    ap.add_argument("--workers", type=int)
    ap.add_argument("--out", help="output folder (default: a temporary one)")
    args = ap.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="stress_"))
    t0 = time.perf_counter()
    rows, s = stress.run(out, args.count, batch.parse_seeds(args.seeds), args.first,
                         workers=args.workers)
    wall = time.perf_counter() - t0
    print(f"{s['runs']} runs ({args.count} scenarios x seeds {args.seeds} x avoidance off/on) "
          f"in {wall:.0f} s wall; outputs in {out}")
    print("| avoidance | runs | " + " | ".join(("done", "blocked", "timeout", "other")) + " |")
    print("|---|---:|---:|---:|---:|---:|")
    for label, counts in s["by_stop_reason"].items():
        n = sum(counts.values())
        other = n - sum(counts.get(k, 0) for k in ("done", "blocked", "timeout"))
        print(f"| {label} | {n} | {counts.get('done', 0)} | {counts.get('blocked', 0)} | "
              f"{counts.get('timeout', 0)} | {other} |")
    emerg = [r for r in rows if r.emergency_samples]
    print("| avoidance | SUMO's driver done (no contact) | ego done there too | share | "
          "median finish-time ratio ego / driver |")
    print("|---|---:|---:|---:|---:|")
    for label, cmp in s["versus_sumo_driver"].items():
        n, m = cmp["driver_done"], cmp["ego_done_where_driver_done"]
        print(f"| {label} | {n} | {m} | {m / max(1, n):.0%} | {cmp['median_time_ratio']} |")
    print("| avoidance, where both are done | time standing [s] ego / driver | acceleration sign "
          "changes ego / driver | peak jerk [m/s^3] ego / driver |")
    print("|---|---:|---:|---:|")
    for label, cmp in s["versus_sumo_driver"].items():
        e, d = cmp["smoothness_both_done"]["ego"], cmp["smoothness_both_done"]["sumo_driver"]
        print(f"| {label} | {e['time_stopped_s']} / {d['time_stopped_s']} | "
              f"{e['accel_sign_changes']} / {d['accel_sign_changes']} | "
              f"{e['peak_jerk']} / {d['peak_jerk']} |")
    print(f"ego contacts by the exact footprints (every sample): {s['contacts']} in "
          f"{s['runs_with_contact']} runs; standing inside a junction of the route: "
          f"{s['stopped_in_junction_s']} s in {s['runs_stopped_in_junction']} runs")
    for r in rows:
        if r.contacts:
            print(f"  {r.scenario} {r.label} seed {r.seed}: {r.failure}")
    print(f"ego collisions in SUMO's collision output: {s['sumo_collisions']} (of them with the "
          f"exact rotated footprints overlapping: {s['exact_collisions']})")
    for r in rows:
        if r.sumo_collisions:
            print(f"  {r.scenario} {r.label} seed {r.seed}: {r.failure} (exact overlap: "
                  f"{bool(r.exact_collisions)})")
    hard = [r for r in rows if r.max_braking > 4.5 + 1e-9]
    print(f"hardest braking: {s['max_braking']:.3f} m/s^2 (b_max 4.5, b_emergency 9); above "
          f"b_max: {len(hard)} runs, each with reported emergency samples: "
          f"{all(r.emergency_samples for r in hard)}")
    print(f"runs with emergency braking: {len(emerg)} ({s['emergency_samples']} samples)")
    print(f"wall per run: mean {sum(r.wall_time for r in rows) / max(1, len(rows)):.2f} s")
    entries, flips = smoothness(rows)
    if entries:
        print(f"per run, mean / max: fail-safe entries {sum(entries) / len(entries):.1f} / "
              f"{max(entries)}, sign changes of the acceleration {sum(flips) / len(flips):.1f} "
              f"/ {max(flips)}")


def smoothness(rows: list) -> tuple[list[int], list[int]]:
    """Per run, how often the fail-safe took over (entries into mode failsafe) and how
    often the applied acceleration changed sign (the run's own count, accel_sign_changes):
    a speed sawn between speeding up and braking shows as many of both."""
    import numpy as np
    import pandas as pd

    entries, flips = [], []
    for r in rows:
        try:
            d = pd.read_parquet(Path(r.out_dir) / "steps.parquet", columns=["mode"])
        except (OSError, ValueError):
            continue
        fs = d["mode"].to_numpy() == "failsafe"
        entries.append(int(np.sum(fs[1:] & ~fs[:-1])))
        if r.accel_sign_changes >= 0:
            flips.append(r.accel_sign_changes)
    return entries, flips


if __name__ == "__main__":
    main()
