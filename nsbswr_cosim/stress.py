"""Random SUMO scenarios as the judge of the closed loop: ``nsbswr-cosim stress``.

A product tuned to its own handful of scenarios proves little. This module writes scenario
folders the project never saw: a network from SUMO's ``netgenerate`` (a grid, a spider web
or a random network; 1-3 lanes; junction corners rounded at 15 m), a random connected
route of 150-400 m through it, waypoints generated along the route's lane chain (through
the junctions), and traffic on and around it: cars parked on the ego's lane or beside it,
a slow car ahead, oncoming cars, a flow across the network. The ego is inserted by the
tool (the routes file does not name it). Each scenario then runs in SUMO through both
FMUs (``batch.run_batch``: a process per run), with avoidance off and on, and every run is
judged by the exact footprints every sample (the master's contact judge, outside the
controller) and by SUMO's own collision output (``collisions.xml``).
"""

from __future__ import annotations

import math
import subprocess
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

KINDS = ("grid", "spider", "rand")  # netgenerate's; and "roundabout" (every tenth seed)


@dataclass(frozen=True)
class Spec:
    """What one generated scenario is made of (drawn from its seed)."""

    name: str
    kind: str
    lanes: int
    seed: int
    V_T: float
    parked_on_lane: int
    parked_beside: int
    slow_ahead: bool
    oncoming: int
    flow_period: float  # s between the flow's vehicles (0: no flow)


def _sumo_bin(tool: str) -> Path:
    import sumo

    exe = Path(sumo.SUMO_HOME) / "bin" / tool
    if not exe.is_file():
        raise FileNotFoundError(f"{exe}: not found in the eclipse-sumo package")
    return exe


def roundabout(lanes: int, seed: int, out: Path) -> Path:
    """Write a roundabout network with netconvert: a ring of random radius (14-22 m, one or
    two lanes, 4.5 or 4 m each) with 3-5 two-way arms of 3.5-4 m lanes at random angles,
    rounded corners (12-16 m); the ring is SUMO's roundabout (priority to the ring)."""
    from .sumo.netbuild import netconvert

    rng = np.random.default_rng(seed + 2000)
    R, n = float(rng.uniform(14.0, 22.0)), int(rng.integers(3, 6))
    ring_lanes = 1 if lanes < 3 else 2
    angles = np.sort((np.arange(n) + rng.uniform(-0.25, 0.25, n)) * 2 * math.pi / n)
    arm_w, radius = float(rng.uniform(3.5, 4.0)), float(rng.uniform(12.0, 16.0))
    nodes, edges = ET.Element("nodes"), ET.Element("edges")
    for k, a in enumerate(angles):
        L = float(rng.uniform(100.0, 150.0))
        ET.SubElement(nodes, "node", id=f"r{k}", x=f"{R * math.cos(a):.2f}",
                      y=f"{R * math.sin(a):.2f}", type="priority", radius=f"{radius:.1f}")
        ET.SubElement(nodes, "node", id=f"a{k}", x=f"{(R + L) * math.cos(a):.2f}",
                      y=f"{(R + L) * math.sin(a):.2f}", type="dead_end")
        for eid, fr, to in ((f"in{k}", f"a{k}", f"r{k}"), (f"out{k}", f"r{k}", f"a{k}")):
            ET.SubElement(edges, "edge", id=eid, attrib={"from": fr, "to": to},
                          numLanes=str(max(1, min(lanes, 2))), speed="13.89",
                          width=f"{arm_w:.2f}")
        b = angles[(k + 1) % n] + (2 * math.pi if k + 1 == n else 0.0)
        arc = [(R * math.cos(a + (b - a) * i / 12), R * math.sin(a + (b - a) * i / 12))
               for i in range(13)]
        ET.SubElement(edges, "edge", id=f"ring{k}", attrib={"from": f"r{k}",
                      "to": f"r{(k + 1) % n}"}, numLanes=str(ring_lanes), speed="8.33",
                      width="4.50" if ring_lanes == 1 else "4.00",
                      shape=" ".join(f"{x:.2f},{y:.2f}" for x, y in arc))
    ET.SubElement(edges, "roundabout", nodes=" ".join(f"r{k}" for k in range(n)),
                  edges=" ".join(f"ring{k}" for k in range(n)))
    nod, edg = out.with_suffix(".nod.xml"), out.with_suffix(".edg.xml")
    ET.ElementTree(nodes).write(nod)
    ET.ElementTree(edges).write(edg)
    res = subprocess.run([str(netconvert()), "--node-files", str(nod), "--edge-files", str(edg),
                          "-o", str(out), "--no-turnarounds", "true", "--no-warnings", "true",
                          "--offset.disable-normalization", "true"],
                         capture_output=True, text=True)
    if res.returncode != 0 or not out.is_file():
        raise RuntimeError(f"netconvert roundabout failed: {res.stdout}{res.stderr}")
    return out


