"""Exact frequency-domain inversion of a linear vehicle model.

The measured wheel acceleration is A = s^2 G(s) H with G = z_m / h of the model, so
H = A / (s^2 G(s)). The double integration is done first, in the time domain and from
rest (exactly, as for Virtual RPC): z_m = the measurement integrated twice, then
H = Z_m / G(s), where G(0) = 1, so a finite record's end values need no special care:
the record is extended by holding them (``pad_s`` each side, default 4 / highpass_hz
seconds) and the non-causal inverse's tails and the FFT's wrap fall in that padding.
Below the useful band the double integration grows as 1/w^2 and turns offset and drift
into parabolas; a zero-phase high-pass weight regularises it (Butterworth power response
of order 4, cut-off ``highpass_hz``, default 0.3 Hz, where it is 0.5; 1 - 7e-5 at 1 Hz).
Above the band the inverse differentiates (1/G grows as m s / c_m, by 700 at 500 Hz for
Table 1) and would amplify the sampled signal's content near Nyquist; the mirror-image
low-pass weight at ``lowpass_hz`` (default a quarter of the sample rate) cuts it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.registry import Estimator, option
from equiroad.methods.regularisation import (
    apply_response,
    check_highpass,
    highpass_weight,
    lowpass_weight,
)
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate

__all__ = [
    "DEFAULT_HIGHPASS_HZ",
    "ESTIMATOR",
    "InverseOptions",
    "model_inverse",
]

DEFAULT_HIGHPASS_HZ = 0.3


def model_inverse(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    highpass_hz: float = DEFAULT_HIGHPASS_HZ,
    pad_s: float | None = None,
    lowpass_hz: float | None = None,
) -> Reconstruction:
    """Reconstruct the excitation by inverting the linear model in the frequency domain.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        A linear model (Table 1 by default).
    highpass_hz : float
        Regularisation cut-off (Hz); see the module notes.
    pad_s : float, optional
        Padding each side (s); 4 / highpass_hz by default.
    lowpass_hz : float, optional
        Upper regularisation cut-off (Hz); fs / 4 by default.

    Returns
    -------
    Reconstruction
        ``accel_simulated`` is the model's response to the estimate.
    """
    model = QuarterCar.paper() if model is None else model
    a = check_signal(accel, fs, "measured acceleration")
    cutoff = check_highpass(highpass_hz, fs)
    if cutoff is None:
        raise InputError(
            "method 'inverse' needs a cut-off (the inverse of s^2 grows at DC)", "highpass_hz"
        )
    highpass_hz = cutoff
    pad = 4.0 / highpass_hz if pad_s is None else float(pad_s)

    lowpass_hz = 0.25 * fs if lowpass_hz is None else check_highpass(lowpass_hz, fs, "lowpass_hz")

    def inverse(f: np.ndarray) -> np.ndarray:
        weight = highpass_weight(f, highpass_hz) * lowpass_weight(f, lowpass_hz)
        return weight / model.frequency_response(f)["unsprung_displacement"]

    z_pre = double_integrate(a, fs)[0]
    h = apply_response(z_pre, fs, inverse, pad)
    sim = simulate(h, fs, model).accel_unsprung
    return Reconstruction(
        time=np.arange(a.size) / fs,
        excitation=h,
        accel_simulated=sim,
        accel_measured=a,
        preliminary_excitation=z_pre,
        method="inverse",
        parameters={"highpass_hz": highpass_hz, "lowpass_hz": lowpass_hz, "pad_s": pad},
        model=model,
    )


@dataclass(frozen=True)
class InverseOptions:
    """Options of the frequency-domain model inverse (``method="inverse"``).

    Attributes
    ----------
    highpass_hz : float
        Low-frequency regularisation (Hz).
    lowpass_hz : float | None
        Upper regularisation; fs / 4 by default (Hz).
    pad_s : float | None
        Padding each side; 4 / highpass_hz by default (s).
    """

    highpass_hz: float = option(DEFAULT_HIGHPASS_HZ, "Hz", "low-frequency regularisation")
    lowpass_hz: float | None = option(None, "Hz", "upper regularisation; fs / 4 by default")
    pad_s: float | None = option(None, "s", "padding each side; 4 / highpass_hz by default")


def _run(accel, fs, model, options: InverseOptions, progress) -> Reconstruction:
    return model_inverse(
        accel, fs, model, highpass_hz=options.highpass_hz, pad_s=options.pad_s,
        lowpass_hz=options.lowpass_hz,
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="inverse",
    summary="the linear model inverted exactly in the frequency domain (offline)",
    options=InverseOptions,
    run=_run,
    accepts_model=lambda model: isinstance(model, QuarterCar),
    models="a linear model",
)
