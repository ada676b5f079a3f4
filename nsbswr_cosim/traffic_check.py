"""The traffic model against the traffic: every logged moving vehicle of a run, checked
against the occupancy NSbSWR.fmu predicted for it (the FMU's own rectangles, from the row
the master fed it), at later samples where the same vehicle is logged again. A footprint
that leaves its predicted occupancy is a breach of the model the fail-safe's proofs rest
on (docs/method.md: traffic that keeps the rules)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from shapely import union_all
from shapely.geometry import Polygon

from . import core, road

HORIZONS = (0.5, 1.0, 2.0, 3.0)  # s after the prediction its footprint is checked at
EVERY = 0.5  # s between the predictions checked
A_MAX = 3.0  # m/s^2: NSbSWR.fmu's obs.a_max (its default)
MOVING = 0.1  # m/s: the FMU's rule (slower stands)


@dataclass
class Breach:
    """One footprint outside its predicted occupancy."""

    id: str
    t: float  # the prediction's time [s]
    horizon: float  # s after it
    outside: float  # m^2 of the footprint outside
    model: str  # "lane" (it had a path) or "kinematic"
    lane_change: bool = False  # it changed lanes of one edge meanwhile (its own to make safely)


@dataclass
class CheckResult:
    checked: int = 0
    breaches: list[Breach] = field(default_factory=list)


def _path(text: object) -> list[tuple[float, float]]:
    if not isinstance(text, str) or not text:
        return []
    return [tuple(map(float, p.split())) for p in text.split(";")]  # type: ignore[misc]


def _changed_lane(rows: pd.DataFrame) -> bool:
    """Whether a vehicle changed lanes in these samples (the check's, and 3 s after: the
    heading tells a lane change a little after it starts): the master saw it changing (its
    heading off its lane's: lat_max above lat), or it moved to another lane of the same edge
    (internal lanes of junctions aside)."""
    if bool((rows.lat_max > rows.lat + 1e-9).any()):
        return True
    seen: dict[str, str] = {}
    for ln in rows.lane.astype(str):
        if not ln or ln.startswith(":") or "_" not in ln:
            continue
        edge = ln.rsplit("_", 1)[0]
        if seen.setdefault(edge, ln) != ln:
            return True
    return False


def check_run(run: Path, horizons: tuple[float, ...] = HORIZONS, every: float = EVERY,
              a_max: float = A_MAX, dt: float | None = None) -> CheckResult:
    """Check every moving vehicle of the run folder's ``obstacles.csv`` (see the module)."""
    obs = pd.read_csv(Path(run) / "obstacles.csv", keep_default_na=False,
                      na_values={c: ["", "nan"] for c in ("x", "y")},
                      dtype={"id": str, "path": str, "lane": str})
    if obs.empty:
        return CheckResult()
    if dt is None:
        steps = np.diff(np.unique(obs.step.to_numpy()))
        ts = np.diff(np.unique(obs.t.to_numpy()))
        dt = float(np.median(ts / steps)) if len(ts) else 0.02
    res = CheckResult()
    stride = max(1, round(every / dt))
    lag = round(3.0 / dt)  # a lane change is told by its heading a little after it starts
    for vid, g in obs.groupby("id"):
        g = g.set_index("step")
        for k in g.index[g.index % stride == 0]:
            r = g.loc[k]
            if not r.speed > MOVING:
                continue
            path = _path(r.path)
            for h in horizons:
                j = k + round(h / dt)
                if j not in g.index:
                    continue
                q = g.loc[j]
                # a stop line bounds it only while it must yield: once that ends (s_max 0
                # logged since), it may go on
                held = r.s_max > 0 and bool((g.loc[k:j, "s_max"] > 0).all())
                row = (r.x, r.y, r.theta, r.length, r.width, r.speed, r.kappa_lo,
                       r.kappa_hi, r.s_max if held else 0.0, r.turn_lo, r.turn_hi, r.lat,
                       r.lat_max, r["head"])
                pieces = core.occupancy_pieces(row, h - dt, h, a_max, 0.0, path)
                occ = union_all([Polygon(p) for p in pieces]).buffer(1e-6)
                fp = road.rectangle(q.x, q.y, q.theta, q.length, q.width)
                res.checked += 1
                out = fp.difference(occ).area
                if out > 1e-6:
                    res.breaches.append(Breach(str(vid), float(r.t), h, float(out),
                                               "lane" if len(path) >= 2 else "kinematic",
                                               _changed_lane(g.loc[k:j + lag])))
    return res


def summary(results: list[CheckResult]) -> dict:
    """Totals over runs: footprints checked, outside, and the worst ones."""
    br = [b for r in results for b in r.breaches]
    worst = sorted(br, key=lambda b: -b.outside)[:5]
    return {"checked": sum(r.checked for r in results), "outside": len(br),
            "outside_lane_model": sum(b.model == "lane" for b in br),
            "outside_by_lane_change": sum(b.lane_change for b in br),
            "worst": [(b.id, round(b.t, 2), b.horizon, round(b.outside, 3), b.model)
                      for b in worst]}


if __name__ == "__main__":  # python -m nsbswr_cosim.traffic_check RUN [RUN ...]
    import sys

    print(summary([check_run(Path(p)) for p in sys.argv[1:]]))
