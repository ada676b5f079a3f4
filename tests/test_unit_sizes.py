"""Units a reader takes in at once: no function over 80 lines and no file over 600 lines in
fmu/ and nsbswr_cosim/ (C and Python; generated files are written to the build folder, not
kept here). The measures are plain functions, also run on made-up sources, so that they are
seen to fail."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from conftest import REPO

MAX_FUNCTION = 80  # lines, signature to closing brace (or last statement)
MAX_FILE = 600
ROOTS = (REPO / "fmu", REPO / "nsbswr_cosim")
C_SUFFIXES = {".c", ".h", ".inc"}
# a definition at file scope: a type and a name at column 0, then its parameters
C_START = re.compile(r"^(?!typedef\b|return\b|else\b)[A-Za-z_][\w \*]*?\b([A-Za-z_]\w*)\(")


def c_functions(text: str) -> list[tuple[str, int]]:
    """(name, lines) of each function defined at file scope in C source text: from the
    line that starts it to the closing brace at column 0."""
    out: list[tuple[str, int]] = []
    lines = text.split("\n")
    start: tuple[str, int] | None = None
    for i, line in enumerate(lines):
        m = C_START.match(line)
        if start is None and m:
            start = (m.group(1), i)
        if start is not None and line.rstrip().endswith(";") and "{" not in line and \
                not any(x.startswith("{") for x in lines[start[1]:i + 1]):
            start = None  # a declaration, not a definition
            continue
        if start is not None and line.startswith("}"):
            out.append((start[0], i - start[1] + 1))
            start = None
    return out


def py_functions(text: str) -> list[tuple[str, int]]:
    return [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(ast.parse(text))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]


def oversized(paths: list[Path]) -> list[str]:
    """Every file over MAX_FILE lines and every function over MAX_FUNCTION lines."""
    bad = []
    for p in paths:
        text = p.read_text()
        n = text.count("\n")
        if n > MAX_FILE:
            bad.append(f"{p}: {n} lines")
        funcs = c_functions(text) if p.suffix in C_SUFFIXES else py_functions(text)
        bad += [f"{p}: {name}() is {k} lines" for name, k in funcs if k > MAX_FUNCTION]
    return bad


def sources() -> list[Path]:
    return sorted(p for root in ROOTS for p in root.rglob("*")
                  if p.suffix in C_SUFFIXES | {".py"} and "__pycache__" not in p.parts)


def test_no_long_function_or_file() -> None:
    files = sources()
    assert len(files) > 80  # the tree is really read
    assert sum(len(c_functions(p.read_text())) for p in files if p.suffix == ".c") > 300
    assert oversized(files) == []


def test_the_measure_sees_a_long_function_and_file(tmp_path: Path) -> None:
    body = "\n".join(f"    x += {i};" for i in range(MAX_FUNCTION))
    c = tmp_path / "long.c"
    c.write_text(f"static int f(int x,\n             int y)\n{{\n{body}\n    return x + y;\n}}\n"
                 "int g(void);\n" + "\n" * MAX_FILE)
    py = tmp_path / "long.py"
    py.write_text("def f(x):\n" + "\n".join(f"    x += {i}" for i in range(MAX_FUNCTION)) +
                  "\n    return x\n")
    assert c_functions(c.read_text()) == [("f", MAX_FUNCTION + 5)]
    assert oversized([c, py]) == [f"{c}: {MAX_FILE + MAX_FUNCTION + 6} lines",
                                  f"{c}: f() is {MAX_FUNCTION + 5} lines",
                                  f"{py}: f() is {MAX_FUNCTION + 2} lines"]
