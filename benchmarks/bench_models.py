"""Benchmark: cost per internal step of Virtual RPC through each kind of model.

The compiled linear kernel is the reference, timed in the same run; the compiled
nonlinear quarter car (spring and damper tables, both stops, lift-off) must stay within
2x of it. The Python protocol model (one call per step) is timed on a short record.

    python benchmarks/bench_models.py [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from timing import median_time

import equiroad
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.protocol import LinearQuarterCarModel

FS = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    base = equiroad.QuarterCar.paper()
    nonlinear = NonlinearQuarterCar(
        base,
        spring_table=((-0.1, -2500.0), (0.0, 0.0), (0.05, 900.0), (0.1, 2600.0)),
        damper_table=((-1.0, -900.0), (-0.1, -150.0), (0.0, 0.0), (0.1, 400.0), (1.0, 3000.0)),
        bump_stop_clearance=0.02,
        bump_stop_stiffness=2e5,
        rebound_stop_clearance=0.03,
        rebound_stop_stiffness=3e5,
        tyre_lift_off=True,
    )
    t = np.arange(30_000) / FS
    h = 0.01 * np.sin(2 * np.pi * 2 * t) + 0.004 * np.sin(2 * np.pi * 9 * t)
    accel = equiroad.simulate(h, FS, nonlinear).accel_unsprung
    steps = (accel.size - 1) * 100 + 1
    for model in (base, nonlinear):
        equiroad.reconstruct(accel[:100], FS, model)  # compile / load caches
    t_lin = median_time(lambda: equiroad.reconstruct(accel, FS, base))
    t_nl = median_time(lambda: equiroad.reconstruct(accel, FS, nonlinear))
    # forward simulation of the nonlinear model (what a report re-simulates), same steps
    t_sim = median_time(lambda: equiroad.simulate(h, FS, nonlinear))
    short = accel[:300]
    t_py = median_time(lambda: equiroad.reconstruct(short, FS, LinearQuarterCarModel()), 3)
    out = {
        "internal_steps": steps,
        "linear_ns_per_step": t_lin / steps * 1e9,
        "nonlinear_ns_per_step": t_nl / steps * 1e9,
        "nonlinear_over_linear": t_nl / t_lin,
        "nonlinear_simulate_ns_per_step": t_sim / steps * 1e9,
        "nonlinear_simulate_over_linear_vrpc": t_sim / t_lin,
        "python_protocol_ns_per_step": t_py / ((short.size - 1) * 100 + 1) * 1e9,
    }
    try:
        import tempfile

        from equiroad.models.fmu import FmuModel, build_quarter_car_fmu

        with tempfile.TemporaryDirectory() as folder:
            fmu = build_quarter_car_fmu(folder, base)
            model = FmuModel(fmu)
            t_fmu = median_time(lambda: equiroad.reconstruct(short, FS, model), 3)
            out["fmu_ns_per_step"] = t_fmu / ((short.size - 1) * 100 + 1) * 1e9
    except Exception as exc:  # the FMU path needs fmpy and gcc
        out["fmu_ns_per_step"] = None
        out["fmu_skipped"] = f"{type(exc).__name__}: {exc}"
    if args.json:
        print(json.dumps(out))
        return
    print(f"Virtual RPC, 30 s at 1 kHz, dt = 1e-5 s ({steps:,} steps)")
    print(f"  compiled linear     {out['linear_ns_per_step']:8.2f} ns/step")
    print(
        f"  compiled nonlinear  {out['nonlinear_ns_per_step']:8.2f} ns/step "
        f"({out['nonlinear_over_linear']:.2f}x linear; target <= 2x)"
    )
    print(
        f"  nonlinear forward simulation {out['nonlinear_simulate_ns_per_step']:.2f} ns/step "
        f"({out['nonlinear_simulate_over_linear_vrpc']:.2f}x linear Virtual RPC)"
    )
    print(f"  Python protocol     {out['python_protocol_ns_per_step']:8.0f} ns/step")
    if out["fmu_ns_per_step"] is not None:
        print(f"  FMU (fmpy)          {out['fmu_ns_per_step']:8.0f} ns/step")
    else:
        print(f"  FMU: skipped ({out['fmu_skipped']})")


if __name__ == "__main__":
    main()
