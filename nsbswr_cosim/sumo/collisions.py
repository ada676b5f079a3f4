"""SUMO's own collision output as the judge of a run: the ego's collisions in
``collisions.xml`` (what batch and stress count), and of those, the ones whose exact
footprints overlap (SUMO's strips along the lanes can touch where the real ones do not)."""

from __future__ import annotations

from pathlib import Path


def ego_collisions(run_dir: Path, ego: str = "ego") -> int:
    """Collisions SUMO's own collision output (collisions.xml) records for the ego: its
    <collision> elements naming the ego as collider or victim (read as text, so a file cut
    short by a killed run still counts what it holds)."""
    import re

    f = Path(run_dir) / "collisions.xml"
    if not f.is_file():
        return 0
    n = 0
    for m in re.finditer(r"<collision\b[^>]*(?:>|$)", f.read_text(errors="replace")):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(0)))
        n += ego in (attrs.get("collider"), attrs.get("victim"))
    return n



def exact_overlaps(run_dir: Path, length: float = 4.0, width: float = 1.8, rear: float = 0.7,
                   ego: str = "ego", window: float = 0.1) -> int:
    """Of the ego's collisions in SUMO's output, those where the exact footprints overlap
    (the ego's rotated rectangle from steps.parquet against the other vehicle's from
    obstacles.csv, within ``window`` s of the collision): SUMO judges a vehicle by a strip
    along its lane, so the strip of an ego 10 degrees off its lane is up to 0.35 m off at
    its ends (the session centres it on the footprint). 0 without the files."""
    import re

    import pandas as pd

    from .. import road

    f = Path(run_dir) / "collisions.xml"
    if not f.is_file():
        return 0
    hits = []
    for m in re.finditer(r"<collision\b[^>]*(?:>|$)", f.read_text(errors="replace")):
        a = dict(re.findall(r'(\w+)="([^"]*)"', m.group(0)))
        if ego in (a.get("collider"), a.get("victim")):
            other = a.get("victim") if a.get("collider") == ego else a.get("collider")
            hits.append((float(a.get("time", "nan")), other))
    if not hits:
        return 0
    try:
        steps = pd.read_parquet(Path(run_dir) / "steps.parquet", columns=["t", "x", "y", "theta"])
        obs = pd.read_csv(Path(run_dir) / "obstacles.csv")
    except (OSError, ValueError):
        return len(hits)  # nothing to tell them apart: SUMO's word stands
    n = 0
    for t_sumo, other in hits:
        o = obs[(obs["id"] == other)]
        near = o[(o["t"] - (t_sumo - 0.04)).abs() <= window]  # SUMO's clock runs 2 dt ahead
        dmin = float("inf")
        for _, r in near.iterrows():
            e = steps[(steps["t"] - r["t"]).abs() < 1e-6]
            if len(e):
                e = e.iloc[0]
                dmin = min(dmin, road.rectangle(e.x, e.y, e.theta, length, width, back=rear)
                           .distance(road.rectangle(r.x, r.y, r.theta, r.length, r.width)))
        n += dmin <= 1e-9 or dmin == float("inf")
    return n
