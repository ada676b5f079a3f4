"""Scenario regression batches: many (scenario, seed) runs of the co-simulation.

Each run goes to its own worker process (libsumo runs one simulation per process, and a
crash of one run must not take the others with it): a local process pool by default, or a
Dask cluster when one machine is not enough (``scheduler``: a scheduler address, or
``"local"`` for a Dask LocalCluster on this machine). Every finished run is judged against
its scenario's ``[expected]`` table and appended to ``results.csv`` as it completes (so an
interrupted batch keeps its rows); at the end ``results.parquet``, ``report.html`` (the
table as a page) and ``junit.xml`` (one test case per run, for CI) are written. With
``resume`` a run whose ``summary.json`` is already in the output folder is judged from it
instead of being run again.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, fields, replace
from multiprocessing import get_context
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from . import loader, scenario
from .master.verdict import judge


@dataclass(frozen=True)
class Task:
    """One run: a scenario (id or path), a disturbance seed, SUMO or the scenario world,
    ``--set``-style overrides applied to the scenario and a label naming them (the run's
    folder is <out>/<scenario id>[/<label>]/<seed>)."""

    scenario: str
    seed: int
    sumo: bool = True
    overrides: tuple[str, ...] = ()
    label: str = ""
    timeout: float | None = None  # s of wall time: the run ends wall_timeout past it
    sumo_driver: bool = False  # also drive the route with SUMO's own driver (the yardstick)


@dataclass
class Outcome:
    """One row of the results table: what the run did and whether it passed."""

    scenario: str
    seed: int
    passed: bool
    failure: str  # why it failed ("" when it passed)
    stop_reason: str
    switches: int
    waypoints: int
    expected_waypoints: int  # -1: not checked
    finish_time: float  # NaN when the mission was not completed
    sim_time: float
    wall_time: float
    collisions: int
    min_road_clearance: float
    min_obstacle_clearance: float
    unmitigated: int
    world: str
    resumed: bool
    out_dir: str
    label: str = ""
    sumo_collisions: int = 0  # <collision> elements of SUMO's own output naming the ego
    exact_collisions: int = 0  # of those, where the exact rotated footprints overlap
    contacts: int = 0  # samples' contacts of the exact footprints (the run's own judge)
    stopped_in_junction_s: float = 0.0  # s standing with the footprint in a route junction
    # SUMO's own driver on the same route (batch --sumo-driver, stress): its outcome, and
    # the ego's beside it; the ego's finish time over the driver's when both are done
    driver_stop_reason: str = ""
    driver_finish_time: float = float("nan")
    driver_contacts: int = 0
    versus: str = ""
    time_ratio: float = float("nan")
    # how smoothly each drove: time standing [s], acceleration sign changes, peak jerk
    time_stopped_s: float = float("nan")
    accel_sign_changes: int = -1
    peak_jerk: float = float("nan")  # m/s^3
    driver_time_stopped_s: float = float("nan")
    driver_accel_sign_changes: int = -1
    driver_peak_jerk: float = float("nan")
    max_braking: float = 0.0  # m/s^2, the plant's hardest
    failsafe_samples: int = 0
    emergency_samples: int = 0
    predicted_intersections: int = 0
    gain_changes: int = 0


def _outcome(task: Task, scn: scenario.Scenario, summary: dict[str, Any], out: Path,
             resumed: bool) -> Outcome:
    from .sumo.collisions import ego_collisions, exact_overlaps

    extra = summary.get("extra", {})
    failure = judge(scn, summary)
    nan = float("nan")
    sumo_coll = ego_collisions(out, scn.sumo.ego) if scn.sumo is not None else 0
    v = scn.vehicle
    exact = (exact_overlaps(out, v.length, v.width, v.rear_overhang, scn.sumo.ego)
             if sumo_coll else 0)
    if sumo_coll and not extra.get("collisions", 0):
        failure = "; ".join(x for x in (failure, f"{sumo_coll} collision(s) in SUMO's "
                                        "collision output") if x)
    return Outcome(
        scenario=scn.id, seed=task.seed, passed=not failure, failure=failure,
        stop_reason=summary["stop_reason"], switches=int(summary["switches"]),
        waypoints=int(summary["waypoints"]),
        expected_waypoints=-1 if scn.expected.waypoints_reached is None
        else int(scn.expected.waypoints_reached),
        finish_time=nan if summary.get("finish_time") is None else float(summary["finish_time"]),
        sim_time=float(summary["sim_time"]), wall_time=float(summary["wall_time"]),
        collisions=int(extra.get("collisions", 0)),
        min_road_clearance=float(extra.get("min_road_clearance", nan)),
        min_obstacle_clearance=float(extra.get("min_obstacle_clearance", nan)),
        unmitigated=int(extra.get("unmitigated", 0)), world=str(extra.get("world", "")),
        resumed=resumed, out_dir=str(out), label=task.label, sumo_collisions=sumo_coll,
        exact_collisions=exact, contacts=int(extra.get("contacts", 0)),
        stopped_in_junction_s=float(extra.get("stopped_in_junction_s", 0.0)),
        time_stopped_s=float(extra.get("time_stopped_s", nan)),
        accel_sign_changes=int(extra.get("accel_sign_changes", -1)),
        peak_jerk=float(extra.get("peak_jerk", nan)),
        **_driver_fields(summary, out),
        max_braking=float(extra.get("max_braking", 0.0)),
        failsafe_samples=int(extra.get("failsafe_samples", 0)),
        emergency_samples=int(extra.get("emergency_samples", 0)),
        predicted_intersections=int(extra.get("predicted_intersections", 0)),
        gain_changes=int(extra.get("gain_changes", 0)))


def _driver_fields(summary: dict[str, Any], out: Path) -> dict[str, Any]:
    """The results' columns of SUMO's driver beside the run (none when it was not driven)."""
    from .master import sumo_driver

    d = sumo_driver.read(out)
    if d is None:
        return {}
    done = summary["stop_reason"] == "done"
    both = done and d.stop_reason == "done" and d.finish_time
    return {"driver_stop_reason": d.stop_reason, "driver_time_stopped_s": d.time_stopped,
            "driver_accel_sign_changes": d.accel_sign_changes, "driver_peak_jerk": d.peak_jerk,
            "driver_finish_time": float("nan") if d.finish_time is None else d.finish_time,
            "driver_contacts": d.contacts, "versus": sumo_driver.versus(done, d),
            "time_ratio": summary["finish_time"] / d.finish_time if both else float("nan")}


def run_dir(out_root: Path, task: Task) -> Path:
    """Where a task writes its run: <out_root>/<scenario id>[/<label>]/<seed>."""
    try:
        sid = scenario.resolve(task.scenario).parent.name
    except scenario.ScenarioError:
        sid = Path(task.scenario).name  # the run reports the error
    base = Path(out_root) / sid
    return (base / task.label if task.label else base) / str(task.seed)


def run_task(task: Task, out_root: str) -> dict[str, Any]:
    """Run one task (in a worker process) and return its outcome as a dict. A failure of the
    run itself (an exception) becomes a failed outcome with the traceback's last line."""
    from . import cosim

    t0 = time.perf_counter()
    out = run_dir(Path(out_root), task)
    try:
        scn = loader.load(task.scenario, list(task.overrides))
        cosim.run(scn, out, seed=task.seed, progress=False, sumo=task.sumo,
                  wall_budget=task.timeout)
        if task.sumo_driver and task.sumo:
            from .master import sumo_driver

            sumo_driver.drive(scn, task.seed, out)
        cosim.freeze_long_lived()  # once per worker: the libraries are loaded now
        summary = json.loads((out / "summary.json").read_text())
        return asdict(_outcome(task, scn, summary, out, resumed=False))
    except Exception as exc:  # noqa: BLE001  (any failure of one run is that run's result)
        return _error_row(task, out, exc, time.perf_counter() - t0)


