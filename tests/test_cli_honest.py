"""The CLI never lies (issue: strict configuration, honest exit codes, whole outputs): every
misleading case a user met, with its exact message and exit code. Bad input is one line on
stderr and exit 2 before anything runs; a run that fails its judgement exits 1 with FAIL and
the reason; a run owns its output folder."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from nsbswr_cosim import cli

REPO = Path(__file__).resolve().parents[1]
TWO_BENDS = REPO / "sumo_nets" / "two_bends"


def run(args: list[str], capsys) -> tuple[int, str]:
    rc = cli.main(["run", "--no-progress", *args])
    return rc, capsys.readouterr().err.strip()


@pytest.fixture()
def copy(tmp_path) -> Path:
    """A copy of two_bends to edit."""
    d = tmp_path / "two_bends"
    shutil.copytree(TWO_BENDS, d)
    return d


def _edit(folder: Path, old: str, new: str) -> None:
    f = folder / "scenario.toml"
    text = f.read_text()
    assert old in text
    f.write_text(text.replace(old, new, 1))


# (edit of the file or None, --set options, the exact stderr line after "nsbswr-cosim: ")
BAD_KEYS = [
    (("K_theta = 0.19", "K_thta = 0.19"), [],
     "{file}: gains.K_thta: unknown key (did you mean gains.K_theta?)"),
    (("[gains]", "[gainz]\nK_d = 1.0\n\n[gains]"), [],
     "{file}: gainz: unknown key (did you mean gains?)"),
    (None, ["nosuch.key=1"], "--set nosuch.key=1: nosuch: unknown key (the keys of the file "
     "are avoidance, disturbance, expected, failsafe, gains, lanes, monitor, obstacles, risk, "
     "road, scenario, start, sumo, uncertainty, vehicle, waypoints)"),
    (None, ["gains.K_thta=0.3"],
     "--set gains.K_thta=0.3: gains.K_thta: unknown key (did you mean gains.K_theta?)"),
    (None, ["duration=400"],
     "--set duration=400: duration: unknown key (did you mean scenario.duration?)"),
    (None, ["gains.K_theta=abc"],
     "--set gains.K_theta=abc: gains.K_theta: expected a number, got 'abc'"),
]


@pytest.mark.parametrize("edit,sets,message", BAD_KEYS)
def test_unknown_and_bad_keys_are_one_line_exit_2(copy, tmp_path, capsys, edit, sets,
                                                  message) -> None:
    if edit:
        _edit(copy, *edit)
    out = tmp_path / "out"
    rc, err = run([str(copy), "--no-sumo", "--out", str(out),
                   *[a for s in sets for a in ("--set", s)]], capsys)
    assert rc == 2
    assert err == "nsbswr-cosim: " + message.format(file=copy / "scenario.toml")
    assert not out.exists()


def test_a_failed_run_exits_1_with_its_own_reason(copy, tmp_path, capsys) -> None:
    """P5 moved 190 m off the road: the ego stands still for want of a verified segment;
    that is its own stop reason, and run fails it as batch does."""
    _edit(copy, 'name = "P5", x = 29.59, y = 7.591', 'name = "P5", x = 29.59, y = 200.0')
    rc, err = run([str(copy), "--no-sumo", "--out", str(tmp_path / "o")], capsys)
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert rc == 1 and s["stop_reason"] == "unverified"
    assert "the segment to waypoint 3 (P4) is not verified" in s["error"]
    assert err.splitlines()[-1].startswith(
        "nsbswr-cosim run: FAIL: stopped by unverified (standing still for 10 s")
    assert err.splitlines()[-1].endswith("expected 12 waypoints, reached 3")


def test_a_run_owns_its_folder(tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert run([str(TWO_BENDS)], capsys)[0] == 0
    assert run([str(TWO_BENDS), "--no-sumo"], capsys)[0] == 0
    sumo_dir, plain = tmp_path / "runs/two_bends/sumo/1", tmp_path / "runs/two_bends/no-sumo/1"
    assert (sumo_dir / "sumo.log").exists() and not (plain / "sumo.log").exists()
    (plain / "plots" / "stale.png").write_text("from an earlier run")
    assert run([str(TWO_BENDS), "--no-sumo"], capsys)[0] == 0  # the default folder: replaced
    assert not (plain / "plots" / "stale.png").exists()
    rc, err = run([str(TWO_BENDS), "--no-sumo", "--out", str(plain)], capsys)
    assert rc == 2 and err == (f"nsbswr-cosim run: --out {plain}: holds an earlier run (add "
                               "--overwrite to replace it, or choose a new folder)")
    (plain / "plots" / "stale.png").write_text("from an earlier run")
    assert run([str(TWO_BENDS), "--no-sumo", "--out", str(plain), "--overwrite"], capsys)[0] == 0
    assert not (plain / "plots" / "stale.png").exists()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("not a run")
    rc, err = run([str(TWO_BENDS), "--no-sumo", "--out", str(mine), "--overwrite"], capsys)
    assert rc == 2 and err == (f"nsbswr-cosim run: --out {mine}: not empty and not a run "
                               "folder (choose a new or empty folder)")
    assert (mine / "notes.txt").exists()


def test_unwritable_output_and_no_display_are_one_line_exit_2(tmp_path, capsys,
                                                              monkeypatch) -> None:
    afile = tmp_path / "afile"
    afile.write_text("")
    rc, err = run([str(TWO_BENDS), "--no-sumo", "--out", str(afile / "run")], capsys)
    assert rc == 2 and err.startswith(f"nsbswr-cosim run: --out {afile / 'run'}: cannot be "
                                      "written") and len(err.splitlines()) == 1
    rc, err = run([str(TWO_BENDS), "--no-sumo", "--out", str(afile)], capsys)
    assert rc == 2 and err == f"nsbswr-cosim run: --out {afile}: exists and is not a folder"
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    rc, err = run([str(TWO_BENDS), "--gui", "--out", str(tmp_path / "g")], capsys)
    assert rc == 2 and err == ("nsbswr-cosim run: --gui needs a display (DISPLAY is not set): "
                               "run without --gui, or from a desktop session")
    assert not (tmp_path / "g").exists()


def test_no_sumo_needs_no_sumo_files_and_the_summary_names_the_copy(copy, tmp_path,
                                                                    capsys) -> None:
    for f in list(copy.glob("*.sumocfg")) + list(copy.glob("*.net.xml")):
        f.unlink()
    rc, err = run([str(copy), "--no-sumo", "--out", str(tmp_path / "o")], capsys)
    assert rc == 0, err
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["extra"]["scenario_file"] == str(copy / "scenario.toml")
    rc, err = run([str(copy), "--out", str(tmp_path / "s")], capsys)  # with SUMO it needs them
    assert rc == 2 and "sumo.config" in err and "not found" in err


def test_every_option_has_help_text() -> None:
    """Every argument of every command says what it is in --help."""
    import argparse

    sub = next(a for a in cli.build_parser()._actions
               if isinstance(a, argparse._SubParsersAction))
    missing = [f"{name} {a.option_strings or a.dest}" for name, sp in sub.choices.items()
               for a in sp._actions
               if not a.help and not isinstance(a, argparse._HelpAction)]
    assert len(sub.choices) >= 11 and missing == []


def test_info_is_readable_and_names_the_versions(capsys) -> None:
    assert cli.main(["info"]) == 0
    out = capsys.readouterr().out
    assert "eclipse-sumo 1.28.0" in out and "fmpy 0.3.32" in out
    assert "NSbSWR-fmi3.fmu: FMI 3.0" in out
    assert cli.main(["info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["versions"]["libsumo"] == "1.28.0" and info["junction_box_vertices"] == 32


def test_build_net_never_writes_into_the_installed_package(tmp_path, monkeypatch,
                                                           capsys) -> None:
    """An id that resolves to the copy installed with the package is refused (exit 2, one
    line naming what to do); a copy of the folder is rebuilt."""
    from importlib import resources

    installed = Path(str(resources.files("nsbswr_cosim"))) / "sumo_nets" / "two_bends"
    monkeypatch.chdir(tmp_path)  # no ./sumo_nets here: the id resolves to the package's
    before = (installed / "two_bends.net.xml").read_bytes()
    assert cli.main(["build-net", "two_bends"]) == 2
    assert "copy the folder" in capsys.readouterr().err
    assert (installed / "two_bends.net.xml").read_bytes() == before
    mine = tmp_path / "copy" / "two_bends"  # a scenario's folder is named after its id
    shutil.copytree(installed, mine)
    assert cli.main(["build-net", str(mine)]) == 0
    assert (mine / "two_bends.net.xml").is_file()


def test_the_run_help_example_passes(tmp_path, capsys) -> None:
    """The --set example of `run --help` ends as its text implies: the run passes."""
    import re
    import shlex

    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    example = re.search(r"e\.g\. --set ('[^']+'|\S+)", text).group(1)
    assert cli.main(["run", "two_bends", "--no-sumo", "--no-progress", "--out",
                     str(tmp_path / "r"), "--set", *shlex.split(example)]) == 0
