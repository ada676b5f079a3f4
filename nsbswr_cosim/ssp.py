"""The closed loop as an SSP 1.0 system file (``NSbSWR-system.ssp``) that any SSP-capable
tool runs without this package: both FMUs, their connections (the vehicle's pose to the
controller, its commands back) and a parameter set for a scenario without SUMO (its
waypoints, its road borders and its parked cars as the controller's inputs).

The parameter set is written in the scenario's start frame (the start pose at the origin,
heading along +x): a master that starts every connector at 0 (fmpy's does) then hands the
controller its true start pose at the first step. Positions and headings in the tool's
results are in that frame; :func:`to_scenario_frame` maps them back.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

from .binaries import fmu_path
from .master import params
from .master.inputs import NSB_MAX_BND
from .scenario import Scenario

SSD_NS = ('xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
          'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"')
SSV_NS = ('xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
          'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"')
# (component, connector, kind, type): what the system wires and what a tool records
CONNECTORS = (
    ("vehicle", "V", "input", "Real"), ("vehicle", "gamma", "input", "Real"),
    ("vehicle", "pose.x", "output", "Real"), ("vehicle", "pose.y", "output", "Real"),
    ("vehicle", "pose.theta", "output", "Real"),
    ("controller", "pose.x", "input", "Real"), ("controller", "pose.y", "input", "Real"),
    ("controller", "pose.theta", "input", "Real"),
    ("controller", "V", "output", "Real"), ("controller", "gamma", "output", "Real"),
    ("controller", "switches", "output", "Integer"),
    ("controller", "reach.count", "output", "Integer"),
    ("controller", "done", "output", "Boolean"))
CONNECTIONS = (("vehicle", "pose.x", "controller", "pose.x"),
               ("vehicle", "pose.y", "controller", "pose.y"),
               ("vehicle", "pose.theta", "controller", "pose.theta"),
               ("controller", "V", "vehicle", "V"), ("controller", "gamma", "vehicle", "gamma"))


def _frame(scn: Scenario):  # noqa: ANN202  (a point and heading mapping)
    """Scenario coordinates to the start frame."""
    c, s = math.cos(scn.start.theta), math.sin(scn.start.theta)

    def pt(x: float, y: float) -> tuple[float, float]:
        dx, dy = x - scn.start.x, y - scn.start.y
        return c * dx + s * dy, -s * dx + c * dy

    def th(a: float) -> float:
        return math.remainder(a - scn.start.theta, math.tau)

    return pt, th


def to_scenario_frame(scn: Scenario, x: float, y: float, theta: float
                      ) -> tuple[float, float, float]:
    """A pose of the SSP's frame in the scenario's coordinates."""
    c, s = math.cos(scn.start.theta), math.sin(scn.start.theta)
    return (scn.start.x + c * x - s * y, scn.start.y + s * x + c * y,
            math.remainder(theta + scn.start.theta, math.tau))


def _border(line: Any, n: int) -> list[tuple[float, float]]:
    """A border polyline with at most n points (simplified by the least tolerance that
    gets it there)."""
    from shapely.geometry import LineString

    ls = LineString(line)
    tol, out = 1e-4, ls
    while len(out.coords) > n:
        out = ls.simplify(tol)
        tol *= 1.5
    return list(out.coords)


def parameters(scn: Scenario, seed: int | None = None) -> dict[str, Any]:
    """Every start value the system sets, as "component.variable": the controller's
    parameters, its road and obstacle inputs, the vehicle's parameters, in the start frame."""
    if scn.road is None:
        raise ValueError(f"{scn.path}: an SSP system needs a scenario with its own [road] "
                         "(runs without SUMO)")
    pt, th = _frame(scn)
    ctrl = params.nsbswr_parameters(scn)
    for i in range(len(scn.waypoints)):
        ctrl[f"wp[{i}].x"], ctrl[f"wp[{i}].y"] = pt(ctrl[f"wp[{i}].x"], ctrl[f"wp[{i}].y"])
    from .world import ScenarioWorld

    geom = ScenarioWorld(scn).road()
    for side, line in (("left", geom.left), ("right", geom.right)):
        pts = _border(line, NSB_MAX_BND)
        ctrl[f"bnd_{side}.count"] = len(pts)
        for k, (x, y) in enumerate(pts):
            ctrl[f"bnd_{side}[{k}].x"], ctrl[f"bnd_{side}[{k}].y"] = pt(x, y)
    ctrl["obs.count"] = len(scn.obstacles)
    for j, o in enumerate(scn.obstacles):
        x, y = pt(o.x, o.y)
        ctrl.update({f"obs[{j}].x": x, f"obs[{j}].y": y, f"obs[{j}].theta": th(o.heading),
                     f"obs[{j}].length": o.length, f"obs[{j}].width": o.width,
                     f"obs[{j}].speed": 0.0, f"obs[{j}].valid": True})
    ctrl.update({"pose.x": 0.0, "pose.y": 0.0, "pose.theta": 0.0})
    veh = params.vehicle_parameters(scn, seed) | {"x0": 0.0, "y0": 0.0, "theta0": 0.0,
                                                  "V": 0.0, "gamma": 0.0}
    return ({f"controller.{k}": v for k, v in ctrl.items()}
            | {f"vehicle.{k}": v for k, v in veh.items()})


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return f'<ssv:Boolean value="{"true" if v else "false"}"/>'
    if isinstance(v, int):
        return f'<ssv:Integer value="{v}"/>'
    return f'<ssv:Real value="{float(v)!r}"/>'


