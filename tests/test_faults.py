"""Nothing lost under faults: a real run killed, interrupted, or out of disk, and a batch
whose worker is killed; each test asserts what is on disk afterwards."""

from __future__ import annotations

import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from nsbswr_cosim import batch, logs

REPO = Path(__file__).resolve().parents[1]
HANG_GUARD = 900.0  # s: only a hung run gets here, never a slow machine (not a speed bound)


@pytest.fixture()
def standing(tmp_path) -> Path:
    """two_bends with P5 moved off the road and a long patience: the ego stands still
    before P4 for the whole run (thousands of steps of real co-simulation to interrupt)."""
    d = tmp_path / "standing"
    shutil.copytree(REPO / "sumo_nets" / "two_bends", d)
    f = d / "scenario.toml"
    f.write_text(f.read_text().replace('name = "P5", x = 29.59, y = 7.591',
                                       'name = "P5", x = 29.59, y = 200.0')
                 .replace("[scenario]", "[failsafe]\nblocked_after = 1000.0\n\n[scenario]", 1)
                 .replace("duration = 30.0", "duration = 60.0"))
    assert "y = 200.0" in f.read_text() and "duration = 60.0" in f.read_text()
    return d


def _start(scenario: Path, out: Path, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "nsbswr_cosim.cli", "run", str(scenario),
                             "--no-sumo", "--no-progress", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _rows(out: Path) -> int:
    f = out / "steps.csv"
    return f.read_bytes().count(b"\n") - 1 if f.is_file() else -1


def _wait_rows(p: subprocess.Popen, out: Path, n: int) -> None:
    t0 = time.monotonic()
    while _rows(out) < n:
        assert p.poll() is None, p.communicate()
        assert time.monotonic() - t0 < HANG_GUARD, "the run did not get going"
        time.sleep(0.05)


def test_sigkill_leaves_every_row_up_to_the_last_flush(standing, tmp_path) -> None:
    out = tmp_path / "killed"
    p = _start(standing, out)
    _wait_rows(p, out, 1000)
    p.kill()
    p.wait()
    assert not (out / "summary.json").exists()  # not a finished run, and it does not say so
    assert not (out / "steps.parquet").exists()  # no footer-less file posing as a log
    df = logs.read_steps(out)
    assert len(df) >= 1000 and len(df) % 250 == 0  # whole flushes, whole rows
    assert (df["step"].to_numpy() == range(len(df))).all()
    assert str(df["t"].dtype) == "float64" and df["mode"].notna().all()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_and_sigint_end_the_run_whole(standing, tmp_path, sig) -> None:
    out = tmp_path / sig.name
    p = _start(standing, out)
    _wait_rows(p, out, 500)
    p.send_signal(sig)
    _, err = p.communicate(timeout=HANG_GUARD)
    assert p.returncode == 1, err  # judged: it did not get there
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["stop_reason"] == "interrupted" and s["error"].startswith(f"{sig.name} at t = ")
    assert batch.complete(out, s)  # the summary describes exactly the logs beside it
    assert len(logs.read_steps(out)) == s["logs"]["steps.csv"]["rows"] == s["steps"]


def test_a_full_disk_is_io_error_with_whole_rows(standing, tmp_path) -> None:
    """A file size limit (the disk-full path of the OS: EFBIG on the write that would pass
    it; above the FMU binaries fmpy unpacks, below the step log of 3000 samples): the run
    ends io_error, names the error, and keeps whole rows."""
    out = tmp_path / "full"
    limit = 700_000

    def small_disk() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    p = _start(standing, out, preexec_fn=small_disk)
    _, err = p.communicate(timeout=HANG_GUARD)
    assert p.returncode == 1 and "Traceback" not in err, err
    s = json.loads((out / "summary.json").read_text())
    assert s["stop_reason"] == "io_error" and ("File too large" in s["error"]
                                            or "No space left" in s["error"])
    df = logs.read_steps(out)
    assert 0 < len(df) == s["logs"]["steps.csv"]["rows"] and batch.complete(out, s)
    assert (df["step"].to_numpy() == range(len(df))).all()
    assert (out / "steps.csv").stat().st_size <= limit


def test_a_killed_worker_fails_only_its_run_and_resume_completes_it(standing, tmp_path):
    """Six runs on two workers; the worker running the long one is killed mid-run (SIGKILL,
    from outside, as the OOM killer would): that run alone is recorded as killed, with the
    signal, the five others pass; --resume then runs it again, and only it."""
    import threading

    tasks = [batch.Task(str(standing), 1, sumo=False)] + [
        batch.Task(str(REPO / "sumo_nets" / "two_bends"), s, sumo=False) for s in range(1, 6)]
    out = tmp_path / "batch"
    victim = batch.run_dir(out, tasks[0]) / "steps.csv"
    killed: list[int] = []

    def watch() -> None:  # the worker that has the long run's log open, once it has rows
        t0 = time.monotonic()
        while time.monotonic() - t0 < HANG_GUARD and not killed:
            if _rows(victim.parent) >= 500:
                for proc in psutil.Process().children(recursive=True):
                    try:
                        if any(Path(f.path) == victim for f in proc.open_files()):
                            proc.kill()
                            killed.append(proc.pid)
                    except psutil.Error:
                        pass
            time.sleep(0.02)

    watcher = threading.Thread(target=watch)
    watcher.start()
    rows = batch.run_batch(tasks, out, workers=2)
    watcher.join()
    assert killed
    long = rows[0]
    assert long.stop_reason == "killed" and long.failure == "worker killed by SIGKILL"
    assert [r.passed for r in rows[1:]] == [True] * 5
    assert not (batch.run_dir(out, tasks[0]) / "summary.json").exists()
    again = batch.run_batch(tasks, out, workers=2, resume=True)
    assert [r.resumed for r in again] == [False] + [True] * 5
    assert again[0].stop_reason == "timeout"  # this time it ran to its end (60 s)


def test_resume_never_passes_a_run_whose_logs_changed(tmp_path) -> None:
    task = batch.Task(str(REPO / "sumo_nets" / "two_bends"), 1, sumo=False)
    out = tmp_path / "b"
    assert batch.run_batch([task], out)[0].passed
    run = batch.run_dir(out, task)
    csv = run / "steps.csv"
    csv.write_bytes(csv.read_bytes()[: csv.stat().st_size // 2])  # cut short afterwards
    again = batch.run_batch([task], out, resume=True)
    assert not again[0].resumed and again[0].passed  # run again, not taken on its word
    os.remove(run / "obstacles.csv")
    assert not batch.run_batch([task], out, resume=True)[0].resumed


def test_a_run_over_its_time_budget_ends_itself_and_is_recorded(standing, tmp_path) -> None:
    """A task's time budget: the run given one it cannot meet on any machine (an hour of
    simulated standing, re-verified every sample, in 1 s of wall time) ends at its budget
    with its logs whole (wall_timeout); the run beside it has no budget and passes however
    busy the machine is. No bound on how fast anything runs is asserted."""
    tasks = [batch.Task(str(standing), 1, sumo=False, timeout=1.0,
                        overrides=("scenario.duration=3600", "monitor.rerun=1")),
             batch.Task(str(REPO / "sumo_nets" / "two_bends"), 1, sumo=False)]
    rows = batch.run_batch(tasks, tmp_path / "b", workers=2)
    long, short = rows
    assert long.stop_reason == "wall_timeout" and "over its time budget of 1 s" in long.failure
    assert long.sim_time < 3600 and short.passed and short.stop_reason == "done"
    s = json.loads((Path(long.out_dir) / "summary.json").read_text())
    assert batch.complete(Path(long.out_dir), s)
