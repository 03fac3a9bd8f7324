"""The paper's "Virtual RPC" estimator (Section 2), compiled.

1. z_TE = measured unsprung acceleration integrated twice (preliminary excitation).
2. The model, driven by the corrected excitation, gives the simulated acceleration a_S.
3. e'' = a_T - a_S is integrated twice and passed through a PID (kp, ki, kd): z_C.
4. h = z_TE + z_C drives the model at the next internal step.

The loop runs at a fixed internal step (1e-5 s by default, as in the paper) with the
measurement linearly interpolated onto it; results are kept at the measured samples
only, so memory scales with the number of samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc_response import derivative_gain_bound
from equiroad.models.discretize import zoh
from equiroad.models.kernels import VRPC_STATE_SIZE, vrpc_chunk
from equiroad.models.quarter_car import QuarterCar

#: The paper's Table 2 gains.
PAPER_GAINS = {"kp": 25.0, "ki": 0.0, "kd": 0.194}
#: The paper's internal step (s).
PAPER_DT = 1e-5
#: Internal steps per kernel call, so progress can be reported on long records.
_STEPS_PER_CHUNK = 250_000
#: A loop whose acceleration error exceeds this many times the measured peak diverged.
_DIVERGENCE_FACTOR = 1e3

ProgressCallback = Callable[[int, int], None]


def internal_steps_per_sample(fs: float, dt: float) -> int:
    """Number of internal steps per sample interval: the smallest with step <= ``dt``."""
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"internal step dt must be a positive number of seconds, got {dt!r}")
    ratio = 1.0 / (fs * dt)
    n_sub = max(1, math.ceil(ratio - 1e-9 * ratio))
    if n_sub > 10_000_000:
        raise InputError(f"internal step dt={dt:g} s is too small for a {fs:g} Hz signal")
    return n_sub


def check_gains(kp: float, ki: float, kd: float) -> tuple[float, float, float]:
    """Validate PID gains (finite numbers) and return them as floats."""
    out = []
    for name, value in (("kp", kp), ("ki", ki), ("kd", kd)):
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(f"gain {name} must be a number, got {value!r}") from None
        if not math.isfinite(number):
            raise InputError(f"gain {name} must be finite, got {value!r}")
        out.append(number)
    return out[0], out[1], out[2]


def virtual_rpc(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    progress: ProgressCallback | None = None,
) -> Reconstruction:
    """Reconstruct the excitation with the paper's Virtual RPC loop.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung (wheel) vertical acceleration (m/s^2), uniformly sampled,
        starting at t = 0 from rest.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        Vehicle model (paper Table 1 by default).
    kp, ki, kd : float
        PID gains acting on the twice-integrated acceleration error (paper: 25, 0, 0.194).
    dt : float
        Largest internal step (s). The step used divides the sample interval evenly:
        ``1 / (fs * ceil(1 / (fs * dt)))``; it is reported in ``parameters["dt"]``.
    progress : callable, optional
        Called as ``progress(samples_done, samples_total)`` while the loop runs.

    Returns
    -------
    Reconstruction

    Raises
    ------
    ReconstructionDiverged
        When the loop becomes unstable (the acceleration error grows beyond 1000 times
        the measured peak); the error names the gains and the time.
    """
    model = QuarterCar.paper() if model is None else model
    a_meas = check_signal(accel, fs, "measured acceleration")
    kp, ki, kd = check_gains(kp, ki, kd)
    n_sub = internal_steps_per_sample(fs, dt)
    step = 1.0 / (fs * n_sub)
    z_pre, v_pre = double_integrate(a_meas, fs)
    a, b, c, d = model.state_space()
    phi, gam = zoh(a, b, step)
    n = a_meas.size
    out_h = np.empty(n)
    out_a = np.empty(n)
    state = np.zeros(VRPC_STATE_SIZE)
    limit = _DIVERGENCE_FACTOR * max(float(np.max(np.abs(a_meas))), 1.0)
    chunk = max(1, _STEPS_PER_CHUNK // n_sub)
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        k = vrpc_chunk(
            phi, gam, c[0], d[0], a_meas, z_pre, v_pre, 1.0 / fs, n_sub,
            kp, ki, kd, state, start, stop, out_h, out_a, limit,
        )  # fmt: skip
        if k >= 0:
            raise ReconstructionDiverged(kp, ki, kd, k / fs, step, hint=_stability_hint(model, kd))
        if progress is not None:
            progress(stop, n)
    return Reconstruction(
        time=np.arange(n) / fs,
        excitation=out_h,
        accel_simulated=out_a,
        accel_measured=a_meas,
        preliminary_excitation=z_pre,
        method="vrpc",
        parameters={"kp": kp, "ki": ki, "kd": kd, "dt": step, "steps_per_sample": n_sub},
        model=model,
    )


def _stability_hint(model: QuarterCar, kd: float) -> str:
    bound = derivative_gain_bound(model)
    if kd >= 0.9 * bound:
        return (
            f"the derivative term reaches the tyre damper one step late, which bounds kd below "
            f"about m/c_m = {bound:.3g} for this model"
        )
    return "try smaller gains"