def netgenerate(kind: str, lanes: int, seed: int, out: Path) -> Path:
    """Write a network with SUMO's netgenerate (no turnarounds, rounded junction corners),
    or a roundabout (:func:`roundabout`)."""
    import os

    if kind == "roundabout":
        return roundabout(lanes, seed, out)

    import sumo

    env = dict(os.environ, SUMO_HOME=str(sumo.SUMO_HOME))
    common = ["-L", str(lanes), "--default.lanewidth", "3.2", "--default.speed", "13.89",
              "--default.junctions.radius", "15", "--junctions.corner-detail", "8",
              "--no-turnarounds", "true", "--seed", str(seed), "--no-warnings", "true",
              "-o", str(out)]
    by_kind = {
        "grid": ["--grid", "--grid.number", "3", "--grid.length", "120"],
        "spider": ["--spider", "--spider.arm-number", str(4 + seed % 3),
                   "--spider.circle-number", "3", "--spider.space-radius", "70"],
        "rand": ["--rand", "--rand.iterations", "40", "--rand.min-distance", "70",
                 "--rand.max-distance", "160", "--rand.min-angle", "60"],
    }
    res = subprocess.run([str(_sumo_bin("netgenerate")), *by_kind[kind], *common],
                         capture_output=True, text=True, env=env)
    if res.returncode != 0 or not out.is_file():
        raise RuntimeError(f"netgenerate {kind} failed: {res.stdout}{res.stderr}")
    return out


def _turn(a, b) -> float:  # noqa: ANN001  (sumolib edges)
    """The heading change from the end of edge a to the start of edge b [rad]."""
    sa, sb = a.getShape(), b.getShape()
    ha = math.atan2(sa[-1][1] - sa[-2][1], sa[-1][0] - sa[-2][0])
    hb = math.atan2(sb[1][1] - sb[0][1], sb[1][0] - sb[0][0])
    return (hb - ha + math.pi) % (2 * math.pi) - math.pi


def turn_radius(net, a, b) -> float:  # noqa: ANN001
    """The tightest radius [m] of the internal lanes that connect edge a to edge b (by the
    circle through each three consecutive shape points; inf when straight)."""
    best = math.inf
    for c in a.getConnections(b):
        via = c.getViaLaneID()
        if not via:
            continue
        p = np.array(net.getLane(via).getShape(), dtype=float)
        for i in range(1, len(p) - 1):
            u, v, w = p[i - 1], p[i], p[i + 1]
            area2 = abs((v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0]))
            if area2 > 1e-9:
                r = (np.hypot(*(v - u)) * np.hypot(*(w - v)) * np.hypot(*(w - u))) / (2 * area2)
                best = min(best, float(r))
    return best


