"""The docs' worked examples run as written: every ```python block of the FMU guide
(docs/fmu-interface.md) is executed, and what it prints is checked."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def blocks(md: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", md.read_text(), re.S)


def test_fmu_guide_fmpy_example_runs(tmp_path, monkeypatch) -> None:
    code = [b for b in blocks(REPO / "docs" / "fmu-interface.md") if "FMU2Slave" in b]
    assert len(code) == 1
    monkeypatch.chdir(tmp_path)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code[0], "docs/fmu-interface.md", "exec"), {})  # noqa: S102
    m = re.search(r"done True at t = ([\d.]+) s, x = ([\d.]+) m, last analysis verified True",
                  out.getvalue())
    assert m, out.getvalue()
    assert float(m.group(1)) < 20.0 and 55.0 < float(m.group(2)) < 65.0


def test_fmu_guide_fmi3_example_runs_like_the_fmi2_one(tmp_path, monkeypatch) -> None:
    outs = []
    for marker in ("FMU2Slave", "FMU3Slave"):
        code = [b for b in blocks(REPO / "docs" / "fmu-interface.md") if marker in b]
        assert len(code) == 1
        monkeypatch.chdir(tmp_path)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code[0], "docs/fmu-interface.md", "exec"), {})  # noqa: S102
        outs.append(out.getvalue())
    assert "done True" in outs[1] and outs[0] == outs[1]  # the same drive, the same print


def test_fmu_guide_ssp_example_runs(tmp_path, monkeypatch) -> None:
    import zipfile

    import numpy as np

    from nsbswr_cosim import cli

    code = [b for b in blocks(REPO / "docs" / "fmu-interface.md") if "simulate_ssp" in b]
    assert len(code) == 1
    monkeypatch.chdir(tmp_path)
    assert cli.main(["build-fmu", "--out", ".", "--ssp-scenario",
                     str(REPO / "sumo_nets" / "two_bends")]) == 0
    with zipfile.ZipFile("NSbSWR-system.ssp") as z:  # "extracted from the archive"
        z.extract("resources/two_bends.ssv")
    env: dict = {}
    exec(compile(code[0], "docs/fmu-interface.md", "exec"), env)  # noqa: S102
    r = env["r"]
    assert r["controller.done"].any() and r["controller.switches"].max() == 12
    assert 12.4 < r["time"][int(np.argmax(r["controller.done"]))] < 12.9


def test_user_guide_sumo_driver_example_runs(tmp_path, monkeypatch) -> None:
    """The user guide's `batch --sumo-driver` command, as written (in a scratch folder):
    the results table gains SUMO's driver beside the ego."""
    import shlex

    import pandas as pd

    from nsbswr_cosim import cli

    cmds = re.findall(r"```bash\n(nsbswr-cosim batch [^\n]*--sumo-driver[^\n]*)\n```",
                      (REPO / "docs" / "user-guide.md").read_text())
    assert len(cmds) == 1
    monkeypatch.chdir(tmp_path)
    assert cli.main(shlex.split(cmds[0])[1:] + ["--no-progress"]) == 0
    r = pd.read_csv(tmp_path / "runs" / "vs-driver" / "results.csv")
    assert list(r.versus) == ["both done"] and r.time_ratio.iloc[0] > 1.0
