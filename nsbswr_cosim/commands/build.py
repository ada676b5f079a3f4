"""``nsbswr-cosim build-net``, ``build-fmu`` and ``info``: a net from its sources, the FMUs for
another tool, what is installed."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from .. import __version__, loader, scenario
from .common import UsageError


def _cmd_build_net(args: argparse.Namespace) -> int:
    from importlib import resources

    from ..sumo import netbuild

    folder = scenario.resolve(args.scenario).parent
    installed = Path(str(resources.files("nsbswr_cosim"))).resolve()
    if folder.resolve().is_relative_to(installed):
        raise UsageError(f"{args.scenario}: resolves to the copy installed with the package "
                         f"({folder}), which build-net does not rewrite: copy the folder "
                         f"(cp -r {folder} .) and give the copy")
    print(netbuild.build(folder))
    return 0


def add_build_net(sub: argparse._SubParsersAction) -> None:
    n = sub.add_parser("build-net", help="regenerate a scenario's .net.xml with netconvert",
                       description="Run netconvert (from the eclipse-sumo package) on the "
                       "scenario folder's <id>.nod.xml and <id>.edg.xml.")
    n.add_argument("scenario", help="scenario id under sumo_nets/ or a folder")
    n.set_defaults(func=_cmd_build_net)


def _cmd_build_fmu(args: argparse.Namespace) -> int:
    from .. import ssp
    from ..binaries import fmu_path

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


def add_build_fmu(sub: argparse._SubParsersAction) -> None:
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


def _versions() -> dict[str, str]:
    """The versions of what the product runs on (SUMO's from its package)."""
    from importlib import metadata

    out = {}
    for name in ("eclipse-sumo", "libsumo", "sumolib", "fmpy"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _cmd_info(args: argparse.Namespace) -> int:
    from .. import core
    from ..binaries import bin_dir, fmu_path
    from ..fmu import describe

    fmus = {m: describe(fmu_path(m)) for m in ("NSbSWR", "Vehicle")}
    fmus |= {f"{m}-fmi3": describe(fmu_path(m, 3)) for m in ("NSbSWR", "Vehicle")}
    slots = fmus["NSbSWR"]["slots"]
    info = {"version": __version__, "bin_dir": str(bin_dir()), "versions": _versions(),
            "waypoint_slots": core.max_waypoints(), "obstacle_slots": slots.get("obs", 0),
            "boundary_slots": {"left": slots.get("bnd_left", 0),
                               "right": slots.get("bnd_right", 0)},
            "junction_box_vertices": slots.get("box", 0),
            "hull_points": slots.get("hull", 0), "fmus": fmus}
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"nsbswr-cosim {__version__}; the C core and FMUs in {info['bin_dir']}")
    print("  " + ", ".join(f"{k} {v}" for k, v in info["versions"].items()))
    print(f"  slots: {info['waypoint_slots']} waypoints, {info['obstacle_slots']} obstacles, "
          f"{slots.get('bnd_left', 0)} + {slots.get('bnd_right', 0)} border points, "
          f"{info['junction_box_vertices']} junction-box vertices, {info['hull_points']} hull "
          "points")
    for name, d in fmus.items():
        print(f"  {name}.fmu: FMI {d['fmi']}, {d['variables']} variables "
              f"({', '.join(f'{n} {k}' for k, n in d['by_causality'].items())}), "
              f"guid {d['guid']}")
    return 0


def add_info(sub: argparse._SubParsersAction) -> None:
    i = sub.add_parser("info", help="show the installed FMUs, the C core and the versions of "
                       "SUMO and fmpy")
    i.add_argument("--json", action="store_true", help="everything as JSON (the FMUs' "
                   "variable counts, slots, paths)")
    i.set_defaults(func=_cmd_info)