def pick_route(net, rng: np.random.Generator, min_len: float = 150.0,  # noqa: ANN001
               max_len: float = 400.0, tries: int = 200, min_radius: float = 10.0) -> list[str]:
    """A random connected route the vehicle can drive: a walk from a random edge of at least
    40 m over outgoing connections with heading changes below 100 degrees and junction
    curves no tighter than min_radius (the vehicle turns at 6.9 m at the most), no edge
    twice, until it is at least min_len long (at most max_len); one through a junction at
    least, unless none is found in half the tries."""
    edges = [e for e in net.getEdges() if e.getFunction() != "internal"]
    for _ in range(tries):
        e = edges[int(rng.integers(len(edges)))]
        if e.getLength() < 40.0:
            continue
        route, length = [e], e.getLength()
        while length < min_len:
            nxt = [o for o in e.getOutgoing() if o.getFunction() != "internal"
                   and o not in route and abs(_turn(e, o)) < math.radians(100)
                   and e.getConnections(o) and turn_radius(net, e, o) >= min_radius]
            if not nxt:
                break
            e = nxt[int(rng.integers(len(nxt)))]
            if length + e.getLength() > max_len and length >= 0.6 * min_len:
                break
            route.append(e)
            length += e.getLength()
        if length >= min_len and (len(route) >= 2 or _ > tries // 2):  # junctions first
            return [x.getID() for x in route]
    raise RuntimeError("no route of the wanted length in this network")


def _reverse(net, edge):  # noqa: ANN001, ANN202
    """The edge from edge's end node to its start node, if any."""
    for o in edge.getToNode().getOutgoing():
        if o.getToNode() == edge.getFromNode():
            return o
    return None


def write_routes(path: Path, net, route: list[str], spec: Spec,  # noqa: ANN001
                 rng: np.random.Generator) -> None:
    """The traffic of a scenario: parked cars (stopped on their lane, parking="false"),
    a slow car ahead on the ego's route, oncoming cars, a flow between random edges."""
    root = ET.Element("routes")
    ET.SubElement(root, "vType", id="car_t", length="4.5", width="1.8", vClass="passenger")
    ET.SubElement(root, "vType", id="slow_t", length="4.5", width="1.8", vClass="passenger",
                  maxSpeed=f"{rng.uniform(2.0, 4.0):.2f}")
    edges = [net.getEdge(e) for e in route]
    # places along the route, 45 m past the start at least, 15 m before an edge's end
    places = []
    s0 = 0.0
    for e in edges:
        for pos in np.arange(20.0, e.getLength() - 15.0, 8.0):
            if s0 + pos >= 45.0:
                places.append((e, float(pos)))
        s0 += e.getLength()
    rng.shuffle(places)
    used: list[tuple[str, float]] = []
    n = 0

    def free(e, pos: float) -> bool:  # noqa: ANN001
        return all(eid != e.getID() or abs(p - pos) > 12.0 for eid, p in used)

    def parked(e, pos: float, lane: int, lat: float) -> None:  # noqa: ANN001
        nonlocal n
        rid = f"park_r{n}"
        ET.SubElement(root, "route", id=rid, edges=e.getID())
        v = ET.SubElement(root, "vehicle", id=f"parked{n}", type="car_t", route=rid, depart="0",
                          departLane=str(lane), departPos=f"{pos:.2f}", departSpeed="0",
                          departPosLat=f"{lat:.2f}")
        ET.SubElement(v, "stop", lane=f"{e.getID()}_{lane}", endPos=f"{pos:.2f}",
                      posLat=f"{lat:.2f}", duration="100000", parking="false")
        used.append((e.getID(), pos))
        n += 1

    free_places = (p for p in places if free(*p))  # re-checked as cars are placed
    for k in range(spec.parked_on_lane + spec.parked_beside):
        e, pos = next(free_places, (None, 0.0))
        if e is None:
            break
        if k < spec.parked_on_lane:  # on the ego's (right) lane
            parked(e, pos, 0, float(rng.uniform(-0.4, 0.4)))
        else:  # at the far (left) kerb of the leftmost lane: beside the ego's way
            w = e.getLane(e.getLaneNumber() - 1).getWidth()
            parked(e, pos, e.getLaneNumber() - 1, 0.5 * w - 0.9 - 0.05)
    if spec.slow_ahead:
        pos = float(rng.uniform(35.0, 60.0))
        if edges[0].getLength() > pos + 5.0 and free(edges[0], pos):
            ET.SubElement(root, "route", id="slow_r", edges=" ".join(route))
            ET.SubElement(root, "vehicle", id="slow0", type="slow_t", route="slow_r",
                          depart="0", departLane="0", departPos=f"{pos:.2f}", departSpeed="0")
    rev = [r for r in (_reverse(net, e) for e in reversed(edges)) if r is not None]
    for i in range(spec.oncoming if rev else 0):
        ET.SubElement(root, "route", id=f"onc_r{i}", edges=rev[i % len(rev)].getID())
        ET.SubElement(root, "vehicle", id=f"oncoming{i}", type="car_t", route=f"onc_r{i}",
                      depart=f"{2.0 + 6.0 * i:.1f}", departLane="0", departSpeed="max")
    if spec.flow_period > 0:
        all_e = [e for e in net.getEdges() if e.getFunction() != "internal"]
        a, b = (all_e[int(rng.integers(len(all_e)))] for _ in range(2))
        way, _ = net.getShortestPath(a, b)
        if a != b and way:
            ET.SubElement(root, "flow", id="flow0", type="car_t", begin="0", end="120",
                          period=f"{spec.flow_period:.1f}", attrib={"from": a.getID(),
                                                                     "to": b.getID()})
    # SUMO wants vehicles sorted by depart time
    vehicles = [el for el in root if el.tag in ("vehicle", "flow")]
    for el in vehicles:
        root.remove(el)
    for el in sorted(vehicles, key=lambda el: float(el.get("depart", el.get("begin", "0")))):
        root.append(el)
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)


