"""``nsbswr-cosim reach``, ``validate``, ``sweep`` and ``gain-table``: the monitor offline (one
segment, the paper's validation, the soundness sweep, Algorithm 3's table)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import loader, scenario


def _scenario_case(args: argparse.Namespace):  # -> sweep.Case
    """Segment ``args.segment`` of scenario ``args.scenario`` (sweep.scenario_segments)."""
    from .. import sweep

    scn = loader.load(args.scenario, args.set)
    cases = sweep.scenario_segments(scn)
    if not 0 <= args.segment < len(cases):
        raise scenario.ScenarioError(f"{scn.path}: --segment: expected 0..{len(cases) - 1} "
                                     f"(segment i goes to waypoint i), got {args.segment}")
    return scn, cases[args.segment]


def _cmd_reach(args: argparse.Namespace) -> int:
    import numpy as np

    from .. import core, plots, validate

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


def add_reach(sub: argparse._SubParsersAction) -> None:
    a = sub.add_parser("reach", help="analyse the Section 3.2 segment, plot boxes and hull",
                       description="One segment's reachability (docs/method.md): step boxes, "
                       "the reachable-space hull and Monte Carlo runs in a PNG (Fig. 5).")
    a.add_argument("--mode", choices=["enhanced", "paper"], default="enhanced",
                   help="the monitor's mode: enhanced (mean-value zonotopes, the default) or "
                   "paper (the interval Taylor method, Algorithm 2)")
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


def _cmd_validate(args: argparse.Namespace) -> int:
    from .. import validate

    out = Path(args.out)
    rep = validate.run(out, runs=args.runs, seed=args.seed, ekf=not args.no_ekf,
                       progress=not args.no_progress, generators=args.generators,
                       pieces=args.pieces)
    print((out / "report.md").read_text())
    bad = any(m["mc_points_outside"] or m["adversarial_points_outside"]
              for m in rep.modes.values())
    return 1 if bad else 0


def add_validate(sub: argparse._SubParsersAction) -> None:
    v = sub.add_parser("validate", help="reproduce the Section 3.2 validation (report, plots)",
                       description="Monte Carlo (true state and EKF) and the adversarial inner "
                       "bound against both modes: containment counts, width ratios, Figs. 7-10, "
                       "report.md and report.json. Exit code 1 if any point is outside.")
    v.add_argument("--runs", type=int, default=200,
                   help="Monte Carlo runs drawn for the containment check (default 200)")
    v.add_argument("--seed", type=int, default=1, help="seed of the Monte Carlo runs (default 1)")
    v.add_argument("--no-ekf", action="store_true", help="skip the EKF batch")
    v.add_argument("--no-progress", action="store_true", help="no progress bars")
    v.add_argument("--out", default="runs/validate", help="output folder")
    v.add_argument("--generators", type=int, default=scenario.DEFAULT_GENERATORS,
                   help="zonotope generators of the enhanced mode (4..64; default "
                   f"{scenario.DEFAULT_GENERATORS})")
    v.add_argument("--pieces", type=int, default=scenario.DEFAULT_PIECES,
                   help="zonotopes the enhanced mode's set may be split into "
                   f"(1..{scenario.MAX_PIECES}; default {scenario.DEFAULT_PIECES})")
    v.set_defaults(func=_cmd_validate)


def _cmd_sweep(args: argparse.Namespace) -> int:
    import csv
    from dataclasses import asdict, fields
    from itertools import chain

    from .. import sweep, sweep_avoid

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


def add_sweep(sub: argparse._SubParsersAction) -> None:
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
    s.add_argument("--seed", type=int, default=2026,
                   help="seed of the random segments and runs (default 2026)")
    s.add_argument("--out", default="runs/sweep", help="output folder")
    s.add_argument("--no-progress", action="store_true", help="no progress bars")
    s.set_defaults(func=_cmd_sweep)


def _cmd_gain_table(args: argparse.Namespace) -> int:
    import csv

    import numpy as np

    from .. import core, plots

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


def add_gain_table(sub: argparse._SubParsersAction) -> None:
    t = sub.add_parser("gain-table", help="the offline K_theta -> rotation table (CSV, plot)",
                       description="Algorithm 3's table as the paper builds it offline: for "
                       "each segment of a scenario (from its nominal start), the rotation of "
                       "the nominal path's direction for equally spaced K_theta. The FMU "
                       "builds the same table online per segment.")
    t.add_argument("scenario", nargs="?", default="two_bends",
                   help="scenario id, folder or scenario.toml (default: two_bends)")
    t.add_argument("--k-min", type=float, default=0.02,
                   help="smallest K_theta of the table (default 0.02)")
    t.add_argument("--k-max", type=float, default=2.0,
                   help="largest K_theta of the table (default 2.0)")
    t.add_argument("--n", type=int, default=34, help="K_theta values")
    t.add_argument("--steps", type=int, default=100, help="samples of each nominal run")
    t.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (repeatable)")
    t.add_argument("--out", default="runs/gain_table",
                   help="output folder for the table (CSV) and its plot (default: "
                   "runs/gain_table)")
    t.set_defaults(func=_cmd_gain_table)
