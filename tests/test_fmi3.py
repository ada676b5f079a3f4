"""The FMI 3.0 FMUs (NSbSWR-fmi3.fmu, Vehicle-fmi3.fmu): valid for fmpy, the slot groups of
the FMI 2.0 FMUs as arrays, and the same outputs as the FMI 2.0 FMUs, bit for bit, on the
closed loop of two_bends (its road borders and parked car as array inputs) and on each
FMU's default experiment."""

from __future__ import annotations

import ctypes
import math
import re
import shutil
import subprocess
import zipfile
from pathlib import Path
from typing import Any

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from nsbswr_cosim import ssp
from nsbswr_cosim.binaries import fmu_path

SLOT = re.compile(r"(.+)\[(\d+)\]\.(.+)")
GROUPS = ("adapt.table", "bnd_left", "bnd_right", "box", "hull", "obs", "wp")  # FMI 2.0 slots


def element_names(name: str, n: int) -> list[str]:
    """The FMI 2.0 names of the n elements of FMI 3.0 array ``name`` ('obs.x' ->
    'obs[0].x' ...); the group is the longest slot group the name starts with."""
    group = max((g for g in GROUPS if name.startswith(g + ".")), key=len)
    return [f"{group}[{k}].{name[len(group) + 1:]}" for k in range(n)]


class Instance:
    """One FMU instance over fmpy's own FMI 2.0 or 3.0 classes (nothing of this package's
    master), addressed by the FMI 2.0 names: element 'obs[3].x' of the FMI 3.0 FMU is
    element 3 of its array 'obs.x'."""

    def __init__(self, path: Path, name: str, messages: list[str] | None = None):
        self.md = read_model_description(str(path), validate=True)
        self.v3 = self.md.fmiVersion.startswith("3")
        cls = FMU3Slave if self.v3 else FMU2Slave
        self.slave = cls(guid=self.md.guid, unzipDirectory=extract(str(path)),
                         modelIdentifier=self.md.coSimulation.modelIdentifier,
                         instanceName=name)
        if self.v3 and messages is not None:
            self.slave.instantiate(logMessage=lambda env, status, cat, msg:
                                   messages.append(msg.decode()))
        else:
            self.slave.instantiate()
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output"]

    def size(self, var: Any) -> int:
        return math.prod(d.start for d in var.dimensions) if self.v3 and var.dimensions else 1

    def _ref(self, name: str) -> tuple[Any, int | None]:
        m = SLOT.fullmatch(name) if self.v3 else None
        return (self.vars[f"{m[1]}.{m[3]}"], int(m[2])) if m else (self.vars[name], None)

    def _get(self, var_list: list[Any]) -> list[Any]:
        """The values of variables of one type, arrays flattened, in one call."""
        if not var_list:
            return []
        vrs = [v.valueReference for v in var_list]
        typ = var_list[0].type
        if self.v3:
            return list(getattr(self.slave, f"get{typ}")(
                vrs, nValues=sum(self.size(v) for v in var_list)))
        return list(getattr(self.slave, f"get{typ}")(vrs))

    def _set(self, var: Any, values: list[Any]) -> None:
        getattr(self.slave, f"set{var.type}")([var.valueReference], values)

    def set(self, values: dict[str, Any]) -> None:
        arrays: dict[str, tuple[Any, dict[int, Any]]] = {}
        for name, value in values.items():
            var, k = self._ref(name)
            if k is None:
                self._set(var, [value])
            else:
                arrays.setdefault(var.name, (var, {}))[1][k] = value
        for var, elems in arrays.values():
            current = self._get([var])
            for k, value in elems.items():
                current[k] = value
            self._set(var, current)

    def start(self, values: dict[str, Any]) -> None:
        if self.v3:
            self.slave.enterInitializationMode(startTime=0.0)
        else:
            self.slave.setupExperiment(startTime=0.0)
            self.slave.enterInitializationMode()
        self.set(values)
        self.slave.exitInitializationMode()

    def step(self, t: float, h: float) -> None:
        self.slave.doStep(t, h)

    def get_outputs(self) -> dict[str, Any]:
        """Every output by its FMI 2.0 name ('hull[3].x' for element 3 of 'hull.x')."""
        out: dict[str, Any] = {}
        for typ in {v.type for v in self.outputs}:
            vs = [v for v in self.outputs if v.type == typ]
            flat = iter(self._get(vs))
            for v in vs:
                n = self.size(v)
                if self.v3 and v.dimensions:
                    for elem in element_names(v.name, n):
                        out[elem] = next(flat)
                else:
                    out[v.name] = next(flat)
        return out

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fmpy_validates_the_fmi3_fmus(model: str, nsbswr_fmu3: Path, vehicle_fmu3: Path) -> None:
    path = nsbswr_fmu3 if model == "NSbSWR" else vehicle_fmu3
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path), validate=True)
    assert md.fmiVersion == "3.0" and md.coSimulation is not None
    assert md.modelVariables[0].name == "time" and md.modelVariables[0].causality == "independent"


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fmi3_archive_layout_and_exports(model: str) -> None:
    """binaries/x86_64-linux, the sources with their buildDescription.xml, and exactly the
    FMI 3.0 API exported (every function of fmi3FunctionTypes.h, nothing else)."""
    import fmpy

    path = fmu_path(model, 3)
    names = zipfile.ZipFile(path).namelist()
    assert {"modelDescription.xml", f"binaries/x86_64-linux/{model}.so", "sources/all.c",
            "sources/buildDescription.xml", "sources/fmi3Functions.h",
            "documentation/index.html"} <= set(names)
    assert not any(n.startswith("binaries/linux64") or "fmi2" in n for n in names), names
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h").read_text()
    api = set(re.findall(r"typedef\s+[\w*\s]+?\b(fmi3\w+)TYPE\s*\(", header))
    out = Path(extract(str(path)))
    table = subprocess.run(["nm", "-D", "--defined-only",
                            str(out / "binaries" / "x86_64-linux" / f"{model}.so")],
                           capture_output=True, text=True, check=True).stdout
    syms = {line.split()[-1] for line in table.splitlines() if len(line.split()) == 3}
    assert len(api) == 75 and syms == api, (sorted(api - syms), sorted(syms - api))


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fmi3_sources_rebuild_with_fmpy(model: str, tmp_path: Path) -> None:
    """fmpy compiles the shipped sources from buildDescription.xml into a binary that
    gives the shipped one's default experiment."""
    from fmpy.build import build_platform_binary

    path = fmu_path(model, 3)
    unz = Path(extract(str(path)))
    so = unz / "binaries" / "x86_64-linux" / f"{model}.so"
    so.unlink()
    (tmp_path / "build").mkdir()
    build_platform_binary(str(unz), build_dir=str(tmp_path / "build"))
    assert so.is_file()
    rebuilt = tmp_path / path.name
    with zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(unz.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(unz).as_posix())
    out = ["V", "gamma"] if model == "NSbSWR" else ["pose.x", "pose.y"]
    a, b = simulate_fmu(str(path), output=out), simulate_fmu(str(rebuilt), output=out)
    for n in out:
        assert abs(a[n] - b[n]).max() < 1e-9, n