SCENARIO = """# Generated by nsbswr-cosim stress ({kind}, {lanes} lane(s), seed {seed}): a network
# from netgenerate, a random route, waypoints along its lane chain, random traffic.
[scenario]
description = "stress {name}: {kind} network, {lanes} lane(s)"
duration = {duration:.1f}

[sumo]
config = "{name}.sumocfg"
route = {route}
ego = "ego"

[waypoints]
V_T = {V_T:.2f}
generate = {{ route = true, spacing = 8.0, lane = "right", start = 2.0, end = {end:.1f} }}

[risk]
LD = {LD:.2f}            # m, fitted to the route's narrowest lane (as `new` writes it)

[disturbance]          # realistic bounds (Table 3 scale), truncated Gaussian per sample
w_x = 0.05
w_y = 0.05
w_theta_deg = 0.5
"""


def draw(name: str, seed: int) -> Spec:
    """The make-up of scenario ``name`` from its seed."""
    rng = np.random.default_rng(seed)
    kind = "roundabout" if seed % 10 == 9 else KINDS[seed % 3]
    return Spec(name, kind, int(rng.integers(1, 4)), seed,
                float(rng.uniform(3.0, 8.0)), int(rng.integers(0, 3)), int(rng.integers(0, 3)),
                bool(rng.random() < 0.4), int(rng.integers(0, 3)),
                float(rng.choice([0.0, 0.0, 6.0, 10.0])) or (8.0 if kind == "roundabout" else 0.0))


def generate(folder: Path, spec: Spec) -> Path:
    """Write the scenario folder (net, routes, sumocfg, scenario.toml); returns the folder."""
    from .sumo.network import read_net

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    net_file = folder / f"{spec.name}.net.xml"
    netgenerate(spec.kind, spec.lanes, spec.seed, net_file)
    net = read_net(net_file)
    rng = np.random.default_rng(spec.seed + 1000)
    # a roundabout's entry turns tighter than a grid's corners: down to what the vehicle
    # turns (6.9 m)
    route = pick_route(net, rng, min_radius=7.0 if spec.kind == "roundabout" else 10.0)
    write_routes(folder / f"{spec.name}.rou.xml", net, route, spec, rng)
    (folder / f"{spec.name}.sumocfg").write_text(
        "<configuration>\n  <input>\n"
        f'    <net-file value="{spec.name}.net.xml"/>\n'
        f'    <route-files value="{spec.name}.rou.xml"/>\n'
        "  </input>\n</configuration>\n")
    length = sum(net.getEdge(e).getLength() for e in route)
    end = max(30.0, length - 12.0)
    from .sumo.network import fitted_LD, route_lane_width

    (folder / "scenario.toml").write_text(SCENARIO.format(
        LD=fitted_LD(route_lane_width(net_file, route)),
        name=spec.name, kind=spec.kind, lanes=spec.lanes, seed=spec.seed,
        duration=2.5 * length / spec.V_T + 30.0, route="[" + ", ".join(f'"{e}"' for e in route)
        + "]", V_T=spec.V_T, end=end))
    return folder


AVOIDANCE = {"off": ("avoidance.enabled=false",), "on": ("avoidance.enabled=true",)}


def tasks(folders: list[Path], seeds: list[int], avoidance: tuple[str, ...] = ("off", "on")):
    """The batch tasks: every scenario folder x seed x avoidance setting."""
    from .batch import Task

    return [Task(str(f), seed, True, AVOIDANCE[a], f"avoid-{a}", sumo_driver=True)
            for f in folders for a in avoidance for seed in seeds]


