"""Benchmark: the paper's 10x10x10 gain grid on a 30 s signal at dt = 1e-5 s.

3e9 gain-set steps through ``equiroad.tuning.grid_tune`` (vectorised batch kernel on a
local process pool, one process per core), against running the same 1000 simulations
one by one with the single-run kernel (``equiroad.reconstruct``), in the same run.

    python benchmarks/bench_tune.py [--json] [--single N]

``--single N`` times only N of the one-by-one runs and scales to 1000 (default: all).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import equiroad
from equiroad.executors import default_workers, open_executor
from equiroad.tuning import default_training_case, grid_tune
from equiroad.tuning.ranges import PAPER_RANGES, parse_range


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--single", type=int, default=1000)
    args = parser.parse_args()

    case = default_training_case(duration_s=30.0)
    steps = (case.accel.size - 1) * 100 + 1
    equiroad.reconstruct(case.accel[:100], case.fs)  # compile / load caches
    with open_executor() as pool:
        grid_tune(case, kp_range="1:1:1", ki_range="0:0:1", kd_range="0:0:1", executor=pool)
        start = time.perf_counter()
        result = grid_tune(case, executor=pool)
        grid_wall = time.perf_counter() - start

    kp, ki, kd = (parse_range(PAPER_RANGES[k]).values() for k in ("kp", "ki", "kd"))
    combos = [(p, i, d) for p in kp for i in ki for d in kd]
    count = max(1, min(args.single, len(combos)))
    pick = np.linspace(0, len(combos) - 1, count).round().astype(int)
    start = time.perf_counter()
    for index in pick:
        p, i, d = combos[index]
        equiroad.reconstruct(case.accel, case.fs, kp=p, ki=i, kd=d)
    single_wall = (time.perf_counter() - start) * len(combos) / count

    gain_set_steps = steps * len(combos)
    out = {
        "grid_shape": list(result.errors.shape),
        "gain_set_steps": gain_set_steps,
        "workers": default_workers(),
        "grid_wall_s": grid_wall,
        "grid_ns_per_gain_set_step": grid_wall / gain_set_steps * 1e9,
        "one_by_one_wall_s": single_wall,
        "one_by_one_runs_timed": count,
        "speedup": single_wall / grid_wall,
        "best": result.best(),
    }
    if args.json:
        print(json.dumps(out))
        return
    print(
        f"gain grid {out['grid_shape']}, {gain_set_steps:.3g} gain-set steps, "
        f"{out['workers']} worker processes"
    )
    print(
        f"  grid_tune            {grid_wall:7.2f} s  "
        f"({out['grid_ns_per_gain_set_step']:.2f} ns per gain-set step)"
    )
    print(f"  1000 runs one by one {single_wall:7.2f} s  ({count} timed)")
    print(f"  speed-up {out['speedup']:.1f}x; best {out['best']}")


if __name__ == "__main__":
    main()
