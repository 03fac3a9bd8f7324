"""Exact inversion of a linear vehicle model: in the frequency domain, or causal in time.

The causal form (``form="causal"``, :func:`causal_inverse`) runs the quarter car's inverse
forward in time, in one compiled pass: the measurement, taken as linear between samples
(as everywhere in equiroad), is integrated twice to z_m; the body follows z_m through its
own stable equation; the tyre force is F = m a + k_s (z_m - z_M) + c_s (z_m' - z_M'); and
c_t u' + k_t u = F (time constant c_t / k_t, 1.6 ms for Table 1) gives u = h - z_m.
These form one linear system of five states driven by the acceleration, discretised
exactly (first-order hold), so the estimate is exact for a piecewise-linear measurement
from rest, at every sample, the record's ends included. The frequency-domain form below
is the default until the low band is defined for every estimator alike (issue 13).

The frequency-domain form:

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
from equiroad.models.simulate import simulate_accel_unsprung

__all__ = [
    "DEFAULT_HIGHPASS_HZ",
    "ESTIMATOR",
    "InverseOptions",
    "causal_inverse",
    "inverse_state_space",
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
    sim = simulate_accel_unsprung(h, fs, model)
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


def inverse_state_space(model: QuarterCar) -> tuple[np.ndarray, np.ndarray]:
    """The quarter car's inverse as a state-space system driven by the wheel acceleration.

    State ``[z_M, z_M', z_m, z_m', u]`` (m, m/s) with u = h - z_m, input the wheel
    acceleration a (m/s^2): h = z_m + u. Without tyre damping (c_t = 0) u is algebraic,
    u = F / k_t, and the state is the first four.

    Parameters
    ----------
    model : QuarterCar
        The linear quarter car.

    Returns
    -------
    a, b : ndarray
        ``x' = a x + b acc``, shapes (5, 5) and (5,); with c_t = 0 the row of u is zero
        (u is then computed from the others).
    """
    m, big_m = model.unsprung_mass, model.sprung_mass
    kt, ct = model.tyre_stiffness, model.tyre_damping
    ks, cs = model.suspension_stiffness, model.suspension_damping
    a = np.zeros((5, 5))
    a[0, 1] = 1.0
    a[1] = [-ks / big_m, -cs / big_m, ks / big_m, cs / big_m, 0.0]
    a[2, 3] = 1.0
    b = np.zeros(5)
    b[3] = 1.0
    if ct == 0:
        return a, b
    a[4] = [-ks / ct, -cs / ct, ks / ct, cs / ct, -kt / ct]
    b[4] = m / ct
    return a, b


def causal_inverse(accel: np.ndarray, fs: float, model: QuarterCar | None = None) -> Reconstruction:
    """Reconstruct the excitation by running the model's inverse forward in time.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung acceleration (m/s^2), from rest.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        A linear model (Table 1 by default).

    Returns
    -------
    Reconstruction
        ``accel_simulated`` is the model's response to the estimate.
    """
    from equiroad.models.discretize import foh
    from equiroad.models.kernels import propagate_foh5

    model = QuarterCar.paper() if model is None else model
    acc = check_signal(accel, fs, "measured acceleration")
    a, b = inverse_state_space(model)
    phi, gam0, gam1 = foh(a, b[:, None], 1.0 / fs)
    states = np.empty((acc.size, 5))
    propagate_foh5(phi, np.ascontiguousarray(gam0[:, 0]), np.ascontiguousarray(gam1[:, 0]),
                   acc, states)  # fmt: skip
    z_body, v_body, z_wheel, v_wheel = states[:, 0], states[:, 1], states[:, 2], states[:, 3]
    if model.tyre_damping > 0:
        u = states[:, 4]
    else:  # no tyre damping: u = F / k_t
        ks, cs = model.suspension_stiffness, model.suspension_damping
        force = model.unsprung_mass * acc + ks * (z_wheel - z_body) + cs * (v_wheel - v_body)
        u = force / model.tyre_stiffness
    h = z_wheel + u
    return Reconstruction(
        time=np.arange(acc.size) / fs,
        excitation=h,
        accel_simulated=simulate_accel_unsprung(h, fs, model),
        accel_measured=acc,
        preliminary_excitation=z_wheel.copy(),
        method="inverse",
        parameters={"form": "causal"},
        model=model,
    )


@dataclass(frozen=True)
class InverseOptions:
    """Options of the model inverse (``method="inverse"``).

    Attributes
    ----------
    highpass_hz : float
        Low-frequency regularisation (Hz).
    lowpass_hz : float | None
        Upper regularisation; fs / 4 by default (Hz).
    pad_s : float | None
        Padding each side; 4 / highpass_hz by default (s).
    form : str
        ``"spectral"`` (frequency domain, regularised by the two weights) or ``"causal"``
        (:func:`causal_inverse`: one pass in time from rest; the weights do not apply).
    """

    highpass_hz: float = option(DEFAULT_HIGHPASS_HZ, "Hz", "low-frequency regularisation")
    lowpass_hz: float | None = option(None, "Hz", "upper regularisation; fs / 4 by default")
    pad_s: float | None = option(None, "s", "padding each side; 4 / highpass_hz by default")
    form: str = option(
        "spectral", "", "spectral (frequency domain) or causal (one pass in time, from rest)"
    )

    def __post_init__(self) -> None:
        form = str(self.form).strip().lower()
        if form not in ("spectral", "causal"):
            raise InputError(f"must be spectral or causal, got {self.form!r}", "form")
        object.__setattr__(self, "form", form)


def _run(accel, fs, model, options: InverseOptions, progress) -> Reconstruction:
    if options.form == "causal":
        given = [n for n in ("lowpass_hz", "pad_s") if getattr(options, n) is not None]
        if given or options.highpass_hz != DEFAULT_HIGHPASS_HZ:
            name = given[0] if given else "highpass_hz"
            raise InputError("does not apply to the causal inverse (no weights, no padding)", name)
        return causal_inverse(accel, fs, model)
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
