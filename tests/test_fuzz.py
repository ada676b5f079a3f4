"""A short run of the FMI fuzzer (fmu/tests/fuzz_fmi.c) over each FMU's shipped sources
under AddressSanitizer and UndefinedBehaviorSanitizer: random call sequences, values,
allocation failures and tampered serialized states give no crash, no sanitizer report,
no error without a message and no non-finite output. The long run: benchmarks/fuzz.py."""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import pytest
from conftest import REPO
from test_sanitizers import CC, ENV, FLAGS

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def build_fuzzer(fmu: Path, work: Path) -> Path:
    """The fuzzer compiled with one FMU's shipped sources (sanitizers on)."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(work / "fmu")
    src = work / "fmu" / "sources"
    exe = work / "fuzz"
    subprocess.run([CC, *FLAGS, f"-I{src}", str(REPO / "fmu" / "tests" / "fuzz_fmi.c"),
                    str(src / "all.c"), "-lm", "-o", str(exe)], check=True,
                   capture_output=True, text=True)
    return exe


def run_fuzzer(exe: Path, seed: int, cases: int, timeout: float = 600) -> dict[str, int]:
    res = subprocess.run([str(exe), str(seed), str(cases)], capture_output=True, text=True,
                         env=ENV, timeout=timeout)
    assert "Sanitizer" not in res.stderr and "runtime error" not in res.stderr, res.stderr
    assert res.returncode == 0, res.stdout + res.stderr
    m = re.search(r"(\d+) cases, (\d+) FMI calls, (\d+) error returns, (\d+) steps done, "
                  r"(\d+) findings", res.stdout)
    assert m, res.stdout
    return dict(zip(("cases", "calls", "errors", "steps", "findings"), map(int, m.groups())))


@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fuzz_smoke(model: str, tmp_path: Path, nsbswr_fmu: Path, vehicle_fmu: Path) -> None:
    exe = build_fuzzer(nsbswr_fmu if model == "NSbSWR" else vehicle_fmu, tmp_path)
    got = run_fuzzer(exe, seed=20261220, cases=150 if model == "NSbSWR" else 600)
    assert got["findings"] == 0
    assert got["calls"] > 1000 and got["errors"] > 100  # it does reach the error paths
    assert got["steps"] > 100  # and the step paths
