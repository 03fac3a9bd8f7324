"""Benchmark: Virtual RPC on one 30 s channel at dt = 1e-5 s (3 M internal steps).

Reports the wall time of ``equiroad.reconstruct`` (JIT compile excluded), ns per internal
step, and the ratios against a plain-Python loop of the same arithmetic and a C loop of
the same arithmetic built with gcc -O2, all timed in this run (medians of repeats), since
these machines are shared and noisy.

    python benchmarks/bench_vrpc.py [--json] [--repeats 7]
"""

from __future__ import annotations

import argparse
import ctypes
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy import signal
from timing import median_time

import equiroad
from equiroad.analysis.integration import double_integrate
from equiroad.methods.vrpc.kernels import VRPC_STATE_SIZE, vrpc_chunk
from equiroad.methods.vrpc.loop import PAPER_DT, PAPER_GAINS
from equiroad.models.discretize import zoh

HERE = Path(__file__).resolve().parent
FS = 1000.0
DURATION_S = 30.0


def measured_signal() -> np.ndarray:
    """A road-like wheel acceleration: band-limited noise through the model."""
    rng = np.random.default_rng(2024)
    n = int(DURATION_S * FS)
    b, a = signal.butter(2, [0.5, 25.0], btype="band", fs=FS)
    road = signal.lfilter(b, a, rng.standard_normal(n)) * 0.004
    return equiroad.simulate(road, FS).accel_unsprung


def loop_inputs(accel: np.ndarray):
    model = equiroad.QuarterCar.paper()
    a, b, c, d = model.state_space()
    n_sub = round(1 / (FS * PAPER_DT))
    phi, gam = zoh(a, b, 1 / (FS * n_sub))
    z_pre, v_pre = double_integrate(accel, FS)
    limit = 1e3 * max(float(np.max(np.abs(accel))), 1.0)
    return phi, gam, c[0].copy(), d[0].copy(), z_pre, v_pre, n_sub, limit


def python_loop(phi, gam, c_acc, d_acc, accel, z_pre, v_pre, n_sub, kp, ki, kd, n_samples):
    """The kernel's arithmetic in plain Python (the 20x reference)."""
    phi = phi.tolist()
    gam = gam.tolist()
    c_acc = c_acc.tolist()
    d_acc = d_acc.tolist()
    accel = accel.tolist()
    z_pre = z_pre.tolist()
    v_pre = v_pre.tolist()
    sample_dt = 1 / FS
    dt = sample_dt / n_sub
    x = [0.0, 0.0, 0.0, 0.0]
    ei = e_prev = edd_prev = 0.0
    out_h = [0.0] * n_samples
    for k in range(n_samples):
        a0, z0, v0 = accel[k], z_pre[k], v_pre[k]
        slope = (accel[k + 1] - a0) / sample_dt
        for j in range(n_sub):
            tau = j * dt
            a_meas = a0 + slope * tau
            zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
            vp = v0 + tau * (a0 + 0.5 * tau * slope)
            e = zp - x[2]
            ed = vp - x[3]
            ei += 0.5 * dt * (e_prev + e)
            h = zp + kp * e + ki * ei + kd * ed
            hd = vp + kp * ed + ki * e + kd * edd_prev
            a_sim = sum(c_acc[i] * x[i] for i in range(4)) + d_acc[0] * h + d_acc[1] * hd
            edd = a_meas - a_sim
            if j == 0:
                out_h[k] = h
            x = [
                phi[r][0] * x[0] + phi[r][1] * x[1] + phi[r][2] * x[2] + phi[r][3] * x[3]
                + gam[r][0] * h + gam[r][1] * hd
                for r in range(4)
            ]  # fmt: skip
            e_prev = e
            edd_prev = edd
    return out_h


