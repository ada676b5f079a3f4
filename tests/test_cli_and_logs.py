"""The command line, the run outputs, and what survives a failure half-way."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import tomllib
from conftest import REPO

from nsbswr_cosim import cli, cosim, loader, logs, scenario
from nsbswr_cosim.fmu import FMU, FMUError


def test_help_lists_the_commands() -> None:
    out = subprocess.run([sys.executable, "-m", "nsbswr_cosim.cli", "--help"],
                         capture_output=True, text=True, check=True).stdout
    for cmd in ("run", "batch", "reach", "validate", "gain-table", "build-net", "build-fmu",
                "info"):
        assert cmd in out


def test_run_no_sumo_writes_every_output(tmp_path: Path) -> None:
    out = tmp_path / "run"
    rc = cli.main(["run", "--no-sumo", "--no-progress", "--out", str(out),
                   str(REPO / "sumo_nets" / "two_bends")])
    assert rc == 0
    for f in ("steps.parquet", "steps.csv", "schema.json", "summary.json", "fmu.log", "reach.json",
              "effective_config.toml", "plots/trajectory.png", "plots/errors.png"):
        assert (out / f).is_file(), f
    df = pd.read_parquet(out / "steps.parquet")
    csv = pd.read_csv(out / "steps.csv")
    steps = json.loads((out / "summary.json").read_text())["steps"]
    assert len(df) == len(csv) == steps + 1 and 600 < steps < 660
    assert list(df.columns) == [c.name for c in logs.SCHEMA]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "done" and summary["switches"] == 12
    assert "switched from wp[0] to wp[1]" in (out / "fmu.log").read_text()
    eff = tomllib.loads((out / "effective_config.toml").read_text())
    assert eff["gains"]["K_theta"] == 0.19
    assert (out / "plots" / "trajectory.png").stat().st_size > 20_000
    # schema.json describes every output, and exactly what is in it
    schema = {f: [c["name"] for c in cols]
              for f, cols in json.loads((out / "schema.json").read_text()).items()}
    assert schema["steps.csv"] == list(df.columns) == list(csv.columns)
    assert schema["obstacles.csv"] == list(pd.read_csv(out / "obstacles.csv").columns)
    assert all(list(a) == schema["reach.json"]
               for a in json.loads((out / "reach.json").read_text()))
    assert list(summary) == schema["summary.json"]


def test_set_override_reaches_the_fmu(tmp_path: Path, capsys) -> None:
    out = tmp_path / "r"
    rc = cli.main(["run", "--no-sumo", "--no-progress", "--out", str(out), "--set",
                   "gains.K_theta=0.3", "--set", "scenario.duration=2.0",
                   str(REPO / "sumo_nets" / "two_bends")])
    assert rc == 1  # 2 s is too short to reach the waypoints: run judges it as batch does
    assert "FAIL: stopped by timeout; expected 12 waypoints, reached" in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "timeout" and summary["sim_time"] == pytest.approx(2.0)
    eff = tomllib.loads((out / "effective_config.toml").read_text())
    assert eff["gains"]["K_theta"] == 0.3


def test_run_defaults_to_sumo(tmp_path: Path, capsys) -> None:
    out = tmp_path / "s"
    assert cli.main(["run", "--no-progress", "--out", str(out),
                     str(REPO / "sumo_nets" / "two_bends")]) == 0
    assert "two_bends (sumo): done" in capsys.readouterr().out
    assert (out / "sumo.log").is_file()


BROKEN = [
    ('K_theta = 0.19', 'K_theta = -0.19', "gains.K_theta: expected a value > 0.0"),
    ('K_d = 0.1', 'K_d = "fast"', "gains.K_d: expected a number"),
    ('V_T = 5.0', '', "waypoints.V_T: missing number"),
    ('{ name = "P3", x = 17.599, y = 2.011 }', '{ name = "P3", y = 2.011 }',
     "waypoints.points[2].x: missing number"),
    ('{ type = "straight", length = 12.0 }', '{ type = "spiral", length = 12.0 }',
     "road.pieces[0].type: expected 'straight' or 'arc'"),
    ('[0.1, 0.1, 1.0],  # P2|P3', '[0.1, 0.1],  # P2|P3', "uncertainty.periods[2]"),
    ('[scenario]', '[scenario', "not valid TOML"),
    ('pieces = 8 ', 'pieces = 17 ', "monitor.pieces: expected an integer <= 16"),
]


@pytest.mark.parametrize(("old", "new", "message"), BROKEN)
def test_malformed_scenario_names_file_and_key(tmp_path: Path, old: str, new: str,
                                               message: str, capsys) -> None:
    import shutil

    text = (REPO / "sumo_nets" / "two_bends" / "scenario.toml").read_text()
    assert old in text
    shutil.copytree(REPO / "sumo_nets" / "two_bends", tmp_path / "broken")
    bad = tmp_path / "broken" / "scenario.toml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(scenario.ScenarioError) as e:
        loader.load(str(bad))
    assert str(bad) in str(e.value) and message in str(e.value)
    assert cli.main(["run", "--no-sumo", str(bad)]) == 2
    assert message in capsys.readouterr().err


def test_unknown_scenario() -> None:
    with pytest.raises(scenario.ScenarioError, match="no such scenario"):
        loader.load("does_not_exist")


def test_failure_half_way_keeps_the_rows(two_bends, tmp_path: Path, monkeypatch) -> None:
    """An FMU error at step 300 ends the run with reason fmu_error; the 300 rows before it
    (and the one of the failing step) are in both log files and in obstacles.csv, and
    summary.json says why."""
    real = FMU.do_step
    calls = {"n": 0}

    def failing(self: FMU, t: float, h: float) -> None:
        if self.name == "vehicle":
            calls["n"] += 1
            if calls["n"] == 301:
                self.set({"V": 1.0})
                raise FMUError(self.name, "fmi2DoStep", 3, ["injected fault"])
        real(self, t, h)

    monkeypatch.setattr(FMU, "do_step", failing)
    res = cosim.run(two_bends, tmp_path, progress=False)
    assert res.stop_reason == "fmu_error" and "injected fault" in res.error
    df = pd.read_parquet(tmp_path / "steps.parquet")
    assert len(df) == 301 and df.step.iloc[-1] == 300
    assert len(pd.read_csv(tmp_path / "steps.csv")) == 301
    obs = pd.read_csv(tmp_path / "obstacles.csv")  # the parked car at every sample
    assert len(obs) == 301 and obs.step.iloc[-1] == 300 and (obs.id == "obstacle0").all()
    assert json.loads((tmp_path / "summary.json").read_text())["stop_reason"] == "fmu_error"


def test_obstacle_log_keeps_every_digit_and_odd_ids(tmp_path: Path) -> None:
    """obstacles.csv (Arrow's CSV writer): floats read back bit for bit, ids with commas and
    quotes survive, and rows are on disk after each flush, before close."""
    import csv

    vals = [1 / 3, 0.1 + 0.2, 1e-300, 123456.78901234567, -2.5e-7, 16.449290176334042, 7.25,
            -0.0625, 1 / 9, -0.25, 1.75]
    log = logs.ObstacleLog(tmp_path / "obstacles.csv", flush_every=2)
    ids = ["car,1", 'say "hi"', "plain"]
    for k in range(3):
        log.append((k, 0.02 * k, ids[k], *vals, 0.5, 3.7, 0.1, "1.5 2.25;3.0 -4.125", "e_0"))
    rows = list(csv.reader(open(tmp_path / "obstacles.csv", newline="")))
    assert len(rows) == 3  # header + the first flush of 2 rows
    log.close()
    rows = list(csv.reader(open(tmp_path / "obstacles.csv", newline="")))
    assert rows[0] == [n for n, _ in logs.OBSTACLE_COLUMNS] and len(rows) == 4
    for k, r in enumerate(rows[1:]):
        assert int(r[0]) == k and r[2] == ids[k]
        assert [float(v) for v in r[3:14]] == vals and r[-2] == "1.5 2.25;3.0 -4.125"


def test_reach_command_writes_the_segment_plot(tmp_path: Path, capsys) -> None:
    assert cli.main(["reach", "--runs", "20", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Monte Carlo points outside: 0" in out
    assert (tmp_path / "reach_enhanced.png").stat().st_size > 20_000


def test_validate_command_report(tmp_path: Path) -> None:
    """A short validation: zero points outside in both modes, report and figures."""
    assert cli.main(["validate", "--runs", "20", "--no-progress", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "report.json").read_text())
    for mode in ("enhanced", "paper"):
        m = rep["modes"][mode]
        assert m["mc_points_outside"] == 0 and m["adversarial_points_outside"] == 0
        assert m["mc_ekf_points_outside"] is not None
    assert rep["modes"]["enhanced"]["width_ratio"]["50"][0] < 1.05
    for f in ("report.md", "fig7_batch_2d.png", "fig8_x.png", "fig9_y.png", "fig10_theta.png"):
        assert (tmp_path / f).is_file(), f


def test_validate_with_more_generators_is_tighter_at_step_250(tmp_path: Path) -> None:
    """--generators reaches the enhanced mode: with 40 the step-250 widths are within 1.15
    of the inner bound on every axis (20, the default: theta 1.22)."""
    assert cli.main(["validate", "--runs", "5", "--no-ekf", "--no-progress", "--generators",
                     "40", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["segment"]["generators"] == 40
    assert max(rep["modes"]["enhanced"]["width_ratio"]["250"]) <= 1.15


def test_gain_table_command(tmp_path: Path) -> None:
    """The offline table: K_theta -> rotation per segment; rotation 0 at the nominal K_theta
    and with the sign SPEC section 7 gives (raising K_theta turns towards e_theta)."""
    assert cli.main(["gain-table", str(REPO / "sumo_nets" / "two_bends"), "--out", str(tmp_path),
                     "--k-min", "0.19", "--k-max", "1.9", "--n", "10"]) == 0
    df = pd.read_csv(tmp_path / "gain_table.csv")
    assert len(df) == 12 * 10 and set(df.columns) == {"segment", "waypoint", "K_theta",
                                                      "rotation_deg"}
    first = df[df.K_theta == df.K_theta.min()]
    assert (first.rotation_deg.abs() < 1e-9).all()  # the nominal value itself
    assert df.rotation_deg.abs().max() > 5.0
    assert (tmp_path / "gain_table.png").stat().st_size > 20_000


def test_more_obstacles_than_slots_feeds_the_nearest_and_says_so(two_bends,
                                                                   tmp_path: Path) -> None:
    """A world that reports 20 vehicles (the FMU has 16 slots), the far ones first: the
    master feeds the 16 nearest and records one obstacles_truncated event."""
    from nsbswr_cosim.world import Obstacle, ScenarioWorld

    class Crowded(ScenarioWorld):
        def obstacles(self, x: float, y: float) -> list[Obstacle]:
            far = [Obstacle(f"far{i}", 200.0 + 5 * i, 200.0, 0.0, 4.0, 1.8, 0.0)
                   for i in range(4)]
            return far + [Obstacle(f"near{i}", 60.0 + 6 * i, 40.0, 0.0, 4.0, 1.8, 0.0)
                          for i in range(16)]

    obs = Crowded(two_bends).obstacles(0.0, 0.0)
    fed = cosim.nearest_obstacles(obs, 10.0, 10.0)
    assert len(fed) == cosim.NSB_MAX_OBS and all(o.id.startswith("near") for o in fed)
    res = cosim.run(two_bends, tmp_path, progress=False, max_steps=60,
                    world=Crowded(two_bends))
    assert res.stop_reason == "timeout"
    ev = json.loads((tmp_path / "events.json").read_text())
    trunc = [e for e in ev if e["event"] == "obstacles_truncated"]
    assert len(trunc) == 1 and trunc[0]["seen"] == 20 and trunc[0]["slots"] == 16
