"""Iterative RPC on any measured response(s): the drive corrected until the model's
responses match every target, each channel weighed by its noise.

The first drive is the spectral inverse of the targets (:func:`equiroad.methods.inverse.causal.
target_inverse`: per frequency the noise-weighted least-squares fit of every channel).
Each iteration simulates the model for the drive, takes every channel's error and adds
the same weighted inverse of those errors:

    drive_(k+1) = drive_k + gain * inverse(targets - responses(drive_k)).

The inverse is the *discrete* one, of the responses :func:`equiroad.models.simulate.
simulate` actually computes (:func:`~equiroad.models.simulate.discrete_frequency_response`),
of the model's linear part for a nonlinear car. Per frequency the correction times the
response is then |T|^2 W / sum |T|^2 in [0, 1] for the linear car, and the iteration is
a contraction, not an amplifier, up to the Nyquist frequency.

Two things keep it honest on measured data:

- The error is judged noise-weighted, RMS(e_i / s_i) over the channels in % of
  RMS(y_i / s_i), and the iteration stops at the noise (the discrepancy principle): a
  residual below what the noise alone leaves is fitting the noise.
- A record that starts mid-drive is simulated from the straight-line lead-in of
  :func:`equiroad.methods.evidence.assessment.open_loop_responses`, and judged and corrected
  only after :data:`SETTLE_S`: from rest, the step of the drive's first value, fed back
  through a non-causal inverse, grew from one iteration to the next (a tyre-force
  target: 1.7 % after the first, 38 % after the fifth iteration).

For the linear car the first drive is already the weighted inverse (the iteration only
refits the regularised bands, which is the noise), so it stops there; a nonlinear car
iterates as a Newton-like method with its linear part's inverse.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.evidence.assessment import open_loop_responses
from equiroad.methods.result import Reconstruction
from equiroad.methods.rpc.iteration import iterate
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import discrete_frequency_response

__all__ = ["SETTLE_S", "TARGET_GAIN", "target_rpc"]

#: Seconds at a mid-drive record's start that are neither judged nor corrected.
SETTLE_S = 2.0
#: The default relaxation of the drive update. A nonlinear car's linear part
#: over-corrects where the car is stiffer (a bump stop): on a class C road at 20 m/s
#: through Table 1's car with a bump stop at 10 mm, 1 % noise, a tyre-force target
#: diverged with gain 1 (51 % weighted error, then 87 % at iteration 7) and reached the
#: noise with 0.5 (1.13 %, 0.04 mm in band 0.5-30 Hz, in 20 iterations).
TARGET_GAIN = 0.5


def target_rpc(
    measured: np.ndarray,
    fs: float,
    model: Any,
    targets: tuple[str, ...],
    noise_rms: list[float],
    *,
    moving: bool,
    gain: float = TARGET_GAIN,
    max_iterations: int = 20,
    tolerance_pct: float = 0.02,
    highpass_hz: float | None = None,
    lowpass_hz: float | None = None,
    pad_s: float | None = None,
) -> Reconstruction:
    """Iterative RPC of the drive against one or more measured responses.

    Parameters
    ----------
    measured : ndarray, shape (N,) or (N, p)
        The measured responses, one column per target (SI), their means removed.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, NonlinearQuarterCar or StateSpaceModel, optional
        The vehicle model (Table 1 by default).
    targets : tuple of str
        The responses measured (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`).
    noise_rms : list of float
        Each channel's noise RMS (its unit): the weights, and the residual at which the
        iteration stops.
    moving : bool
        The record starts mid-drive (module notes).
    gain : float
        Relaxation factor of the drive update, in (0, 1.5].
    max_iterations : int
        Iterations at most.
    tolerance_pct : float
        Stop at this weighted RMS error (% of the weighted targets' RMS), or at the
        noise, whichever is larger.
    highpass_hz, lowpass_hz, pad_s : float, optional
        Regularisation and padding of the inverse (:func:`~equiroad.methods.inverse.causal.
        target_inverse`).

    Returns
    -------
    Reconstruction
        ``accel_simulated`` and ``accel_measured`` are the first target's; ``details``
        as :func:`~equiroad.methods.rpc.iterative.iterative_rpc`'s, with ``noise_floor_pct`` (the
        weighted error that the noise alone leaves) and ``target_rms_error`` (per target,
        in its unit, over the judged samples).
    """
    from equiroad.methods.inverse.causal import SPECTRAL_HIGHPASS_HZ, target_inverse
    from equiroad.models.state_space import StateSpaceModel

    model = QuarterCar.paper() if model is None else model
    linear: Any
    if isinstance(model, NonlinearQuarterCar):
        linear = model.base
    elif isinstance(model, (QuarterCar, StateSpaceModel)):
        linear = model
    else:
        raise InputError(
            f"method 'rpc' takes targets other than the wheel acceleration for a quarter car, "
            f"a nonlinear one or a model from data, not a {type(model).__name__}", "target",
        )  # fmt: skip
    if not (0 < gain <= 1.5):
        raise InputError(f"must be in (0, 1.5], got {gain!r}", "gain")
    y = np.asarray(measured, dtype=float)
    y = y[:, None] if y.ndim == 1 else y
    n, p = y.shape
    scale = np.array([max(float(s), 1e-300) for s in noise_rms])
    highpass = SPECTRAL_HIGHPASS_HZ if highpass_hz is None else highpass_hz

    def transfer(f: np.ndarray) -> dict[str, np.ndarray]:
        return discrete_frequency_response(linear, fs, f)

    def invert(columns: np.ndarray) -> np.ndarray:
        return target_inverse(columns, fs, linear, targets, list(scale), highpass,
                              lowpass_hz, pad_s, transfer=transfer).excitation  # fmt: skip

    start = min(round(SETTLE_S * fs), n // 4) if moving else 0
    judged = np.zeros(n * p, dtype=bool)
    for k in range(p):
        judged[k * n + start : (k + 1) * n] = True
    # corrections fade in over the settling time: a step in the error would be a step
    # in the drive
    keep = np.ones(n)
    keep[:start] = 0.5 - 0.5 * np.cos(np.pi * np.arange(start) / max(start, 1))

    def flat(columns: np.ndarray) -> np.ndarray:
        return (columns / scale).T.ravel()

    def simulator(drive: np.ndarray) -> np.ndarray:
        return flat(np.column_stack(open_loop_responses(drive, fs, model, moving, targets)))

    def correct(drive: np.ndarray, error: np.ndarray) -> np.ndarray:
        columns = error.reshape(p, n).T * scale * keep[:, None]
        return drive + gain * invert(columns)

    weighted = flat(y)
    noise_floor_pct = 100.0 / float(np.sqrt(np.mean(weighted[judged] ** 2)))
    drive, response, details = iterate(
        weighted, invert(y), simulator, judged, correct, int(max_iterations),
        max(tolerance_pct, noise_floor_pct), remove_line=False, exact=linear is model,
        exact_message="exact for the linear model (its weighted inverse)",
    )  # fmt: skip
    responses = response.reshape(p, n).T * scale
    details["noise_floor_pct"] = noise_floor_pct
    details["target_rms_error"] = {
        name: float(np.sqrt(np.mean((y[start:, k] - responses[start:, k]) ** 2)))
        for k, name in enumerate(targets)
    }
    parameters: dict[str, Any] = {
        "gain": gain, "max_iterations": int(max_iterations), "tolerance_pct": tolerance_pct,
        "update": "model", "targets": list(targets), "highpass_hz": highpass,
        "noise_by_target": dict(zip(targets, map(float, scale), strict=True)),
    }  # fmt: skip
    return Reconstruction(
        time=np.arange(n) / fs,
        excitation=drive,
        accel_simulated=responses[:, 0],
        accel_measured=y[:, 0],
        preliminary_excitation=double_integrate(y[:, 0], fs)[0],
        method="rpc",
        parameters=parameters,
        model=model,
        details=details,
    )
