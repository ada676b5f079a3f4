"""Batches on a real multi-process Dask cluster: a ``dask scheduler`` and a ``dask worker``
with two worker processes, started in their own temporary folders with no access to the
repository's sumo_nets/; the client sends relative scenario names, the scenarios travel,
the run folders come back, and the outcomes are those of the local pool."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nsbswr_cosim import batch, cli

REPO = Path(__file__).resolve().parents[1]
DASK = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The scheduler's address, with 2 worker processes (one thread each) attached."""
    from dask.distributed import Client

    base = tmp_path_factory.mktemp("cluster")
    sched_dir, work_dir = base / "scheduler", base / "workers"
    sched_dir.mkdir()
    work_dir.mkdir()
    info = base / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = [subprocess.Popen([DASK, "scheduler", "--scheduler-file", str(info), "--port", "0",
                               "--no-dashboard"], cwd=sched_dir, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    t0 = time.monotonic()
    while not info.exists():
        assert time.monotonic() - t0 < 600, "the scheduler did not start"  # a hang guard
        time.sleep(0.1)
    procs.append(subprocess.Popen([DASK, "worker", "--scheduler-file", str(info), "--nworkers",
                                   "2", "--nthreads", "1", "--no-dashboard"], cwd=work_dir,
                                  env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    address = json.loads(info.read_text())["address"]
    with Client(address, timeout=300) as c:
        c.wait_for_workers(2, timeout=600)
    yield address
    for p in reversed(procs):
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()


def test_a_batch_on_a_real_cluster_comes_back_whole(cluster, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(REPO)  # relative names, resolved by the client only
    out = tmp_path / "dask"
    args = ["batch", "two_bends", "sumo_nets/straight_parked", "--seeds", "1-2", "--grid",
            "gains.K_theta=0.19,0.25", "--no-progress"]
    assert cli.main([*args, "--scheduler", cluster, "--out", str(out)]) == 1
    rows = batch.read_results(out)
    assert len(rows) == 8
    # the gain matters: two_bends passes at the paper's 0.19 and is blocked at 0.25
    assert {(r["scenario"], r["label"]): r["passed"] for r in rows}[
        ("two_bends", "gains.K_theta=0.19")]
    assert not {(r["scenario"], r["label"]): r["passed"] for r in rows}[
        ("two_bends", "gains.K_theta=0.25")]
    for r in rows:
        run = Path(r["out_dir"])
        assert run.is_relative_to(out) and r["label"] in ("gains.K_theta=0.19",
                                                          "gains.K_theta=0.25")
        summary = json.loads((run / "summary.json").read_text())
        assert batch.complete(run, summary)  # every log came back, whole
        eff = (run / "effective_config.toml").read_text()
        assert f"K_theta = {r['label'].split('=')[1]}" in eff
    local = tmp_path / "local"
    assert cli.main([*args, "--out", str(local)]) == 1
    key = ("scenario", "seed", "label", "stop_reason", "switches", "finish_time",
           "min_obstacle_clearance")

    def outcome(r: dict) -> tuple:
        return tuple(None if r[k] != r[k] else r[k] for k in key)  # NaN: None, comparable

    assert {outcome(r) for r in rows} == {outcome(r) for r in batch.read_results(local)}


def test_a_scenario_naming_a_file_outside_its_folder_cannot_travel(tmp_path, capsys) -> None:
    from nsbswr_cosim.cluster import PackError, pack

    d = tmp_path / "outside"
    shutil.copytree(REPO / "sumo_nets" / "two_bends", d)
    net = next(d.glob("*.net.xml"))
    shutil.move(net, tmp_path / net.name)
    cfg = next(d.glob("*.sumocfg"))
    cfg.write_text(cfg.read_text().replace(f'"{net.name}"', f'"../{net.name}"'))
    with pytest.raises(PackError, match=r"outside its folder: a cluster worker would not have"):
        pack(str(d))