def build_c() -> ctypes.CDLL | None:
    if shutil.which("gcc") is None:
        return None
    build = HERE / "build"
    build.mkdir(exist_ok=True)
    lib = build / "vrpc_loop.so"
    src = HERE / "vrpc_loop.c"
    cmd = ["gcc", "-O2", "-shared", "-fPIC", "-o", str(lib), str(src), "-lm"]
    subprocess.run(cmd, check=True)
    dll = ctypes.CDLL(str(lib))
    dbl = ctypes.POINTER(ctypes.c_double)
    dll.vrpc_loop.restype = ctypes.c_long
    dll.vrpc_loop.argtypes = [dbl] * 7 + [
        ctypes.c_long, ctypes.c_double, ctypes.c_long, ctypes.c_double, ctypes.c_double,
        ctypes.c_double, dbl, dbl, dbl, ctypes.c_double,
    ]  # fmt: skip
    return dll


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()

    accel = measured_signal()
    kp, ki, kd = PAPER_GAINS["kp"], PAPER_GAINS["ki"], PAPER_GAINS["kd"]
    phi, gam, c_acc, d_acc, z_pre, v_pre, n_sub, limit = loop_inputs(accel)
    n = accel.size
    steps = (n - 1) * n_sub + 1

    equiroad.reconstruct(accel[:100], FS)  # JIT compile (or load the cache) first
    t_api = median_time(lambda: equiroad.reconstruct(accel, FS), args.repeats)

    out_h = np.empty(n)
    out_a = np.empty(n)

    def kernel():
        state = np.zeros(VRPC_STATE_SIZE)
        vrpc_chunk(
            phi, gam, c_acc, d_acc, accel, z_pre, v_pre, 1 / FS, n_sub,
            kp, ki, kd, False, state, 0, n, out_h, out_a, limit,
        )  # fmt: skip

    t_kernel = median_time(kernel, args.repeats)
    reference = out_h.copy()

    py_samples = 300  # 30 000 steps: enough for a stable per-step figure
    t_py = median_time(
        lambda: python_loop(
            phi, gam, c_acc, d_acc, accel, z_pre, v_pre, n_sub, kp, ki, kd, py_samples
        ),
        max(3, args.repeats // 2),
    )
    py_check = python_loop(
        phi, gam, c_acc, d_acc, accel, z_pre, v_pre, n_sub, kp, ki, kd, py_samples
    )
    py_ns = t_py / (py_samples * n_sub) * 1e9
    assert np.allclose(py_check, reference[:py_samples], rtol=1e-9, atol=1e-15)

    result = {
        "signal": f"{DURATION_S:g} s at {FS:g} Hz, dt = {PAPER_DT:g} s",
        "internal_steps": steps,
        "reconstruct_wall_s": t_api,
        "reconstruct_ns_per_step": t_api / steps * 1e9,
        "kernel_ns_per_step": t_kernel / steps * 1e9,
        "python_ns_per_step": py_ns,
        "speedup_vs_python": py_ns / (t_api / steps * 1e9),
    }
    dll = build_c()
    if dll is not None:
        dbl = ctypes.POINTER(ctypes.c_double)
        c_h = np.empty(n)
        c_a = np.empty(n)
        phi_c = np.ascontiguousarray(phi)
        gam_c = np.ascontiguousarray(gam)

        def ptr(x):
            return x.ctypes.data_as(dbl)

        def c_loop():
            state = np.zeros(VRPC_STATE_SIZE)
            dll.vrpc_loop(
                ptr(phi_c), ptr(gam_c), ptr(c_acc), ptr(d_acc), ptr(accel), ptr(z_pre),
                ptr(v_pre), n, 1 / FS, n_sub, kp, ki, kd, ptr(state), ptr(c_h), ptr(c_a), limit,
            )  # fmt: skip

        t_c = median_time(c_loop, args.repeats)
        assert np.allclose(c_h, reference, rtol=1e-9, atol=1e-15)
        result |= {
            "c_ns_per_step": t_c / steps * 1e9,
            "reconstruct_over_c": t_api / t_c,
            "kernel_over_c": t_kernel / t_c,
        }
    if args.json:
        print(json.dumps(result))
        return
    ns = result
    print(f"Virtual RPC, {result['signal']}: {steps:,} internal steps")
    print(f"  reconstruct      {t_api * 1e3:8.1f} ms  {ns['reconstruct_ns_per_step']:6.2f} ns/step")
    print(f"  kernel alone     {t_kernel * 1e3:8.1f} ms  {ns['kernel_ns_per_step']:6.2f} ns/step")
    print(f"  plain Python                 {py_ns:6.0f} ns/step")
    print(f"  speed-up of reconstruct over plain Python: {ns['speedup_vs_python']:.0f}x")
    if "c_ns_per_step" in result:
        t_c_ms = ns["c_ns_per_step"] * steps / 1e6
        print(f"  C loop, gcc -O2  {t_c_ms:8.1f} ms  {ns['c_ns_per_step']:6.2f} ns/step")
        print(
            f"  reconstruct / C = {ns['reconstruct_over_c']:.2f}, "
            f"kernel / C = {ns['kernel_over_c']:.2f}"
        )
    else:
        print("  C loop: gcc not found, skipped", file=sys.stderr)


if __name__ == "__main__":
    main()
