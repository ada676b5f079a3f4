"""FMI compliance of both FMUs, checked by three independent tools, and the sources/
rebuild: fmpy.validate, fmu-manipulation-toolbox (fmutool -check), OSP libcosim."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.build import build_platform_binary
from fmpy.validation import validate_fmu

from nsbswr_cosim import core, cosim, loader, scenario
from nsbswr_cosim.binaries import fmu_path
from nsbswr_cosim.fmu import FMU

MODELS = ["NSbSWR", "Vehicle"]


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validate_reports_no_problem(model: str, nsbswr_fmu: Path, vehicle_fmu: Path) -> None:
    path = nsbswr_fmu if model == "NSbSWR" else vehicle_fmu
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("model", MODELS)
def test_archive_layout(model: str, nsbswr_fmu: Path, vehicle_fmu: Path) -> None:
    path = nsbswr_fmu if model == "NSbSWR" else vehicle_fmu
    names = zipfile.ZipFile(path).namelist()
    assert "modelDescription.xml" in names
    assert f"binaries/linux64/{model}.so" in names
    assert "sources/all.c" in names and "sources/fmi2Functions.h" in names
    assert "documentation/index.html" in names
    assert not any(n.startswith("/") or "\\" in n for n in names)
    # only the 34 FMI 2 functions are exported
    out = Path(extract(str(path)))
    try:
        so = out / "binaries" / "linux64" / f"{model}.so"
        table = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True,
                               text=True, check=True).stdout
        syms = [line.split()[-1] for line in table.splitlines() if len(line.split()) == 3]
        exported = sorted(s for s in syms if s.startswith("fmi2"))
        others = [s for s in syms if not s.startswith("fmi2")]
        assert len(exported) == 34, exported
        assert others == [], others
    finally:
        shutil.rmtree(out)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("model", MODELS)
def test_fmutool_check(model: str, fmi: int) -> None:
    """fmu-manipulation-toolbox: the XSD of the FMU's FMI version and its semantic checks."""
    exe = shutil.which("fmutool")
    assert exe, "fmutool (fmu-manipulation-toolbox) is a test dependency"
    res = subprocess.run([exe, "-input", str(fmu_path(model, fmi)), "-check"],
                         capture_output=True, text=True)
    text = res.stdout + res.stderr
    assert res.returncode == 0, text
    assert f"compliant with FMI-{fmi}.0" in text and "No semantic error" in text, text


def test_slot_sizes_agree_between_xml_c_and_python(nsbswr_fmu: Path) -> None:
    md = read_model_description(str(nsbswr_fmu))
    names = {v.name for v in md.modelVariables}
    n = core.max_waypoints()
    assert {f"wp[{i}].x" for i in range(n)} <= names
    assert f"wp[{n}].x" not in names
    wp_count = next(v for v in md.modelVariables if v.name == "wp.count")
    assert int(wp_count.max) == n
    # every name the master uses exists with the type it expects
    with FMU(nsbswr_fmu, "names") as f:
        for name in cosim.CTRL_OUT_REAL + cosim.POSE:
            assert f.variable(name).type == "Real"
        for name in cosim.CTRL_OUT_INT:
            assert f.variable(name).type == "Integer"


def test_default_generators_agree_between_fmu_defaults_and_python(nsbswr_fmu: Path) -> None:
    """An FMU imported elsewhere keeps as many zonotope generators, and splits its set into
    as many pieces, as a scenario run here: the FMU's reach.generators / reach.pieces start
    values (and the pieces' upper limit), defaults.toml and scenario.DEFAULT_GENERATORS /
    DEFAULT_PIECES."""
    md = read_model_description(str(nsbswr_fmu))
    var = next(v for v in md.modelVariables if v.name == "reach.generators")
    assert int(var.start) == scenario.DEFAULT_GENERATORS
    pieces = next(v for v in md.modelVariables if v.name == "reach.pieces")
    assert int(pieces.start) == scenario.DEFAULT_PIECES
    assert int(pieces.max) == scenario.MAX_PIECES
    defaults = loader.load("two_bends").monitor
    assert defaults.generators == scenario.DEFAULT_GENERATORS
    assert defaults.pieces == scenario.DEFAULT_PIECES
    spec = core.reach_spec(core.CGains(0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0),
                           core.CLimits(2.5, 0.35, 3.0))
    assert spec.generators == scenario.DEFAULT_GENERATORS
    assert spec.pieces == scenario.DEFAULT_PIECES


