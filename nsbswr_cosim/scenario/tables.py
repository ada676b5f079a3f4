"""Reading TOML tables strictly: typed access whose errors name the file (or the ``--set``
option) and the dotted key, ``--set key=value`` overrides, and the check that every key
given was read (an unknown key is an error naming the closest valid keys)."""

from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomllib

from .model import ScenarioError


@dataclass
class Reading:
    """What one parse shares between its tables: the dotted keys read (so that any other key
    is reported as unknown) and where an overridden key's value came from (``--set ...``,
    so that an error names the option rather than the file)."""

    seen: set[str] = field(default_factory=set)
    sources: dict[str, str] = field(default_factory=dict)

    def origin(self, name: str, path: Path) -> str:
        """The --set option that gave this key (or a table above or below it), else the
        file."""
        parts = name.replace("[", ".[").split(".")
        for i in range(len(parts), 0, -1):
            src = self.sources.get(".".join(parts[:i]).replace(".[", "["))
            if src:
                return src
        below = [v for k, v in self.sources.items() if k.startswith(name + ".")]
        return below[0] if below else str(path)  # a table an option made


class Table:
    """Typed access to one TOML table; errors name the file (or the ``--set`` option) and
    the dotted key. Every key read is recorded, for the unknown-key check."""

    def __init__(self, path: Path, key: str, data: Any, reading: Reading | None = None):
        self.path, self.key, self.data = path, key, data
        self.reading = reading if reading is not None else Reading()
        if key:
            self.reading.seen.add(key)
        if not isinstance(data, dict):
            raise ScenarioError(f"{self._origin(key)}: [{key}]: expected a table, got "
                                f"{type(data).__name__}")

    def _name(self, k: str) -> str:
        return f"{self.key}.{k}" if self.key else k

    def _origin(self, name: str) -> str:
        return self.reading.origin(name, self.path)

    def fail(self, k: str, reason: str) -> ScenarioError:
        return ScenarioError(f"{self._origin(self._name(k))}: {self._name(k)}: {reason}")

    def read(self, k: str) -> Any:
        """The raw value of key k (None when absent), recorded as read."""
        self.reading.seen.add(self._name(k))
        return self.data.get(k)

    def child(self, k: str, data: Any) -> Table:
        """A table inside this one (``k``: its key, or ``name[i]`` for an array item)."""
        return Table(self.path, self._name(k), data, self.reading)

    def table(self, k: str, optional: bool = False) -> Table | None:
        self.reading.seen.add(self._name(k))  # a table the parser knows, given or not
        if k not in self.data:
            if optional:
                return None
            raise self.fail(k, "missing table")
        return self.child(k, self.data[k])

    def num(self, k: str, default: float | None = None, lo: float | None = None,
            hi: float | None = None, strict: bool = False, allow_inf: bool = False) -> float:
        self.read(k)
        if k not in self.data:
            if default is None:
                raise self.fail(k, "missing number")
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(k, f"expected a number, got {v!r}")
        v = float(v)
        if not math.isfinite(v) and not (allow_inf and v == math.inf):
            raise self.fail(k, f"expected a finite number, got {v}")
        if lo is not None and (v < lo or (strict and v <= lo)):
            raise self.fail(k, f"expected a value {'>' if strict else '>='} {lo}, got {v}")
        if hi is not None and v > hi:
            raise self.fail(k, f"expected a value <= {hi}, got {v}")
        return v

    def opt_num(self, k: str) -> float | None:
        return self.num(k) if k in self.data else None

    def integer(self, k: str, default: int | None = None, lo: int | None = None) -> int:
        self.read(k)
        if k not in self.data:
            if default is None:
                raise self.fail(k, "missing integer")
            return default
        v = self.data[k]
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(k, f"expected an integer, got {v!r}")
        if lo is not None and v < lo:
            raise self.fail(k, f"expected an integer >= {lo}, got {v}")
        return v

    def boolean(self, k: str, default: bool) -> bool:
        self.read(k)
        v = self.data.get(k, default)
        if not isinstance(v, bool):
            raise self.fail(k, f"expected true or false, got {v!r}")
        return v

    def string(self, k: str, default: str | None = None) -> str:
        self.read(k)
        v = self.data.get(k, default)
        if not isinstance(v, str):
            raise self.fail(k, f"expected a string, got {v!r}")
        return v

    def array(self, k: str, optional: bool = False) -> list[Any]:
        self.read(k)
        if k not in self.data:
            if optional:
                return []
            raise self.fail(k, "missing array")
        v = self.data[k]
        if not isinstance(v, list):
            raise self.fail(k, f"expected an array, got {type(v).__name__}")
        return v


def apply_overrides(data: dict[str, Any], overrides: list[str], path: Path,
                    sources: dict[str, str] | None = None) -> dict[str, Any]:
    """Return a copy of ``data`` with ``key.sub=value`` overrides (TOML values) applied;
    ``sources`` gets each overridden key's option (``--set key=value``)."""
    out = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected key=value")
        key, text = (x.strip() for x in item.split("=", 1))
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text  # a bare word is a string
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ScenarioError(f"--set {item}: {p} is not a table")
        node[parts[-1]] = value
        if sources is not None:
            sources[key] = f"--set {item}"
    return out


def _keys(data: dict[str, Any], prefix: str = "") -> list[str]:
    """Every dotted key of a TOML document, tables and array-of-table items included
    (``obstacles[0].x``); arrays of values are one key."""
    out = []
    for k, v in data.items():
        name = f"{prefix}.{k}" if prefix else k
        out.append(name)
        if isinstance(v, dict):
            out += _keys(v, name)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                out += _keys(x, f"{name}[{i}]")
    return out


def _generic(name: str) -> str:
    """A key with its array indices dropped: obstacles[3].x -> obstacles.x."""
    import re

    return re.sub(r"\[\d+\]", "", name)


def check_unknown(data: dict[str, Any], reading: Reading, path: Path,
                  defaults: dict[str, Any]) -> None:
    """A ScenarioError for the first key of ``data`` that the parse did not read: a typo
    or a key of no table (named with the file or its --set option, and the closest valid
    keys), instead of a run with the default silently in its place."""

    known = {_generic(k) for k in reading.seen} | {_generic(k) for k in _keys(defaults)}
    for name in _keys(data):
        if name in reading.seen or _generic(name) in known:
            continue
        leaf = name.rsplit(".", 1)[-1]
        parent = name.rsplit(".", 1)[0] if "." in name else ""
        same_leaf = sorted(k for k in known if k.rsplit(".", 1)[-1] == leaf and k != name)
        siblings = [k.rsplit(".", 1)[-1] for k in known
                    if (k.rsplit(".", 1)[0] if "." in k else "") == _generic(parent)]
        close = difflib.get_close_matches(leaf, siblings, n=3, cutoff=0.6)
        hint = same_leaf[:3] or [f"{_generic(parent)}.{c}" if parent else c for c in close]
        src = reading.origin(name, path)
        raise ScenarioError(f"{src}: {name}: unknown key" +
                            (f" (did you mean {' or '.join(hint)}?)" if hint else
                             f" (the keys of {'[' + parent + ']' if parent else 'the file'} "
                             f"are {', '.join(sorted(siblings)) or 'none'})"))
