"""Benchmark: the whole car's causal inverse on an hour at 1 kHz (target: under 5 s),
beside the quarter car's causal inverse on the same four wheels one after another (each
with its own re-simulation, which the whole car's inverse does not make), timed in the
same run (the ratio is the figure on a shared machine).

    python benchmarks/bench_vehicle.py [--json] [--minutes 60]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import median_time

from equiroad.methods.inverse import causal_inverse
from equiroad.methods.vehicle_inverse import vehicle_inverse
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle import Accelerometer, Corner, FullCar


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    fs = 1000.0
    n = int(args.minutes * 60 * fs)
    corner = Corner(40.0, 250_000.0, 200.0, 30_000.0, 3000.0)
    car = FullCar(1500.0, 2400.0, 550.0, 2.7, 1.2, 1.55, 1.55, 8000.0, 0.0,
                  corners=dict.fromkeys(("FL", "FR", "RL", "RR"), corner),
                  accelerometers=(Accelerometer("body", 1.0, 0.6),))  # fmt: skip
    rng = np.random.default_rng(1)
    accels = {c: rng.normal(size=n) for c in car.corner_names}
    vehicle_inverse({c: a[:5000] for c, a in accels.items()}, fs, car)  # compile
    quarter = QuarterCar(sprung_mass=350.0, **vars(corner))
    causal_inverse(accels["FL"][:5000], fs, quarter)
    whole = median_time(lambda: vehicle_inverse(accels, fs, car), args.repeats)
    corners = median_time(lambda: [causal_inverse(a, fs, quarter) for a in accels.values()],
                          args.repeats)  # fmt: skip
    result = {"minutes": args.minutes, "fs_hz": fs, "whole_car_s": whole,
              "four_quarter_cars_s": corners, "ratio": whole / corners}  # fmt: skip
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"{args.minutes:g} min at 1 kHz: the full car's causal inverse {whole:.2f} s "
            f"(target < 5 s); four quarter cars' {corners:.2f} s ({whole / corners:.2f}x)"
        )


if __name__ == "__main__":
    main()
