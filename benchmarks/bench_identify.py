"""Benchmark: ``identify`` on 120 s at 1 kHz and 150 s at 2 kHz (issue 28's targets: at
most 2 s and 5 s; issue 14's was 10 s).

Wheel and body accelerations of the paper's car on class C at 20 m/s with 2 % noise, the
road known (case a), and without it (case b, the transmissibility). The reference timed
in the same run is one forward simulation of the record: the time-domain refinement
runs a few dozen of them; the targets are read as that many simulations.

    python benchmarks/bench_identify.py [--repeats 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import median_time

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.methods.identification.passive import identify
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    car = equiroad.QuarterCar.paper()
    for fs, seconds, target_s in ((FS, 120.0, 2.0), (2 * FS, 150.0, 5.0)):
        t, h = road_excitation(20.0, seconds, fs, gd_of_class("C"), seed=1)
        h = fade_ends(t, h)
        r = equiroad.simulate(h, fs, car)
        rng = np.random.default_rng(5)
        measured = {k: getattr(r, k) + 0.02 * np.std(getattr(r, k)) * rng.standard_normal(t.size)
                    for k in ("accel_unsprung", "accel_sprung")}  # fmt: skip
        identify(measured, fs, excitation=h)  # compile and warm up
        simulate = median_time(lambda h=h, fs=fs: equiroad.simulate(h, fs, car), args.repeats)
        known = median_time(lambda m=measured, h=h, fs=fs: identify(m, fs, excitation=h),
                            args.repeats)  # fmt: skip
        transmissibility = median_time(lambda m=measured, fs=fs: identify(m, fs), args.repeats)
        print(f"identify, {seconds:g} s at {fs:g} Hz, wheel and body, 2 % noise; medians of "
              f"{args.repeats} (target {target_s:g} s)")  # fmt: skip
        print(f"  (a) known road            {known:7.3f} s  ({known / simulate:5.1f} simulations)")
        print(f"  (b) transmissibility      {transmissibility:7.3f} s  "
              f"({transmissibility / simulate:5.1f} simulations)")  # fmt: skip
        print(f"  one forward simulation    {simulate:7.3f} s")


if __name__ == "__main__":
    main()
