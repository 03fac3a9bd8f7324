"""Benchmark: the whole car's identification on a long rig run, its peak memory and time
(issue 31, "memory that does not grow with the record").

A full car on a four-poster (the identification tests' car and rig run: uncorrelated
random drives, every wheel, two body points and the four travels with 1 % noise), with
its roads known or from the wheels and body alone. The peak (VmHWM) is read before the
call (making the data) and after it.

    python benchmarks/bench_vehicle_identify.py [--seconds 1800] [--roads | --no-roads]

Run it from the repository's root (it borrows the tests' rig run).
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _peak_mb() -> int:
    text = Path("/proc/self/status").read_text()
    return int(re.search(r"VmHWM:\s+(\d+)", text).group(1)) // 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1800.0)
    parser.add_argument("--roads", action=argparse.BooleanOptionalAction, default=True)
    args = parser.parse_args()
    from equiroad.methods.identification.vehicle import identify_vehicle
    from tests.methods.identification.test_vehicle import FS, _full, _off, _rig_run

    car = _full(bars=(8000.0, 3000.0))
    roads, measured = _rig_run(car, seconds=args.seconds)
    if not args.roads:
        measured = {k: v for k, v in measured.items() if not k.startswith("suspension")}
    before = _peak_mb()
    start = time.perf_counter()
    found = identify_vehicle(measured, roads if args.roads else None, FS, _off(car))
    wall = time.perf_counter() - start
    size = sum(v.nbytes for v in measured.values()) / 1e6
    print(f"{args.seconds:g} s at {FS:g} Hz, {'with' if args.roads else 'without'} the roads "
          f"({size:.0f} MB measured): peak {_peak_mb()} MB (making the data: {before} MB), "
          f"{wall:.1f} s, residual {100 * found.residual:.3g} %")  # fmt: skip


if __name__ == "__main__":
    main()
