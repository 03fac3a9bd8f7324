"""Benchmark: four wheels of one record through Virtual RPC, one after another (the
per-channel kernel, the reference) and stepped together (the lanes: each sample's
internal steps as one map, and every internal step), timed in the same run; the figures
are their ratios, since these machines are shared and noisy.

    python benchmarks/bench_lanes.py [--json] [--minutes 10] [--dt 1e-5]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import band_limited_road, median_time

import equiroad
from equiroad.methods.vrpc.lanes import virtual_rpc_lanes
from equiroad.methods.vrpc.loop import virtual_rpc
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
    for kernel in ("mapped", "steps"):  # compile
        virtual_rpc_lanes([a[:2000] for a in accels], fs, [car] * 4, gains, args.dt, kernel=kernel)
    virtual_rpc(accels[0][:2000], fs, car, dt=args.dt)

    def one_by_one():
        for a in accels:
            virtual_rpc(a, fs, car, *gains[0], dt=args.dt)

    def together(threads=None, kernel="mapped"):
        virtual_rpc_lanes(accels, fs, [car] * 4, gains, args.dt, threads=threads, kernel=kernel)

    reference = median_time(one_by_one, args.repeats)
    lanes = median_time(together, args.repeats)
    lanes_one_core = median_time(lambda: together(1), args.repeats)
    lanes_steps = median_time(lambda: together(kernel="steps"), args.repeats)
    steps = 4 * n * round(1.0 / (fs * args.dt))
    result = {
        "minutes": args.minutes,
        "channels": 4,
        "dt_s": args.dt,
        "one_by_one_s": reference,
        "lanes_s": lanes,
        "lanes_one_core_s": lanes_one_core,
        "lanes_steps_s": lanes_steps,
        "speed_up": reference / lanes,
        "speed_up_steps": reference / lanes_steps,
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
            f"{reference / lanes_one_core:.2f}x); every internal step {lanes_steps:.2f} s "
            f"({reference / lanes_steps:.2f}x)"
        )


if __name__ == "__main__":
    main()