def _error_row(task: Task, out: Path, exc: BaseException, wall: float) -> dict[str, Any]:
    """The row of a run that raised, or whose worker process died."""
    last = traceback.format_exception_only(type(exc), exc)[-1].strip()
    return asdict(Outcome(
        scenario=out.parent.name, seed=task.seed, passed=False, failure=f"error: {last}",
        stop_reason="error", switches=0, waypoints=0, expected_waypoints=-1,
        finish_time=float("nan"), sim_time=0.0, wall_time=wall, collisions=0,
        min_road_clearance=float("nan"), min_obstacle_clearance=float("nan"), unmitigated=0,
        world="", resumed=False, out_dir=str(out), label=task.label))


def _resumed(task: Task, out_root: Path) -> dict[str, Any] | None:
    out = run_dir(out_root, task)
    f = out / "summary.json"
    if not f.is_file():
        return None
    try:
        summary = json.loads(f.read_text())
        scn = loader.load(task.scenario, list(task.overrides))
        if not complete(out, summary):
            return None  # its logs are not the ones it describes: run it again
        if task.sumo_driver and task.sumo and not (out / "sumo_driver.json").is_file():
            return None  # SUMO's driver was asked for and has not driven: run it again
    except (OSError, ValueError, KeyError, scenario.ScenarioError):
        return None  # unreadable: run it again
    return asdict(_outcome(task, scn, summary, out, resumed=True))


