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


def band_limited_road(n: int, fs: float, rng, rms_scale_m: float = 0.004):
    """A road-like excitation (m): white noise band-passed 0.5-25 Hz (order 2)."""
    from scipy import signal

    sos = signal.butter(2, [0.5, 25.0], btype="band", fs=fs, output="sos")
    return signal.sosfilt(sos, rng.standard_normal(n)) * rms_scale_m
