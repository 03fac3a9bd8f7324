"""Benchmark: four wheels of one record through Virtual RPC, one after another (the
per-channel kernel, the reference) and stepped together (the lanes), timed in the same
run; the figure is their ratio, since these machines are shared and noisy.

    python benchmarks/bench_lanes.py [--json] [--minutes 10] [--dt 1e-5]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import band_limited_road, median_time

import equiroad
from equiroad.methods.vrpc import virtual_rpc
from equiroad.methods.vrpc_lanes import virtual_rpc_lanes
from equiroad.models.quarter_car import QuarterCar


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--dt", type=float, default=1e-5)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    fs = 1000.0
    n = int(args.minutes * 60 * fs)
    rng = np.random.default_rng(5)
    car = QuarterCar.paper()
    accels = [equiroad.simulate(band_limited_road(n, fs, rng), fs).accel_unsprung
              for _ in range(4)]  # fmt: skip
    gains = [(25.0, 0.0, 0.194)] * 4
    virtual_rpc_lanes([a[:2000] for a in accels], fs, [car] * 4, gains, args.dt)  # compile
    virtual_rpc(accels[0][:2000], fs, car, dt=args.dt)

    def one_by_one():
        for a in accels:
            virtual_rpc(a, fs, car, *gains[0], dt=args.dt)

    def together(threads=None):
        virtual_rpc_lanes(accels, fs, [car] * 4, gains, args.dt, threads=threads)

    reference = median_time(one_by_one, args.repeats)
    lanes = median_time(together, args.repeats)
    lanes_one_core = median_time(lambda: together(1), args.repeats)
    steps = 4 * n * round(1.0 / (fs * args.dt))
    result = {
        "minutes": args.minutes,
        "channels": 4,
        "dt_s": args.dt,
        "one_by_one_s": reference,
        "lanes_s": lanes,
        "lanes_one_core_s": lanes_one_core,
        "speed_up": reference / lanes,
        "speed_up_one_core": reference / lanes_one_core,
        "ns_per_channel_step_one_by_one": 1e9 * reference / steps,
        "ns_per_channel_step_lanes": 1e9 * lanes / steps,
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"{args.minutes:g} min x 4 channels, dt = {args.dt:g} s: one by one {reference:.2f} s, "
            f"lanes {lanes:.2f} s ({reference / lanes:.2f}x; on one core "
            f"{reference / lanes_one_core:.2f}x)"
        )


if __name__ == "__main__":
    main()
