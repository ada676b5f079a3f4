"""The C core under AddressSanitizer and UndefinedBehaviorSanitizer: the kernels with the
C API, and each FMU's shipped sources with the FMI wrapper, driven by C self-tests."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from conftest import CAPI_SOURCES, KERNEL_DIRS, KERNEL_SOURCES, REPO

from nsbswr_cosim.binaries import fmu_path

CC = shutil.which("cc") or shutil.which("gcc")
FLAGS = ["-std=c11", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-g", "-O1",
         "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]
ENV = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:halt_on_error=1",
       "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1", "PATH": "/usr/bin:/bin"}

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def build_and_run(sources: list[Path], includes: list[Path], exe: Path) -> str:
    cmd = [CC, *FLAGS, *(f"-I{i}" for i in includes), *map(str, sources), "-lm", "-o", str(exe)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    res = subprocess.run([str(exe)], capture_output=True, text=True, env=ENV,
                         timeout=1800)  # a hang guard
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Sanitizer" not in res.stderr, res.stderr
    return res.stdout


def test_kernels_and_c_api_are_clean(tmp_path: Path) -> None:
    out = build_and_run([REPO / "fmu" / "tests" / "selftest_kernels.c",
                         *CAPI_SOURCES, *KERNEL_SOURCES],
                        [*KERNEL_DIRS, REPO / "fmu" / "capi"], tmp_path / "kernels")
    assert "all checks passed" in out


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fmu_sources_and_wrapper_are_clean(model: str, fmi: int, tmp_path: Path) -> None:
    """Each FMU's shipped sources with its FMI version's self-test (selftest_fmi.c,
    selftest_fmi3.c: call sequence, bad input, arrays, event mode, FMU states)."""
    with zipfile.ZipFile(fmu_path(model, fmi)) as z:
        z.extractall(tmp_path / model)
    sources = tmp_path / model / "sources"
    name = "selftest_fmi" if fmi == 2 else "selftest_fmi3"
    out = build_and_run([REPO / "fmu" / "tests" / f"{name}.c", sources / "all.c"],
                        [sources], tmp_path / f"{name}_{model}")
    assert f"{name}({model}): all checks passed" in out
