"""One entry point and one result type for every estimator."""

from __future__ import annotations

from typing import Literal

import numpy as np

from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc import PAPER_DT, PAPER_GAINS, Loop, ProgressCallback, virtual_rpc
from equiroad.models.quarter_car import QuarterCar

Method = Literal["vrpc", "inverse", "rpc", "kalman"]
#: Estimators available.
METHODS: tuple[str, ...] = ("vrpc", "inverse", "rpc", "kalman")
#: Estimators that need a linear model (its frequency response or state space).
LINEAR_ONLY: tuple[str, ...] = ("inverse", "kalman")


def reconstruct(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    method: Method = "vrpc",
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    loop: Loop = "explicit",
    highpass_hz: float | None = None,
    noise: str | float | None = None,
    progress: ProgressCallback | None = None,
) -> Reconstruction:
    """Reconstruct the kinematic road excitation from a measured wheel acceleration.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung vertical acceleration (m/s^2), uniformly sampled from t = 0.
    fs : float
        Sample rate (Hz), at least 50 Hz.
    model : QuarterCar, optional
        Vehicle model; the paper's Table 1 by default.
    method : {"vrpc", "inverse", "rpc", "kalman"}
        ``"vrpc"`` the paper's Virtual RPC loop; ``"inverse"`` the exact frequency-domain
        inverse of the linear model; ``"rpc"`` iterative offline RPC against the model;
        ``"kalman"`` a Kalman filter and RTS smoother on an augmented state.
    kp, ki, kd : float
        Virtual RPC PID gains (paper Table 2: 25, 0, 0.194).
    dt : float
        Virtual RPC largest internal step (s), 1e-5 as in the paper.
    loop : {"explicit", "implicit"}
        Virtual RPC loop variant: the paper's (``"explicit"``) or the one that solves the
        derivative term's algebraic loop exactly (``"implicit"``, kd unbounded).
    highpass_hz : float, optional
        Low-frequency regularisation / drift removal (Hz): off by default for vrpc (as
        in the paper), 0.3 Hz by default for inverse and rpc, 0.1 Hz for kalman (the
        excitation's unobservable level).
    noise : float or str, optional
        Kalman measurement-noise RMS (m/s^2) or share ("3%"); estimated when omitted.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` (vrpc).

    Returns
    -------
    Reconstruction
        ``.time``, ``.excitation`` (m), ``.accel_simulated``, ``.accel_measured``, ...

    Examples
    --------
    >>> import numpy as np, equiroad
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> meas = equiroad.simulate(0.003 * np.sin(2 * np.pi * 5 * t), fs).accel_unsprung
    >>> rec = equiroad.reconstruct(meas, fs)
    >>> bool(rec.rms_accel_error < 0.05 * np.std(meas))
    True
    """
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; available: {', '.join(METHODS)}")
    if method in LINEAR_ONLY and model is not None and not isinstance(model, QuarterCar):
        usable = ", ".join(m for m in METHODS if m not in LINEAR_ONLY)
        raise InputError(f"method {method!r} needs a linear model; for this model use: {usable}")
    if method == "vrpc":
        return virtual_rpc(
            accel, fs, model, kp=kp, ki=ki, kd=kd, dt=dt, loop=loop, highpass_hz=highpass_hz,
            progress=progress,
        )  # fmt: skip
    if method == "inverse":
        from equiroad.methods.inverse import DEFAULT_HIGHPASS_HZ, model_inverse

        return model_inverse(accel, fs, model, highpass_hz=highpass_hz or DEFAULT_HIGHPASS_HZ)
    if method == "rpc":
        from equiroad.methods.inverse import DEFAULT_HIGHPASS_HZ
        from equiroad.methods.rpc import iterative_rpc

        return iterative_rpc(accel, fs, model, highpass_hz=highpass_hz or DEFAULT_HIGHPASS_HZ)
    from equiroad.methods.kalman import kalman_smoother

    if highpass_hz is None:
        return kalman_smoother(accel, fs, model, noise=noise)
    return kalman_smoother(accel, fs, model, noise=noise, highpass_hz=highpass_hz)
