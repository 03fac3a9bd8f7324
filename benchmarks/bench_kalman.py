"""Benchmark: the Kalman smoother's cost per minute of 2 kHz data, and its growth.

Road-like wheel accelerations of 1, 2 and 5 minutes at 2 kHz on Table 1 with 0.5 % noise,
the noise level estimated (the default). Target (issue 13): at most 2 s per minute, cost
linear in the length. Timed beside the causal inverse on the same records in the same
run, as a ratio (shared, noisy machines).

    python benchmarks/bench_kalman.py [--repeats 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import band_limited_road, median_time

import equiroad
from equiroad.methods.inverse.causal import causal_inverse
from equiroad.methods.kalman.smoother import kalman_smoother
from equiroad.models.simulate import simulate_accel_unsprung

FS = 2000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    car = equiroad.QuarterCar.paper()
    rng = np.random.default_rng(0)
    kalman_smoother(np.zeros(4000), FS, car, noise=0.01)  # compile (or load the cache)
    causal_inverse(np.zeros(4000), FS, car)
    print(f"Kalman smoother at {FS:g} Hz, noise estimated; medians of {args.repeats}")
    per_minute = []
    for minutes in (1.0, 2.0, 5.0):
        n = round(minutes * 60 * FS)
        h = band_limited_road(n, FS, rng)
        accel = simulate_accel_unsprung(h, FS, car)
        accel = accel + 0.005 * np.std(accel) * rng.standard_normal(n)
        kalman = median_time(lambda a=accel: kalman_smoother(a, FS, car), args.repeats)
        causal = median_time(lambda a=accel: causal_inverse(a, FS, car), args.repeats)
        per_minute.append(kalman / minutes)
        print(f"  {minutes:3g} min: kalman {kalman:6.2f} s ({kalman / minutes:5.2f} s/min), "
              f"causal inverse {causal:6.3f} s, ratio {kalman / causal:5.1f}")  # fmt: skip
    print(
        f"  s/min at 5 min over s/min at 1 min: {per_minute[-1] / per_minute[0]:.2f} (1 is linear)"
    )


if __name__ == "__main__":
    main()