def complete(run: Path, summary: dict[str, Any]) -> bool:
    """Whether a run folder holds the finished run its summary describes: every log the
    summary lists is there with the same rows and SHA-256 (a summary from before the
    digests, or beside logs that were cut short or rewritten, is not)."""
    from .logs import file_digest

    logs = summary.get("logs")
    if not isinstance(logs, dict) or "steps.csv" not in logs:
        return False
    return all((run / name).is_file() and file_digest(run / name) == want
               for name, want in logs.items())


COLUMNS = [f.name for f in fields(Outcome)]


class _Table:
    """results.csv, a row appended (and flushed) as each run completes."""

    def __init__(self, path: Path):
        self.f = open(path, "w", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=COLUMNS)
        self.w.writeheader()

    def add(self, row: dict[str, Any]) -> None:
        self.w.writerow(row)
        self.f.flush()

    def close(self) -> None:
        self.f.close()


def _worker_main(conn: Connection, out_root: str) -> None:
    """A local batch worker: runs the tasks it is sent, one at a time, until it gets None.
    It lives across runs, so the FMUs and SUMO's libraries load once per worker."""
    while True:
        task = conn.recv()
        if task is None:
            return
        conn.send(run_task(task, out_root))


@dataclass
class _Worker:
    proc: Any  # a multiprocessing Process
    conn: Connection
    task: Task | None = None
    started: float = 0.0


def _died(task: Task, out_root: Path, cause: str, reason: str, wall: float) -> dict[str, Any]:
    """The row of a run whose worker died (or was stopped over its time budget)."""
    row = _error_row(task, run_dir(out_root, task), RuntimeError(cause), wall)
    row["stop_reason"], row["failure"] = reason, cause
    return row


KILL_GRACE = 1.5  # a run this far over its --timeout (plus 10 s) is killed with its worker


def _local(tasks: list[Task], out_root: Path, workers: int) -> Iterable[dict[str, Any]]:
    """Run the tasks on ``workers`` local processes (spawned: each starts clean, with no
    inherited libsumo, FMU or BLAS state). A worker that dies (killed, a segfault in a
    native library, out of memory) fails only the run it had, with the signal or exit code
    as its cause, and is replaced. A run ends itself at its task's ``timeout``
    (``wall_timeout``); one still going well past it (stuck in a native call) is killed with
    its worker."""
    ctx = get_context("spawn")
    queue = list(tasks)

    def start() -> _Worker:
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker_main, args=(child, str(out_root)), daemon=True)
        proc.start()
        child.close()
        return _Worker(proc, parent)

    pool = [start() for _ in range(min(workers, len(queue)))]
    try:
        while queue or any(w.task for w in pool):
            for w in pool:
                if w.task is None and queue:
                    w.task, w.started = queue.pop(0), time.monotonic()
                    w.conn.send(w.task)
            busy = [w for w in pool if w.task is not None]
            wait([x for w in busy for x in (w.conn, w.proc.sentinel)], timeout=1.0)
            for i, w in enumerate(pool):
                if w.task is None:
                    continue
                row = None
                if w.conn.poll():
                    try:
                        row = w.conn.recv()
                    except (EOFError, OSError):
                        row = None
                if row is not None:
                    w.task = None
                    yield row
                    continue
                wall = time.monotonic() - w.started
                if not w.proc.is_alive():
                    w.proc.join()
                    code = w.proc.exitcode
                    cause = (f"worker killed by {signal.Signals(-code).name}" if code and code < 0
                             else f"worker exited with code {code}")
                    yield _died(w.task, out_root, cause, "killed", wall)
                elif (budget := w.task.timeout) is not None and wall > KILL_GRACE * budget + 10.0:
                    # the run ends itself at its budget; one stuck in a native call is killed
                    w.proc.kill()
                    w.proc.join()
                    yield _died(w.task, out_root, f"over its time budget of {budget:g} s "
                                "(--timeout) and not ending: killed", "wall_timeout", wall)
                else:
                    continue
                w.conn.close()
                pool[i] = start()  # the remaining runs go on
    finally:
        for w in pool:
            with contextlib.suppress(OSError, ValueError):
                w.conn.send(None)
        for w in pool:
            w.proc.join(timeout=5)
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join()


SCHEDULER_FILE_WAIT = 60.0  # s: how long a scheduler file may take to appear


