"""Exact inversion of a linear vehicle model: in the frequency domain, or causal in time.

The causal form (``form="causal"``, :func:`causal_inverse`) runs the quarter car's inverse
forward in time, in one compiled pass: the measurement, taken as linear between samples
(as everywhere in equiroad), is integrated twice to z_m; the body follows z_m through its
own stable equation; the tyre force is F = m a + k_s (z_m - z_M) + c_s (z_m' - z_M'); and
c_t u' + k_t u = F (time constant c_t / k_t, 1.6 ms for Table 1) gives u = h - z_m.
These form one linear system of five states driven by the acceleration, discretised
exactly (first-order hold), so the estimate is exact for a piecewise-linear measurement
from rest, at every sample, the record's ends included. A sampled measurement is not
piecewise linear: its linear interpolant loses (w dt)^2 / 12 of a sine's amplitude, so
the samples are first corrected by a three-tap filter (:func:`interpolation_corrected`),
which makes the error fourth order in the step. It is the default form; the
frequency-domain form below is an option (``form="spectral"``).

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

import dataclasses
import functools
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    apply_response,
    check_highpass,
    highpass_weight,
    lowpass_weight,
)
from equiroad.methods.inverse.options import LOWPASS_FORMS, InverseOptions
from equiroad.methods.registry import Estimator
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.models.simulate import simulate_accel_unsprung

__all__ = [
    "DEFAULT_PAD_S",
    "ESTIMATOR",
    "LOWPASS_FORMS",
    "SPECTRAL_HIGHPASS_HZ",
    "CausalInverse",
    "InverseOptions",
    "causal_inverse",
    "causal_lowpass",
    "check_wheel_options",
    "interpolation_corrected",
    "inverse_state_space",
    "lowpass",
    "model_inverse",
    "spectral_inverse_response",
    "target_inverse",
]

#: Padding (s) each side of the spectral form without a low weight of its own.
DEFAULT_PAD_S = 8.0
#: The spectral form's own low-frequency weight (Hz): it treats the record as if it
#: went on, so without one it leaves a level and a ramp that no rest state pins.
SPECTRAL_HIGHPASS_HZ = 0.3


def model_inverse(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    highpass_hz: float | None = SPECTRAL_HIGHPASS_HZ,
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
    highpass_hz : float, optional
        The low-frequency weight's cut-off (Hz), see the module notes; None for none.
    pad_s : float, optional
        Padding each side (s); :data:`DEFAULT_PAD_S`, or 4 / highpass_hz with a weight.
    lowpass_hz : float, optional
        Upper regularisation cut-off (Hz); fs / 4 by default.

    Returns
    -------
    Reconstruction
        ``accel_simulated`` is the model's response to the estimate.
    """
    model = QuarterCar.paper() if model is None else model
    a = check_signal(accel, fs, "measured acceleration")
    inverse, parameters = spectral_inverse_response(model, fs, highpass_hz, pad_s, lowpass_hz)
    z_pre = double_integrate(a, fs)[0]
    h = apply_response(z_pre, fs, inverse, parameters["pad_s"])
    sim = simulate_accel_unsprung(h, fs, model)
    return Reconstruction(
        time=np.arange(a.size) / fs,
        excitation=h,
        accel_simulated=sim,
        accel_measured=a,
        preliminary_excitation=z_pre,
        method="inverse",
        parameters=parameters,
        model=model,
    )


