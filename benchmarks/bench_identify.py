"""Benchmark: ``identify`` on 120 s at 1 kHz (issue 14's target: under 10 s).

Wheel and body accelerations of the paper's car on class C at 20 m/s with 2 % noise, the
road known (case a), and without it (case b, the transmissibility). The reference timed
in the same run is one forward simulation of the record: the time-domain refinement
runs a few dozen of them.

    python benchmarks/bench_identify.py [--repeats 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import median_time

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.methods.identification import identify
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    car = equiroad.QuarterCar.paper()
    t, h = road_excitation(20.0, 120.0, FS, gd_of_class("C"), seed=1)
    h = fade_ends(t, h)
    r = equiroad.simulate(h, FS, car)
    rng = np.random.default_rng(5)
    measured = {k: getattr(r, k) + 0.02 * np.std(getattr(r, k)) * rng.standard_normal(t.size)
                for k in ("accel_unsprung", "accel_sprung")}  # fmt: skip
    identify(measured, FS, excitation=h)  # compile and warm up
    simulate = median_time(lambda: equiroad.simulate(h, FS, car), args.repeats)
    known = median_time(lambda: identify(measured, FS, excitation=h), args.repeats)
    transmissibility = median_time(lambda: identify(measured, FS), args.repeats)
    print(f"identify, 120 s at {FS:g} Hz, wheel and body, 2 % noise; medians of {args.repeats}")
    print(f"  (a) known road            {known:7.3f} s  ({known / simulate:5.1f} simulations)")
    print(f"  (b) transmissibility      {transmissibility:7.3f} s")
    print(f"  one forward simulation    {simulate:7.3f} s")


if __name__ == "__main__":
    main()
