"""Benchmark: the report of a long recording against the reconstruction it reports on.

One channel at 1 kHz (default one hour, 3.6 M samples): Virtual RPC (dt 1e-5 s) and then
``reconstruction_report`` (open-loop re-simulation, metrics, three figures, the HTML
page), each a median of repeats in the same run; printed with their ratio and the page's
size.

    python benchmarks/bench_report.py [--json] [--minutes 60] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
from timing import band_limited_road, median_time

import equiroad
from equiroad.report.pages import reconstruction_report, run_metadata


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    fs = 1000.0
    n = int(args.minutes * 60 * fs)
    rng = np.random.default_rng(5)
    road = band_limited_road(n, fs, rng)
    accel = equiroad.simulate(road, fs).accel_unsprung
    equiroad.reconstruct(accel[:2000], fs)  # JIT outside the timing
    holder = {}

    def run_reconstruction():
        holder["rec"] = equiroad.reconstruct(accel, fs)

    t_rec = median_time(run_reconstruction, args.repeats)
    meta = run_metadata("bench", {"method": "vrpc"}, {"model": holder["rec"].model})
    with tempfile.TemporaryDirectory() as folder:
        index = Path(folder) / "index.html"

        def run_report():
            reconstruction_report(folder, [("wheel", holder["rec"])], meta, speed_m_s=20.0)

        run_report()  # first call imports matplotlib and compiles the simulation
        t_report = median_time(run_report, args.repeats)
        size_mb = index.stat().st_size / 1e6
    result = {
        "minutes": args.minutes,
        "samples": n,
        "reconstruct_s": t_rec,
        "report_s": t_report,
        "report_over_reconstruct": t_report / t_rec,
        "index_html_mb": size_mb,
    }
    if args.json:
        print(json.dumps(result))
        return
    print(
        f"{args.minutes:g} min at 1 kHz ({n} samples): reconstruct {t_rec:.2f} s, "
        f"report {t_report:.2f} s ({t_report / t_rec:.2f}x the reconstruction), "
        f"index.html {size_mb:.2f} MB"
    )


if __name__ == "__main__":
    main()
