"""The C core's layers (fmu/CMakeLists.txt): fmu/src/ is one folder a layer, bottom up, and
a file includes only files of its own layer or the layers below it; no include circle; no
circle of calls between the core's source files (the reachability monitor's driver calls
its steps, never the other way round). The checks are plain functions, also run on small
made-up trees, so that they are seen to fail."""

from __future__ import annotations

import re
from pathlib import Path

import networkx as nx
from conftest import LAYERS, REPO

FMU = REPO / "fmu"
SRC = FMU / "src"
# What the FMI layer is compiled for: each model's generated variable table and its data
# (as the Reference FMUs' config.h), found in the model's folder, not a layer of the core
MODEL_CONFIG = {"vars.h", "model_data.h"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
# a function defined at file scope (not static): its name at the start of the definition
DEFINED = re.compile(r"^(?!static\b)(?:[A-Za-z_][\w ]*?[\s*])([a-z_]\w*)\(([^;]*?)\)\s*\{",
                     re.M | re.S)


def layer_of(root: Path) -> dict[str, int]:
    """File name -> layer rank, for every file of root/<layer>/ (names are unique)."""
    rank: dict[str, int] = {}
    for i, name in enumerate(LAYERS):
        for p in sorted((root / name).glob("*")):
            assert p.name not in rank, f"{p.name} in two layers"
            rank[p.name] = i
    return rank


def upward_includes(root: Path) -> list[str]:
    """Every include of a layer's file that names a file of a higher layer, or a file that
    is in no layer (model configuration headers and system-provided FMI headers aside)."""
    rank = layer_of(root)
    bad = []
    for i, name in enumerate(LAYERS):
        for p in sorted((root / name).glob("*")):
            for inc in INCLUDE.findall(p.read_text()):
                if inc in MODEL_CONFIG or inc.startswith("fmi2") or inc.startswith("fmi3"):
                    continue
                if inc not in rank:
                    bad.append(f"{name}/{p.name} includes {inc}, in no layer")
                elif rank[inc] > i:
                    bad.append(f"{name}/{p.name} includes {LAYERS[rank[inc]]}/{inc}")
    return bad


def include_graph(root: Path) -> nx.DiGraph:
    g = nx.DiGraph()
    for p in root.rglob("*"):
        if p.suffix in (".c", ".h", ".inc"):
            g.add_node(p.name)
            for inc in INCLUDE.findall(p.read_text()):
                if inc != p.name:
                    g.add_edge(p.name, inc)
    return g


def call_graph(root: Path) -> nx.DiGraph:
    """Source file -> source file whose external function it calls (templates .inc are part
    of the files that include them)."""
    text = {p.name: p.read_text() for p in root.rglob("*.c")}
    owner = {}
    for name, t in text.items():
        for fn, _ in DEFINED.findall(t):
            owner[fn] = name
    g = nx.DiGraph()
    for name, t in text.items():
        g.add_node(name)
        for fn in set(re.findall(r"\b([a-z_]\w*)\s*\(", t)):
            if fn in owner and owner[fn] != name:
                g.add_edge(name, owner[fn])
    return g


def test_every_include_goes_down_a_layer() -> None:
    assert len(layer_of(SRC)) > 40  # the tree is really read
    assert upward_includes(SRC) == []


def test_no_include_circle() -> None:
    g = include_graph(FMU)
    assert g.number_of_edges() > 80
    assert list(nx.simple_cycles(g)) == []


def test_no_call_circle_between_source_files() -> None:
    g = call_graph(SRC)
    assert g.has_edge("reach.c", "reach_guard.c") and g.has_edge("policy.c", "risk.c")
    assert list(nx.simple_cycles(g)) == []


def test_the_checks_fail_on_an_upward_include_and_a_circle(tmp_path: Path) -> None:
    for name in LAYERS:
        (tmp_path / name).mkdir()
    (tmp_path / "base" / "types.h").write_text('#include "risk.h"\n')
    (tmp_path / "policy" / "risk.h").write_text('#include "types.h"\n')
    (tmp_path / "monitor" / "a.c").write_text('int f(void)\n{\n    return g();\n}\n')
    (tmp_path / "monitor" / "b.c").write_text('int g(void)\n{\n    return f();\n}\n')
    assert upward_includes(tmp_path) == ["base/types.h includes policy/risk.h"]
    assert list(nx.simple_cycles(include_graph(tmp_path))) != []
    assert list(nx.simple_cycles(call_graph(tmp_path))) != []