def _address(scheduler: str) -> str:
    """A scheduler's address as given, or the one in a scheduler file (``dask scheduler
    --scheduler-file F`` writes it once the scheduler is up: it is waited for)."""
    if not scheduler.endswith(".json"):
        return scheduler
    path, t0 = Path(scheduler), time.monotonic()
    while True:
        try:
            return str(json.loads(path.read_text())["address"])
        except (OSError, ValueError, KeyError) as exc:  # not there yet, or half-written
            if time.monotonic() - t0 > SCHEDULER_FILE_WAIT:
                raise RuntimeError(f"--scheduler {scheduler}: no scheduler address in it "
                                   f"after {SCHEDULER_FILE_WAIT:g} s ({exc})") from None
            time.sleep(0.2)


def _dask(tasks: list[Task], out_root: Path, workers: int, scheduler: str
          ) -> Iterable[dict[str, Any]]:
    """The tasks on Dask: a LocalCluster here (``local``) or the scheduler at an address.
    Scenarios travel to the workers and run folders come back (:mod:`.cluster`): the
    workers need the package installed, nothing else."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise RuntimeError("scheduler given but dask.distributed is not installed "
                           "(pip install 'nsbswr-cosim[dask]')") from None
    from .cluster import run_on

    cluster = None
    if scheduler == "local":
        # one thread per worker process: a worker runs one simulation at a time
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(_address(scheduler), timeout=30)
        except OSError as exc:
            raise RuntimeError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    try:
        yield from run_on(client, tasks, out_root, run_task, run_dir,
                          lambda t, out, exc: _error_row(t, out, exc, 0.0))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_batch(tasks: list[Task], out_root: Path, workers: int | None = None,
              scheduler: str | None = None, resume: bool = False,
              on_result: Callable[[dict[str, Any]], None] | None = None,
              timeout: float | None = None,
              baseline: list[dict[str, Any]] | None = None) -> list[Outcome]:
    """Run the tasks and write results.csv, results.parquet and junit.xml in out_root.
    Returns the outcomes in task order."""
    out_root = Path(out_root)
    out_root.mkdir(parents=True, exist_ok=True)
    workers = workers or max(1, min(len(tasks), os.cpu_count() or 1))
    if timeout is not None:  # every run ends itself at its budget, locally and on Dask
        tasks = [replace(t, timeout=timeout) for t in tasks]
    rows: dict[Task, dict[str, Any]] = {}
    table = _Table(out_root / "results.csv")
    try:
        pending = []
        for t in tasks:
            row = _resumed(t, out_root) if resume else None
            if row is None:
                pending.append(t)
            else:
                rows[t] = row
                table.add(row)
                if on_result:
                    on_result(row)
        by_dir = {str(run_dir(out_root, t)): t for t in pending}
        stream = (_dask(pending, out_root, workers, scheduler) if scheduler
                  else _local(pending, out_root, workers)) if pending else iter(())
        for row in stream:
            t = by_dir[row["out_dir"]]
            rows[t] = row
            table.add(row)
            if on_result:
                on_result(row)
    finally:
        table.close()
    outcomes = [Outcome(**rows[t]) for t in tasks if t in rows]
    if baseline is not None:
        outcomes = compare_baseline(outcomes, baseline)
        _rewrite_csv(outcomes, out_root / "results.csv")
    _write_parquet(outcomes, out_root / "results.parquet")
    write_junit(outcomes, out_root / "junit.xml")
    from .report import batch_page

    batch_page.write([asdict(o) for o in outcomes], out_root, baseline is not None)
    return outcomes


def read_results(path: Path) -> list[dict[str, Any]]:
    """A batch's results table, a dict per row in task order: its folder (results.parquet),
    or a results .parquet or .csv file."""
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        path = path / "results.parquet"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no results table (give a batch's --out folder or "
                                "its results.parquet / results.csv)")
    df = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(
        path, keep_default_na=False, na_values=["nan", "NaN", ""],
        dtype={"label": str, "failure": str, "world": str})
    return df.to_dict("records")


# What a baseline comparison checks, with its tolerance (None: equal).
BASELINE_FIELDS: tuple[tuple[str, float | None, str], ...] = (
    ("stop_reason", None, ""), ("switches", None, ""), ("collisions", None, ""),
    ("sumo_collisions", None, ""), ("finish_time", 0.05, "s"),
    ("min_road_clearance", 0.01, "m"), ("min_obstacle_clearance", 0.01, "m"),
    ("predicted_intersections", None, ""), ("unmitigated", None, ""),
    ("gain_changes", None, ""))


def _key(row: Any) -> tuple[str, str, int]:
    get = row.get if isinstance(row, dict) else (lambda k: getattr(row, k))
    label = get("label")
    return str(get("scenario")), "" if label is None or label != label else str(label), \
        int(get("seed"))


def without_baseline(outcomes: list[Outcome], baseline: list[dict[str, Any]]) -> int:
    """How many outcomes have no baseline row (same scenario, label and seed)."""
    keys = {_key(r) for r in baseline}
    return sum(_key(o) not in keys for o in outcomes)


def compare_baseline(outcomes: list[Outcome], baseline: list[dict[str, Any]]
                     ) -> list[Outcome]:
    """Each outcome against its baseline row (same scenario, label and seed): a changed
    field beyond its tolerance (BASELINE_FIELDS) fails the run, and its failure says what
    changed ("baseline: finish_time 12.6 -> 13.1 (tolerance 0.05 s)"). An outcome without
    a row is not compared (:func:`without_baseline` counts them)."""
    base = {_key(r): r for r in baseline}
    out = []
    for o in outcomes:
        b = base.get(_key(o))
        if b is None:
            out.append(o)
            continue
        changed = []
        for name, tol, unit in BASELINE_FIELDS:
            if name not in b:
                continue
            new, old = getattr(o, name), b[name]
            if tol is None:
                same = str(new) == str(old) if name == "stop_reason" else int(new) == int(old)
            else:
                both_nan = new != new and old != old
                same = both_nan or (new == new and old == old and abs(new - old) <= tol)
            if not same:
                changed.append(f"{name} {old} -> {new}"
                               + (f" (tolerance {tol:g} {unit})" if tol is not None else ""))
        if changed:
            why = "baseline: " + "; ".join(changed)
            o = replace(o, passed=False, failure="; ".join(x for x in (o.failure, why) if x))
        out.append(o)
    return out


def save_baseline(outcomes: list[Outcome], path: Path) -> Path:
    """A baseline for later batches: the results table as Parquet (or CSV by suffix)."""
    import pandas as pd

    df = pd.DataFrame([asdict(o) for o in outcomes], columns=COLUMNS)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".csv":
        df.to_csv(path, index=False)
    else:
        df.to_parquet(path, index=False)
    return path


def _rewrite_csv(outcomes: list[Outcome], path: Path) -> None:
    """results.csv again, whole, once the baseline has judged the rows."""
    table = _Table(path)
    try:
        for o in outcomes:
            table.add(asdict(o))
    finally:
        table.close()


def _write_parquet(outcomes: list[Outcome], path: Path) -> None:
    import pandas as pd

    pd.DataFrame([asdict(o) for o in outcomes], columns=COLUMNS).to_parquet(path, index=False)


def write_junit(outcomes: list[Outcome], path: Path) -> Path:
    """JUnit XML: one test case per run (class = scenario, name = seed), a failure element
    with the reason for every run that did not pass."""
    failures = sum(not o.passed for o in outcomes)
    suite = ET.Element("testsuite", name="nsbswr-cosim batch", tests=str(len(outcomes)),
                       failures=str(failures), errors="0",
                       time=f"{sum(o.wall_time for o in outcomes):.3f}")
    for o in outcomes:
        name = f"{o.label} seed {o.seed}" if o.label else f"seed {o.seed}"
        case = ET.SubElement(suite, "testcase", classname=o.scenario, name=name,
                             time=f"{o.wall_time:.3f}")
        if not o.passed:
            fail = ET.SubElement(case, "failure", message=o.failure)
            fail.text = f"{o.scenario} seed {o.seed}: {o.failure} (outputs in {o.out_dir})"
        ET.SubElement(case, "system-out").text = (
            f"stop {o.stop_reason}, {o.switches}/{o.waypoints} waypoints, "
            f"finish {o.finish_time} s, {o.collisions} collisions, world {o.world}"
            + (", resumed" if o.resumed else ""))
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)
    return path


def parse_seeds(text: str) -> list[int]:
    """Seeds as ``1,2,5`` or ``1-4`` (or both: ``1-3,7``)."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            lo, hi = int(a), int(b)
            if hi < lo:
                raise ValueError(f"seed range {part!r}: the end is before the start")
            seeds.extend(range(lo, hi + 1))
        else:
            seeds.append(int(part))
    if not seeds:
        raise ValueError(f"no seeds in {text!r}")
    return seeds


def all_scenarios() -> list[str]:
    """The scenario folders under ./sumo_nets (else those installed with the package)."""
    from importlib import resources

    for base in (Path("sumo_nets"), Path(str(resources.files("nsbswr_cosim") / "sumo_nets"))):
        found = sorted(str(p.parent) for p in base.glob("*/scenario.toml"))
        if found:
            return found
    return []
