"""Scenario files: ``sumo_nets/<id>/scenario.toml`` read into typed dataclasses.

A scenario is layered: the packaged defaults, the file, then ``--set key=value``
overrides (dotted keys, TOML values). Every malformed file fails with a
:class:`ScenarioError` that names the file, the key and the reason, before anything runs.
The folder name is the scenario id. Units in the file are m, s and deg; the dataclasses
hold SI with angles in radians.

The package, bottom up: :mod:`.model` (the dataclasses, errors and the Network protocol),
:mod:`.tables` (strict typed TOML access, overrides, unknown keys), :mod:`.parse` (tables
into the model), :mod:`.files` (finding, defaults, layering, :func:`load`). Its users
import from here.
"""

from __future__ import annotations

from .files import defaults, load, merge, resolve
from .model import (
    ADAPT_MODES,
    DEFAULT_GENERATORS,
    DEFAULT_PIECES,
    DEG,
    MAX_PIECES,
    MONITOR_MODES,
    Avoidance,
    Disturbance,
    Expected,
    Failsafe,
    Gains,
    Lanes,
    Monitor,
    Network,
    NetworkLookupError,
    Obstacle,
    Piece,
    Pose,
    Road,
    Scenario,
    ScenarioError,
    SumoSetup,
    Vehicle,
    Waypoint,
)
from .parse import parse
from .tables import apply_overrides, check_unknown

__all__ = ["ADAPT_MODES", "DEFAULT_GENERATORS", "DEFAULT_PIECES", "DEG", "MAX_PIECES",
           "MONITOR_MODES", "Avoidance", "Disturbance", "Expected", "Failsafe", "Gains", "Lanes",
           "Monitor", "Network", "NetworkLookupError", "Obstacle", "Piece", "Pose", "Road",
           "Scenario", "ScenarioError", "SumoSetup", "Vehicle", "Waypoint", "apply_overrides",
           "check_unknown", "defaults", "load", "merge", "parse", "resolve"]
