"""The FMUs' start values for a scenario: NSbSWR.fmu's parameters (gains, limits,
waypoints, uncertainty, the monitor, Algorithm 3's offline table, avoidance, the fail-safe)
and Vehicle.fmu's (the plant and its seeded disturbance), by variable name. The one place
that maps the scenario model onto the FMUs' interface."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..scenario import ADAPT_MODES, MONITOR_MODES, Scenario

POSE = ["pose.x", "pose.y", "pose.theta"]  # the pose both FMUs exchange


def _limit(a: float) -> float:
    """An acceleration limit as the FMUs take it: 0 for none (inf)."""
    return 0.0 if math.isinf(a) else a


def nsbswr_parameters(scn: Scenario, lanes: list[tuple[float, float]] | None = None
                      ) -> dict[str, Any]:
    """Start values of NSbSWR.fmu for a scenario (by variable name); ``lanes``: per
    waypoint the distances [m] to the adjacent lanes left and right that a lane change may
    use (the world's lane_offsets; None: none)."""
    g, v = scn.gains, scn.vehicle
    p: dict[str, Any] = {
        "K_d": g.K_d, "K_l": g.K_l, "K_o": g.K_o, "K_x": g.K_x, "K_VT": g.K_VT,
        "K_theta": g.K_theta, "eps": g.eps, "literal_law": g.literal_law,
        "l_b": v.wheelbase, "V_max": v.V_max, "gamma_max": v.gamma_max, "dt": scn.dt,
        "wp.count": len(scn.waypoints), "a_max": _limit(v.a_max), "b_max": _limit(v.b_max),
        "b_emergency": _limit(v.b_emergency), "failsafe.mode": scn.failsafe.enabled,
        "failsafe.margin": scn.failsafe.margin,
        "failsafe.static_margin": scn.failsafe.static_margin,
        "failsafe.hold": scn.failsafe.hold,
        "failsafe.junction_box": scn.failsafe.junction_box,
        "failsafe.follower_reaction": scn.failsafe.follower_reaction,
        "failsafe.follower_braking": scn.failsafe.follower_braking,
        "lane_change.mode": scn.lanes.change, "lane_change.lookahead": scn.lanes.lookahead,
    }
    for i, (left, right) in enumerate(lanes or []):
        p.update({f"wp[{i}].lane_left": left, f"wp[{i}].lane_right": right})
    for i, w in enumerate(scn.waypoints):
        p.update({f"wp[{i}].x": w.x, f"wp[{i}].y": w.y, f"wp[{i}].V_T": w.V_T,
                  f"wp[{i}].E_d": w.E_d, f"wp[{i}].E_angle": w.E_angle})
        if scn.uncertainty:
            ux, uy, ut = scn.uncertainty[i]
            p.update({f"wp[{i}].unc.x": ux, f"wp[{i}].unc.y": uy, f"wp[{i}].unc.theta": ut})
    m = scn.monitor
    p.update({"reach.mode": MONITOR_MODES[m.mode], "adapt.mode": ADAPT_MODES[m.adapt],
              "LD": scn.LD, "LD.moving": scn.LD_moving, "reach.order": m.order,
              "reach.generators": m.generators, "reach.pieces": m.pieces,
              "reach.horizon": m.horizon,
              "reach.rerun": m.rerun, "adapt.early_stop": m.early_stop,
              "slow.static": m.speed_lever,
              "veh.length": v.length, "veh.width": v.width, "veh.rear": v.rear_overhang})
    if m.adapt == "table" and m.table is not None:
        K, rot = offline_table(m.table)
        p["adapt.table.count"] = len(K)
        for j, (k, r) in enumerate(zip(K, rot)):
            p[f"adapt.table[{j}].K"] = k
            p[f"adapt.table[{j}].rotation"] = r
    a = scn.avoidance
    p.update({"avoid.mode": a.enabled, "avoid.mu": a.mu, "avoid.margin": a.margin,
              "avoid.activation": a.activation, "avoid.K_h": a.K_h})
    for key, vals in (("x0", m.x0), ("w", m.w), ("n", m.n)):
        p.update({f"unc.{key}.x": vals[0], f"unc.{key}.y": vals[1], f"unc.{key}.theta": vals[2]})
    return p


def offline_table(path: Path) -> tuple[list[float], list[float]]:
    """The paper's single offline table from a gain-table CSV: rotation [rad] per K_theta,
    averaged over the segments (at most 34 entries)."""
    import pandas as pd

    df = pd.read_csv(path)
    mean = df.groupby("K_theta").rotation_deg.mean().sort_index()
    if len(mean) > 34:
        mean = mean.iloc[np.linspace(0, len(mean) - 1, 34).round().astype(int)]
    return list(mean.index), [math.radians(v) for v in mean.to_numpy()]


def vehicle_parameters(scn: Scenario, seed: int | None = None) -> dict[str, Any]:
    """Start values of Vehicle.fmu for a scenario."""
    v, d = scn.vehicle, scn.disturbance
    return {"l_b": v.wheelbase, "V_max": v.V_max, "gamma_max": v.gamma_max, "dt": scn.dt,
            "a_max": _limit(v.a_max), "b_emergency": _limit(v.b_emergency),
            "x0": scn.start.x, "y0": scn.start.y, "theta0": scn.start.theta,
            "w.x": d.w_x, "w.y": d.w_y, "w.theta": d.w_theta,
            "seed": d.seed if seed is None else seed}