def _short_run(path_ctrl: Path, path_veh: Path, scn, steps: int = 200) -> np.ndarray:
    """Run the closed loop through the given FMU files; return the pose track."""
    with FMU(path_ctrl, "c") as c, FMU(path_veh, "v") as v:
        v.initialize(0.0, cosim.vehicle_parameters(scn))
        pose = v.channel(cosim.POSE).get()
        c.initialize(0.0, cosim.nsbswr_parameters(scn), dict(zip(cosim.POSE, pose)))
        track = [pose]
        for k in range(steps):
            c.channel(cosim.POSE).set(pose)
            c.do_step(k * scn.dt, scn.dt)
            v.set(dict(zip(["V", "gamma"], c.channel(["V", "gamma"]).get())))
            v.do_step(k * scn.dt, scn.dt)
            pose = v.channel(cosim.POSE).get()
            track.append(pose)
    return np.array(track)


def test_sources_rebuild_gives_the_same_outputs(tmp_path: Path, nsbswr_fmu: Path,
                                                vehicle_fmu: Path, two_bends) -> None:
    rebuilt = {}
    for model, path in (("NSbSWR", nsbswr_fmu), ("Vehicle", vehicle_fmu)):
        unz = tmp_path / model
        with zipfile.ZipFile(path) as z:
            z.extractall(unz)
        so = unz / "binaries" / "linux64" / f"{model}.so"
        so.unlink()
        (tmp_path / f"build_{model}").mkdir()
        build_platform_binary(str(unz), build_dir=str(tmp_path / f"build_{model}"))
        assert so.is_file()
        out = tmp_path / f"{model}.fmu"
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
            for f in sorted(unz.rglob("*")):
                if f.is_file():
                    z.write(f, f.relative_to(unz).as_posix())
        rebuilt[model] = out
    a = _short_run(nsbswr_fmu, vehicle_fmu, two_bends)
    b = _short_run(rebuilt["NSbSWR"], rebuilt["Vehicle"], two_bends)
    assert np.abs(a - b).max() < 1e-9
    assert np.hypot(*(a[-1, :2] - a[0, :2])) > 10.0  # the vehicle really moved


def test_runs_under_osp_libcosim(nsbswr_fmu: Path, vehicle_fmu: Path, two_bends) -> None:
    """A C++ master (Jacobi-style, one-step delay) also drives the loop to the last
    waypoint."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=int(round(two_bends.dt * 1e9)))
    c = ex.add_local_slave(CosimLocalSlave(fmu_path=str(nsbswr_fmu), instance_name="ctrl"))
    v = ex.add_local_slave(CosimLocalSlave(fmu_path=str(vehicle_fmu), instance_name="veh"))

    def refs(idx: int) -> dict[str, tuple[int, int]]:
        return {x.name.decode(): (x.reference, x.type) for x in ex.slave_variables(idx)}

    cv, vv = refs(c), refs(v)
    for idx, table, params in ((c, cv, cosim.nsbswr_parameters(two_bends)),
                               (v, vv, cosim.vehicle_parameters(two_bends))):
        for name, val in params.items():
            ref, typ = table[name]
            if typ == CosimVariableType.REAL.value:
                ex.real_initial_value(idx, ref, float(val))
            elif typ == CosimVariableType.INTEGER.value:
                ex.integer_initial_value(idx, ref, int(val))
            else:
                ex.boolean_initial_value(idx, ref, bool(val))
    for n in cosim.POSE:
        ex.connect_real_variables(v, vv[n][0], c, cv[n][0])
    for n in ("V", "gamma"):
        ex.connect_real_variables(c, cv[n][0], v, vv[n][0])
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=int(15e9))
    switches, target = obs.last_integer_values(c, [cv["switches"][0], cv["target"][0]])
    assert switches == 12 and target == 12
    assert obs.last_boolean_values(c, [cv["done"][0]]) == [True]


def test_cached_fmi_prototypes_are_fmpys(nsbswr_fmu: Path, vehicle_fmu: Path) -> None:
    """FMU2SlaveCached reuses the C prototypes fmpy derives per instance: for a second FMU
    they must be exactly what fmpy itself would set (names, argument and result types)."""
    from fmpy.fmi2 import FMU2Slave

    with FMU(nsbswr_fmu, "proto_a"), FMU(vehicle_fmu, "proto_b") as b:
        ours = b._slave._functions
        md = read_model_description(str(vehicle_fmu))
        folder = extract(str(vehicle_fmu))
        try:
            ref = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                            modelIdentifier=md.coSimulation.modelIdentifier)
            theirs = ref._functions
            assert sorted(ours) == sorted(theirs) and len(ours) > 30
            for name, f in theirs.items():
                g = ours[name]
                assert (g.argnames, g.argtypes, g.restype) == (f.argnames, f.argtypes,
                                                               f.restype), name
            ref.freeLibrary()
        finally:
            shutil.rmtree(folder, ignore_errors=True)
