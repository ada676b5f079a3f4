"""Scenario files: find one by id or path, the packaged commented defaults
(defaults.toml, the first layer), the merge of layers, and :func:`load`."""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

import tomllib

from .model import Network, Scenario, ScenarioError
from .parse import parse
from .tables import Reading, apply_overrides, check_unknown


def resolve(name_or_path: str) -> Path:
    """Find a scenario: a ``scenario.toml`` path, a scenario folder, or an id looked up in
    ``./sumo_nets/`` and then in the scenarios installed with the package."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.is_dir() and (p / "scenario.toml").is_file():
        return p / "scenario.toml"
    for base in (Path("sumo_nets"), Path(str(resources.files("nsbswr_cosim") / "sumo_nets"))):
        cand = base / name_or_path / "scenario.toml"
        if cand.is_file():
            return cand
    raise ScenarioError(f"{name_or_path}: no such scenario (expected a scenario.toml, a folder "
                        "holding one, or the id of a folder under sumo_nets/)")


def defaults() -> dict[str, Any]:
    """The packaged, commented defaults (defaults.toml): the first layer."""
    text = (resources.files("nsbswr_cosim") / "defaults.toml").read_text()
    return tomllib.loads(text)


def merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``: tables merge key by key, everything else replaces."""
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load(name_or_path: str, overrides: list[str] | None = None,
         network: Network | None = None, sumo: bool = True) -> Scenario:
    """Load a scenario by id or path on top of the defaults, apply overrides, validate.
    A SUMO scenario needs ``network`` (:func:`nsbswr_cosim.loader.load` hands it in).
    ``sumo=False`` (a run without SUMO): a scenario with its own [road] and waypoints not
    generated from the network is read without its [sumo] table, so its SUMO files need
    not exist."""
    path = resolve(name_or_path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    base = defaults()
    wps = data.get("waypoints", {})
    if not sumo and "road" in data and not (isinstance(wps, dict) and "generate" in wps):
        data.pop("sumo", None)  # not needed by a run on the scenario's own road
    if "sumo" not in data or "config" not in data.get("sumo", {}):
        base.pop("sumo")  # a scenario without SUMO has no [sumo] table at all
    reading = Reading()
    data = apply_overrides(merge(base, data), overrides or [], path, reading.sources)
    scn = parse(data, path, path.parent.name, network, reading)
    check_unknown(data, reading, path, defaults())
    return scn