def ssv(scn: Scenario, seed: int | None = None) -> str:
    """The parameter set (SSP 1.0 .ssv)."""
    rows = "\n".join(f"    <ssv:Parameter name={quoteattr(k)}>{_value(v)}</ssv:Parameter>"
                     for k, v in parameters(scn, seed).items())
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<ssv:ParameterSet {SSV_NS} '
            f'version="1.0" name={quoteattr(scn.id)}>\n  <ssv:Parameters>\n{rows}\n'
            "  </ssv:Parameters>\n</ssv:ParameterSet>\n")


def ssd(scn: Scenario) -> str:
    """The system structure (SSP 1.0 SystemStructure.ssd)."""
    comps = []
    for name, fmu in (("vehicle", "Vehicle"), ("controller", "NSbSWR")):
        conns = "\n".join(f'          <ssd:Connector name={quoteattr(c)} kind="{k}">'
                          f"<ssc:{t}/></ssd:Connector>"
                          for comp, c, k, t in CONNECTORS if comp == name)
        comps.append(f'      <ssd:Component name="{name}" source="resources/{fmu}.fmu" '
                     'type="application/x-fmu-sharedlibrary">\n        <ssd:Connectors>\n'
                     f"{conns}\n        </ssd:Connectors>\n      </ssd:Component>")
    links = "\n".join(f'      <ssd:Connection startElement="{a}" startConnector="{b}" '
                      f'endElement="{c}" endConnector="{d}"/>' for a, b, c, d in CONNECTIONS)
    stop = scn.duration
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription {SSD_NS} '
            'version="1.0" name="NSbSWR-system">\n'
            f'  <ssd:System name="NSbSWR-system" description={quoteattr(scn.description)}>\n'
            "    <ssd:ParameterBindings>\n"
            f'      <ssd:ParameterBinding source="resources/{scn.id}.ssv"/>\n'
            "    </ssd:ParameterBindings>\n"
            "    <ssd:Elements>\n" + "\n".join(comps) + "\n    </ssd:Elements>\n"
            f"    <ssd:Connections>\n{links}\n    </ssd:Connections>\n  </ssd:System>\n"
            f'  <ssd:DefaultExperiment startTime="0" stopTime="{stop:g}"/>\n'
            "</ssd:SystemStructureDescription>\n")


def export(scn: Scenario, out: Path, seed: int | None = None) -> Path:
    """Write the SSP archive (SystemStructure.ssd, resources/ with both FMUs and the
    parameter set) to ``out``."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd(scn))
        z.writestr(f"resources/{scn.id}.ssv", ssv(scn, seed))
        for m in ("NSbSWR", "Vehicle"):
            z.write(fmu_path(m), f"resources/{m}.fmu")
    return out
