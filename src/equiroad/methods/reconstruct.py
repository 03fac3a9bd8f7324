"""One entry point for every estimator: :func:`reconstruct` looks the method up in the
registry (:mod:`equiroad.methods.registry`) and passes it the options it takes."""

from __future__ import annotations

from typing import Any

import numpy as np

from equiroad.methods.registry import ProgressCallback, estimator
from equiroad.methods.result import Reconstruction

__all__ = ["reconstruct"]


def reconstruct(
    accel: np.ndarray,
    fs: float,
    model: Any = None,
    method: str = "vrpc",
    *,
    progress: ProgressCallback | None = None,
    **options: Any,
) -> Reconstruction:
    """Reconstruct the kinematic road excitation from a measured wheel acceleration.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung vertical acceleration (m/s^2), uniformly sampled from t = 0.
    fs : float
        Sample rate (Hz), at least 50 Hz.
    model : QuarterCar, NonlinearQuarterCar or VehicleModel, optional
        Vehicle model; the paper's Table 1 by default. Each method says which models it
        accepts (:func:`equiroad.methods.registry.describe_estimators`).
    method : str
        A registered estimator: ``"vrpc"`` the paper's Virtual RPC loop (default);
        ``"inverse"`` the exact frequency-domain inverse of the linear model; ``"rpc"``
        iterative offline RPC against the model; ``"kalman"`` a Kalman filter and RTS
        smoother on an augmented state; or one added with
        :func:`~equiroad.methods.registry.register_estimator`.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` for estimators that report it (vrpc).
    **options
        The method's options, each with a default: for ``"vrpc"`` ``kp``, ``ki``, ``kd``
        (paper Table 2: 25, 0, 0.194), ``dt`` (s, 1e-5), ``loop`` ("explicit" or
        "implicit") and ``highpass_hz`` (off); for ``"inverse"`` and ``"rpc"``
        ``highpass_hz`` (0.3 Hz) and more; for ``"kalman"`` ``noise`` (m/s^2 or "3%"),
        ``highpass_hz`` (0.1 Hz). ``equiroad methods`` lists them all with their units.

    Returns
    -------
    Reconstruction
        ``.time``, ``.excitation`` (m), ``.accel_simulated``, ``.accel_measured``, ...

    Raises
    ------
    InputError
        For an unknown method, an option the method does not take (naming the method's
        valid options), a model it cannot use, or bad input data.
    ReconstructionDiverged
        When a closed loop becomes unstable.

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
    spec = estimator(method)
    chosen = spec.make_options(options)
    spec.check_model(model)
    return spec.run(accel, fs, model, chosen, progress)