def spectral_inverse_response(
    model: QuarterCar, fs: float, highpass_hz: float | None, pad_s: float | None,
    lowpass_hz: float | None,
) -> tuple[Callable[[np.ndarray], np.ndarray], dict[str, Any]]:  # fmt: skip
    """The spectral inverse's response (the double integral to the road) and its
    parameters, checked: what :func:`model_inverse` applies to the double integral of
    the measurement, in memory or over a long record's blocks.

    Parameters
    ----------
    model : QuarterCar
        The linear model.
    fs : float
        Sample rate (Hz).
    highpass_hz, pad_s, lowpass_hz
        As for :func:`model_inverse`.

    Returns
    -------
    (callable, dict)
        ``response(f_hz)`` and ``highpass_hz``, ``lowpass_hz``, ``pad_s``.
    """
    highpass_hz = check_highpass(highpass_hz, fs)
    if pad_s is not None:
        pad = float(pad_s)
    else:
        pad = DEFAULT_PAD_S if highpass_hz is None else max(DEFAULT_PAD_S, 4.0 / highpass_hz)
    lowpass_hz = 0.25 * fs if lowpass_hz is None else check_highpass(lowpass_hz, fs, "lowpass_hz")

    def inverse(f: np.ndarray) -> np.ndarray:
        weight = highpass_weight(f, highpass_hz) * lowpass_weight(f, lowpass_hz)
        return weight / model.frequency_response(f)["unsprung_displacement"]

    return inverse, {"highpass_hz": highpass_hz, "lowpass_hz": lowpass_hz, "pad_s": pad}


def target_inverse(
    measured: np.ndarray,
    fs: float,
    model: QuarterCar,
    targets: tuple[str, ...],
    noise_rms: list[float],
    highpass_hz: float | None = SPECTRAL_HIGHPASS_HZ,
    lowpass_hz: float | None = None,
    pad_s: float | None = None,
    transfer: Callable[[np.ndarray], Mapping[str, np.ndarray]] | None = None,
) -> Reconstruction:
    """The spectral inverse from any measured response(s): per frequency the weighted
    least-squares estimate H = sum_i T_i* Y_i / s_i^2 / sum_i |T_i|^2 / s_i^2, with each
    channel's transfer T_i = response / h of the model and white-noise weights s_i^2, and
    the same regularisation weights as :func:`model_inverse` (a high-pass for the level
    no acceleration or travel sees, a low-pass above the band).

    Parameters
    ----------
    measured : ndarray, shape (N,) or (N, p)
        The measured responses, one column per target (SI).
    fs : float
        Sample rate (Hz).
    model : QuarterCar
        The linear model.
    targets : tuple of str
        The responses measured.
    noise_rms : list of float
        Each one's noise RMS (its unit): only their ratios weigh the channels.
    highpass_hz, lowpass_hz, pad_s : float, optional
        As for :func:`model_inverse`.
    transfer : callable, optional
        ``transfer(f_hz) -> {name: response}``: the T_i inverted; the model's continuous
        :meth:`~equiroad.models.quarter_car.QuarterCar.frequency_response` by default.
    """
    transfer = model.frequency_response if transfer is None else transfer
    y = np.asarray(measured, dtype=float)
    y = y[:, None] if y.ndim == 1 else y
    columns = [check_signal(y[:, k], fs, f"measured {name}") for k, name in enumerate(targets)]
    highpass_hz = check_highpass(highpass_hz, fs)
    lowpass_hz = 0.25 * fs if lowpass_hz is None else check_highpass(lowpass_hz, fs, "lowpass_hz")
    if pad_s is not None:
        pad = float(pad_s)
    else:
        pad = DEFAULT_PAD_S if highpass_hz is None else max(DEFAULT_PAD_S, 4.0 / highpass_hz)
    weights = [1.0 / max(float(s) ** 2, 1e-300) for s in noise_rms]

    def channel_filter(k: int):
        def response(f: np.ndarray) -> np.ndarray:
            frf = transfer(f)
            total = sum(w * np.abs(frf[name]) ** 2 for w, name in zip(weights, targets,
                                                                     strict=True))  # fmt: skip
            weight = highpass_weight(f, highpass_hz) * lowpass_weight(f, lowpass_hz)
            with np.errstate(divide="ignore", invalid="ignore"):
                out = weight * weights[k] * np.conj(frf[targets[k]]) / total
            return np.where(np.isfinite(out), out, 0.0)

        return response

    h = sum(apply_response(c, fs, channel_filter(k), pad) for k, c in enumerate(columns))
    h = np.asarray(h, dtype=float)
    from equiroad.models.simulate import simulate

    first = np.asarray(getattr(simulate(h, fs, model), targets[0]))
    return Reconstruction(
        time=np.arange(h.size) / fs,
        excitation=h,
        accel_simulated=first,
        accel_measured=columns[0],
        preliminary_excitation=double_integrate(columns[0], fs)[0],
        method="inverse",
        parameters={"form": "spectral", "highpass_hz": highpass_hz, "lowpass_hz": lowpass_hz,
                    "pad_s": pad, "targets": list(targets),
                    "noise_by_target": dict(zip(targets, map(float, noise_rms), strict=True))},
        model=model,
    )  # fmt: skip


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


