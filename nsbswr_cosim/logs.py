"""Per-step log: a schema (name, dtype, unit, meaning) and a streaming writer.

Rows go to ``steps.csv`` (flushed every ``flush_every`` rows, whole rows at a time) and to
``steps.parquet`` (one row group per flush, in ``steps.parquet.partial`` until the log is
closed, then renamed: a Parquet file is only readable once its footer is written) while
the run goes on, so a run that fails half-way keeps every row written before the failure
(:meth:`StepLog.close` runs from the master's ``finally``), and a run killed outright keeps
every row of its CSV up to the last flush: :func:`read_steps` opens either.
The schema of every output (``steps.csv``/``.parquet``, ``obstacles.csv``,
``reach.json``, ``events.json``, ``summary.json``: name, type, unit, meaning) is written
once beside them as ``schema.json``. ``obstacles.csv`` (every
obstacle the world reports, per sample) streams the same way (:class:`ObstacleLog`).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import operator
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq


@dataclass(frozen=True)
class Column:
    name: str
    dtype: str  # float64 | int32 | bool | str
    unit: str
    meaning: str


SCHEMA: tuple[Column, ...] = (
    Column("step", "int32", "", "sample index k"),
    Column("t", "float64", "s", "time of sample k"),
    Column("x", "float64", "m", "true pose x (rear-axle midpoint) at t"),
    Column("y", "float64", "m", "true pose y at t"),
    Column("theta", "float64", "rad", "true heading at t"),
    Column("meas_x", "float64", "m", "pose x fed to NSbSWR.fmu"),
    Column("meas_y", "float64", "m", "pose y fed to NSbSWR.fmu"),
    Column("meas_theta", "float64", "rad", "heading fed to NSbSWR.fmu"),
    Column("target", "int32", "", "current target index (count of waypoints when done)"),
    Column("switches", "int32", "", "waypoint switches so far"),
    Column("done", "bool", "", "the last waypoint has been switched"),
    Column("V", "float64", "m/s", "speed command held over [t, t + dt)"),
    Column("gamma", "float64", "rad", "steering command held over [t, t + dt)"),
    Column("V_L", "float64", "", "Lyapunov function w.r.t. the current target"),
    Column("e_d", "float64", "m", "distance to the current target"),
    Column("e_theta", "float64", "rad", "heading error to the current target"),
    Column("e_VT", "float64", "rad", "position-angle error to the current target"),
    Column("steer_saturated", "bool", "", "curvature command clipped at gamma_max"),
    Column("reach_status", "int32", "",
           "last reachability analysis: 0 none, 1 VERIFIED, 2 UNVERIFIED, 3 ERROR"),
    Column("reach_count", "int32", "", "analyses so far (details in reach.json)"),
    Column("K_theta", "float64", "", "K_theta the controller uses (adapted per segment)"),
    Column("gain_changes", "int32", "", "segments run with an adapted K_theta so far"),
    Column("mode", "str", "", "driving mode: nominal, avoid (limit cycle), slow or stop "
           "(speed fallback), failsafe (braking at b_max: the command was not verified "
           "safe), emergency (braking at b_emergency: not even the fail-safe verified)"),
    Column("avoid_dir", "int32", "", "orbit direction while avoiding: +1 counter-clockwise, "
           "-1 clockwise, 0 not avoiding"),
    Column("lane", "int32", "", "the lane the waypoints ahead are in: 0 their own, +1 the "
           "adjacent one on the left, -1 on the right (a verified lane change)"),
    Column("speed_setpoint", "float64", "m/s", "set-point speed in use (0 when stopped)"),
    Column("V_applied", "float64", "m/s", "speed Vehicle.fmu applied over [t - dt, t) (the "
           "command within its acceleration limits)"),
    Column("accel", "float64", "m/s^2", "acceleration Vehicle.fmu applied over [t - dt, t) "
           "(< 0: braking)"),
    Column("failsafe_verified", "bool", "", "the command of sample k was sent with a "
           "verified braking manoeuvre after it (false: the fail-safe or emergency braked)"),
    Column("failsafe_clearance", "float64", "m", "clearance of the command's braking "
           "manoeuvre: when verified, a lower bound of it to the obstacles (1e9: none); when "
           "not, the smallest to obstacles and borders (<= 0: into the margin)"),
    Column("failsafe_kind", "str", "", "what the unverified manoeuvre met: left, right, "
           "obstacle (empty: nothing)"),
    Column("failsafe_obstacle", "int32", "", "obstacle slot it met (-1: none)"),
    Column("prediction", "str", "", "what the last analysis still predicts after the risk "
           "management: an intersection with the left or right border or an obstacle (empty: "
           "nothing, or it was cleared)"),
    Column("prediction_with", "str", "", "the obstacle of that prediction, by the world's id "
           "(empty: a border, or none)"),
    Column("prediction_mitigated", "bool", "", "the last analysis predicted an intersection "
           "and the risk management cleared it (a K_theta or a slower speed verified clear)"),
    Column("n_obstacles", "int32", "", "obstacles fed to NSbSWR.fmu at this sample"),
    Column("nearest_obstacle", "float64", "m", "distance from the ego's rear axle to the "
           "nearest obstacle centre (NaN: none)"),
    Column("collision", "bool", "", "a collision of the ego: its exact footprint overlaps an "
           "obstacle's, or the world (SUMO) reported one"),
    Column("world_time", "float64", "s", "time of the world (SUMO) after its step"),
)

C = Column
# The other outputs of a run, described like the step log's columns (schema.json holds all).
OUTPUT_SCHEMAS: dict[str, tuple[Column, ...]] = {
    "obstacles.csv": (
        C("step", "int32", "", "sample index k"), C("t", "float64", "s", "time of sample k"),
        C("id", "str", "", "the world's id of the obstacle (SUMO's vehicle id)"),
        C("x", "float64", "m", "footprint centre x"), C("y", "float64", "m", "centre y"),
        C("theta", "float64", "rad", "heading"), C("length", "float64", "m", "length"),
        C("width", "float64", "m", "width"),
        C("speed", "float64", "m/s", "speed along its heading (<= 0.1: standing)"),
        C("s_max", "float64", "m", "how far it may go along its path: its stop line, where it "
          "must yield to the ego (0: no bound)"),
        C("kappa_lo", "float64", "1/m", "the least curvature of its predicted path (its "
          "lanes ahead; 0, 0: it keeps its heading)"),
        C("kappa_hi", "float64", "1/m", "the greatest curvature of its predicted path"),
        C("turn_lo", "float64", "rad", "how far its heading may turn right from now along "
          "its predicted path (0 with turn_hi 0: not bounded but by the curvature)"),
        C("turn_hi", "float64", "rad", "how far its heading may turn left from now"),
        C("lat", "float64", "m", "how far its centre may stray from its path now"),
        C("lat_max", "float64", "m", "how far it may stray at the most (lane changes)"),
        C("head", "float64", "rad", "how far its heading may stray from its path's"),
        C("path", "str", "m", "its path ahead (the lane model of its occupancy): 'x y' "
          "points joined by ';' (empty: none, the kinematic model)"),
        C("lane", "str", "", "the world's lane it is on (SUMO's lane id)")),
    "reach.json": (  # a list, one object per analysis
        C("step", "int32", "", "sample at which the analysis ran"),
        C("t", "float64", "s", "its time"), C("target", "int32", "", "waypoint index analysed"),
        C("status", "str", "", "VERIFIED, UNVERIFIED or ERROR"),
        C("reason", "int32", "", "why it ended (the FMU's reach.reason)"),
        C("steps", "int32", "", "samples integrated"),
        C("t_f", "float64", "s", "time by which the whole set switched (-1: not)"),
        C("cpu_us", "float64", "us", "CPU time of the analysis"),
        C("pieces", "int32", "", "most zonotopes the set was split into"),
        C("hull", "list[[float64, float64]]", "m", "the reachable space's convex hull"),
        C("window_covered", "bool", "", "the boundary windows fed reached past the hull"),
        C("border_beyond", "int32", "", "bit 0 left, bit 1 right: the hull reaches past a "
          "boundary input's end"),
        C("risk", "bool", "", "a predicted intersection"),
        C("risk_kind", "str", "", "left, right or obstacle (empty: none)"),
        C("risk_obstacle", "str", "", "the obstacle's id, the world's (empty: none)"),
        C("risk_slot", "int32", "", "its NSbSWR.fmu obstacle slot (-1: none)"),
        C("risk_depth", "float64", "m", "penetration of the deepest entry"),
        C("theta_R", "float64", "rad", "the rotation that would clear it (Fig. 13)"),
        C("regions", "object", "m", "per region (left, right, obstacle): clearance and the "
          "closest points a (hull) and b (region)"),
        C("tried", "int32", "", "K_theta candidates re-verified (Algorithm 3)"),
        C("mitigated", "bool", "", "a candidate cleared the prediction"),
        C("K_theta", "float64", "", "the gain used for the segment"),
        C("predicted", "bool", "", "the prediction acts (an obstacle grown by LD, a border)")),
    "events.json": (  # a list, one object per event
        C("step", "int32", "", "sample of the event"), C("t", "float64", "s", "its time"),
        C("event", "str", "", "lane_too_narrow (lane, needed: the ego does not fit its "
          "route's narrowest lane with its margins), contact (with, overlap_m2, ego and "
          "other poses: the exact "
          "footprints overlap), collision (with: SUMO reported it), teleport (vehicle), "
          "ego_removed, "
          "obstacles_truncated (seen, slots), hull_beyond_window (target), blocked (by), "
          "unverified (target), interrupted (signal), wall_timeout")),
    "summary.json": (
        C("scenario", "str", "", "scenario id"), C("out_dir", "str", "", "this folder"),
        C("stop_reason", "str", "", "done, timeout, collision, blocked, unverified, "
          "interrupted, wall_timeout, io_error, ego_removed, sumo_error, fmu_error"),
        C("steps", "int32", "", "last sample index"),
        C("sim_time", "float64", "s", "simulated time"),
        C("waypoints", "int32", "", "waypoints of the scenario"),
        C("switches", "int32", "", "waypoint switches made"),
        C("finish_time", "float64", "s", "time of the last switch (null: not done)"),
        C("wall_time", "float64", "s", "wall time of the run"),
        C("error", "str", "", "what stopped it, when not done (null: nothing)"),
        C("extra", "object", "", "verdict (pass or fail, as run and batch judge the run) and "
          "verdict_reasons, warnings (what the user should know), clearances [m] "
          "(min_road_clearance, "
          "min_obstacle_clearance), world, scenario_file (the scenario.toml a name resolved "
          "to), collisions (vehicles in contact by either judge), contacts (exact footprint "
          "overlaps), sumo_collisions (SUMO's reports), stopped_in_junction_s [s] (standing "
          "with the footprint in a junction's conflict area on the route: the junction within "
          "the ego's path corridor, a roundabout's entry), time_stopped_s [s], "
          "accel_sign_changes, peak_jerk [m/s^3] (how smoothly it drove), sumo_seed, "
          "ego_inserted, "
          "speed_changes, lane_changes (verified lane changes, there and back two), "
          "failsafe_samples, emergency_samples, max_braking and "
          "max_acceleration [m/s^2], the monitor's figures (reach_analyses, reach_verified, "
          "reach_cpu_us_mean/max [us], predicted_intersections, gain_changes, mitigated, "
          "unmitigated, predicted_in_periods), samples_by_mode"),
        C("logs", "object", "", "per log file: rows and sha256 (a finished run's logs "
          "match)")),
}

_PA = {"float64": pa.float64(), "int32": pa.int32(), "bool": pa.bool_(), "str": pa.string()}


def arrow_schema() -> pa.Schema:
    return pa.schema([pa.field(c.name, _PA[c.dtype]) for c in SCHEMA])


class _Sink:
    """One table streamed to CSV (and Parquet) by Arrow, a table per flush; the CSV header
    is written at once, so a run that fails before the first flush still leaves a valid
    (empty) table. Arrow's CSV writer is ~10x faster than the csv module on these rows and
    writes every float with the shortest digits that read back exactly."""

    def __init__(self, csv_path: Path, parquet_path: Path | None, schema: pa.Schema,
                 quoting: str):
        self._opts = pacsv.WriteOptions(quoting_style=quoting, include_header=False)
        self._schema = schema
        self._fd = os.open(csv_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._size = 0
        self._put(",".join(f'"{n}"' if quoting != "none" else n for n in schema.names) + "\n")
        self._parquet = parquet_path
        self._partial = (parquet_path.with_name(parquet_path.name + ".partial")
                         if parquet_path else None)
        self._pq = pq.ParquetWriter(self._partial, schema) if self._partial else None

    def _put(self, text: str | bytes) -> None:
        """All of it in one write (whole rows: a kill never leaves half a row behind a
        flush); a short or failed write (a full disk, a file size limit) is cut back to
        the last whole flush and raised as an OSError."""
        data = text.encode() if isinstance(text, str) else text
        try:
            n = os.write(self._fd, data)
            if n != len(data):
                raise OSError(28, f"No space left: {n} of {len(data)} bytes written")
        except OSError:
            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, self._size)
                os.lseek(self._fd, self._size, os.SEEK_SET)
            raise
        self._size += n

    def write(self, table: pa.Table) -> None:
        buf = io.BytesIO()
        pacsv.write_csv(table, buf, write_options=self._opts)
        self._put(buf.getvalue())
        if self._pq is not None:
            self._pq.write_table(table)

    def close(self) -> None:
        """Close both files; the Parquet one is renamed to its final name once whole."""
        try:
            os.close(self._fd)
        finally:
            if self._pq is not None:
                self._pq.close()
                os.replace(self._partial, self._parquet)


class _TableLog:
    """Rows buffered and written as one Arrow table every ``flush_every`` rows (and at
    close, which the master calls from its ``finally``)."""

    def __init__(self, sink: _Sink, schema: pa.Schema, names: list[str], flush_every: int):
        self._sink, self._schema, self.names = sink, schema, names
        self._buf: list[Any] = []
        self.flush_every = flush_every
        self.rows = 0
        self._closed = False

    def _columns(self, rows: list[Any]) -> dict[str, tuple[Any, ...]]:
        return dict(zip(self.names, zip(*rows)))

    def append(self, row: Any) -> None:
        self._buf.append(row)
        if len(self._buf) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        if not self._buf:
            return
        self._sink.write(pa.table(self._columns(self._buf), schema=self._schema))
        self.rows += len(self._buf)
        self._buf = []

    def close(self) -> None:
        """Flush what is buffered and close the files (idempotent); a flush that fails (a
        full disk) still closes them, then raises."""
        if self._closed:
            return
        self._closed = True
        try:
            self.flush()
        finally:
            self._sink.close()


def file_digest(path: Path) -> dict[str, Any]:
    """A log file's data rows and SHA-256 (what summary.json records of each log): the
    CSV's lines after its header, a Parquet file's rows."""
    h = hashlib.sha256()
    lines = 0
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
            lines += chunk.count(b"\n")
    rows = pq.ParquetFile(path).metadata.num_rows if path.suffix == ".parquet" else lines - 1
    return {"rows": int(rows), "sha256": h.hexdigest()}


def read_steps(run_dir: Path):  # noqa: ANN201  (a pandas DataFrame)
    """The step log of a run folder as a DataFrame with the schema's dtypes: steps.parquet
    when the run closed it, else (a run killed outright) every whole row of steps.csv."""
    import pandas as pd

    run_dir = Path(run_dir)
    if (run_dir / "steps.parquet").is_file():
        return pd.read_parquet(run_dir / "steps.parquet")
    raw = (run_dir / "steps.csv").read_bytes()
    whole = raw[: raw.rfind(b"\n") + 1]  # a row cut by a kill mid-write is dropped
    table = pacsv.read_csv(io.BytesIO(whole), convert_options=pacsv.ConvertOptions(
        column_types=arrow_schema()))
    return table.to_pandas()


class StepLog(_TableLog):
    """Streaming writer of the per-step log in ``out_dir``: rows are dicts with every
    schema column; both files get the same Arrow table per flush."""

    def __init__(self, out_dir: Path, flush_every: int = 250):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        (self.out_dir / "schema.json").write_text(json.dumps(
            {"steps.csv": [asdict(c) for c in SCHEMA]}
            | {f: [asdict(c) for c in cols] for f, cols in OUTPUT_SCHEMAS.items()},
            indent=1) + "\n")
        schema = arrow_schema()
        super().__init__(_Sink(self.out_dir / "steps.csv", self.out_dir / "steps.parquet",
                               schema, "none"), schema, [c.name for c in SCHEMA], flush_every)
        self._row = operator.itemgetter(*self.names)

    def _columns(self, rows: list[dict[str, Any]]) -> dict[str, tuple[Any, ...]]:
        # rows to columns through one C-level itemgetter per row (29 list comprehensions
        # over the rows took ~3x as long)
        return dict(zip(self.names, zip(*map(self._row, rows))))


OBSTACLE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("step", "int32"), ("t", "float64"), ("id", "str"), ("x", "float64"), ("y", "float64"),
    ("theta", "float64"), ("length", "float64"), ("width", "float64"), ("speed", "float64"),
    ("s_max", "float64"), ("kappa_lo", "float64"), ("kappa_hi", "float64"),
    ("turn_lo", "float64"), ("turn_hi", "float64"), ("lat", "float64"),
    ("lat_max", "float64"), ("head", "float64"), ("path", "str"), ("lane", "str"))


class ObstacleLog(_TableLog):
    """``obstacles.csv``: every obstacle the world reports at every sample (the columns of
    OBSTACLE_COLUMNS), rows given as tuples in that order, streamed like the step log (the
    csv module cost the two_bends loop ~10 ms per run)."""

    def __init__(self, path: Path, flush_every: int = 250):
        schema = pa.schema([pa.field(n, _PA[t]) for n, t in OBSTACLE_COLUMNS])
        # ids are the world's (SUMO's) strings: quoted
        super().__init__(_Sink(Path(path), None, schema, "needed"), schema,
                         [n for n, _ in OBSTACLE_COLUMNS], flush_every)
