"""Shared fixtures: the installed FMUs, the default scenario, small helpers."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from nsbswr_cosim import scenario
from nsbswr_cosim.binaries import fmu_path

REPO = Path(__file__).resolve().parent.parent
DEG = math.pi / 180.0


@pytest.fixture(scope="session")
def two_bends() -> scenario.Scenario:
    return scenario.load(str(REPO / "sumo_nets" / "two_bends"))


@pytest.fixture(scope="session")
def nsbswr_fmu() -> Path:
    return fmu_path("NSbSWR")


@pytest.fixture(scope="session")
def vehicle_fmu() -> Path:
    return fmu_path("Vehicle")
