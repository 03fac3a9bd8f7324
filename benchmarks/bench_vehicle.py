"""Benchmark: the whole car's causal inverse on an hour at 1 kHz (target: under 5 s),
beside the quarter car's causal inverse on the same four wheels one after another (each
with its own re-simulation, which the whole car's inverse does not make); and the whole
car's Virtual RPC at dt = 1e-5 s on ten minutes (target: within 4x the quarter car's
step cost per wheel) beside four quarter cars' loops, every internal step and as mapped
lanes. Timed in the same run: the ratios are the figures on a shared machine.

    python benchmarks/bench_vehicle.py [--json] [--minutes 60]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import median_time

from equiroad.methods.inverse.causal import causal_inverse
from equiroad.methods.inverse.vehicle import vehicle_inverse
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
    # Virtual RPC: the coupled loop (each sample one map) against the quarter car's, one
    # wheel one after another (the reference, every internal step) and as lanes (mapped)
    from equiroad.methods.vrpc.lanes import virtual_rpc_lanes
    from equiroad.methods.vrpc.loop import virtual_rpc
    from equiroad.methods.vrpc.vehicle import vehicle_vrpc

    m = int(10 * 60 * fs)
    short = {c: np.cumsum(a[:m]) * 1e-3 for c, a in accels.items()}
    vehicle_vrpc({c: a[:3000] for c, a in short.items()}, fs, car, kd=0.1)  # compile
    virtual_rpc(short["FL"][:3000], fs, quarter, kd=0.1)
    virtual_rpc_lanes([a[:3000] for a in short.values()], fs, [quarter] * 4, [(25, 0, 0.1)] * 4,
                      1e-5)  # fmt: skip
    coupled = median_time(lambda: vehicle_vrpc(short, fs, car, kd=0.1), args.repeats)
    stepping = median_time(lambda: [virtual_rpc(a, fs, quarter, kd=0.1) for a in short.values()],
                           args.repeats)  # fmt: skip
    gains = [(25.0, 0.0, 0.1)] * 4
    lanes = median_time(lambda: virtual_rpc_lanes(list(short.values()), fs, [quarter] * 4, gains,
                                                  1e-5), args.repeats)  # fmt: skip
    result = {"minutes": args.minutes, "fs_hz": fs, "whole_car_s": whole,
              "four_quarter_cars_s": corners, "ratio": whole / corners,
              "vrpc_minutes": 10.0, "vrpc_whole_car_s": coupled,
              "vrpc_quarter_cars_stepping_s": stepping, "vrpc_quarter_car_lanes_s": lanes,
              "vrpc_ratio_to_stepping": coupled / stepping,
              "vrpc_ratio_to_lanes": coupled / lanes}  # fmt: skip
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{args.minutes:g} min at 1 kHz: the full car's causal inverse {whole:.2f} s "
              f"(target < 5 s); four quarter cars' with their re-simulations {corners:.2f} s "
              f"({whole / corners:.2f}x)")  # fmt: skip
        print(f"10 min at 1 kHz, dt = 1e-5 s: the full car's Virtual RPC {coupled:.2f} s; four "
              f"quarter cars one after another, every internal step, {stepping:.2f} s "
              f"({coupled / stepping:.2f}x); as mapped lanes {lanes:.2f} s "
              f"({coupled / lanes:.2f}x)")  # fmt: skip


if __name__ == "__main__":
    main()
