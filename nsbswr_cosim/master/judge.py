"""The judge of each sample: whether the run stops here, and why (a collision the world
reported, the last waypoint switched, or the ego standing still where it cannot go on).
It sits outside the controller: nothing here feeds back into the FMU."""

from __future__ import annotations

import math
from collections import deque
from typing import Any

from ..scenario import Scenario
from ..world import Obstacle
from .inputs import nearest_obstacles
from .stages import RISK_KINDS, ControllerOut, Pose, Trace

BLOCKED_PROGRESS = 0.5  # m: less than this in [failsafe] blocked_after, held, is blocked
HELD_MODES = (3, 4, 5)  # stop, failsafe, emergency


class BlockedWatch:
    """The last blocked_after seconds: where the ego was, and whether it was held (a stop,
    the fail-safe or emergency braking) in that sample. Stuck: the window is full, held in
    at least half of it, and less than BLOCKED_PROGRESS from where it began."""

    def __init__(self, samples: int):
        self.n = samples
        self.recent: deque[tuple[float, float, bool]] = deque(maxlen=samples)
        self.held = 0  # held samples in recent

    def stuck(self, x: float, y: float, held: bool) -> bool:
        if len(self.recent) == self.n:
            self.held -= self.recent[0][2]  # the sample leaving the window
        self.recent.append((x, y, held))
        self.held += held
        return (len(self.recent) == self.n and 2 * self.held >= self.n
                and math.hypot(x - self.recent[0][0], y - self.recent[0][1]) < BLOCKED_PROGRESS)


def judge(scn: Scenario, out: ControllerOut, ev: Any, obs: list[Obstacle], pose: Pose,
          k: int, t: float, watch: BlockedWatch, trace: Trace) -> bool:
    """The world's collisions and teleports into the events; True when the run stops at
    this sample (``collision``, ``done``, ``unverified`` or ``blocked``, in that order)."""
    for c in ev.collisions:
        trace.events.append({"step": k, "t": t, "event": "collision", "with": c})
    for tp in ev.teleports:
        trace.events.append({"step": k, "t": t, "event": "teleport", "vehicle": tp})
    if ev.collisions:
        return trace.stop("collision",
                          f"collision with {', '.join(ev.collisions)} at t = {t:.2f} s", None)
    if out.done:
        trace.finish = t
        return trace.stop("done", None, None)
    # the FMU will not drive on an unverified segment
    unverified = out.V == 0.0 and out.reach_status == 2 and out.mode == 0
    held = out.mode in HELD_MODES or unverified
    if not watch.stuck(pose[0], pose[1], held):
        return False
    wait = scn.failsafe.blocked_after
    if unverified:
        return trace.stop(
            "unverified",
            f"standing still for {wait:g} s at t = {t:.2f} s: the segment to waypoint "
            f"{out.target} ({scn.waypoints[out.target].name}) is not verified, and "
            "NSbSWR.fmu does not drive an unverified segment (fmu.log says why)",
            {"step": k, "t": t, "event": "unverified", "target": out.target})
    near_obs = nearest_obstacles(obs, pose[0], pose[1])
    slot = out.fs_slot if out.fs_slot >= 0 else out.avoid_slot  # met, or not verified around
    who = (near_obs[slot].id if 0 <= slot < len(near_obs)
           else f"the {RISK_KINDS[out.fs_kind]} border" if out.fs_kind else "the road")
    return trace.stop(
        "blocked",
        f"no progress for {wait:g} s at t = {t:.2f} s (held by the fail-safe or a stop): no "
        f"verified way on past {who} (the fail-safe's last check met "
        f"{RISK_KINDS[out.fs_kind] or 'nothing'})",
        {"step": k, "t": t, "event": "blocked", "by": who})
