"""A short run of the FMI fuzzers (fmu/tests/fuzz_fmi.c, fuzz_fmi3.c for the FMI 3.0 FMUs)
over each FMU's shipped sources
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

from nsbswr_cosim.binaries import fmu_path

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def build_fuzzer(fmu: Path, work: Path, fmi: int = 2) -> Path:
    """The fuzzer of the FMU's FMI version compiled with its shipped sources (sanitizers
    on)."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(work / "fmu")
    src = work / "fmu" / "sources"
    exe = work / "fuzz"
    fuzzer = "fuzz_fmi.c" if fmi == 2 else "fuzz_fmi3.c"
    subprocess.run([CC, *FLAGS, f"-I{src}", str(REPO / "fmu" / "tests" / fuzzer),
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


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("model", ["NSbSWR", "Vehicle"])
def test_fuzz_smoke(model: str, fmi: int, tmp_path: Path) -> None:
    exe = build_fuzzer(fmu_path(model, fmi), tmp_path, fmi)
    got = run_fuzzer(exe, seed=20261220, cases=150 if model == "NSbSWR" else 600)
    assert got["findings"] == 0
    assert got["calls"] > 1000 and got["errors"] > 100  # it does reach the error paths
    assert got["steps"] > 100  # and the step paths
