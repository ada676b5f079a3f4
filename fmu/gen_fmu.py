#!/usr/bin/env python3
"""Generate ``modelDescription.xml`` and the C variable table of each FMU.

One table per FMU (fmu_tables.py) is the source of truth for every FMI variable: its name,
type, causality, variability, start value, range and unit. From it this script writes

* ``<out>/modelDescription.xml`` (FMI 2.0 Co-Simulation, or FMI 3.0 with ``3``: each
  slot group's field is then one array variable, ``obs.x`` for ``obs[0..15].x``), and
* ``<out>/vars.h``: value-reference order, typed storage indices and the run-time
  table (name, causality, range) that the FMI wrapper uses to check every call (FMI 3.0:
  plus the array table that maps each value reference onto its elements), and
* with ``3``, ``<out>/buildDescription.xml`` for the FMU's sources.

Slot sizes (``NSB_MAX_WP`` ...) are read from ``src/base/sizes.h`` so that C, XML and Python
agree by construction. The GUID is a hash of the variable list, so an FMU whose
interface changes gets a new GUID. Only the standard library is used: this runs inside
the CMake build.

Both FMI versions describe the same storage, so one model, compiled unchanged, serves both.

Usage: ``gen_fmu.py MODEL OUTDIR [2|3]`` (FMI version, default 2).
"""

from __future__ import annotations

import math
import re
import sys
import uuid
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from fmu_tables import INF, MODELS, Var, read_sizes  # beside this script

UNITS = {
    "m": '<BaseUnit m="1"/>',
    "m/s": '<BaseUnit m="1" s="-1"/>',
    "s": '<BaseUnit s="1"/>',
    "rad": '<BaseUnit rad="1"/>',
    "rad/s": '<BaseUnit rad="1" s="-1"/>',
    "m/s2": '<BaseUnit m="1" s="-2"/>',
    "1/s": '<BaseUnit s="-1"/>',
    "1/m": '<BaseUnit m="-1"/>',  # path curvature
}


# The <LogCategories> and <DefaultExperiment> of both FMI versions
LOG_AND_EXPERIMENT = (
    '  <LogCategories>',
    '    <Category name="logStatusError" description="Errors: what was expected, what came"/>',
    '    <Category name="logStatusWarning" description="Warnings"/>',
    '    <Category name="logEvents" description="Waypoint switches and mode changes"/>',
    '    <Category name="logRisk" description="Predicted intersections and gain changes"/>',
    '  </LogCategories>',
    '  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.02"/>',
)


def fmt(x: float | int | bool) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def build_xml(model: str, desc: str, vars_: list[Var], guid: str) -> str:
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiModelDescription fmiVersion="2.0"',
        f'  modelName="{model}"',
        f'  guid="{guid}"',
        f'  description="{desc}"',
        '  generationTool="nsbswr-cosim gen_fmu.py"',
        '  variableNamingConvention="structured"',
        '  numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{model}" needsExecutionTool="false"'
        ' canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false"'
        ' maxOutputDerivativeOrder="0" canRunAsynchronuously="false"'
        ' canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"'
        ' canGetAndSetFMUstate="true" canSerializeFMUstate="true"'
        ' providesDirectionalDerivative="false">',
        '    <SourceFiles>',
        '      <File name="all.c"/>',
        '    </SourceFiles>',
        '  </CoSimulation>',
        '  <UnitDefinitions>',
    ]
    lines += [
        *unit_definitions(vars_)[1:],
        *LOG_AND_EXPERIMENT,
        '  <ModelVariables>',
    ]
    for vr, v in enumerate(vars_):
        attrs = [f'name={quoteattr(v.name)}', f'valueReference="{vr}"',
                 f'causality="{v.causality}"', f'variability="{v.variability}"']
        if v.causality == "output":
            attrs.append('initial="calculated"')
        attrs.append(f'description={quoteattr(v.description)}')
        lines.append(f'    <ScalarVariable {" ".join(attrs)}>')
        t = [v.type]
        if v.unit:
            t.append(f'unit="{v.unit}"')
            if display_unit(v) and v.type == "Real":
                t.append(f'displayUnit="{display_unit(v)}"')
        t += bounds(v)
        if v.start is not None:
            t.append(f'start="{fmt(v.start)}"')
        lines.append(f'      <{" ".join(t)}/>')
        lines.append('    </ScalarVariable>')
    lines.append('  </ModelVariables>')
    lines.append('  <ModelStructure>')
    outs = [vr for vr, v in enumerate(vars_) if v.causality == "output"]
    lines.append('    <Outputs>')
    for vr in outs:
        lines.append(f'      <Unknown index="{vr + 1}"/>')
    lines.append('    </Outputs>')
    lines.append('    <InitialUnknowns>')
    for vr in outs:
        lines.append(f'      <Unknown index="{vr + 1}"/>')
    lines.append('    </InitialUnknowns>')
    lines.append('  </ModelStructure>')
    lines.append('</fmiModelDescription>')
    return "\n".join(lines) + "\n"


FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
# FMI 3.0: a variable's unit through a declared type (as the Reference FMUs do: some
# importers read units only from type definitions)
FMI3_UNIT_TYPES = {"m": "Length", "m/s": "Speed", "s": "Time", "rad": "Angle",
                   "rad/s": "AngularVelocity", "m/s2": "Acceleration", "1/s": "Rate",
                   "1/m": "Curvature"}


def bounds(v: Var) -> list[str]:
    """A numeric variable's finite min and max as XML attributes (the same in FMI 2.0 and
    3.0)."""
    if v.type not in ("Real", "Integer"):
        return []
    return [f'{name}="{fmt(int(x) if v.type == "Integer" else x)}"'
            for name, x in (("min", v.lo), ("max", v.hi)) if math.isfinite(x)]


def display_unit(v: Var) -> str | None:
    return ("deg" if v.unit == "rad" else "deg/s") if v.display_unit and v.unit else None


def type_definitions3(vars_: list[Var]) -> list[str]:
    """<TypeDefinitions>: one Float64Type per unit in use, with its display unit."""
    lines = ['  <TypeDefinitions>']
    seen: dict[str, str | None] = {}
    for v in vars_:
        if v.unit and v.type == "Real":
            seen.setdefault(v.unit, display_unit(v))
    seen.setdefault("s", None)  # time
    for unit, du in sorted(seen.items(), key=lambda kv: FMI3_UNIT_TYPES[kv[0]]):
        extra = f' displayUnit="{du}"' if du else ""
        lines.append(f'    <Float64Type name="{FMI3_UNIT_TYPES[unit]}" unit="{unit}"{extra}/>')
    lines.append('  </TypeDefinitions>')
    return lines


def unit_definitions(vars_: list[Var]) -> list[str]:
    """The <UnitDefinitions> block (the same in FMI 2.0 and 3.0)."""
    lines = ['  <UnitDefinitions>']
    for u in sorted({v.unit for v in vars_ if v.unit}):
        base = UNITS[u]
        if u.startswith("rad"):
            du = "deg" if u == "rad" else "deg/s"
            lines.append(f'    <Unit name="{u}">{base}<DisplayUnit name="{du}" '
                         f'factor="{fmt(180.0 / math.pi)}"/></Unit>')
        else:
            lines.append(f'    <Unit name="{u}">{base}</Unit>')
    lines.append('  </UnitDefinitions>')
    return lines


