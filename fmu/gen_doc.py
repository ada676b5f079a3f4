#!/usr/bin/env python3
"""Write an FMU's documentation/index.html: a variable table from its modelDescription.xml.

Usage: ``gen_doc.py MODEL modelDescription.xml OUT.html`` (standard library only)."""

from __future__ import annotations

import html
import sys
import xml.etree.ElementTree as ET


def main(argv: list[str]) -> int:
    model, xml_path, out = argv[1], argv[2], argv[3]
    root = ET.parse(xml_path).getroot()
    DEFAULT_EXPERIMENT = {
        "NSbSWR": "With the start values, the controller drives from the pose (0, 0, 0) "
                  "towards four waypoints of a gentle S, (10, 0), (20, 3), (30, 3), (40, 0), "
                  "at 5 m/s; its monitor verifies the first segment at initialization "
                  "(<code>reach.status</code> 1). Its pose inputs are not moved by anything "
                  "when it runs alone: connect <code>V</code>, <code>gamma</code> to "
                  "Vehicle.fmu and its pose back (see the wiring in the project's "
                  "docs/fmu-interface.md) to close the loop.",
        "Vehicle": "With the start values, the tricycle drives a constant left turn: "
                   "<code>V</code> = 5 m/s, <code>gamma</code> = 0.1 rad (a circle of "
                   "about 25 m radius); connect its inputs to NSbSWR.fmu's outputs to "
                   "follow waypoints."}
    fmi3 = root.get("fmiVersion", "").startswith("3")
    rows = []
    if fmi3:  # FMI 3.0: the type is the element, arrays have a <Dimension>, units by type
        type_defs = root.find("TypeDefinitions")
        types = {d.get("name"): d.get("unit", "") for d in
                 (type_defs if type_defs is not None else [])}
        for var in root.iterfind("ModelVariables/*"):
            dim = var.find("Dimension")
            name = var.get("name", "") + (f"[{dim.get('start')}]" if dim is not None else "")
            start = var.get("start", "").split()
            shown = start[0] + (" ..." if len(set(start)) > 1 else "") if start else ""
            unit = var.get("unit") or types.get(var.get("declaredType", ""), "")
            rows.append((name, var.tag, var.get("causality", ""), unit, shown,
                         var.get("description", "")))
    else:
        for sv in root.iter("ScalarVariable"):
            name = sv.get("name", "")
            if "[" in name and not name.split("[", 1)[1].startswith("0]"):
                continue  # one row per slot field: slot 0 stands for all
            t = sv[0]
            rows.append((name, t.tag, sv.get("causality", ""), t.get("unit", ""),
                         t.get("start", ""), sv.get("description", "")))
    cells = ["<tr>" + "".join(f"<td>{html.escape(x)}</td>" for x in row) + "</tr>"
             for row in rows]
    version = ("FMI 3.0 Co-Simulation, part of nsbswr-cosim. Each slot group is one array "
               "variable per field (name[size]); the first start value is shown."
               if fmi3 else "FMI 2.0 Co-Simulation, part of nsbswr-cosim. Slot variables are "
               "listed for slot 0.")
    page = f"""<!DOCTYPE html><html><head><meta charset="utf-8"><title>{model}</title></head>
<body><h1>{model}.fmu</h1><p>{html.escape(root.get("description", ""))}.
{version}</p>
<h2>Simulated alone</h2><p>{DEFAULT_EXPERIMENT.get(model, "")}</p>
<h2>Timing</h2><p>The FMU samples at its own <code>dt</code> (0.02 s) whatever the
communication step: a step runs the samples whose instants fall in it and holds the outputs
of the last one; a step shorter than <code>dt</code> or not a multiple of it is fine.</p>
<table border="1"><tr><th>name</th><th>type</th><th>causality</th><th>unit</th>
<th>start</th><th>description</th></tr>
{chr(10).join(cells)}
</table></body></html>
"""
    with open(out, "w", encoding="ascii", errors="xmlcharrefreplace") as f:
        f.write(page)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
