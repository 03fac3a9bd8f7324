"""One entry point for every estimator: :func:`reconstruct` looks the method up in the
registry (:mod:`equiroad.methods.registry`), passes it the options it takes, and fixes
what no estimator can observe the same way for all of them
(:mod:`equiroad.methods.conditioning`)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.methods.conditioning import Conditioning
from equiroad.methods.registry import ProgressCallback, estimator
from equiroad.methods.result import Reconstruction

__all__ = [
    "DEFAULT_METHOD",
    "FALLBACK_METHOD",
    "VRPC_ONLY_OPTIONS",
    "default_method",
    "reconstruct",
]

#: The estimator used when none is named: the causal model inverse (see the README,
#: "Why the default is what it is").
DEFAULT_METHOD = "inverse"
#: The estimator for a model the default cannot invert (nonlinear, FMU, user's code).
FALLBACK_METHOD = "vrpc"
#: Options only Virtual RPC takes: given without a method, they choose it.
VRPC_ONLY_OPTIONS = ("kp", "ki", "kd", "dt", "loop")


def default_method(model: Any = None) -> str:
    """The estimator used for ``model`` when none is named.

    Parameters
    ----------
    model : object, optional
        A vehicle model, or None for Table 1.

    Returns
    -------
    str
        :data:`DEFAULT_METHOD` when it accepts the model, else :data:`FALLBACK_METHOD`.
    """
    if model is None or estimator(DEFAULT_METHOD).accepts_model(model):
        return DEFAULT_METHOD
    return FALLBACK_METHOD


def reconstruct(
    accel: np.ndarray,
    fs: float,
    model: Any = None,
    method: str | None = None,
    *,
    conditioning: Conditioning | None = None,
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
    method : str, optional
        A registered estimator: ``"inverse"`` the exact inverse of the linear model
        (the default for a linear model); ``"vrpc"`` the paper's Virtual RPC loop (the
        default for any other model, and when Virtual RPC's own options ``kp``, ``ki``,
        ``kd``, ``dt`` or ``loop`` are given); ``"rpc"`` iterative offline RPC against the model;
        ``"kalman"`` a Kalman filter and RTS smoother on an augmented state; or one added
        with :func:`~equiroad.methods.registry.register_estimator`.
    conditioning : Conditioning, optional
        How the measurement's mean and the excitation's trend and low band are fixed,
        the same for every method (:mod:`equiroad.methods.conditioning`). By default the
        record is taken to start mid-drive: the mean is removed (gravity is detected),
        the trend is removed and the low band is cut at 0.2 Hz. ``Conditioning(record=
        "from-rest")`` for a record that starts at rest, ``"event"`` for one that starts
        and ends at rest; ``Conditioning.as_measured()`` takes the record as it is, from
        rest (the paper's way, as ``verify`` does).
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
        ``.time``, ``.excitation`` (m), ``.accel_simulated``, ``.accel_measured`` (the
        measurement the estimator saw: its mean removed unless kept), ``.conditioning``.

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
    >>> truth = 0.003 * np.sin(2 * np.pi * 5 * t)
    >>> meas = equiroad.simulate(truth, fs).accel_unsprung  # simulated from rest
    >>> rec = equiroad.reconstruct(meas, fs, conditioning=equiroad.Conditioning("from-rest"))
    >>> rec.method, bool(np.max(np.abs(rec.excitation - truth)) < 0.005 * 0.003)
    ('inverse', True)
    """
    if method is None:
        # Virtual RPC's own settings (gains, internal step, loop) choose it
        method = "vrpc" if set(options) & set(VRPC_ONLY_OPTIONS) else default_method(model)
    spec = estimator(method)
    conditioning = Conditioning() if conditioning is None else conditioning
    if "start" in spec.option_names() and options.get("start") is None:
        # an estimator that can use the record's start state gets it from its kind
        moving = conditioning.record == "mid-drive"
        options = {**options, "start": "moving" if moving else "rest"}
    chosen = spec.make_options(options)
    spec.check_model(model)
    measured = check_signal(accel, fs, "measured acceleration")
    used, mean = conditioning.condition_measurement(measured)
    rec = spec.run(used, fs, model, chosen, progress)
    info = {
        **conditioning.describe(), "mean_m_s2": mean.mean_m_s2, "gravity": mean.gravity,
        "mean_removed_m_s2": mean.removed_m_s2,
    }  # fmt: skip
    if conditioning.is_identity:
        return dataclasses.replace(rec, conditioning=info)
    excitation = conditioning.condition_excitation(rec.excitation, fs)
    simulated = rec.accel_simulated
    from equiroad.methods.assessment import can_resimulate, open_loop_accel

    if not spec.in_loop and can_resimulate(rec.model):
        # an offline estimate's own response is re-simulated for the conditioned estimate
        moving = conditioning.record == "mid-drive"
        simulated = open_loop_accel(excitation, fs, rec.model, moving=moving)
    return dataclasses.replace(
        rec, excitation=excitation, accel_simulated=simulated, conditioning=info
    )