def test_slot_groups_are_arrays_and_the_other_variables_the_same(nsbswr_fmu: Path,
                                                                 nsbswr_fmu3: Path) -> None:
    v2 = read_model_description(str(nsbswr_fmu)).modelVariables
    v3 = {v.name: v for v in read_model_description(str(nsbswr_fmu3)).modelVariables}
    assert set(GROUPS) == {m[1] for v in v2 if (m := SLOT.fullmatch(v.name))}
    expanded = set()
    for v in v3.values():
        if v.dimensions:
            expanded |= set(element_names(v.name, v.dimensions[0].start))
        elif v.name != "time":
            expanded.add(v.name)
    assert expanded == {v.name for v in v2}
    for name in ("obs.x", "obs.valid", "obs.kappa_hi", "bnd_left.x", "bnd_right.y", "wp.x",
                 "hull.x"):
        assert v3[name].dimensions, name
    assert v3["obs.x"].dimensions[0].start == 16 and v3["bnd_left.x"].dimensions[0].start == 32
    assert v3["obs.count"].type == "Int32" and not v3["obs.count"].dimensions


def test_closed_loop_is_the_fmi2_loop_bit_for_bit(two_bends, nsbswr_fmu: Path,
                                                  vehicle_fmu: Path, nsbswr_fmu3: Path,
                                                  vehicle_fmu3: Path) -> None:
    """two_bends without SUMO (the SSP parameter set: its waypoints, road borders and
    parked car), Gauss-Seidel at 0.02 s: every output of both FMUs equal at every step."""
    params = ssp.parameters(two_bends, seed=3)
    ctrl_p = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("controller.")}
    veh_p = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("vehicle.")}
    loops = []
    for tag, (c_path, v_path) in (("2", (nsbswr_fmu, vehicle_fmu)),
                                  ("3", (nsbswr_fmu3, vehicle_fmu3))):
        c, v = Instance(c_path, f"c{tag}"), Instance(v_path, f"v{tag}")
        v.start(veh_p)
        c.start(ctrl_p)
        loops.append((c, v))
    h, t, steps, done = 0.02, 0.0, 0, False
    while t < 16.0 and not done:
        rows = []
        for c, v in loops:
            pose = v.get_outputs()
            c.set({k: pose[k] for k in ("pose.x", "pose.y", "pose.theta")})
            c.step(t, h)
            out = c.get_outputs()
            v.set({"V": out["V"], "gamma": out["gamma"]})
            v.step(t, h)
            rows.append((out, v.get_outputs()))
        for a, b in zip(*rows):
            a.pop("reach.cpu_us", None), b.pop("reach.cpu_us", None)  # a clock reading
            diff = {k for k in a if a[k] != b[k]}
            assert not diff and a.keys() == b.keys(), f"FMI 2.0 and 3.0 differ at t = {t}: {diff}"
        done = bool(rows[0][0]["done"])
        t = (steps + 1) * h
        steps += 1
    assert done and rows[0][0]["switches"] == 12  # the whole route, as `run --no-sumo`
    assert rows[0][0]["reach.count"] >= 12 and rows[0][0]["risk.count"] >= 1  # parked car
    for c, v in loops:
        c.close()
        v.close()


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_default_experiment_matches_fmi2(model: str, nsbswr_fmu: Path, vehicle_fmu: Path,
                                        nsbswr_fmu3: Path, vehicle_fmu3: Path) -> None:
    paths = (nsbswr_fmu, nsbswr_fmu3) if model == "NSbSWR" else (vehicle_fmu, vehicle_fmu3)
    names = (["V", "gamma", "target", "reach.status", "e_d"] if model == "NSbSWR"
             else ["pose.x", "pose.y", "pose.theta", "V_applied"])
    r2, r3 = (simulate_fmu(str(p), output=names) for p in paths)
    assert len(r2) == len(r3) == 1001
    for n in names:
        assert (r2[n] == r3[n]).all(), n
    if model == "NSbSWR":
        assert (r3["reach.status"][1:] == 1).all() and r3["V"].max() > 1.0


