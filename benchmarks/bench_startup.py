"""Start-up time of the command line: process start to exit, median of runs.

Targets (issue 12): ``equiroad --help``, ``--version`` and ``info FILE`` under 0.3 s.
References timed in the same run: a bare interpreter (``python -c pass``) and the two
imports no command can avoid (``import numpy, typer``), so the ratios say what equiroad
adds on this machine, whatever its load.

    python benchmarks/bench_startup.py [--repeats 15]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def median_run(command: list[str], repeats: int) -> float:
    """Median wall time (s) of running ``command`` to its exit."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    import numpy as np

    from equiroad.io.csv import write_csv

    exe = shutil.which("equiroad") or sys.exit("equiroad is not on PATH (pip install .)")
    with tempfile.TemporaryDirectory() as tmp:
        t = np.arange(60_000) / 1000.0
        csv = write_csv(Path(tmp) / "drive.csv", {"time": t, "accel_unsprung": np.sin(t)})
        cases = {
            "python -c pass": [sys.executable, "-c", "pass"],
            "python -c 'import numpy, typer'": [sys.executable, "-c", "import numpy, typer"],
            "equiroad --version": [exe, "--version"],
            "equiroad --help": [exe, "--help"],
            "equiroad info (60 s at 1 kHz, csv)": [exe, "info", str(csv)],
        }
        results = {name: median_run(cmd, args.repeats) for name, cmd in cases.items()}
    base = results["python -c 'import numpy, typer'"]
    print(f"median of {args.repeats} runs; ratio to 'import numpy, typer'")
    for name, seconds in results.items():
        target = "" if name.startswith("python") else ("  ok" if seconds < 0.3 else "  OVER 0.3 s")
        print(f"{name:<40} {seconds:7.3f} s  {seconds / base:5.2f}x{target}")


if __name__ == "__main__":
    main()
