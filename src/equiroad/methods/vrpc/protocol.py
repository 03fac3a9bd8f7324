"""Virtual RPC with a black-box model (the protocol of :mod:`equiroad.models.protocol`).

The same loop as the compiled kernel (see :func:`equiroad.methods.vrpc.kernels.vrpc_chunk`),
in Python, one model call per internal step. With ``wheel_motion()`` the error's double
integral is z_TE - z_m exactly; without it, e'' is integrated twice numerically (held
over each step), which is the paper's literal reading and leaves the integration
constants free to drift slowly (a neutrally stable mode of the discrete loop).
"""

from __future__ import annotations

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.errors import ReconstructionDiverged
from equiroad.methods.registry import ProgressCallback
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc.common import (
    PAPER_DT,
    PAPER_GAINS,
    check_gains,
    check_loop,
    divergence_limit,
    internal_steps_per_sample,
    loop_result,
    preliminary_excitation,
)
from equiroad.models.protocol import VehicleModel

__all__ = [
    "virtual_rpc_model",
]


def virtual_rpc_model(
    accel: np.ndarray,
    fs: float,
    model: VehicleModel,
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    loop: str = "explicit",
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
) -> Reconstruction:
    """Virtual RPC through any :class:`~equiroad.models.protocol.VehicleModel`.

    Parameters as :func:`equiroad.methods.vrpc.loop.virtual_rpc`. With ``loop="implicit"``
    the derivative term's algebraic loop is solved with one extra model evaluation per
    step (a secant on h', exact for models whose acceleration is affine in h').

    Parameters
    ----------
    accel : ndarray
        Measured wheel acceleration (m/s^2), from rest.
    fs : float
        Sample rate (Hz).
    model : VehicleModel
        Any object with the protocol's methods.
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    dt : float
        Internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    highpass_hz : float, optional
        Drift-removal cut-off (Hz); off by default.
    progress : ProgressCallback, optional
        ``progress(samples_done, samples_total)``.
    """
    a_meas, z_pre, v_pre = preliminary_excitation(
        check_signal(accel, fs, "measured acceleration"), fs, highpass_hz
    )
    kp, ki, kd = check_gains(kp, ki, kd)
    implicit = check_loop(loop) == "implicit"
    n_sub = internal_steps_per_sample(fs, dt)
    step = 1.0 / (fs * n_sub)
    sample_dt = 1.0 / fs
    exact = callable(getattr(model, "wheel_motion", None))
    limit = divergence_limit(a_meas)
    n = a_meas.size
    out_h = np.empty(n)
    out_a = np.empty(n)
    model.reset()
    e = ed = ei = e_prev = edd_prev = 0.0
    report = max(1, n // 200)
    for k in range(n):
        a0, z0, v0 = a_meas[k], z_pre[k], v_pre[k]
        last = k == n - 1
        slope = 0.0 if last else (a_meas[k + 1] - a0) / sample_dt
        for j in range(n_sub):
            tau = j * step
            a_t = a0 + slope * tau
            zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
            vp = v0 + tau * (a0 + 0.5 * tau * slope)
            if exact:
                z_m, v_m = model.wheel_motion()  # type: ignore[attr-defined]  # optional
                e, ed = zp - z_m, vp - v_m
            ei += 0.5 * step * (e_prev + e)
            h = zp + kp * e + ki * ei + kd * ed
            base = vp + kp * ed + ki * e
            if implicit and kd:
                # a_S is affine in h' for the tyre damper: two evaluations give the slope
                a_rest = model.accel_unsprung(h, 0.0)
                slope_hd = model.accel_unsprung(h, 1.0) - a_rest
                hd = (base + kd * (a_t - a_rest)) / (1.0 + kd * slope_hd)
            else:
                hd = base + kd * edd_prev
            a_sim = model.accel_unsprung(h, hd)
            edd = a_t - a_sim
            if j == 0:
                out_h[k] = h
                out_a[k] = a_sim
                if not (abs(edd) <= limit):
                    raise ReconstructionDiverged(kp, ki, kd, k / fs, step)
                if last:
                    break
            model.step(h, hd, step)
            if not exact:
                e += step * ed + 0.5 * step * step * edd
                ed += step * edd
            e_prev = e
            edd_prev = edd
        if progress is not None and (k % report == 0 or last):
            progress(k + 1, n)
    return loop_result(
        out_h,
        out_a,
        a_meas,
        z_pre,
        fs,
        (kp, ki, kd),
        step,
        n_sub,
        loop,
        highpass_hz,
        None,
        model=type(model).__name__,
        error_integral="exact (wheel_motion)" if exact else "numerical",
    )
