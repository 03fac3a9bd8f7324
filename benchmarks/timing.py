"""Timing shared by the benchmark scripts: medians of repeats (shared, noisy machines)."""

from __future__ import annotations

import statistics
import time


def median_time(func, repeats: int = 5) -> float:
    """Median wall time (s) of ``repeats`` calls of ``func``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)
