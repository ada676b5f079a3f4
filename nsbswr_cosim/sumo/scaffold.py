"""``nsbswr-cosim new``: a runnable scenario folder from a user's SUMO network.

From a ``.net.xml``, a ``.sumocfg`` (its net and routes are copied untouched) or an
OpenDRIVE road (converted with the ``eclipse-sumo`` netconvert), and a route (``--from``,
``--to``, ``--via`` edges joined by shortest paths, or ``--route`` naming a route of the
routes file, or none: a random connected route), it writes the net, a ``.sumocfg`` and a
commented ``scenario.toml`` whose waypoints are generated along the route's lane chain and
whose ego the tool inserts at run time. ``nsbswr-cosim run DIR`` runs it as it is.
"""

from __future__ import annotations

import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

from .network import NetworkError, read_net


class ScaffoldError(ValueError):
    """The inputs of ``new`` do not give a scenario: the message says which and why."""


SCENARIO = """# Scaffolded by nsbswr-cosim new from {source}. Every key is documented in
# docs/scenario-keys.md; the packaged defaults fill in what is not here.
[scenario]
description = "{name}: {source}"
duration = {duration:.1f}            # s; the run ends "timeout" after it

[sumo]
config = "{name}.sumocfg"
route = {route}
ego = "ego"                 # inserted by the tool when the routes do not define it

[waypoints]
V_T = {V_T:.1f}                   # m/s, set-point speed
# along the route's lane chain, through its junctions; the start is the chain at `start`
generate = {{ route = true, spacing = 8.0, lane = "right", start = 2.0 }}

[vehicle]                   # SUMO's passenger car; a_max = inf etc. is the paper's model
a_max = 2.6
b_max = 4.5
b_emergency = 9.0

[avoidance]
enabled = true              # go round parked cars on a verified limit cycle

[risk]
LD = {LD:.2f}                   # m, to kerbs and parked cars: fitted to the route's narrowest lane
"""


def _netconvert(opendrive: Path, out: Path) -> Path:
    import os

    import sumo

    exe = Path(sumo.SUMO_HOME) / "bin" / "netconvert"
    env = dict(os.environ, SUMO_HOME=str(sumo.SUMO_HOME))
    res = subprocess.run([str(exe), "--opendrive-files", str(opendrive), "-o", str(out),
                          "--no-warnings", "true"], capture_output=True, text=True, env=env)
    if res.returncode != 0 or not out.is_file():
        raise ScaffoldError(f"{opendrive}: netconvert could not convert it: "
                            f"{(res.stderr or res.stdout).strip()[:400]}")
    return out


def _cfg_files(cfg: Path) -> tuple[Path, list[Path]]:
    """A .sumocfg's net file and route files."""
    try:
        root = ET.parse(cfg).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ScaffoldError(f"{cfg}: not a readable SUMO configuration: {exc}") from None
    net = root.find("./input/net-file")
    if net is None or not net.get("value"):
        raise ScaffoldError(f"{cfg}: names no net-file")
    routes = root.find("./input/route-files")
    names = [n.strip() for n in (routes.get("value", "").split(",") if routes is not None
                                 else []) if n.strip()]
    return cfg.parent / net.get("value"), [cfg.parent / n for n in names]


def _named_route(route_files: list[Path], rid: str) -> list[str]:
    for f in route_files:
        try:
            for _, node in ET.iterparse(f):
                if node.tag == "route" and node.get("id") == rid and node.get("edges"):
                    return node.get("edges").split()
                if node.tag == "vehicle" and node.get("id") == rid and node.get("route"):
                    return _named_route(route_files, node.get("route"))
        except (ET.ParseError, OSError):
            continue
    raise ScaffoldError(f"--route {rid}: no route (or vehicle) of that id in "
                        f"{', '.join(str(f) for f in route_files) or 'the routes (none given)'}")


def _joined(net, edges: list[str]) -> list[str]:  # noqa: ANN001  (a sumolib Net)
    """--from, --via ..., --to joined by shortest paths."""
    for e in edges:
        if not net.hasEdge(e):
            raise ScaffoldError(f"edge {e!r} is not in the network")
    route: list[str] = [edges[0]]
    for a, b in zip(edges, edges[1:]):
        way, _ = net.getShortestPath(net.getEdge(a), net.getEdge(b))
        if not way:
            raise ScaffoldError(f"no way from edge {a!r} to edge {b!r} in the network")
        route += [e.getID() for e in way[1:]]
    return route


