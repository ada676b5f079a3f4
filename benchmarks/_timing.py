"""Shared timing helper of the benchmark scripts."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def best_with_result(fn: Callable[[], Any], repeat: int) -> tuple[Any, float]:
    """fn's (last) result and the smallest wall time of repeat calls [s] (the least
    disturbed run)."""
    out, times = None, []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, min(times)


def best(fn: Callable[[], Any], repeat: int) -> float:
    """The smallest wall time of repeat calls [s]."""
    return best_with_result(fn, repeat)[1]


def interleaved(fns: list[Callable[[], Any]], repeat: int) -> list[tuple[float, float]]:
    """(best, median) wall time [s] of each fn over repeat rounds, every round calling each
    fn once in turn: a disturbed phase of the machine then hits every fn alike instead of
    the one that happened to run in it."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(max(1, repeat)):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return [(min(t), sorted(t)[len(t) // 2]) for t in times]
