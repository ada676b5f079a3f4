"""``nsbswr-cosim``: run scenarios, export the FMUs, show what is installed."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from . import __version__, loader, scenario

RUN_FILES = ("summary.json", "effective_config.toml", "steps.csv", "fmu.log")


class UsageError(Exception):
    """A command line that cannot run as given: one line, exit 2, before anything runs."""


def run_folder(out: Path, default: bool, overwrite: bool) -> Path:
    """Make ``out`` the run's own folder before anything runs: new or empty; a folder of an
    earlier run is cleared when it is the default one (it holds the latest run of that
    scenario and seed) or with --overwrite; anything else is refused (UsageError), and so
    is a folder that cannot be written."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and any(out.iterdir()):
        earlier = any((out / f).exists() for f in RUN_FILES)
        if not earlier:
            raise UsageError(f"--out {out}: not empty and not a run folder (choose a new or "
                             "empty folder)")
        if not (default or overwrite):
            raise UsageError(f"--out {out}: holds an earlier run (add --overwrite to replace "
                             "it, or choose a new folder)")
        shutil.rmtree(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot be written ({exc.strerror or exc})") from None
    return out


def _cmd_run(args: argparse.Namespace) -> int:
    import os

    scn = loader.load(args.scenario, args.set, sumo=not args.no_sumo)
    if args.gui and args.no_sumo:
        raise UsageError("--gui shows SUMO: it does not go with --no-sumo")
    if args.gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise UsageError("--gui needs a display (DISPLAY is not set): run without --gui, or "
                         "from a desktop session")
    if not args.no_sumo and scn.sumo is None:
        raise UsageError(f"{scn.path}: has no [sumo] table: run it with --no-sumo")
    seed = args.seed if args.seed is not None else scn.disturbance.seed
    default = Path("runs") / scn.id / ("no-sumo" if args.no_sumo else "sumo") / str(seed)
    out = run_folder(Path(args.out) if args.out else default, args.out is None, args.overwrite)

    import pandas as pd

    from . import batch, cosim, plots

    res = cosim.run(scn, out, seed=args.seed, progress=not args.no_progress,
                    sumo=not args.no_sumo, gui=args.gui)
    df = pd.read_parquet(out / "steps.parquet")
    if not df.empty:
        (out / "plots").mkdir(exist_ok=True)
        analyses = json.loads((out / "reach.json").read_text())
        geom = None
        if not args.no_sumo and scn.sumo is not None:
            from .sumo.network import route_geometry

            geom = route_geometry(scn.sumo.net, list(scn.sumo.route),
                                  scn.LD)
        obstacles = pd.read_csv(out / "obstacles.csv")
        plots.trajectory(scn, df, out / "plots" / "trajectory.png", analyses=analyses,
                         geom=geom, obstacles=obstacles)
        plots.errors(scn, df, out / "plots" / "errors.png")
        plots.avoidance_run(scn, df, obstacles, out / "plots" / "avoidance.png", geom=geom)
    print(f"{scn.id} ({res.extra.get('world')}): {res.stop_reason} after {res.sim_time:.2f} s "
          f"simulated ({res.switches}/{res.waypoints} waypoints, {res.wall_time:.2f} s wall)")
    for k, v in res.extra.items():
        print(f"  {k}: {v}")
    if res.error:
        print(f"  error: {res.error}", file=sys.stderr)
    print(f"  outputs in {out}/ (steps.parquet, steps.csv, summary.json, reach.json, "
          "events.json, fmu.log, plots/)")
    failure = batch.judge(scn, json.loads((out / "summary.json").read_text()))
    if failure:  # judged as batch judges a run: its [expected], else every waypoint
        print(f"nsbswr-cosim run: FAIL: {failure}", file=sys.stderr)
    return 1 if failure else 0


def _seeds(args: argparse.Namespace) -> list[int] | None:
    """--seeds as a list, or None after a one-line message naming the command."""
    from . import batch

    try:
        return batch.parse_seeds(args.seeds)
    except ValueError as exc:
        print(f"nsbswr-cosim {args.command}: --seeds: {exc}", file=sys.stderr)
        return None


def _cmd_new(args: argparse.Namespace) -> int:
    from .sumo.scaffold import ScaffoldError, scaffold

    edges = ([args.from_edge, *args.via, args.to_edge] if args.from_edge and args.to_edge
             else None)
    if (args.from_edge is None) != (args.to_edge is None) or (args.via and not edges):
        print("nsbswr-cosim new: --from and --to go together (--via between them)",
              file=sys.stderr)
        return 2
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

    from .sumo.scaffold import tight_turns

    print(f"{toml}: {len(scn.waypoints)} waypoints along {len(scn.sumo.route)} edges "
          f"({' '.join(scn.sumo.route)}); run it with: nsbswr-cosim run {args.dir}")
    v = scn.vehicle
    for w in tight_turns(scn.sumo.net, list(scn.sumo.route),
                         v.wheelbase / math.tan(v.gamma_max) + 0.5 * v.width):
        print(f"  warning: {w}", file=sys.stderr)
    return 0


def _cmd_stress(args: argparse.Namespace) -> int:
    from . import stress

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
    print(f"  ego collisions (SUMO's collision output): {summary['sumo_collisions']}, of them "
          f"with the exact footprints overlapping: {summary['exact_collisions']}")
    print(f"  hardest braking: {summary['max_braking']:.3f} m/s^2; runs with emergency "
          f"braking: {summary['runs_with_emergency']}")
    errors = [r for r in rows if r.stop_reason in ("error", "fmu_error", "sumo_error")]
    for r in errors[:10]:
        print(f"  ERROR {r.scenario} {r.label} seed {r.seed}: {r.failure}", file=sys.stderr)
    return 1 if summary["sumo_collisions"] or errors else 0


def _cmd_batch(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from . import batch

    seeds = _seeds(args)
    if seeds is None:
        return 2
    names = args.scenarios or batch.all_scenarios()
    if not names:
        print("nsbswr-cosim batch: no scenarios given and none under ./sumo_nets",
              file=sys.stderr)
        return 2
    from .cluster import PackError, grid_cells

    try:
        cells = grid_cells(args.grid)
    except ValueError as exc:
        print(f"nsbswr-cosim batch: {exc}", file=sys.stderr)
        return 2
    for n in names:
        for cell in cells:  # fail before starting anything, naming the file and field
            loader.load(n, [*args.set, *cell])
    tasks = [batch.Task(n, s, sumo=not args.no_sumo, overrides=(*args.set, *cell),
                        label=",".join(cell)) for n in names for cell in cells for s in seeds]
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
          + f"; results in {out}/ (results.csv, results.parquet, junit.xml)")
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


def _cmd_build_net(args: argparse.Namespace) -> int:
    from .sumo import netbuild

    folder = scenario.resolve(args.scenario).parent
    print(netbuild.build(folder))
    return 0


def _scenario_case(args: argparse.Namespace):  # -> sweep.Case
    """Segment ``args.segment`` of scenario ``args.scenario`` (sweep.scenario_segments)."""
    from . import sweep

    scn = loader.load(args.scenario, args.set)
    cases = sweep.scenario_segments(scn)
    if not 0 <= args.segment < len(cases):
        raise scenario.ScenarioError(f"{scn.path}: --segment: expected 0..{len(cases) - 1} "
                                     f"(segment i goes to waypoint i), got {args.segment}")
    return scn, cases[args.segment]


def _cmd_reach(args: argparse.Namespace) -> int:
    import numpy as np

    from . import core, plots, validate

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.scenario is None:
        seg = validate.SECTION_32
        res = validate.analyse(seg, args.mode, args.generators, args.pieces)
        mc = validate.monte_carlo(seg, args.runs, 1) if args.runs else None
        title, name = f"Section 3.2 segment, {args.mode} mode", f"reach_{args.mode}.png"
    else:
        scn, c = _scenario_case(args)
        spec = core.reach_spec(c.gains, c.limits, mode=args.mode, generators=args.generators,
                               pieces=args.pieces, horizon=scn.monitor.horizon, w_bound=c.w,
                               n_bound=c.n, footprint=c.footprint)
        res = core.reach(spec, c.target, c.box)
        mc = c.monte_carlo(args.runs, max(res.steps, 1))[0] if args.runs else None
        title = f"{scn.id}, segment {args.segment} (to wp[{args.segment}]), {args.mode} mode"
        name = f"reach_{scn.id}_{args.segment}_{args.mode}.png"
    png = plots.segment(res, mc, out / name, title)
    w = res.boxes[-1, :, 1] - res.boxes[-1, :, 0]
    print(f"{args.mode}: {res.message}")
    print(f"  steps {res.steps}, CPU {res.cpu_us / 1e3:.2f} ms "
          f"({res.cpu_us / max(res.steps, 1):.1f} us/step); last box widths "
          f"{w[0]:.3f} m, {w[1]:.3f} m, {np.degrees(w[2]):.2f} deg; hull {len(res.hull)} vertices")
    if mc is not None:
        print(f"  Monte Carlo points outside: {validate.outside(mc, res.boxes, res.steps)} "
              f"of {args.runs} runs")
    print(f"  {png}")
    del core
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from . import validate

    out = Path(args.out)
    rep = validate.run(out, runs=args.runs, seed=args.seed, ekf=not args.no_ekf,
                       progress=not args.no_progress, generators=args.generators,
                       pieces=args.pieces)
    print((out / "report.md").read_text())
    bad = any(m["mc_points_outside"] or m["adversarial_points_outside"]
              for m in rep.modes.values())
    return 1 if bad else 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    import csv
    from dataclasses import asdict, fields
    from itertools import chain

    from . import sweep, sweep_avoid

    detours = [] if args.scenario else sweep_avoid.avoid_segments(args.avoid, args.seed + 1)
    if args.scenario:
        scn = loader.load(args.scenario, args.set)
        cases, what = sweep.scenario_segments(scn), f"{scn.id}'s segments"
    else:
        cases, what = (sweep.stress_segments(args.segments, args.seed)
                       + sweep.rate_segments(args.rate, args.seed + 2),
                       f"{args.segments} stress segments and {args.rate} with rate-limited "
                       f"speed (seed {args.seed})")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    with open(out / "sweep.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, [f.name for f in fields(sweep.Row)])
        wr.writeheader()
        for row in chain(sweep.iter_rows(cases, runs=args.runs, seed=args.seed,
                                         progress=not args.no_progress),
                         sweep_avoid.iter_avoid_rows(detours, runs=args.runs, seed=args.seed,
                                                     progress=not args.no_progress)):
            wr.writerow(asdict(row))
            fh.flush()
            rows.append(row)
    print(f"{what}{f' and {len(detours)} detours' if detours else ''}, {args.runs} Monte "
          "Carlo runs each, adversarial points per axis and sign at thirds of each horizon "
          "(detours: Monte Carlo with extreme disturbances in every other run):")
    print("| mode | cases | verified | MC points | outside | adversarial points | outside | "
          "switching states | outside the exit box | footprints | outside the hull |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    bad = 0
    for mode, s in sweep.summary(rows).items():
        bad += (s["mc_outside"] + s["adversarial_outside"] + s["exit_outside"]
                + s["hull_outside"])
        print(f"| {mode} | {s['cases']} | {s['verified']} | {s['mc_points']} | "
              f"{s['mc_outside']} | {s['adversarial_points']} | {s['adversarial_outside']} | "
              f"{s['exit_points']} | {s['exit_outside']} | {s['hull_points']} | "
              f"{s['hull_outside']} |")
    print(f"  {out / 'sweep.csv'}")
    return 1 if bad else 0


def _cmd_gain_table(args: argparse.Namespace) -> int:
    import csv

    import numpy as np

    from . import core, plots

    scn = loader.load(args.scenario, args.set)
    g, lim = core.gains_struct(scn.gains), core.limits_struct(scn.vehicle)
    wps = core.waypoint_array(scn.waypoints)
    th = core.headings(wps)
    sim = core.scenario_sim(scn)
    K = np.linspace(args.k_min, args.k_max, args.n)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, curves = [], {}
    for i, w in enumerate(scn.waypoints):
        k0 = int(np.argmax(sim.target[0] == i)) if i else 0
        t = core.CWaypoint(w.x, w.y, th[i], w.V_T, 0.0, w.E_d, w.E_angle)
        rot = core.gain_table(g, lim, t, tuple(sim.states[0, k0]), K, steps=args.steps,
                              dt=scn.dt)
        curves[w.name] = np.degrees(rot)
        rows += [(i, w.name, k, r) for k, r in zip(K, np.degrees(rot))]
    with open(out / "gain_table.csv", "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["segment", "waypoint", "K_theta", "rotation_deg"])
        wr.writerows(rows)
    png = plots.gain_table(K, curves, scn.gains.K_theta, out / "gain_table.png",
                           f"{scn.id}: reachable-space rotation vs K_theta")
    print(f"{out / 'gain_table.csv'} ({len(rows)} rows), {png}")
    return 0


def _cmd_build_fmu(args: argparse.Namespace) -> int:
    from . import ssp
    from .binaries import fmu_path

    scn = loader.load(args.ssp_scenario)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for fmi in (2, 3):
        for m in ("NSbSWR", "Vehicle"):
            src = fmu_path(m, fmi)
            dst = out / src.name
            shutil.copyfile(src, dst)
            print(dst)
    try:
        print(ssp.export(scn, out / "NSbSWR-system.ssp"))
    except ValueError as exc:
        raise UsageError(f"--ssp-scenario: {exc}") from None
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from . import core
    from .binaries import bin_dir, fmu_path
    from .fmu import describe

    fmus = {m: describe(fmu_path(m)) for m in ("NSbSWR", "Vehicle")}
    fmus |= {f"{m}-fmi3": describe(fmu_path(m, 3)) for m in ("NSbSWR", "Vehicle")}
    slots = fmus["NSbSWR"]["slots"]
    info = {"version": __version__, "bin_dir": str(bin_dir()),
            "waypoint_slots": core.max_waypoints(), "obstacle_slots": slots.get("obs", 0),
            "boundary_slots": {"left": slots.get("bnd_left", 0),
                               "right": slots.get("bnd_right", 0)},
            "hull_points": slots.get("hull", 0), "fmus": fmus}
    print(json.dumps(info, indent=1))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="nsbswr-cosim",
        description="NSbSWR waypoint navigation (FMI 2.0 and 3.0 FMUs) co-simulated from "
        "Python.")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a scenario: NSbSWR.fmu and Vehicle.fmu against SUMO",
                       description="Run a scenario against SUMO (or, with --no-sumo, its own "
                       "road): writes steps.parquet/.csv, schema.json, summary.json, "
                       "reach.json, events.json, fmu.log, effective_config.toml, plots/*.png.")
    r.add_argument("scenario", nargs="?", default="two_bends",
                   help="scenario id under sumo_nets/, a folder or a scenario.toml "
                   "(default: two_bends)")
    r.add_argument("--no-sumo", action="store_true",
                   help="road and obstacles from the scenario file, no SUMO")
    r.add_argument("--gui", action="store_true", help="run sumo-gui instead of sumo")
    r.add_argument("--out", help="output folder, new or empty (default: runs/<scenario>/"
                   "sumo|no-sumo/<seed>, replaced by each run)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the earlier run in --out")
    r.add_argument("--seed", type=int, help="disturbance seed (default: the scenario's)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set gains.K_theta=0.3 (repeatable)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_run)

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
    src.add_argument("--net", help="a SUMO .net.xml")
    src.add_argument("--sumocfg", help="a .sumocfg (its net and routes are copied untouched)")
    src.add_argument("--opendrive", help="an OpenDRIVE .xodr road (converted by netconvert)")
    nw.add_argument("--from", dest="from_edge", help="the route's first edge")
    nw.add_argument("--to", dest="to_edge", help="the route's last edge")
    nw.add_argument("--via", action="append", default=[], metavar="EDGE",
                    help="an edge the route passes, in order (repeatable)")
    nw.add_argument("--route", help="the id of a route (or vehicle) of the routes file")
    nw.add_argument("--V-T", dest="V_T", type=float, default=6.0,
                    help="set-point speed [m/s] (default 6)")
    nw.add_argument("--seed", type=int, default=1, help="seed of the random route (default 1)")
    nw.set_defaults(func=_cmd_new)

    st = sub.add_parser("stress", help="generated SUMO scenarios judged by SUMO's collisions",
                        description="Generate --count scenarios the project never saw (SUMO "
                        "netgenerate grids, spiders and random networks, 1-3 lanes, a random "
                        "route, waypoints along it, parked, slow, oncoming and flowing "
                        "traffic), run each per seed with avoidance off and on (a process per "
                        "run) and judge every run by SUMO's own collision output. Writes "
                        "results.csv, results.parquet, junit.xml, stress.json and the "
                        "scenario folders. Exit code 1 on any ego collision or run error.")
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
                   "or 'local' for a Dask LocalCluster here")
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
    b.add_argument("--timeout", type=float, metavar="SECONDS",
                   help="a run ends after this much wall time (wall_timeout), locally and on "
                   "Dask; one stuck in a native call is killed with its local worker")
    b.add_argument("--no-sumo", action="store_true", help="the scenario world, no SUMO")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(func=_cmd_batch)

    a = sub.add_parser("reach", help="analyse the Section 3.2 segment, plot boxes and hull",
                       description="One segment's reachability (docs/method.md): step boxes, "
                       "the reachable-space hull and Monte Carlo runs in a PNG (Fig. 5).")
    a.add_argument("--mode", choices=["enhanced", "paper"], default="enhanced")
    a.add_argument("--generators", type=int, default=scenario.DEFAULT_GENERATORS,
                   help="enhanced mode (4..64)")
    a.add_argument("--pieces", type=int, default=scenario.DEFAULT_PIECES,
                   help="enhanced mode: zonotopes the set may be split into "
                   f"(1..{scenario.MAX_PIECES})")
    a.add_argument("--runs", type=int, default=100, help="Monte Carlo runs drawn (0: none)")
    a.add_argument("--scenario", help="analyse a segment of this scenario (id under "
                   "sumo_nets/, a folder or a scenario.toml) instead of the Section 3.2 one, "
                   "from where its nominal run is assigned the waypoint")
    a.add_argument("--segment", type=int, default=0, help="with --scenario: the segment, "
                   "i.e. the waypoint index (default 0)")
    a.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="with --scenario: override a scenario key (repeatable)")
    a.add_argument("--out", default="runs/reach", help="output folder")
    a.set_defaults(func=_cmd_reach)

    v = sub.add_parser("validate", help="reproduce the Section 3.2 validation (report, plots)",
                       description="Monte Carlo (true state and EKF) and the adversarial inner "
                       "bound against both modes: containment counts, width ratios, Figs. 7-10, "
                       "report.md and report.json. Exit code 1 if any point is outside.")
    v.add_argument("--runs", type=int, default=200)
    v.add_argument("--seed", type=int, default=1)
    v.add_argument("--no-ekf", action="store_true", help="skip the EKF batch")
    v.add_argument("--no-progress", action="store_true")
    v.add_argument("--out", default="runs/validate", help="output folder")
    v.add_argument("--generators", type=int, default=scenario.DEFAULT_GENERATORS,
                   help="zonotope generators of the enhanced mode (4..64; default "
                   f"{scenario.DEFAULT_GENERATORS})")
    v.add_argument("--pieces", type=int, default=scenario.DEFAULT_PIECES,
                   help="zonotopes the enhanced mode's set may be split into "
                   f"(1..{scenario.MAX_PIECES}; default {scenario.DEFAULT_PIECES})")
    v.set_defaults(func=_cmd_validate)

    s = sub.add_parser("sweep", help="soundness sweep: random segments, both modes",
                       description="Analyse random segments from wide ranges (steering "
                       "limits, speeds, switch-rule sizes, bounds, perception errors) in both "
                       "modes, and random limit-cycle detours around a parked car, and count "
                       "the reachable points (Monte Carlo, adversarial, switching states, "
                       "footprints) outside the step boxes, exit box and hull; writes "
                       "sweep.csv row by row. Exit code 1 if any point is outside.")
    s.add_argument("--segments", type=int, default=200, help="stress segments drawn")
    s.add_argument("--rate", type=int, default=50, help="segments with a rate-limited speed "
                   "command (a_max, b_max and the previous command drawn; Monte Carlo only)")
    s.add_argument("--avoid", type=int, default=50, help="limit-cycle detours around a "
                   "random parked car drawn (nsb_reach_avoid; not with --scenario)")
    s.add_argument("--scenario", help="check this scenario's segments instead (id under "
                   "sumo_nets/, a folder or a scenario.toml; from its nominal run)")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="with --scenario: override a scenario key (repeatable)")
    s.add_argument("--runs", type=int, default=100, help="Monte Carlo runs per segment")
    s.add_argument("--seed", type=int, default=2026)
    s.add_argument("--out", default="runs/sweep", help="output folder")
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(func=_cmd_sweep)

    n = sub.add_parser("build-net", help="regenerate a scenario's .net.xml with netconvert",
                       description="Run netconvert (from the eclipse-sumo package) on the "
                       "scenario folder's <id>.nod.xml and <id>.edg.xml.")
    n.add_argument("scenario", help="scenario id under sumo_nets/ or a folder")
    n.set_defaults(func=_cmd_build_net)

    t = sub.add_parser("gain-table", help="the offline K_theta -> rotation table (CSV, plot)",
                       description="Algorithm 3's table as the paper builds it offline: for "
                       "each segment of a scenario (from its nominal start), the rotation of "
                       "the nominal path's direction for equally spaced K_theta. The FMU "
                       "builds the same table online per segment.")
    t.add_argument("scenario", nargs="?", default="two_bends")
    t.add_argument("--k-min", type=float, default=0.02)
    t.add_argument("--k-max", type=float, default=2.0)
    t.add_argument("--n", type=int, default=34, help="K_theta values")
    t.add_argument("--steps", type=int, default=100, help="samples of each nominal run")
    t.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    t.add_argument("--out", default="runs/gain_table")
    t.set_defaults(func=_cmd_gain_table)

    b = sub.add_parser("build-fmu", help="copy the built FMUs (FMI 2.0 and 3.0) to a folder, "
                       "with an SSP system of the closed loop",
                       description="Copy the FMUs compiled at install time, for import into "
                       "another FMI tool: NSbSWR.fmu and Vehicle.fmu (FMI 2.0), "
                       "NSbSWR-fmi3.fmu and Vehicle-fmi3.fmu (the same as FMI 3.0, slot "
                       "groups as arrays); and write NSbSWR-system.ssp: both FMI 2.0 FMUs, "
                       "their connections and a scenario's parameter set (SSP 1.0).")
    b.add_argument("--out", default=".", help="destination folder (default: .)")
    b.add_argument("--ssp-scenario", default="two_bends",
                   help="the scenario (with its own [road]) whose waypoints, borders and "
                   "parked cars the SSP system NSbSWR-system.ssp carries (default: two_bends)")
    b.set_defaults(func=_cmd_build_fmu)

    i = sub.add_parser("info", help="show the installed FMUs and the C core")
    i.set_defaults(func=_cmd_info)
    return p


def main(argv: list[str] | None = None) -> int:
    from .scenario import ScenarioError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ScenarioError as exc:
        print(f"nsbswr-cosim: {exc}", file=sys.stderr)
        return 2
    except UsageError as exc:
        print(f"nsbswr-cosim {args.command}: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # the C core or an FMU does not match this package
        from .core import CoreMismatch

        if not isinstance(exc, CoreMismatch):
            raise
        print(f"nsbswr-cosim {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
