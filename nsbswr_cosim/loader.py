"""Scenario loading for the commands: the one place that hands the plain scenario parser
(:mod:`nsbswr_cosim.scenario`, the bottom layer, which imports nothing of SUMO) the SUMO
adapter's network queries (:mod:`nsbswr_cosim.sumo.network`: route checks, waypoints
generated along a route, the start pose on it)."""

from __future__ import annotations

from . import scenario
from .scenario import Scenario


def load(name_or_path: str, overrides: list[str] | None = None, sumo: bool = True
         ) -> Scenario:
    """:func:`nsbswr_cosim.scenario.load` with the SUMO network reader behind it
    (``sumo=False``: for a run without SUMO)."""
    from .sumo import network  # sumolib and shapely: only when a command loads a scenario

    return scenario.load(name_or_path, overrides, network=network, sumo=sumo)
