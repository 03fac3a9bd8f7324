"""Benchmark: a one-hour four-channel recording at 1 kHz, reconstructed (Virtual RPC).

Writes the recording as RPC III, runs ``equiroad reconstruct --all`` on it in a child
process and reports the wall time and the child's peak resident memory (target: at most
1 GB); with ``--report`` the run also writes its HTML report.

    python benchmarks/bench_scale.py [--json] [--minutes 60] [--report]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import band_limited_road

import equiroad
from equiroad.io.formats import write_recording
from equiroad.io.recording import Channel, Recording


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--report", action="store_true", help="also write the HTML report")
    parser.add_argument("--method", default=None, help="estimator (default: the model's)")
    args = parser.parse_args()
    fs = 1000.0
    n = int(args.minutes * 60 * fs)
    rng = np.random.default_rng(3)
    channels = []
    for name in ("FL", "FR", "RL", "RR"):
        road = band_limited_road(n, fs, rng)
        channels.append(Channel(name, equiroad.simulate(road, fs).accel_unsprung, fs, "m/s2"))
    with tempfile.TemporaryDirectory() as folder:
        source = write_recording(Path(folder) / "drive.rsp", Recording(channels))
        out = Path(folder) / "road.drv"
        del channels
        start = time.perf_counter()
        command = [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(source)]
        extra = ["--report", str(Path(folder) / "report")] if args.report else []
        if args.method:
            extra += ["--method", args.method]
        subprocess.run([*command, "-o", str(out), "--all", *extra], check=True, capture_output=True)
        wall = time.perf_counter() - start
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    result = {
        "minutes": args.minutes,
        "channels": 4,
        "samples_per_channel": n,
        "report": args.report,
        "method": args.method or "default",
        "wall_s": wall,
        "peak_rss_mb": peak_mb,
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(
            f"{args.minutes:g} min x 4 channels at 1 kHz{' with report' if args.report else ''}: "
            f"{wall:.1f} s wall, "
            f"peak RSS of the reconstruct process {peak_mb:.0f} MB (target <= 1024 MB)"
        )


if __name__ == "__main__":
    main()