def interpolation_corrected(accel: np.ndarray) -> np.ndarray:
    """Samples whose linear interpolant has the sampled signal's own amplitude.

    A signal's samples joined by straight lines lose (w dt)^2 / 12 of a sine's amplitude
    (the first-order hold's sinc^2): 0.05 % at 25 Hz and 2 kHz, which the twice
    integrated wheel displacement keeps. The symmetric filter [-1, 14, -1] / 12 has the
    gain 1 + (w dt)^2 / 12 + O((w dt)^4) and restores it; it looks one sample ahead and
    leaves the first and last samples as they are. Measured against the continuous car
    (scipy's DOP853, tests/methods/test_continuous_oracle.py): 0.051 % -> 0.001 % at
    25 Hz, 2 kHz. It raises white noise near the Nyquist rate by up to a third.

    Parameters
    ----------
    accel : ndarray
        Samples (any unit).
    """
    x = np.asarray(accel, dtype=float)
    out = x.copy()
    if x.size > 2:
        out[1:-1] += (2.0 * x[1:-1] - x[:-2] - x[2:]) / 12.0
    return out


def causal_inverse(
    accel: np.ndarray, fs: float, model: QuarterCar | None = None, resimulate: bool = True
) -> Reconstruction:
    """Reconstruct the excitation by running the model's inverse forward in time.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung acceleration (m/s^2), from rest.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        A linear model (Table 1 by default).
    resimulate : bool
        Re-simulate the estimate for ``accel_simulated``; without, it is NaN (for a
        caller that re-simulates the estimate it conditions: :func:`equiroad.reconstruct`).

    Returns
    -------
    Reconstruction
        ``accel_simulated`` is the model's response to the estimate.
    """
    acc = check_signal(accel, fs, "measured acceleration")
    stepper = CausalInverse(model, fs, acc.size)
    outputs = stepper.step(acc, np.zeros(0))
    model = stepper.model
    z_wheel, h = outputs[0], outputs[1]
    rate = outputs[2] if stepper.has_rate else None
    return Reconstruction(
        time=np.arange(acc.size) / fs,
        excitation=h,
        accel_simulated=(
            simulate_accel_unsprung(h, fs, model, excitation_rate=rate)
            if resimulate
            else np.full(acc.size, np.nan)
        ),
        accel_measured=acc,
        preliminary_excitation=z_wheel,
        method="inverse",
        parameters={"form": "causal"},
        model=model,
    )


