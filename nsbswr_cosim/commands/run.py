"""``nsbswr-cosim run``: one scenario against SUMO (or its own road), its run folder, its
plots, and its verdict."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from .. import loader
from .common import UsageError, has_display

RUN_FILES = ("summary.json", "effective_config.toml", "steps.csv", "fmu.log")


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
    scn = loader.load(args.scenario, args.set, sumo=not args.no_sumo)
    if args.gui and args.no_sumo:
        raise UsageError("--gui shows SUMO: it does not go with --no-sumo")
    if args.gui and not has_display():
        raise UsageError("--gui needs a display (DISPLAY is not set): run without --gui, or "
                         "from a desktop session")
    if not args.no_sumo and scn.sumo is None:
        raise UsageError(f"{scn.path}: has no [sumo] table: run it with --no-sumo")
    seed = args.seed if args.seed is not None else scn.disturbance.seed
    default = Path("runs") / scn.id / ("no-sumo" if args.no_sumo else "sumo") / str(seed)
    out = run_folder(Path(args.out) if args.out else default, args.out is None, args.overwrite)

    from .. import batch, cosim
    from ..report import figures

    res = cosim.run(scn, out, seed=args.seed, progress=not args.no_progress,
                    sumo=not args.no_sumo, gui=args.gui)
    try:
        report, unwritten = figures.make(scn, out, sumo=not args.no_sumo), ""
    except OSError as exc:  # a full disk: the logs stand, the figures are not all there
        report, unwritten = None, f"figures and report.html not written: {exc}"
    print(f"{scn.id} ({res.extra.get('world')}): {res.stop_reason} after {res.sim_time:.2f} s "
          f"simulated ({res.switches}/{res.waypoints} waypoints, {res.wall_time:.2f} s wall)")
    first = ("verdict", "verdict_reasons", "warnings")
    print(f"  verdict: {res.extra.get('verdict')}"
          + "".join(f"\n    {r}" for r in res.extra.get("verdict_reasons", [])))
    for w in res.extra.get("warnings", []):
        print(f"  warning: {w}")
    print(f"  predictions: {res.extra.get('predicted_intersections', 0)} predicted "
          f"intersections, {res.extra.get('mitigated', 0)} cleared by the risk management, "
          f"{res.extra.get('unmitigated', 0)} left to the fail-safe (it sends only commands "
          "whose stop verifies clear)")
    for k, v in res.extra.items():
        if k not in first:
            print(f"  {k}: {v}")
    if res.error:
        print(f"  error: {res.error}", file=sys.stderr)
    print(f"  outputs in {out}/ (steps.parquet, steps.csv, summary.json, reach.json, "
          "events.json, fmu.log, plots/)")
    if report is not None:
        print(f"  report: {report} (open it in a browser)")
    failure = batch.judge(scn, json.loads((out / "summary.json").read_text()))
    failure = "; ".join(f for f in (failure, unwritten) if f)
    if failure:  # judged as batch judges a run: its [expected], else every waypoint
        print(f"nsbswr-cosim run: FAIL: {failure}", file=sys.stderr)
    return 1 if failure else 0


def add_run(sub: argparse._SubParsersAction) -> None:
    r = sub.add_parser("run", help="run a scenario: NSbSWR.fmu and Vehicle.fmu against SUMO",
                       description="Run a scenario against SUMO (or, with --no-sumo, its own "
                       "road): writes steps.parquet/.csv, schema.json, summary.json, "
                       "reach.json, events.json, fmu.log, effective_config.toml, plots/*.png, "
                       "report.html.")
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
                   help="override a scenario key, e.g. --set 'monitor.mode=\"paper\"' (the "
                   "paper's interval Taylor monitor; repeatable)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_run)