def test_bad_array_element_is_refused_with_its_name(nsbswr_fmu3: Path) -> None:
    said: list[str] = []
    c = Instance(nsbswr_fmu3, "bad", said)
    c.slave.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        c.set({"obs[3].x": float("nan")})
    assert any("obs[3].x" in m and "finite" in m for m in said), said
    obs_x = c.vars["obs.x"]
    vr = (ctypes.c_uint32 * 1)(obs_x.valueReference)
    with pytest.raises(FMICallException):  # nValues must cover the whole array
        c.slave.fmi3SetFloat64(c.slave.component, vr, 1, (ctypes.c_double * 2)(), 2)
    assert any("nValues" in m for m in said), said
    c.slave.freeInstance()


# ---------------------------------------------------------------- another FMI 3 importer

def _container_spec(params: dict[str, Any], files: dict[str, Path], fmi: int) -> dict:
    """An fmu-manipulation-toolbox container (its own C runtime imports the FMUs) of the
    closed loop, controller then vehicle, with the SSP parameter set as start values: for
    the FMI 3.0 FMUs each slot group's field as one whole array."""
    import xml.etree.ElementTree as ET

    ctrl, veh = files["controller"].name, files["vehicle"].name
    start: list[list[str]] = []
    inputs: list[list[str]] = []
    for comp, path in files.items():
        root = ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
        starts = {v.get("name"): v.get("start", "") for v in root.find("ModelVariables")}
        arrays: dict[str, list[str]] = {}
        for key, value in params.items():
            c, name = key.split(".", 1)
            if c != comp:
                continue
            text = ("true" if value else "false") if isinstance(value, bool) else repr(value)
            m = SLOT.fullmatch(name) if fmi == 3 else None
            if m:
                arr = f"{m[1]}.{m[3]}"
                arrays.setdefault(arr, starts[arr].split())[int(m[2])] = text
            else:
                start.append([path.name, name, text])
        for arr, vals in arrays.items():
            if arr == "obs.valid":  # the toolbox writes a Boolean array's start value as one
                inputs.append(["obs_valid", path.name, arr])  # token: given as an input
            else:
                start.append([path.name, arr, " ".join(vals)])
    pose = ("pose.x", "pose.y", "pose.theta")
    return {
        "name": f"loop{fmi}.fmu", "step_size": 0.02, "sequential": True, "auto_link": False,
        "auto_input": False, "auto_output": False, "fmu": [ctrl, veh],
        "link": [[veh, p, ctrl, p] for p in pose] + [[ctrl, p, veh, p] for p in ("V", "gamma")],
        "output": [[ctrl, p, p.replace(".", "_")] for p in
                   ("V", "gamma", "switches", "reach.count", "risk.count", "done")]
        + [[veh, p, "vehicle_" + p.replace(".", "_")] for p in pose],
        "input": inputs, "start": start}