class CausalInverse:
    """The causal inverse (:func:`causal_inverse`) over a record given block by block:
    the same recurrence, its state carried from block to block.

    Parameters
    ----------
    model : QuarterCar or None
        A linear model (Table 1 by default).
    fs : float
        Sample rate (Hz).
    n : int
        Samples in the whole record (its last one is not corrected, as the first is not).
    """

    def __init__(self, model: QuarterCar | None, fs: float, n: int) -> None:
        from equiroad.models.discretize import foh

        model = QuarterCar.paper() if model is None else model
        a, b = inverse_state_space(model)
        phi, gam0, gam1 = foh(a, b[:, None], 1.0 / fs)
        self.model, self.n, self.done = model, n, 0
        self._phi = phi
        self._gam0 = np.ascontiguousarray(gam0[:, 0])
        self._gam1 = np.ascontiguousarray(gam1[:, 0])
        m, kt, ct = model.unsprung_mass, model.tyre_stiffness, model.tyre_damping
        ks, cs = model.suspension_stiffness, model.suspension_damping
        # outputs from the state and the (corrected) acceleration: z_m, h = z_m + u and
        # h' = z_m' + u'; without tyre damping u = F / k_t is algebraic and h' is left to
        # the re-simulation's differences
        out_c, out_d = np.zeros((3, 5)), np.zeros(3)
        out_c[0, 2] = 1.0
        if ct > 0:
            out_c[1, 2] = out_c[1, 4] = 1.0
            out_c[2] = a[4]
            out_c[2, 3] += 1.0
            out_d[2] = b[4]
        else:
            out_c[1] = [-ks / kt, -cs / kt, 1.0 + ks / kt, cs / kt, 0.0]
            out_d[1] = m / kt
        self._out_c, self._out_d = out_c, out_d
        self._inertia = m / kt if ct > 0 else 0.0
        self._state = np.zeros(5)
        self._before = 0.0

    @property
    def has_rate(self) -> bool:
        """Whether the third output is the excitation's rate h' (the tyre is damped)."""
        return self._inertia > 0

    def step(self, accel: np.ndarray, after: np.ndarray) -> np.ndarray:
        """The outputs (z_m, h, h') at the block's samples, shape (3, M).

        Parameters
        ----------
        accel : ndarray, shape (M,)
            The block's measured acceleration (m/s^2).
        after : ndarray
            The next two samples (fewer at the record's end): the correction looks one
            sample ahead, and the state steps to the next block's first sample.
        """
        from equiroad.models.kernels import propagate_foh5

        u = np.asarray(accel, dtype=float)
        start, m = self.done, u.size
        if start == 0:
            # the car at rest, the tyre's deflection u carrying the wheel's inertia
            # m a(0) / k_t: from rest a(0) = 0 (unless h' jumps at t = 0: then u(0) is
            # off by c_t h'(0) / k_t for c_t / k_t, 1.6 ms for Table 1); mid-drive it
            # saves a jump of u in the first millisecond, which re-simulated was a spike
            # of 92 m/s^2. The body's state is not observable from the wheel (any one is
            # matched by another road) and starts at rest: its transient fades within
            # about two seconds.
            self._state[4] = self._inertia * u[0]
        ext = np.concatenate([[self._before if start else 0.0], u, after[:2], np.zeros(2)])
        count = min(m + 1, self.n - start)  # the block and the next sample, where there is one
        # the correction of every sample but the record's first and last, in slices (a
        # boolean mask of the samples took half the inverse's time)
        v = ext[1 : 1 + count] * (7.0 / 6.0)
        v -= (ext[:count] + ext[2 : 2 + count]) * (1.0 / 12.0)
        for j in (0 - start, self.n - 1 - start):
            if 0 <= j < count:
                v[j] = ext[1 + j]
        out = np.empty((3, m))
        propagate_foh5(self._phi, self._gam0, self._gam1, v, self._state, self._out_c,
                       self._out_d, out)  # fmt: skip
        self._before = float(u[-1])
        self.done += m
        return out


#: The zero-phase low-pass pads the record by this many periods of its cut-off.
LOWPASS_PAD_PERIODS = 4.0


def lowpass(x: np.ndarray, fs: float, cutoff_hz: float, form: str = "zero-phase") -> np.ndarray:
    """Low-pass an estimate for noisy data: zero-phase with no end transients, or causal.

    ``"zero-phase"`` weights the spectrum by 1 / (1 + (f / f_c)^8) (the power response of
    a Butterworth of order 4) on a record extended by odd reflection at both ends;
    ``"causal"`` runs a Butterworth of order 4 forwards once, from the first value (for
    a real-time chain; it delays the estimate by its group delay).

    Parameters
    ----------
    x : ndarray
        The signal.
    fs : float
        Sample rate (Hz).
    cutoff_hz : float
        Cut-off (Hz).
    form : str
        ``"zero-phase"`` or ``"causal"``.
    """
    from scipy import signal

    cutoff = float(check_highpass(cutoff_hz, fs, "lowpass_hz"))  # type: ignore[arg-type]
    if form == "causal":
        sos = causal_lowpass(cutoff, fs)
        start = signal.sosfilt_zi(sos) * x[0]
        return signal.sosfilt(sos, x, zi=start)[0]
    return apply_response(x, fs, lambda f: lowpass_weight(f, cutoff), LOWPASS_PAD_PERIODS / cutoff)


