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
