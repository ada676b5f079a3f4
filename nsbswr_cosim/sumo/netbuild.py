"""Regenerate a scenario's ``.net.xml`` from its plain sources with the netconvert of the
``eclipse-sumo`` package (``nsbswr-cosim build-net SCENARIO``). Coordinates are kept as
given (no normalisation) so the net, the scenario file and the logs share one frame."""

from __future__ import annotations

import subprocess
from pathlib import Path


def netconvert() -> Path:
    import sumo

    exe = Path(sumo.SUMO_HOME) / "bin" / "netconvert"
    if not exe.is_file():
        raise FileNotFoundError(f"{exe}: netconvert not found in the eclipse-sumo package")
    return exe


def build(folder: Path) -> Path:
    """Run netconvert on ``<id>.nod.xml`` + ``<id>.edg.xml`` of a scenario folder."""
    folder = Path(folder)
    sid = folder.name
    nod, edg = folder / f"{sid}.nod.xml", folder / f"{sid}.edg.xml"
    for f in (nod, edg):
        if not f.is_file():
            raise FileNotFoundError(f"{f}: plain SUMO source not found")
    out = folder / f"{sid}.net.xml"
    cmd = [str(netconvert()), "--node-files", str(nod), "--edge-files", str(edg),
           "--output-file", str(out), "--offset.disable-normalization", "true",
           "--no-turnarounds", "true", "--geometry.remove", "false", "--no-warnings", "true"]
    con = folder / f"{sid}.con.xml"
    if con.is_file():
        cmd += ["--connection-files", str(con)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"netconvert failed for {folder}:\n{res.stdout}{res.stderr}")
    return out
