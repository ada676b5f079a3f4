"""The Python code passes ruff with the project's settings (pyproject.toml)."""

from __future__ import annotations

import shutil
import subprocess

from conftest import REPO


def test_ruff_clean() -> None:
    exe = shutil.which("ruff")
    assert exe, "ruff is a test dependency"
    res = subprocess.run([exe, "check", "nsbswr_cosim", "tests", "benchmarks", "fmu"],
                         cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