def tight_turns(net_file: Path, route: list[str], radius: float) -> list[str]:
    """The junctions of a route whose connecting lanes turn tighter than ``radius`` [m]
    (the vehicle's smallest turning circle plus its half width): it cannot drive them in
    its lane, so a run will end blocked there."""
    from ..stress import turn_radius

    net = read_net(net_file)
    out = []
    for a, b in zip(route, route[1:]):
        r = turn_radius(net, net.getEdge(a), net.getEdge(b))
        if r < radius:
            out.append(f"the turn from {a!r} to {b!r} has a radius of {r:.1f} m, less than "
                       f"the {radius:.1f} m the vehicle needs")
    return out


def scaffold(out: Path, net: Path | None = None, sumocfg: Path | None = None,
             opendrive: Path | None = None, edges: list[str] | None = None,
             route_id: str | None = None, V_T: float = 6.0, seed: int = 1) -> Path:
    """Write the scenario folder ``out`` (see the module docstring); returns its
    scenario.toml. Exactly one of net, sumocfg, opendrive; on any failure the folder is
    removed again."""
    sources = [x for x in (net, sumocfg, opendrive) if x is not None]
    if len(sources) != 1:
        raise ScaffoldError("give exactly one of --net, --sumocfg, --opendrive")
    src = Path(sources[0])
    if not src.is_file():
        raise ScaffoldError(f"{src}: file not found")
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise ScaffoldError(f"{out}: exists and is not empty (choose a new folder)")
    out.mkdir(parents=True, exist_ok=True)
    try:
        return _write(out, src, net, sumocfg, opendrive, edges, route_id, V_T, seed)
    except BaseException:
        shutil.rmtree(out, ignore_errors=True)  # nothing half-written
        raise


def _write(out: Path, src: Path, net: Path | None, sumocfg: Path | None,
           opendrive: Path | None, edges: list[str] | None, route_id: str | None, V_T: float,
           seed: int) -> Path:
    from ..stress import pick_route

    name = out.name
    routes: list[Path] = []
    if opendrive is not None:
        net_file = _netconvert(src, out / f"{name}.net.xml")
    elif sumocfg is not None:
        n, routes = _cfg_files(src)
        net_file = out / n.name
        shutil.copy(n, net_file)
        for r in routes:
            if r.is_file():
                shutil.copy(r, out / r.name)
        routes = [out / r.name for r in routes]
    else:
        net_file = out / src.name
        shutil.copy(src, net_file)
    try:
        sumo_net = read_net(net_file)
    except NetworkError as exc:  # name the user's file, not the copy that goes again
        origin = src if opendrive is None else net_file
        raise ScaffoldError(str(exc).replace(str(net_file), str(
            origin if sumocfg is None else _cfg_files(src)[0]))) from None
    if route_id is not None:
        route = _named_route(routes, route_id)
    elif edges:
        route = _joined(sumo_net, edges)
    else:
        import numpy as np

        try:
            route = pick_route(sumo_net, np.random.default_rng(seed), min_len=80.0)
        except RuntimeError:
            raise ScaffoldError(f"{src}: no connected route of 80 m or more found: give "
                                "--from and --to") from None
    (out / f"{name}.sumocfg").write_text(
        "<configuration>\n  <input>\n"
        f'    <net-file value="{net_file.name}"/>\n'
        + (f'    <route-files value="{",".join(r.name for r in routes)}"/>\n' if routes else "")
        + "  </input>\n</configuration>\n")
    length = sum(sumo_net.getEdge(e).getLength() for e in route)
    from .network import fitted_LD, route_lane_width

    text = SCENARIO.format(source=src.name, name=name, duration=2.5 * length / V_T + 30.0,
                           route="[" + ", ".join(f'"{e}"' for e in route) + "]", V_T=V_T,
                           LD=fitted_LD(route_lane_width(net_file, route)))
    (out / "scenario.toml").write_text(text)
    return out / "scenario.toml"
