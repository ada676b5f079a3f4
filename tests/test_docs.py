"""The docs' worked examples run as written: every ```python block of the FMU guide
(docs/fmu-interface.md) is executed and what it prints is checked, and every ```bash block
of the README and docs/ runs in bash, in a scratch folder beside the repository's
sumo_nets/, ending with the exit code its text says (a comment ``<!-- in the suite: exit 1
-->`` before the block; 0 otherwise). The README's quick start and test command are what
``.ci/run`` runs: that they are there, as written, is checked here."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
SHELL = re.compile(r"(?:<!-- in the suite: exit (\d+) -->\n)?```bash\n(.*?)```", re.S)
CI = ('pip install ".[test]"', "pytest")  # the quick start's install and the test command


def shell_blocks() -> list[tuple[str, str, int]]:
    """(where, script, exit code) of every ```bash block in the README and docs/."""
    out = []
    for md in DOCS:
        text = md.read_text()
        for m in SHELL.finditer(text):
            line = text[: m.start(2)].count("\n") + 1
            out.append((f"{md.name}:{line}", m.group(2), int(m.group(1) or 0)))
    return out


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
    import numpy as np

    from nsbswr_cosim import cli

    code = [b for b in blocks(REPO / "docs" / "fmu-interface.md") if "simulate_ssp" in b]
    assert len(code) == 1
    monkeypatch.chdir(tmp_path)
    assert cli.main(["build-fmu", "--out", ".", "--ssp-scenario",
                     str(REPO / "sumo_nets" / "two_bends")]) == 0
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


def test_the_quick_start_and_test_command_are_what_ci_runs() -> None:
    quick = [b for w, b, _ in shell_blocks() if w.startswith("README.md")]
    assert quick[0].strip() == f"{CI[0]} && nsbswr-cosim run" and quick[1].strip() == CI[1]
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    assert 'python3 -m pip install --quiet ".[test]"' in ci and ci[-1] == "pytest"


@pytest.mark.parametrize("where,script,code", [b for b in shell_blocks()
                                               if b[1].strip() != CI[1]],
                         ids=lambda v: v if isinstance(v, str) and ":" in v else "")
def test_every_shell_example_runs_as_written(where, script, code, tmp_path) -> None:
    """The block in bash (the quick start without its install, which .ci/run makes), from a
    scratch folder that holds a link to sumo_nets/ as the repository's folder does."""
    import os
    import subprocess
    import sys

    if script.startswith(CI[0]):
        script = script.split("&&", 1)[1]
    (tmp_path / "sumo_nets").symlink_to(REPO / "sumo_nets")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    env.pop("DISPLAY", None)
    res = subprocess.run(["bash", "-c", script + "\n"], cwd=tmp_path, env=env, text=True,
                         capture_output=True, timeout=900)
    assert res.returncode == code, f"{where}: exit {res.returncode}\n{res.stdout[-3000:]}" \
        f"\n{res.stderr[-3000:]}"


def test_the_hand_written_scenario_runs(tmp_path) -> None:
    """The user guide's hand-written scenario: its .sumocfg and scenario.toml as written,
    beside the crossroads' net and routes, run to the end."""
    import shutil

    from nsbswr_cosim import cli

    text = (REPO / "docs" / "user-guide.md").read_text()
    xml = re.findall(r"```xml\n(.*?)```", text, re.S)
    toml = re.findall(r"```toml\n(.*?)```", text, re.S)
    assert len(xml) == 1 and len(toml) == 1
    mine = tmp_path / "mine"
    mine.mkdir()
    for f in ("junction.net.xml", "junction.rou.xml"):
        shutil.copy(REPO / "sumo_nets" / "junction" / f, mine / f)
    (mine / "mine.sumocfg").write_text(xml[0])
    (mine / "scenario.toml").write_text(toml[0])
    assert cli.main(["run", str(mine), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
