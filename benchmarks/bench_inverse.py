"""Benchmark: the causal (time-domain) inverse against the frequency-domain one.

One hour of a road-like wheel acceleration at 1 kHz, Table 1. Both include the same
open-loop re-simulation of their estimate (``accel_simulated``); the inverse alone is
timed too. Target (issue 13): the causal inverse at least 10x faster than the
frequency-domain one. Medians of repeats, in the same run.

    python benchmarks/bench_inverse.py [--minutes 60] [--repeats 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import band_limited_road, median_time

import equiroad
from equiroad.methods.inverse.causal import causal_inverse, model_inverse
from equiroad.models.simulate import simulate_accel_unsprung

FS = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    car = equiroad.QuarterCar.paper()
    n = round(args.minutes * 60 * FS)
    h = band_limited_road(n, FS, np.random.default_rng(0))
    accel = simulate_accel_unsprung(h, FS, car)
    causal_inverse(accel[:2000], FS, car)  # compile (or load the cached kernel)
    resim = median_time(lambda: simulate_accel_unsprung(h, FS, car), args.repeats)
    causal = median_time(lambda: causal_inverse(accel, FS, car), args.repeats)
    spectral = median_time(lambda: model_inverse(accel, FS, car), args.repeats)
    print(f"inverse of {args.minutes:g} min at {FS:g} Hz ({n:,} samples), medians of "
          f"{args.repeats}")  # fmt: skip
    print(f"  causal (one pass in time)      {causal:7.3f} s")
    print(f"  frequency domain               {spectral:7.3f} s")
    print(f"  of which re-simulation (both)  {resim:7.3f} s")
    print(f"  spectral / causal              {spectral / causal:7.1f}x with the re-simulation")
    inverse_only = (spectral - resim) / max(causal - resim, 1e-9)
    print(f"  spectral / causal              {inverse_only:7.1f}x for the inverse alone")


if __name__ == "__main__":
    main()
