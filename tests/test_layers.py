"""The package's layers (ARCHITECTURE: the scenario model at the bottom, SUMO above it):
no import cycle between its modules, counting imports inside functions too, and the
scenario model importing nothing of SUMO."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import networkx as nx

PKG = Path(__file__).resolve().parents[1] / "nsbswr_cosim"


def _module(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> nx.DiGraph:
    """Module -> package module it imports (top level or inside a function; type-checking
    only imports excluded, they never run)."""
    g = nx.DiGraph()
    mods = {_module(p): p for p in PKG.rglob("*.py")}
    for name, path in mods.items():
        g.add_node(name)
        tree = ast.parse(path.read_text())
        skip = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                skip.update(id(n) for n in ast.walk(node))
        pkg = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(tree):
            if id(node) in skip or not isinstance(node, ast.ImportFrom):
                continue
            base = pkg.split(".")
            if node.level:
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                for cand in (f"{target}.{alias.name}", target):
                    if cand in mods and cand != name and cand != "nsbswr_cosim":
                        g.add_edge(name, cand)
                        break
    return g


def test_no_import_cycles() -> None:
    g = import_graph()
    assert g.number_of_edges() > 30  # the graph is really read
    assert list(nx.simple_cycles(g)) == []


def test_scenario_model_imports_nothing_of_sumo() -> None:
    g = import_graph()
    below = nx.descendants(g, "nsbswr_cosim.scenario")
    assert not any(m.startswith("nsbswr_cosim.sumo") for m in below), below
    assert nx.has_path(g, "nsbswr_cosim.sumo.network", "nsbswr_cosim.scenario")
    out = subprocess.run([sys.executable, "-c", "import sys, nsbswr_cosim.scenario; "
                          "print(sorted(m for m in sys.modules if 'sumo' in m.lower()))"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
