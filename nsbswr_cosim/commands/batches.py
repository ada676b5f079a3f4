"""``nsbswr-cosim new``, ``stress`` and ``batch``: scenarios from a user's network, generated
stress scenarios, and regression batches."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import loader, scenario


def _seeds(args: argparse.Namespace) -> list[int] | None:
    """--seeds as a list, or None after a one-line message naming the command."""
    from .. import batch

    try:
        return batch.parse_seeds(args.seeds)
    except ValueError as exc:
        print(f"nsbswr-cosim {args.command}: --seeds: {exc}", file=sys.stderr)
        return None


def _cmd_new(args: argparse.Namespace) -> int:
    from ..sumo.scaffold import ScaffoldError, scaffold

    edges = ([args.from_edge, *args.via, args.to_edge] if args.from_edge and args.to_edge
             else None)
    if (args.from_edge is None) != (args.to_edge is None) or (args.via and not edges):
        print("nsbswr-cosim new: --from and --to go together (--via between them)",
              file=sys.stderr)
        return 2
    if args.net and Path(args.net).suffix in (".sumocfg", ".xodr"):  # the file says what it is
        args.sumocfg, args.opendrive = ((args.net, None) if args.net.endswith(".sumocfg")
                                        else (None, args.net))
        args.net = None
    try:
        toml = scaffold(Path(args.dir), net=args.net and Path(args.net),
                        sumocfg=args.sumocfg and Path(args.sumocfg),
                        opendrive=args.opendrive and Path(args.opendrive), edges=edges,
                        route_id=args.route, V_T=args.V_T, seed=args.seed)
    except ScaffoldError as exc:
        print(f"nsbswr-cosim new: {exc}", file=sys.stderr)
        return 2
    try:
        scn = loader.load(str(toml))  # what `run` will read: fail here, not there
    except scenario.ScenarioError as exc:
        import shutil

        shutil.rmtree(toml.parent, ignore_errors=True)  # nothing half-written
        print(f"nsbswr-cosim new: {exc}", file=sys.stderr)
        return 2
    import math

    from ..sumo.scaffold import tight_turns

    print(f"{toml}: {len(scn.waypoints)} waypoints along {len(scn.sumo.route)} edges "
          f"({' '.join(scn.sumo.route)}); run it with: nsbswr-cosim run {args.dir}")
    v = scn.vehicle
    for w in tight_turns(scn.sumo.net, list(scn.sumo.route),
                         v.wheelbase / math.tan(v.gamma_max) + 0.5 * v.width):
        print(f"  warning: {w}", file=sys.stderr)
    return 0


def add_new(sub: argparse._SubParsersAction) -> None:
    nw = sub.add_parser("new", help="a runnable scenario folder from your SUMO network",
                        description="Write DIR: your net (or the net and routes of your "
                        ".sumocfg, or your OpenDRIVE road converted by netconvert), a .sumocfg "
                        "and a commented scenario.toml with waypoints generated along the "
                        "route (--from/--via/--to joined by shortest paths, --route of the "
                        "routes file, or a random connected one) and the ego inserted by the "
                        "tool. `nsbswr-cosim run DIR` runs it as it is. Exit 2 on bad input.")
    nw.add_argument("dir", help="the scenario folder to write (new or empty); its name is "
                    "the scenario id")
    src = nw.add_mutually_exclusive_group(required=True)
    src.add_argument("--net", help="a SUMO .net.xml (a .sumocfg or .xodr given here is taken "
                     "as --sumocfg or --opendrive)")
    src.add_argument("--sumocfg", help="a .sumocfg (its net and routes are copied untouched)")
    src.add_argument("--opendrive", help="an OpenDRIVE .xodr road (converted by netconvert)")
    nw.add_argument("--from", dest="from_edge", help="the route's first edge (an id that "
                    "starts with '-', as netconvert's OpenDRIVE edges do, is fine)")
    nw.add_argument("--to", dest="to_edge", help="the route's last edge")
    nw.add_argument("--via", action="append", default=[], metavar="EDGE",
                    help="an edge the route passes, in order (repeatable)")
    nw.add_argument("--route", help="the id of a route (or vehicle) of the routes file")
    nw.add_argument("--V-T", dest="V_T", type=float, default=6.0,
                    help="set-point speed [m/s] (default 6)")
    nw.add_argument("--seed", type=int, default=1, help="seed of the random route (default 1)")
    nw.set_defaults(func=_cmd_new)


def _cmd_stress(args: argparse.Namespace) -> int:
    from .. import stress

    seeds = _seeds(args)
    if seeds is None:
        return 2
    modes = ("off", "on") if args.avoidance == "both" else (args.avoidance,)
    rows, summary = stress.run(Path(args.out), args.count, seeds, args.first, modes,
                               args.workers, progress=not args.no_progress)
    print(f"{summary['runs']} runs of {args.count} generated scenarios x {len(seeds)} seed(s) "
          f"x avoidance {'/'.join(modes)}; outputs in {args.out}/ (results.csv, stress.json, "
          "scenarios/)")
    for label, counts in summary["by_stop_reason"].items():
        print(f"  {label}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for label, cmp in summary["versus_sumo_driver"].items():
        print(f"  {label} beside SUMO's driver: ego done in {cmp['ego_done_where_driver_done']} "
              f"of the {cmp['driver_done']} scenarios it got through without contact; median "
              f"finish-time ratio {cmp['median_time_ratio']}; {cmp['pairs']}")
    print(f"  ego contacts (the exact footprints, every sample): {summary['contacts']} in "
          f"{summary['runs_with_contact']} run(s); standing inside a junction: "
          f"{summary['stopped_in_junction_s']} s in {summary['runs_stopped_in_junction']} run(s)")
    print(f"  ego collisions (SUMO's collision output): {summary['sumo_collisions']}, of them "
          f"with the exact footprints overlapping: {summary['exact_collisions']}")
    print(f"  hardest braking: {summary['max_braking']:.3f} m/s^2; runs with emergency "
          f"braking: {summary['runs_with_emergency']}")
    errors = [r for r in rows if r.stop_reason in ("error", "fmu_error", "sumo_error")]
    for r in errors[:10]:
        print(f"  ERROR {r.scenario} {r.label} seed {r.seed}: {r.failure}", file=sys.stderr)
    return 1 if summary["sumo_collisions"] or summary["contacts"] or errors else 0


def add_stress(sub: argparse._SubParsersAction) -> None:
    st = sub.add_parser("stress", help="generated SUMO scenarios judged by exact contacts",
                        description="Generate --count scenarios the project never saw (SUMO "
                        "netgenerate grids, spiders and random networks, 1-3 lanes, a random "
                        "route, waypoints along it, parked, slow, oncoming and flowing "
                        "traffic), run each per seed with avoidance off and on (a process per "
                        "run) and judge every run by the exact footprints, every sample, and by "
                        "SUMO's own collision output. Writes results.csv, results.parquet, "
                        "junit.xml, report.html, stress.json and the scenario folders. Exit code "
                        "1 on any ego contact or collision, or run error.")
    st.add_argument("--count", type=int, default=20, help="scenarios to generate (default 20)")
    st.add_argument("--first", type=int, default=1, help="seed of the first scenario "
                    "(default 1; scenario k is drawn from seed k)")
    st.add_argument("--seeds", default="1", help="disturbance seeds per scenario, e.g. 1-2")
    st.add_argument("--avoidance", choices=["off", "on", "both"], default="both",
                    help="limit-cycle avoidance setting(s) (default both)")
    st.add_argument("--out", default="runs/stress", help="output folder (default runs/stress)")
    st.add_argument("--workers", type=int, help="worker processes (default: one per core)")
    st.add_argument("--no-progress", action="store_true", help="no progress bars")
    st.set_defaults(func=_cmd_stress)


def _cmd_batch(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from .. import batch

    seeds = _seeds(args)
    if seeds is None:
        return 2
    names = args.scenarios or batch.all_scenarios()
    if not names:
        print("nsbswr-cosim batch: no scenarios given and none under ./sumo_nets",
              file=sys.stderr)
        return 2
    from ..cluster import PackError, grid_cells

    try:
        cells = grid_cells(args.grid)
    except ValueError as exc:
        print(f"nsbswr-cosim batch: {exc}", file=sys.stderr)
        return 2
    for n in names:
        for cell in cells:  # fail before starting anything, naming the file and field
            loader.load(n, [*args.set, *cell])
    tasks = [batch.Task(n, s, sumo=not args.no_sumo, overrides=(*args.set, *cell),
                        label=",".join(cell), sumo_driver=args.sumo_driver)
             for n in names for cell in cells for s in seeds]
    out = Path(args.out)
    bar = tqdm(total=len(tasks), desc="batch", unit="run", disable=args.no_progress)

    def done(row: dict) -> None:
        bar.update(1)
        if not row["passed"] and not args.no_progress:  # as it happens (listed again below)
            bar.write(f"failed: {row['scenario']} seed {row['seed']}")

    baseline = None
    if args.baseline:
        try:
            baseline = batch.read_results(Path(args.baseline))
        except (OSError, ValueError) as exc:
            print(f"nsbswr-cosim batch: --baseline {args.baseline}: {exc}", file=sys.stderr)
            return 2
    try:
        outcomes = batch.run_batch(tasks, out, workers=args.workers, scheduler=args.scheduler,
                                   resume=args.resume, on_result=done, timeout=args.timeout,
                                   baseline=baseline)
    except (RuntimeError, PackError) as exc:
        bar.close()
        print(f"nsbswr-cosim batch: {exc}", file=sys.stderr)
        return 2
    bar.close()
    failed = [o for o in outcomes if not o.passed]
    resumed = sum(o.resumed for o in outcomes)
    print(f"{len(outcomes) - len(failed)}/{len(outcomes)} runs passed"
          + (f" ({resumed} resumed)" if resumed else "")
          + f"; results in {out}/ (results.csv, results.parquet, junit.xml, report.html)")
    for o in failed:
        print(f"  FAIL {o.scenario}{' ' + o.label if o.label else ''} seed {o.seed}: "
              f"{o.failure}")
    if baseline is not None:
        missing = batch.without_baseline(outcomes, baseline)
        print(f"compared with the baseline {args.baseline}"
              + (f" ({missing} run(s) without a baseline row, not compared)" if missing else ""))
    if args.save_baseline:
        print(f"baseline saved: {batch.save_baseline(outcomes, Path(args.save_baseline))}")
    return 1 if failed else 0


def add_batch(sub: argparse._SubParsersAction) -> None:
    b = sub.add_parser("batch", help="regression batch: many scenarios x seeds, JUnit XML",
                       description="Run every (scenario, seed) pair, each in its own worker "
                       "process (a local pool, or a Dask cluster with --scheduler), judge each "
                       "against its scenario's [expected] table (stop reason done, no "
                       "collision, waypoints, finish time) and write results.csv (row by row), "
                       "results.parquet and junit.xml. Exit code 1 if any run failed.")
    b.add_argument("scenarios", nargs="*",
                   help="scenario ids, folders or files (default: every folder of sumo_nets/)")
    b.add_argument("--seeds", default="1", help="disturbance seeds, e.g. 1-5 or 1,3,7 "
                   "(default: 1)")
    b.add_argument("--out", default="runs/batch", help="output folder (default: runs/batch)")
    b.add_argument("--workers", type=int, help="worker processes (default: one per core, at "
                   "most one per run)")
    b.add_argument("--scheduler", help="run on Dask: a scheduler address (tcp://host:8786), "
                   "a scheduler file (the .json of dask scheduler --scheduler-file, waited "
                   "for), or 'local' for a Dask LocalCluster here")
    b.add_argument("--resume", action="store_true",
                   help="judge runs already finished in --out (a summary.json whose logs "
                   "match its row counts and digests) instead of running them again")
    b.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key in every run (repeatable)")
    b.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="a parameter axis: every run once per value, the cross product of "
                   "all --grid options (repeatable); each cell's runs go to <out>/<scenario>/"
                   "<cell>/<seed> and its overrides are in the results' label column")
    b.add_argument("--baseline", metavar="RESULTS",
                   help="compare every run with its row (same scenario, cell, seed) of an "
                   "earlier batch: its --out folder, results.parquet/.csv or a saved baseline; "
                   "a changed stop reason, waypoint count, collisions, predicted "
                   "intersections or gain changes, or finish time (0.05 s) or clearances "
                   "(0.01 m) beyond tolerance fails the run")
    b.add_argument("--save-baseline", metavar="FILE",
                   help="write this batch's results as a baseline (.parquet, or .csv)")
    b.add_argument("--sumo-driver", action="store_true",
                   help="also drive each run's route with SUMO's own driver (a plain SUMO "
                   "vehicle of the ego's size and limits, the same traffic and seed, judged "
                   "the same way): results gain driver_stop_reason, driver_finish_time, "
                   "versus and time_ratio")
    b.add_argument("--timeout", type=float, metavar="SECONDS",
                   help="a run ends after this much wall time (wall_timeout), locally and on "
                   "Dask; one stuck in a native call is killed with its local worker")
    b.add_argument("--no-sumo", action="store_true", help="the scenario world, no SUMO")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(func=_cmd_batch)