def test_toolbox_container_runs_the_fmi3_loop_as_the_fmi2_one(tmp_path: Path, two_bends,
                                                              nsbswr_fmu: Path, vehicle_fmu: Path,
                                                              nsbswr_fmu3: Path,
                                                              vehicle_fmu3: Path) -> None:
    """fmu-manipulation-toolbox's container runtime, an FMI 3 importer of its own (arrays,
    start values, its own scheduling), runs the closed loop of two_bends with the FMI 3.0
    FMUs to the outcome of the FMI 2.0 FMUs in the same container, output for output."""
    import json

    import numpy as np

    exe = shutil.which("fmucontainer")
    assert exe, "fmucontainer (fmu-manipulation-toolbox) is a test dependency"
    params = ssp.parameters(two_bends, seed=3)
    results = {}
    for fmi, (c_path, v_path) in ((2, (nsbswr_fmu, vehicle_fmu)),
                                  (3, (nsbswr_fmu3, vehicle_fmu3))):
        folder = tmp_path / f"fmi{fmi}"
        folder.mkdir()
        files = {"controller": folder / "nsbswr.fmu", "vehicle": folder / "vehicle.fmu"}
        shutil.copyfile(c_path, files["controller"])
        shutil.copyfile(v_path, files["vehicle"])
        (folder / "loop.json").write_text(json.dumps(_container_spec(params, files, fmi)))
        res = subprocess.run([exe, "-container", "loop.json", "-fmi", str(fmi)], cwd=folder,
                             capture_output=True, text=True, timeout=1800)  # hang guard
        built = folder / f"loop{fmi}.fmu"
        assert res.returncode == 0 and built.is_file(), res.stdout + res.stderr
        valid = np.array([True] + [False] * 15)
        extra = {"start_values": {"obs_valid": valid}} if fmi == 3 else {}
        # the toolbox writes a <Start> element for the Boolean array input, which the FMI 3.0
        # schema does not allow: its own description is read unvalidated
        results[fmi] = simulate_fmu(str(built), validate=False,
                                    stop_time=16.0, step_size=0.02, **extra)
    r2, r3 = results[2], results[3]
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3)
    for name in r2.dtype.names:
        assert np.array_equal(r2[name], r3[name]), name
    assert r3["done"].any() and r3["switches"].max() == 12  # the whole route
    i = int(np.argmax(r3["done"]))
    assert 12.5 < r3["time"][i] < 12.8 and r3["reach_count"][i] >= 12 and r3["risk_count"][i] >= 1


@pytest.mark.parametrize("h", [0.005, 0.01, 0.03, 0.05, 0.1])
def test_fmi3_any_communication_step_samples_at_dt(nsbswr_fmu3: Path, h: float) -> None:
    """fmi3DoStep samples at dt whatever the step, as fmi2DoStep: at the instants both
    runs share, the outputs of a step of h are the 0.02 run's (default experiment)."""
    runs = []
    for step in (0.02, h):
        c = Instance(nsbswr_fmu3, f"step{step}")
        c.start({})
        got = {}
        for k in range(int(round(0.6 / step))):
            c.step(k * step, step)
            out = c.get_outputs()
            out.pop("reach.cpu_us")
            got[round((k + 1) * step, 9)] = out
        c.close()
        runs.append(got)
    shared = sorted(set(runs[0]) & set(runs[1]))
    assert len(shared) >= 6
    assert all(runs[0][t] == runs[1][t] for t in shared)
    assert runs[0][shared[0]]["V"] > 0.0
