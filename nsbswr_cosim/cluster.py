"""Batches on a Dask cluster whose workers share nothing with the client: each scenario
travels to the workers as the zipped folder it lives in (its scenario.toml and every file
it names: net, routes, .sumocfg, additional files, gain table), a worker unpacks it into a
private temporary folder, runs the task there, and sends the whole run folder back zipped;
the client writes it under ``--out`` where a local run would have. Nothing on a worker's
disk is assumed but the installed package.
"""

from __future__ import annotations

import io
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

from . import loader, scenario


class PackError(RuntimeError):
    """A scenario cannot travel: it names a file outside its folder."""


def named_files(name: str) -> list[Path]:
    """The files a scenario names: its .sumocfg, the net, route and additional files the
    .sumocfg names, the gain table."""
    scn = loader.load(name)
    out: list[Path] = []
    if scn.sumo is not None:
        cfg = scn.sumo.config
        out += [cfg, scn.sumo.net]
        inp = ET.parse(cfg).getroot().find("input")
        for el in inp if inp is not None else []:
            for f in (el.get("value") or "").split(","):
                if f.strip():
                    out.append(cfg.parent / f.strip())
    if scn.monitor.table is not None:
        out.append(scn.monitor.table)
    return out


def pack(name: str) -> tuple[str, bytes]:
    """A scenario (id, folder or scenario.toml) as (its folder's name, the folder zipped).
    A file it names outside its folder is a PackError naming both."""
    toml = scenario.resolve(name).resolve()
    folder = toml.parent
    for f in named_files(name):
        if not f.resolve().is_relative_to(folder):
            raise PackError(f"{toml}: names {f}, outside its folder: a cluster worker would "
                            f"not have it (copy it into {folder})")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(folder.rglob("*")):
            rel = p.relative_to(folder)
            if p.is_file() and not any(part.startswith(".") for part in rel.parts):
                z.write(p, f"{folder.name}/{rel.as_posix()}")
    return folder.name, buf.getvalue()


def run_packed(task: Any, folder: str, blob: bytes, run_task: Callable[[Any, str], dict],
               run_dir: Callable[[Path, Any], Path]) -> tuple[dict[str, Any], bytes]:
    """On a worker: unpack the scenario into a private temporary folder, run the task there
    (``run_task``, the batch's own, with its folder layout ``run_dir``) and return its row
    and its run folder zipped (paths inside relative to the batch's output root)."""
    with tempfile.TemporaryDirectory(prefix="nsbswr-worker-") as tmp:
        with zipfile.ZipFile(io.BytesIO(blob)) as z:
            z.extractall(Path(tmp) / "scenario")
        local = replace(task, scenario=str(Path(tmp) / "scenario" / folder))
        out_root = Path(tmp) / "out"
        row = run_task(local, str(out_root))
        run = run_dir(out_root, local)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for p in sorted(run.rglob("*")) if run.is_dir() else []:
                if p.is_file():
                    z.write(p, p.relative_to(out_root).as_posix())
        return row, buf.getvalue()


def unpack_run(blob: bytes, out_root: Path) -> None:
    """On the client: a run folder that came back, written under the output root."""
    with zipfile.ZipFile(io.BytesIO(blob)) as z:
        for info in z.infolist():
            target = (out_root / info.filename).resolve()
            if not target.is_relative_to(out_root.resolve()):
                raise PackError(f"a worker sent {info.filename}, outside the output folder")
        z.extractall(out_root)


def warm_up() -> str:
    """On every worker, before its first run: import the co-simulation, load libsumo and the
    C core, and unpack both FMUs once, so that a worker's first run costs what the others
    do (a worker keeps them between runs)."""
    from . import core, cosim
    from .binaries import fmu_path
    from .fmu import FMU
    from .sumo import session

    core.library()
    session.load_libsumo()
    for name in ("NSbSWR", "Vehicle"):
        with FMU(fmu_path(name), f"warm-{name}"):
            pass
    return cosim.__name__


def run_on(client: Any, tasks: list[Any], out_root: Path, run_task: Callable[[Any, str], dict],
           run_dir: Callable[[Path, Any], Path],
           error_row: Callable[[Any, Path, BaseException], dict[str, Any]]
           ) -> Iterator[dict[str, Any]]:
    """The tasks on a Dask client's cluster: every scenario packed once and scattered, a
    future per task running ``run_task`` (the batch's; ``run_dir`` its folder layout); rows
    (with their run folders written under ``out_root``) as runs end. A run whose worker was
    lost fails with the cause (``error_row``)."""
    from dask.distributed import as_completed

    client.run(warm_up)  # every worker, at once: the libraries load before the clock runs
    packed: dict[str, tuple[str, Any]] = {}
    for t in tasks:
        if t.scenario not in packed:
            folder, blob = pack(t.scenario)
            packed[t.scenario] = (folder, client.scatter(blob, broadcast=False))
    futures = {client.submit(run_packed, t, *packed[t.scenario], run_task, run_dir, pure=False): t
               for t in tasks}
    for f in as_completed(futures):
        t = futures[f]
        local = run_dir(out_root, t)
        try:
            row, blob = f.result()
            unpack_run(blob, out_root)
        except Exception as exc:  # noqa: BLE001  (a lost worker: that run failed)
            yield error_row(t, local, exc)
            continue
        row["out_dir"] = str(local)  # where it is now, not the worker's temporary folder
        yield row


def grid_cells(grid: Iterable[str]) -> list[tuple[str, ...]]:
    """``--grid key=v1,v2,...`` options as the cross product of their overrides (commas
    inside brackets or quotes belong to a value): [("a=1", "b=x"), ("a=1", "b=y"), ...]."""
    axes: list[list[str]] = []
    for g in grid:
        if "=" not in g:
            raise ValueError(f"--grid {g!r}: expected key=v1,v2,...")
        key, text = g.split("=", 1)
        values, depth, cur, quote = [], 0, "", ""
        for ch in text:
            if quote:
                quote = "" if ch == quote else quote
            elif ch in "\"'":
                quote = ch
            elif ch in "[{":
                depth += 1
            elif ch in "]}":
                depth -= 1
            elif ch == "," and depth == 0:
                values.append(cur)
                cur = ""
                continue
            cur += ch
        values.append(cur)
        if not all(v.strip() for v in values):
            raise ValueError(f"--grid {g!r}: an empty value")
        axes.append([f"{key.strip()}={v.strip()}" for v in values])
    cells: list[tuple[str, ...]] = [()]
    for axis in axes:
        cells = [c + (v,) for c in cells for v in axis]
    return cells
