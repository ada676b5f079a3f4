"""Shared fixtures: the installed FMUs, the default scenario, small helpers."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import pytest

from nsbswr_cosim import loader, scenario
from nsbswr_cosim.binaries import fmu_path

REPO = Path(__file__).resolve().parent.parent
# fmu/src/ by layer, bottom up (fmu/CMakeLists.txt); the kernels compiled with the C API are
# every layer's sources but the FMI wrappers'
LAYERS = ("base", "numerics", "law", "monitor", "policy", "fmi")
KERNEL_DIRS = [REPO / "fmu" / "src" / name for name in LAYERS]
KERNEL_SOURCES = [p for d in KERNEL_DIRS[:-1] for p in sorted(d.glob("*.c"))]
CAPI_SOURCES = sorted((REPO / "fmu" / "capi").glob("*.c"))  # the C API, by what it exposes
DEG = math.pi / 180.0


@pytest.fixture(scope="session")
def two_bends() -> scenario.Scenario:
    return loader.load(str(REPO / "sumo_nets" / "two_bends"))


@pytest.fixture(scope="session")
def nsbswr_fmu() -> Path:
    return fmu_path("NSbSWR")


@pytest.fixture(scope="session")
def vehicle_fmu() -> Path:
    return fmu_path("Vehicle")


@pytest.fixture(scope="session")
def nsbswr_fmu3() -> Path:
    return fmu_path("NSbSWR", fmi=3)


@pytest.fixture(scope="session")
def vehicle_fmu3() -> Path:
    return fmu_path("Vehicle", fmi=3)


def obstacle_inputs(car: dict) -> dict:
    """NSbSWR.fmu inputs for one obstacle in slot 0 (keys x, y, theta, length, width, speed)."""
    return {"obs.count": 1, "obs[0].valid": True, **{f"obs[0].{k}": v for k, v in car.items()}}


def drive_past(nsbswr_fmu: Path, vehicle_fmu: Path, params: dict,
               car_at: Callable[[float], dict], outputs: list[str], steps: int,
               grow: float = 0.0) -> dict:
    """Close the loop NSbSWR.fmu -> Vehicle.fmu from the origin with one obstacle whose
    state at time t is car_at(t); stop when the mission is done. Returns the rear-axle
    path, each output per sample, the smallest gap between the ego footprint and the car
    grown by ``grow`` (-1 once they overlap), done, and the FMU's log text."""
    from nsbswr_cosim import road
    from nsbswr_cosim.fmu import FMU

    tr: dict = {"x": [], "y": [], "gap": math.inf, "done": False, **{k: [] for k in outputs}}
    with FMU(nsbswr_fmu, "c", debug_logging=True) as c, FMU(vehicle_fmu, "v") as v:
        v.initialize(0.0, {"x0": 0.0, "y0": 0.0, "theta0": 0.0})
        c.enter_initialization(0.0, params)
        c.set({"pose.x": 0.0, "pose.y": 0.0, "pose.theta": 0.0, **obstacle_inputs(car_at(0.0))})
        c.exit_initialization()
        for k in range(steps):
            t = k * 0.02
            car = car_at(t)
            pose = v.get(["pose.x", "pose.y", "pose.theta"])
            c.set({**pose, **obstacle_inputs(car)})
            c.do_step(t, 0.02)
            out = c.get(["V", "gamma", "done", *outputs])
            ego = road.rectangle(pose["pose.x"], pose["pose.y"], pose["pose.theta"], 4.0, 1.8,
                                 back=0.7)
            other = road.rectangle(car["x"], car["y"], car["theta"], car["length"], car["width"])
            if grow > 0.0:
                other = other.buffer(grow, join_style=2)
            tr["gap"] = min(tr["gap"], -1.0 if ego.intersects(other) else ego.distance(other))
            tr["x"].append(pose["pose.x"])
            tr["y"].append(pose["pose.y"])
            for name in outputs:
                tr[name].append(out[name])
            if out["done"]:
                tr["done"] = True
                break
            v.set({"V": out["V"], "gamma": out["gamma"]})
            v.do_step(t, 0.02)
        tr["log"] = "\n".join(r.message for r in c.records)
    return tr