def build_xml3(model: str, desc: str, vars_: list[Var], token: str) -> str:
    """modelDescription.xml for FMI 3.0 Co-Simulation: value reference 0 is time, then the
    variables of :func:`fmi3_vars` in order (slot groups as one-dimensional arrays)."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiModelDescription fmiVersion="3.0"',
        f'  modelName="{model}"',
        f'  instantiationToken="{token}"',
        f'  description="{desc}"',
        '  generationTool="nsbswr-cosim gen_fmu.py"',
        '  variableNamingConvention="structured">',
        f'  <CoSimulation modelIdentifier="{model}" needsExecutionTool="false"'
        ' canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true"'
        ' canSerializeFMUState="true" providesDirectionalDerivatives="false"'
        ' providesAdjointDerivatives="false" providesPerElementDependencies="false"'
        ' maxOutputDerivativeOrder="0" providesIntermediateUpdate="false"'
        ' mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false"'
        ' canHandleVariableCommunicationStepSize="true" hasEventMode="false"'
        ' providesEvaluateDiscreteStates="false"/>',
        *unit_definitions(vars_),
        *type_definitions3(vars_),
        *LOG_AND_EXPERIMENT,
        '  <ModelVariables>',
        '    <Float64 name="time" valueReference="0" causality="independent"'
        ' variability="continuous" description="Simulation time" declaredType="Time"/>',
    ]
    outputs: list[int] = []
    for vr, v3 in enumerate(fmi3_vars(vars_), start=1):
        v = v3.elem
        desc_ = re.sub(r" \(slot 0\)$", "", v.description)
        attrs = [f'name={quoteattr(v3.name)}', f'valueReference="{vr}"',
                 f'causality="{v.causality}"', f'variability="{v.variability}"']
        if v.causality == "output":
            attrs.append('initial="calculated"')
            outputs.append(vr)
        attrs.append(f'description={quoteattr(desc_)}')
        if v.unit and v.type == "Real":
            attrs.append(f'declaredType="{FMI3_UNIT_TYPES[v.unit]}"')
        attrs += bounds(v)
        if v.start is not None:
            starts = [vars_[v3.first + k].start for k in range(v3.count)]
            attrs.append(f'start="{" ".join(fmt(s) for s in starts)}"')
        tag = FMI3_TYPES[v.type]
        if v.group is None:
            lines.append(f'    <{tag} {" ".join(attrs)}/>')
        else:
            lines.append(f'    <{tag} {" ".join(attrs)}>')
            lines.append(f'      <Dimension start="{v3.count}"/>')
            lines.append(f'    </{tag}>')
    lines.append('  </ModelVariables>')
    lines.append('  <ModelStructure>')
    lines += [f'    <Output valueReference="{vr}"/>' for vr in outputs]
    lines += [f'    <InitialUnknown valueReference="{vr}"/>' for vr in outputs]
    lines.append('  </ModelStructure>')
    lines.append('</fmiModelDescription>')
    return "\n".join(lines) + "\n"


def build_description3(model: str) -> str:
    """sources/buildDescription.xml of the FMI 3.0 FMU: one translation unit, C11."""
    return "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<fmiBuildDescription fmiVersion="3.0">',
        f'  <BuildConfiguration modelIdentifier="{model}">',
        '    <SourceFileSet language="C11">',
        '      <SourceFile name="all.c"/>',
        '    </SourceFileSet>',
        '    <Library name="m"/>',
        '  </BuildConfiguration>',
        '</fmiBuildDescription>',
    ]) + "\n"


def c_double(x: float) -> str:
    if x == INF:
        return "HUGE_VAL"
    if x == -INF:
        return "-HUGE_VAL"
    return repr(float(x))


@dataclass
class Var3:
    """One FMI 3.0 variable: a scalar or a slot group's field as an array. ``first`` is
    the index of its first element in the FMI 2.0 order (NSB_VARS), ``count`` how many."""

    name: str
    first: int
    count: int
    elem: Var


def fmi3_vars(vars_: list[Var]) -> list[Var3]:
    """The FMI 3.0 variables: each slot group's field (contiguous in the FMI 2.0 order) one
    array, the others as they are."""
    out: list[Var3] = []
    for i, v in enumerate(vars_):
        if v.group is not None and out and (out[-1].elem.group, out[-1].elem.field) == (
                v.group, v.field):
            out[-1].count += 1
            continue
        name = f"{v.group}.{v.field}" if v.group is not None else v.name
        out.append(Var3(name, i, 1, v))
    return out


def build_header(model: str, vars_: list[Var], guid: str, fmi: int = 2) -> str:
    counts = {"Real": 0, "Integer": 0, "Boolean": 0}
    index: list[int] = []
    bases: dict[str, tuple[int, str]] = {}
    for v in vars_:
        i = counts[v.type]
        counts[v.type] += 1
        index.append(i)
        if v.group is None:
            bases[v.cname] = (i, v.name)
        elif v.cname not in bases:
            bases[v.cname] = (i, v.name)
    caus = {"parameter": "NSB_CAUS_PARAMETER", "input": "NSB_CAUS_INPUT",
            "output": "NSB_CAUS_OUTPUT"}
    typ = {"Real": "NSB_REAL", "Integer": "NSB_INTEGER", "Boolean": "NSB_BOOLEAN"}
    out = [
        f"/* Generated by fmu/gen_fmu.py for {model}: do not edit. */",
        "#ifndef NSB_VARS_H",
        "#define NSB_VARS_H",
        "",
        '#include "fmu_vars.h"',
        "",
        f"#define NSB_FMI_VERSION {fmi}",
        f'#define MODEL_IDENTIFIER "{model}"',
        f'#define MODEL_GUID "{guid}"',
        f"#define NSB_NR {max(counts['Real'], 1)}",
        f"#define NSB_NI {max(counts['Integer'], 1)}",
        f"#define NSB_NB {max(counts['Boolean'], 1)}",
        f"#define NSB_NVARS {len(vars_)}",
        "",
        "/* Storage index of each variable (slot groups: NAME(i) = base + i). */",
    ]
    grouped = {v.cname for v in vars_ if v.group}
    for cname, (i, _name) in bases.items():
        if cname in grouped:
            out.append(f"#define {cname}(i) ({i} + (i))")
        else:
            out.append(f"#define {cname} {i}")
    out += ["", "static const nsb_var_info NSB_VARS[NSB_NVARS] = {"]
    for v, i in zip(vars_, index):
        start = 0.0 if v.start is None else float(v.start)
        out.append(f'    {{"{v.name}", {typ[v.type]}, {caus[v.causality]}, {i}, '
                   f'{c_double(v.lo)}, {c_double(v.hi)}, {int(v.lo_open)}, {c_double(start)}}},')
    out += ["};", ""]
    if fmi == 3:
        v3 = fmi3_vars(vars_)
        out += [
            "/* FMI 3.0: value reference 0 is the independent variable time (first -1); value",
            " * reference k > 0 is NSB_VARS3[k]: count elements from NSB_VARS[first] on (a",
            " * slot group's field is one array). */",
            "typedef struct {",
            "    const char *name;",
            "    int first;",
            "    int count;",
            "} nsb_var3_info;",
            "",
            f"#define NSB_NVARS3 {len(v3) + 1}",
            "static const nsb_var3_info NSB_VARS3[NSB_NVARS3] = {",
            '    {"time", -1, 1},',
        ]
        out += [f'    {{"{v.name}", {v.first}, {v.count}}},' for v in v3]
        out += ["};", ""]
    out += ["#endif", ""]
    return "\n".join(out)


def main(argv: list[str]) -> int:
    if len(argv) not in (3, 4) or argv[1] not in MODELS or argv[3:] not in ([], ["2"], ["3"]):
        print(f"usage: gen_fmu.py {{{'|'.join(MODELS)}}} OUTDIR [2|3]", file=sys.stderr)
        return 2
    model, outdir = argv[1], Path(argv[2])
    fmi = int(argv[3]) if len(argv) == 4 else 2
    fn, desc = MODELS[model]
    vars_ = fn(read_sizes())
    names = [v.name for v in vars_]
    if len(set(names)) != len(names):
        raise SystemExit(f"{model}: duplicate variable names")
    sig = "\n".join(f"{v.name}|{v.type}|{v.causality}|{v.start}|{v.lo}|{v.hi}" for v in vars_)
    tag = "" if fmi == 2 else "/fmi3"
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"nsbswr-cosim/{model}{tag}\n{sig}")) + "}"
    outdir.mkdir(parents=True, exist_ok=True)
    if fmi == 3:
        (outdir / "modelDescription.xml").write_text(build_xml3(model, desc, vars_, guid))
        (outdir / "buildDescription.xml").write_text(build_description3(model))
    else:
        (outdir / "modelDescription.xml").write_text(build_xml(model, desc, vars_, guid))
    (outdir / "vars.h").write_text(build_header(model, vars_, guid, fmi))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
