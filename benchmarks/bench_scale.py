"""Benchmark: a long four-channel recording at 1 kHz through ``equiroad reconstruct --all``.

Writes the recording as RPC III, runs the command on it in a child process and reports
the wall time and the child's peak resident memory (VmHWM, read by the child itself as
it ends: a peak taken from the parent's rusage would count the parent's own pages, which
the child holds between fork and exec). Targets (issue 17): one hour with ``--report`` at
most 600 MB; eight hours at most 800 MB, in under 8x the one-hour time (``--scale-to 8``
runs both, one after the other, and gives the ratio); one hour with Virtual RPC at most
8 s.

    python benchmarks/bench_scale.py [--json] [--minutes 60] [--report] [--method vrpc]
        [--mode auto|stream|in-memory] [--scale-to HOURS] [--input .rsp|.csv|.mf4|.h5|.mat]
"""

from __future__ import annotations

import argparse
import json
import os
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

#: Run in the child: the command, then its own peak memory into the file it is given.
_CHILD = """
import sys
sys.argv = ["equiroad", *sys.argv[1:]]
try:
    from equiroad.cli.app import main
    code = main()  # a failed command is no measurement: the parent sees its exit code
finally:
    with open("/proc/self/status") as status:
        peak = next(line.split()[1] for line in status if line.startswith("VmHWM"))
    with open(__import__("os").environ["EQUIROAD_BENCH_PEAK"], "w") as out:
        out.write(peak)
raise SystemExit(code)
"""


def _recording(folder: Path, minutes: float, fs: float = 1000.0, suffix: str = ".rsp") -> Path:
    n = int(minutes * 60 * fs)
    rng = np.random.default_rng(3)
    channels = []
    for name in ("FL", "FR", "RL", "RR"):
        road = band_limited_road(n, fs, rng)
        channels.append(Channel(name, equiroad.simulate(road, fs).accel_unsprung, fs, "m/s2"))
    return write_recording(folder / f"drive_{minutes:g}min{suffix}", Recording(channels))


def _run(source: Path, folder: Path, args) -> dict:
    out = folder / "road.drv"
    peak_file = folder / "peak.txt"
    command = [sys.executable, "-c", _CHILD, "reconstruct", str(source), "-o", str(out), "--all",
               "--force"]  # fmt: skip
    if args.report:
        command += ["--report", str(folder / "report")]
    if args.method:
        command += ["--method", args.method]
    if args.mode != "auto":
        command += [f"--{args.mode}"]
    env = {**os.environ, "EQUIROAD_BENCH_PEAK": str(peak_file)}
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"reconstruct failed ({done.returncode}): {done.stderr[-2000:]}")
    return {"wall_s": wall, "peak_rss_mb": int(peak_file.read_text()) / 1024}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--report", action="store_true", help="also write the HTML report")
    parser.add_argument("--method", default=None, help="estimator (default: the model's)")
    parser.add_argument("--mode", choices=("auto", "stream", "in-memory"), default="auto")
    parser.add_argument("--input", default=".rsp", choices=(".rsp", ".csv", ".mf4", ".h5", ".mat"),
                        help="the recording's format, by its extension")  # fmt: skip
    parser.add_argument("--scale-to", type=float, default=None, metavar="HOURS",
                        help="also run a record this long (h), and the time ratio")  # fmt: skip
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        lengths = [args.minutes] + ([60.0 * args.scale_to] if args.scale_to else [])
        for minutes in lengths:
            source = _recording(folder, minutes, suffix=args.input)
            measured = _run(source, folder, args)
            source.unlink()
            results.append({"minutes": minutes, "channels": 4, "samples_per_channel":
                            int(minutes * 60e3), "report": args.report, "method":
                            args.method or "default", "mode": args.mode,
                            "input": args.input, **measured})  # fmt: skip
    if len(results) == 2:
        results[1]["time_ratio"] = results[1]["wall_s"] / results[0]["wall_s"]
        results[1]["length_ratio"] = results[1]["minutes"] / results[0]["minutes"]
    for result in results:
        if args.json:
            print(json.dumps(result))
            continue
        ratio = f", {result['time_ratio']:.2f}x the first" if "time_ratio" in result else ""
        print(
            f"{result['minutes']:g} min x 4 channels at 1 kHz"
            f"{' with report' if args.report else ''} ({result['method']}, {args.mode}): "
            f"{result['wall_s']:.1f} s wall{ratio}, peak RSS {result['peak_rss_mb']:.0f} MB"
        )


if __name__ == "__main__":
    main()
