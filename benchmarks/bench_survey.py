"""Benchmark: ``survey`` of one hour at 1 kHz, four wheel channels, a speed channel
(issue 15's target: under 60 s on this machine).

A class C road at 20 m/s, the paper's car, four wheels (the same road scaled, so the
channels differ), the speed varying 15-25 m/s; the recording is a MAT file (a CSV of
this size is slow to read, which would be timed too). The reference timed in the same
run is one reconstruction (the default inverse) of one channel.

Measured: 26.7 s for 60 min (2880 segments), 7.5 times one channel's reconstruction.

    python benchmarks/bench_survey.py [--minutes 60] [--repeats 1]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import median_time

import equiroad
from equiroad.io.formats import write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.workflows.survey import survey

FS = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    seconds = 60.0 * args.minutes
    t, h = road_excitation(20.0, seconds, FS, gd_of_class("C"), seed=1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    speed = 20.0 + 5.0 * np.sin(2 * np.pi * t / 300.0)
    wheels = [Channel(name, scale * accel, FS, "m/s2") for name, scale in
              (("FL", 1.0), ("FR", 0.9), ("RL", 1.1), ("RR", 0.8))]  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "drive.mat"
        write_recording(path, Recording([*wheels, Channel("v", speed, FS, "m/s")]))
        reference = median_time(lambda: equiroad.reconstruct(accel, FS), args.repeats)
        start = time.perf_counter()
        result = survey(path, speed_channel="v", all_channels=True)
        wall = time.perf_counter() - start
    segments = sum(len(c.segments) for c in result.channels)
    print(
        f"{args.minutes:g} min x 4 channels at {FS:g} Hz: survey {wall:.1f} s "
        f"({segments} segments; target under 60 s); one channel's reconstruction "
        f"{reference:.2f} s, ratio {wall / reference:.1f}"
    )


if __name__ == "__main__":
    main()