def summarize(rows: list) -> dict:  # rows: batch.Outcome
    """The outcome counts: runs, by stop reason per avoidance setting, ego collisions in
    SUMO's own output, the hardest braking, runs and samples with emergency braking."""
    from collections import Counter

    out: dict = {"runs": len(rows), "sumo_collisions": sum(r.sumo_collisions for r in rows),
                 "exact_collisions": sum(r.exact_collisions for r in rows),
                 "contacts": sum(r.contacts for r in rows),
                 "runs_with_contact": sum(r.contacts > 0 for r in rows),
                 "stopped_in_junction_s": round(sum(r.stopped_in_junction_s for r in rows), 2),
                 "runs_stopped_in_junction": sum(r.stopped_in_junction_s > 0 for r in rows),
                 "max_braking": max((r.max_braking for r in rows), default=0.0),
                 "runs_with_emergency": sum(r.emergency_samples > 0 for r in rows),
                 "emergency_samples": sum(r.emergency_samples for r in rows),
                 "by_stop_reason": {}}
    out["versus_sumo_driver"] = {}
    for label in sorted({r.label for r in rows}):
        mine = [r for r in rows if r.label == label]
        out["by_stop_reason"][label] = dict(Counter(r.stop_reason for r in mine).most_common())
        out["versus_sumo_driver"][label] = driver_comparison(mine)
    return out


def driver_comparison(rows: list) -> dict:  # rows: batch.Outcome of one setting
    """The ego beside SUMO's driver on the same routes: the outcome pairs, the share of the
    scenarios SUMO's driver got through without contact that the ego got through too, and
    the median ego / driver finish-time ratio where both did."""
    from collections import Counter

    import numpy as np

    driven = [r for r in rows if r.driver_stop_reason]
    ok = [r for r in driven if r.driver_stop_reason == "done" and not r.driver_contacts]
    ratios = [r.time_ratio for r in driven if r.time_ratio == r.time_ratio]  # not NaN
    both = [r for r in driven if r.versus == "both done" and r.accel_sign_changes >= 0]

    def mean(xs: list[float]) -> float | None:
        return round(float(np.mean(xs)), 2) if xs else None

    return {"pairs": dict(Counter(r.versus for r in driven).most_common()),
            # where both got through: how smoothly each drove (means per run)
            "smoothness_both_done": {
                "ego": {"time_stopped_s": mean([r.time_stopped_s for r in both]),
                        "accel_sign_changes": mean([r.accel_sign_changes for r in both]),
                        "peak_jerk": mean([r.peak_jerk for r in both])},
                "sumo_driver": {
                    "time_stopped_s": mean([r.driver_time_stopped_s for r in both]),
                    "accel_sign_changes": mean([r.driver_accel_sign_changes for r in both]),
                    "peak_jerk": mean([r.driver_peak_jerk for r in both])}},
            "driver_done": len(ok),
            "ego_done_where_driver_done": sum(r.stop_reason == "done" for r in ok),
            "median_time_ratio": round(float(np.median(ratios)), 3) if ratios else None}


def run(out: Path, count: int, seeds: list[int], first: int = 1,
        avoidance: tuple[str, ...] = ("off", "on"), workers: int | None = None,
        progress: bool = True) -> tuple[list, dict]:
    """Generate ``count`` scenarios (seeds first..first+count-1) under out/scenarios and run
    each with every seed and avoidance setting (batch.run_batch; results.csv, junit.xml in
    out). Returns the outcomes and :func:`summarize`'s counts (also out/stress.json)."""
    from tqdm import tqdm

    out = Path(out)
    folders = []
    for k in tqdm(range(first, first + count), desc="generate", disable=not progress,
                  leave=False):
        name = f"stress_{k:04d}"
        folders.append(generate(out / "scenarios" / name, draw(name, k)))
    return run_folders(folders, seeds, out, avoidance, workers, progress)


def run_folders(folders: list[Path], seeds: list[int], out: Path,
                avoidance: tuple[str, ...] = ("off", "on"), workers: int | None = None,
                progress: bool = False) -> tuple[list, dict]:
    """Run scenario folders with every seed and avoidance setting; results as in :func:`run`."""
    import json

    from tqdm import tqdm

    from .batch import run_batch

    out = Path(out)
    ts = tasks(folders, seeds, avoidance)
    bar = tqdm(total=len(ts), desc="runs", disable=not progress, leave=False)
    rows = run_batch(ts, out, workers=workers, on_result=lambda r: bar.update(1))
    bar.close()
    summary = summarize(rows)
    (out / "stress.json").write_text(json.dumps(summary, indent=1) + "\n")
    return rows, summary