def causal_lowpass(cutoff_hz: float, fs: float) -> np.ndarray:
    """The second-order sections of :func:`lowpass`'s causal form: a Butterworth of
    order 4.

    Parameters
    ----------
    cutoff_hz : float
        Cut-off (Hz).
    fs : float
        Sample rate (Hz).
    """
    from scipy import signal

    return signal.butter(4, cutoff_hz, btype="lowpass", fs=fs, output="sos")


def check_wheel_options(options: InverseOptions) -> None:
    """Refuse the options the wheel's inverse does not take: a noise (it weighs several
    targets), and the spectral form with a causal low-pass (a run in memory's check
    and a streamed one's).

    Parameters
    ----------
    options : InverseOptions
        The options.
    """
    if options.noise is not None:
        raise InputError("weighs several targets (--target): not for the wheel alone", "noise")
    if options.form == "spectral" and options.lowpass_form != "zero-phase":
        raise InputError("applies to the causal form only", "lowpass_form")


def _run(accel, fs, model, options: InverseOptions, progress, target=("accel_unsprung",),
         resimulate=True):  # fmt: skip
    from equiroad.models.state_space import StateSpaceModel

    from_data = isinstance(model, StateSpaceModel)
    if from_data:
        for name in target:
            model.row(name)  # a response the model from data does not map: refused

    if tuple(target) != ("accel_unsprung",) or from_data:
        # another target than the wheel acceleration, or a model from data: the spectral
        # form, by the response's frequency response (the causal form is the quarter
        # car's wheel's)
        from equiroad.methods.conditioning.noise import noise_levels

        y = np.asarray(accel, dtype=float)
        y = y[:, None] if y.ndim == 1 else y
        model = QuarterCar.paper() if model is None else model
        levels, _ = noise_levels(options.noise, tuple(target),
                                  [y[:, k] for k in range(y.shape[1])], fs)  # fmt: skip
        highpass = SPECTRAL_HIGHPASS_HZ if options.highpass_hz is None else options.highpass_hz
        return target_inverse(y, fs, model, tuple(target), levels, highpass,
                              options.lowpass_hz, options.pad_s)  # fmt: skip
    check_wheel_options(options)
    if options.form == "causal":
        given = [n for n in ("highpass_hz", "pad_s") if getattr(options, n) is not None]
        if given:
            raise InputError("applies to the spectral form only (--form spectral)", given[0])
        rec = causal_inverse(accel, fs, model, resimulate and options.lowpass_hz is None)
        if options.lowpass_hz is None:
            return rec
        h = lowpass(rec.excitation, fs, options.lowpass_hz, options.lowpass_form)
        return dataclasses.replace(
            rec, excitation=h, accel_simulated=simulate_accel_unsprung(h, fs, rec.model)
            if resimulate else rec.accel_simulated,
            parameters={**rec.parameters, "lowpass_hz": options.lowpass_hz,
                        "lowpass_form": options.lowpass_form},
        )  # fmt: skip
    highpass = SPECTRAL_HIGHPASS_HZ if options.highpass_hz is None else options.highpass_hz
    return model_inverse(
        accel, fs, model, highpass_hz=highpass, pad_s=options.pad_s,
        lowpass_hz=options.lowpass_hz,
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="inverse",
    summary="the linear model inverted exactly, in one causal pass in time (or spectral)",
    options=InverseOptions,
    run=_run,
    run_unsimulated=functools.partial(_run, resimulate=False),
    accepts_model=lambda model: isinstance(model, QuarterCar) or _from_data(model),
    models="a linear model",
    targets=RESPONSE_NAMES,
    multi_target=True,
)


def _from_data(model) -> bool:
    from equiroad.models.state_space import StateSpaceModel

    return isinstance(model, StateSpaceModel)
