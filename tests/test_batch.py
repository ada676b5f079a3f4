"""Regression batches (nsbswr_cosim.batch): real runs in worker processes, judged against
each scenario's [expected] table, with a results table written row by row, JUnit XML that
CI can read, resume, and the Dask path on a real LocalCluster."""

from __future__ import annotations

import shutil
from pathlib import Path
from xml.etree import ElementTree as ET

import pandas as pd
import pytest
from conftest import REPO

from nsbswr_cosim import batch, cli


def broken_copy(tmp_path: Path) -> Path:
    """lane_blocked with an expectation it cannot meet (99 waypoints)."""
    dst = tmp_path / "lane_blocked_wrong"
    shutil.copytree(REPO / "sumo_nets" / "lane_blocked", dst)
    f = dst / "scenario.toml"
    f.write_text(f.read_text().replace("waypoints_reached = 13", "waypoints_reached = 99"))
    return dst


def test_seeds_parse() -> None:
    assert batch.parse_seeds("1-3,7") == [1, 2, 3, 7]
    assert batch.parse_seeds("5") == [5]
    for bad in ("", "3-1", "x"):
        with pytest.raises(ValueError):
            batch.parse_seeds(bad)


def test_local_batch_judges_runs_and_writes_table_and_junit(tmp_path: Path) -> None:
    wrong = broken_copy(tmp_path)
    good = str(REPO / "sumo_nets" / "lane_blocked")
    tasks = [batch.Task(s, seed, sumo=False) for s in (good, str(wrong)) for seed in (1, 2)]
    out = tmp_path / "out"
    res = batch.run_batch(tasks, out, workers=2)
    assert [(o.scenario, o.seed) for o in res] == [
        ("lane_blocked", 1), ("lane_blocked", 2), ("lane_blocked_wrong", 1),
        ("lane_blocked_wrong", 2)]
    assert [o.passed for o in res] == [True, True, False, False]
    assert all(o.switches == 13 and o.stop_reason == "done" for o in res)
    assert res[2].failure == "expected 99 waypoints, reached 13"
    assert (out / "lane_blocked" / "1" / "steps.parquet").is_file()
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 4 and table.passed.sum() == 2
    assert pd.read_parquet(out / "results.parquet").equals(
        pd.DataFrame([o.__dict__ for o in res], columns=batch.COLUMNS))
    suite = ET.parse(out / "junit.xml").getroot()
    assert suite.tag == "testsuite" and suite.get("tests") == "4" and suite.get("failures") == "2"
    fails = [c for c in suite.iter("testcase") if c.find("failure") is not None]
    assert {c.get("classname") for c in fails} == {"lane_blocked_wrong"}
    assert "99 waypoints" in fails[0].find("failure").get("message")
    page = (out / "report.html").read_text()  # the table as a page, each run linked
    assert "2 of 4 runs passed" in page and page.count('<tr class="fail">') == 2
    assert 'href="lane_blocked/1"' in page and "expected 99 waypoints, reached 13" in page


def test_resume_runs_only_what_is_missing(tmp_path: Path) -> None:
    good = str(REPO / "sumo_nets" / "lane_blocked")
    tasks = [batch.Task(good, seed, sumo=False) for seed in (1, 2)]
    out = tmp_path / "out"
    first = batch.run_batch(tasks, out, workers=1)
    (out / "lane_blocked" / "2" / "summary.json").unlink()
    again = batch.run_batch(tasks, out, workers=1, resume=True)
    assert [o.resumed for o in again] == [True, False]
    assert [o.passed for o in again] == [True, True]
    assert again[0].wall_time == first[0].wall_time  # judged from the summary, not re-run


def test_a_run_that_fails_is_a_failed_row_not_a_failed_batch(tmp_path: Path) -> None:
    """The net file disappears after the batch was set up: that run fails naming the file,
    the other runs, and the batch goes on and reports it."""
    folder = tmp_path / "two_bends"
    shutil.copytree(REPO / "sumo_nets" / "two_bends", folder)
    tasks = [batch.Task(str(folder), 1), batch.Task(str(REPO / "sumo_nets" / "lane_blocked"), 1,
                                                    sumo=False)]
    (folder / "two_bends.net.xml").unlink()
    res = batch.run_batch(tasks, tmp_path / "out", workers=2)
    assert not res[0].passed and res[0].stop_reason == "error"
    assert "two_bends.net.xml" in res[0].failure and "not found" in res[0].failure
    assert res[1].passed


def test_cli_batch_exit_code_and_bad_input(tmp_path: Path, capsys) -> None:
    wrong = broken_copy(tmp_path)
    assert cli.main(["batch", str(wrong), "--no-sumo", "--no-progress",
                     "--out", str(tmp_path / "o")]) == 1
    assert "0/1 runs passed" in capsys.readouterr().out
    assert cli.main(["batch", "lane_blocked", "--seeds", "3-1", "--out",
                     str(tmp_path / "o2")]) == 2
    assert "--seeds" in capsys.readouterr().err
    assert cli.main(["batch", "no_such_scenario", "--out", str(tmp_path / "o3")]) == 2


def test_dask_local_cluster_runs_the_batch(tmp_path: Path) -> None:
    """The same batch on a real Dask LocalCluster (two worker processes, one thread each)."""
    good = str(REPO / "sumo_nets" / "lane_blocked")
    tasks = [batch.Task(good, seed) for seed in (1, 2)]  # with SUMO, one per worker process
    res = batch.run_batch(tasks, tmp_path / "out", workers=2, scheduler="local")
    assert [o.passed for o in res] == [True, True]
    assert {o.world for o in res} == {"sumo"}


def test_a_baseline_catches_a_changed_gain(tmp_path, capsys) -> None:
    """--save-baseline, then the same batch against it passes; with K_theta changed on
    purpose every run fails, and its JUnit case says what changed and by how much."""
    two_bends = str(Path(__file__).resolve().parents[1] / "sumo_nets" / "two_bends")
    base = tmp_path / "base.parquet"
    common = ["batch", two_bends, "--seeds", "1-2", "--no-sumo", "--no-progress"]
    assert cli.main([*common, "--out", str(tmp_path / "a"), "--save-baseline", str(base)]) == 0
    assert cli.main([*common, "--out", str(tmp_path / "b"), "--baseline", str(base)]) == 0
    rc = cli.main([*common, "--out", str(tmp_path / "c"), "--baseline", str(tmp_path / "a"),
                   "--set", "gains.K_theta=0.17"])
    assert rc == 1
    msgs = [f.get("message") for f in ET.parse(tmp_path / "c" / "junit.xml").iter("failure")]
    assert len(msgs) == 2 and all(m.startswith("baseline: finish_time 12.6 -> ") and
                                  "(tolerance 0.05 s)" in m for m in msgs), msgs
    assert not any(r["passed"] for r in batch.read_results(tmp_path / "c"))
    page = (tmp_path / "c" / "report.html").read_text()
    assert "0 of 2 runs passed, judged against a baseline as well" in page
    assert "baseline: finish_time 12.6 -&gt; " in page
    out = capsys.readouterr().out
    assert "compared with the baseline" in out and "without a baseline row" not in out
