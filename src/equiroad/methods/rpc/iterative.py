"""Iterative offline Remote Parameter Control, as rigs do it, run against a model.

1. Identify the system's FRF by driving it with a random drive (as a rig would): band-
   limited integrated white noise, H1 estimate (Welch) of acceleration per drive
   displacement, with coherence; bins of coherence below 0.5 are not inverted.
2. First drive = inverse FRF x target; then drive += gain x inverse FRF x (target -
   response), until the RMS error falls below ``tolerance_pct`` % of the target's RMS
   or ``max_iterations`` is reached. The iteration history is part of the result, and a
   run that did not converge says so. An error that grows past ``DIVERGENCE_FACTOR``
   times the best so far, twice in a row, stops the run as diverged; the best
   iteration's drive is returned.
3. The error's least-squares line (offset and linear drift) is taken off before it is
   judged and drives a correction: no drive that the high-pass regularisation allows
   can produce it, and integrated twice it becomes a parabola (a sensor offset, or just
   the mean of the noise over the record) whose residue spoiled the corrections.
4. As on a rig, the drive starts and ends at rest: it is tapered (half cosine) over
   ``TAPER_S`` at each end; the error is judged, and drives corrections, only on the
   record less ``3 TAPER_S`` at each end (a half-cosine ramp between), where the taper
   and the start-up it causes sit.

That is ``update="frf"``, the rig's way. The default (``"auto"``, the same as
``"model"``) corrects the drive with a causal inverse instead: drive += gain x
inverse(target - response), the inverse run forward in time from rest, so the whole
record is judged and corrected and nothing is tapered or padded (a frequency-domain
correction on a finite record needed the taper). The inverse is the quarter car's, a
nonlinear car's linear part's, or, for a model known only by simulating it (a protocol
model, an FMU, ``simulator=``), that of the linear quarter car fitted to the identified
FRF (:func:`fit_quarter_car`). For the linear model the first drive is already the exact
inverse; otherwise it is a Newton-like iteration with an approximate inverse.

The inverse FRF is applied in the displacement domain, as the inverse method does:
target and error are integrated twice from rest, divided by FRF / (jw)^2, regularised
by the same high-pass (default 0.3 Hz) weight and a low-pass weight at 100 Hz (or fs/4),
inside the identification band, since an inverse of a poorly identified FRF makes the
iteration diverge there. Any model that can
be simulated works: pass ``simulator(excitation) -> wheel acceleration``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy import signal

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.analysis.spectra import transfer_h1
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    apply_response,
    check_highpass,
    highpass_weight,
    lowpass_weight,
)
from equiroad.methods.registry import Estimator
from equiroad.methods.result import Reconstruction
from equiroad.methods.rpc.iteration import DIVERGENCE_FACTOR, iterate, run_details
from equiroad.methods.rpc.options import DEFAULT_HIGHPASS_HZ, RpcOptions
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.models.simulate import simulate_accel_unsprung
from equiroad.options import check_field

__all__ = [
    "DEFAULT_HIGHPASS_HZ",
    "DEFAULT_LOWPASS_HZ",
    "DIVERGENCE_FACTOR",
    "ESTIMATOR",
    "MIN_COHERENCE",
    "TAPER_S",
    "RigWindows",
    "RpcOptions",
    "fit_quarter_car",
    "frf_inverse",
    "identify_frf",
    "iterative_rpc",
    "model_update_parameters",
    "random_drive",
    "rig_windows",
    "run_details",
]

Simulator = Callable[[np.ndarray], np.ndarray]
#: Coherence below which an FRF bin is not inverted.
MIN_COHERENCE = 0.5
#: Upper regularisation (Hz): well inside the identified band (drive up to 200 Hz).
DEFAULT_LOWPASS_HZ = 100.0
#: Length (s) of the cosine taper at each end of the error before a drive update.
TAPER_S = 1.0


def identify_frf(
    simulator: Simulator, fs: float, duration_s: float = 120.0, rms_m: float = 0.003, seed: int = 0
):
    """FRF of a simulated system from a random drive: wheel displacement per drive metre.

    The drive is faded in and out so the run starts and ends at rest; the measured
    acceleration is integrated twice (exactly, from rest) and the H1 estimate (Welch,
    8 s segments) is taken from drive to that displacement. In the displacement domain
    the FRF is flat (G(0) = 1), which keeps the window's leakage from the strong high-
    frequency accelerations out of the low-frequency bins (the acceleration FRF estimated
    directly was 3 % low at 1 Hz). Returns ``(frequency_hz, frf, coherence)``.

    Parameters
    ----------
    simulator : Simulator
        ``simulator(excitation_m) -> accel_m_s2`` at ``fs``.
    fs : float
        Sample rate (Hz).
    duration_s : float
        Length (s).
    rms_m : float
        RMS (m) of the drive.
    seed : int
        Random seed.
    """
    drive = random_drive(round(duration_s * fs), fs, rms_m, np.random.default_rng(seed))
    displacement = double_integrate(simulator(drive), fs)[0]
    return transfer_h1(drive, displacement, fs, segment_s=8.0)


def random_drive(n: int, fs: float, rms_m: float, rng: np.random.Generator) -> np.ndarray:
    """A rig's random identification drive: integrated white noise band-passed to
    0.1 Hz .. min(0.35 fs, 200 Hz), faded in and out (Tukey, 2 s each end), of RMS
    ``rms_m``.

    Road-like (integrated white noise), so the response is not dominated by high
    frequencies, whose window leakage would spoil the low-frequency bins.

    Parameters
    ----------
    n : int
        Samples.
    fs : float
        Sample rate (Hz).
    rms_m : float
        The drive's RMS (m).
    rng : numpy.random.Generator
        The random numbers.
    """
    sos = signal.butter(4, [0.1, min(0.35 * fs, 200.0)], btype="bandpass", fs=fs, output="sos")
    drive = signal.sosfiltfilt(sos, np.cumsum(rng.standard_normal(n)))
    return drive * signal.windows.tukey(n, alpha=min(1.0, 4 * fs / n)) * rms_m / np.std(drive)


def fit_quarter_car(
    frequency_hz: np.ndarray, frf: np.ndarray, coherence: np.ndarray, fs: float
) -> QuarterCar:
    """The linear quarter car whose wheel-displacement FRF z_m / h fits an identified one.

    Least squares (Levenberg-Marquardt, on the logarithms) of the complex difference over
    the coherent band (:func:`~equiroad.analysis.spectra.coherent_band`, the rule
    ``identify`` uses) within 0.3 Hz to min(0.35 fs, 200 Hz), from Table 1's ratios. The FRF
    fixes the five ratios to the wheel mass, not the masses: the wheel mass is set to 1 kg,
    which the inverse does not see. Measured on the quarter cars of the tests, stepped as
    protocol models: every ratio within 2 % (the tyre damping), the others within 0.5 %.

    Parameters
    ----------
    frequency_hz, frf, coherence : ndarray
        :func:`identify_frf`'s result.
    fs : float
        Sample rate (Hz).
    """
    from scipy import optimize

    from equiroad.analysis.spectra import coherent_band

    # the one band rule of every command: the widest run of smoothed coherence >= 0.5
    found = coherent_band(frequency_hz, coherence, (0.3, min(0.35 * fs, 200.0)), MIN_COHERENCE)
    band = np.zeros(frequency_hz.shape, dtype=bool) if found is None else (
        (frequency_hz >= found[0]) & (frequency_hz <= found[1]))  # fmt: skip
    f, target = frequency_hz[band], frf[band]
    if f.size < 6:
        raise InputError("the identified FRF has too few coherent bins to fit a quarter car")
    start = QuarterCar.paper()
    ratios = np.array([
        start.sprung_mass, start.tyre_stiffness, start.tyre_damping,
        start.suspension_stiffness, start.suspension_damping,
    ]) / start.unsprung_mass  # fmt: skip

    def car(log_ratios: np.ndarray) -> QuarterCar:
        return QuarterCar(1.0, *np.exp(log_ratios))

    def residual(log_ratios: np.ndarray) -> np.ndarray:
        d = car(log_ratios).frequency_response(f)["unsprung_displacement"] - target
        return np.concatenate([d.real, d.imag])

    return car(optimize.least_squares(residual, np.log(ratios), method="lm").x)


def _linear_part(model) -> QuarterCar | None:
    """The quarter car whose causal inverse corrects the drive, if the model has one."""
    if model is None:
        return QuarterCar.paper()
    if isinstance(model, QuarterCar):
        return model
    if isinstance(model, NonlinearQuarterCar):
        return model.base
    return None


def _model_update_rpc(a, fs, model, simulator, linear, gain, max_iterations, tolerance_pct):
    """RPC whose drive is corrected by the model's causal inverse, over the whole record.

    drive_0 = inverse(target); drive_k+1 = drive_k + gain * inverse(target - response_k).
    The inverse runs forward in time from rest (:func:`equiroad.methods.inverse.causal.
    causal_inverse`), so no correction has an end effect and nothing is tapered: for the
    linear model it converges at once (to the sampling), for a nonlinear one as a Newton
    iteration with its linear part's inverse.
    """
    from equiroad.methods.inverse.causal import causal_inverse

    def invert(target: np.ndarray) -> np.ndarray:
        # a copy of h alone: the inverse's other outputs (z_m, h') are let go with it
        return np.array(causal_inverse(target, fs, linear, resimulate=False).excitation)

    drive, response, details = iterate(
        a, invert(a), simulator, slice(None), lambda drive, error: drive + gain * invert(error),
        max_iterations, tolerance_pct, remove_line=False,
        # for the linear model the first drive is its exact inverse: further steps would
        # fit the simulator's own sampling of h' (0.1 % at 12 Hz, 5 kHz), not the road
        exact=linear is model,
    )  # fmt: skip
    parameters = model_update_parameters(gain, max_iterations, tolerance_pct)
    return _result(a, fs, drive, response, model, parameters, details)


def model_update_parameters(gain: float, max_iterations: int, tolerance_pct: float) -> dict:
    """The ``parameters`` of a run with ``update="model"``.

    Parameters
    ----------
    gain, max_iterations, tolerance_pct
        As for :func:`iterative_rpc`.
    """
    return {"gain": gain, "max_iterations": max_iterations,
            "tolerance_pct": tolerance_pct, "update": "model"}  # fmt: skip


def _result(a, fs, drive, response, model, parameters, details) -> Reconstruction:
    """The Reconstruction of an RPC run (both drive updates)."""
    return Reconstruction(
        time=np.arange(a.size) / fs,
        excitation=drive,
        accel_simulated=response,
        accel_measured=a,
        preliminary_excitation=double_integrate(a, fs)[0],
        method="rpc",
        parameters=parameters,
        model=model,
        details=details,
    )


def rig_windows(n: int, fs: float) -> tuple[np.ndarray, np.ndarray, slice]:
    """The drive's taper, the error's weight and the judged stretch of a rig's
    iteration on ``n`` samples (module notes, point 4).

    The error drives corrections only where it is judged (past the drive's taper and
    the start-up it causes), ramping in over :data:`TAPER_S`: an error the drive cannot
    fix near the ends must not leak into the record's middle through the inverse.

    Parameters
    ----------
    n : int
        Samples.
    fs : float
        Sample rate (Hz).
    """
    windows = RigWindows(n, fs)
    return windows.taper(0, n), windows.weight(0, n), windows.judged


class RigWindows:
    """:func:`rig_windows` at any samples ``[a, b)``, for a record read a block at a
    time: the taper is scipy's Tukey window (its formula, the same numbers), the weight
    zero, rising and one; both are one in the record's middle.

    Parameters
    ----------
    n : int
        Samples.
    fs : float
        Sample rate (Hz).
    """

    def __init__(self, n: int, fs: float) -> None:
        self.n = n
        self.alpha = min(1.0, 2 * TAPER_S * fs / n)
        self.edge = min(round(2 * TAPER_S * fs), n // 4)
        self.ramp = min(round(TAPER_S * fs), n // 8)
        self.judged = slice(self.edge + self.ramp, n - self.edge - self.ramp)
        self._rise = 0.5 - 0.5 * np.cos(np.pi * np.arange(self.ramp) / max(self.ramp, 1))
        self._whole = signal.windows.tukey(n, alpha=self.alpha) if self.alpha >= 1.0 else None

    def taper(self, a: int, b: int) -> np.ndarray:
        """The drive's taper at samples ``[a, b)``.

        Parameters
        ----------
        a, b : int
            The samples.
        """
        if self._whole is not None:  # a record within two tapers: a Hann window
            return self._whole[a:b].copy()
        m, alpha = self.n, self.alpha
        k = np.arange(a, b, dtype=float)
        width = math.floor(alpha * (m - 1) / 2.0)
        out = np.ones(b - a)
        head, tail = k <= width, k >= m - width - 1
        out[head] = 0.5 * (1 + np.cos(np.pi * (-1 + 2.0 * k[head] / alpha / (m - 1))))
        out[tail] = 0.5 * (1 + np.cos(np.pi * (-2.0 / alpha + 1 + 2.0 * k[tail] / alpha
                                                / (m - 1))))  # fmt: skip
        return out

    def weight(self, a: int, b: int) -> np.ndarray:
        """The error's weight at samples ``[a, b)``.

        Parameters
        ----------
        a, b : int
            The samples.
        """
        n, edge, ramp = self.n, self.edge, self.ramp
        k = np.arange(a, b)
        out = ((k >= edge) & (k < n - edge)).astype(float)
        rising = (k >= edge) & (k < edge + ramp)
        out[rising] = self._rise[k[rising] - edge]
        falling = (k >= n - edge - ramp) & (k < n - edge)
        out[falling] = self._rise[::-1][k[falling] - (n - edge - ramp)]
        return out


def frf_inverse(simulator: Simulator, fs: float, highpass_hz: float,
                lowpass_hz: float | None, pad_s: float | None):  # fmt: skip
    """The identified FRF's regularised inverse of ``update="frf"``, its padding and its
    band: ``(inverse, pad_s, lowpass_hz)``, for a run in memory or over blocks.

    Parameters
    ----------
    simulator : callable
        ``simulator(excitation_m) -> accel_m_s2`` at ``fs`` (run on a random drive).
    fs : float
        Sample rate (Hz).
    highpass_hz : float
        The inverse's low-frequency cut-off (Hz), checked.
    lowpass_hz, pad_s : float or None
        As for :func:`iterative_rpc`.
    """
    lowpass_hz = DEFAULT_LOWPASS_HZ if lowpass_hz is None else lowpass_hz
    lowpass_hz = check_highpass(min(lowpass_hz, 0.25 * fs), fs)
    pad = 4.0 / highpass_hz if pad_s is None else float(pad_s)
    f_id, frf_z, coh = identify_frf(simulator, fs)
    usable = coh >= MIN_COHERENCE

    def inverse(f: np.ndarray) -> np.ndarray:
        re = np.interp(f, f_id, frf_z.real)
        im = np.interp(f, f_id, frf_z.imag)
        ok = np.interp(f, f_id, usable.astype(float)) > 0.5
        out = np.zeros(f.size, dtype=complex)
        weight = highpass_weight(f, highpass_hz) * lowpass_weight(f, lowpass_hz)
        out[ok] = weight[ok] / (re[ok] + 1j * im[ok])
        return out

    return inverse, pad, lowpass_hz


def iterative_rpc(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    simulator: Simulator | None = None,
    gain: float = 1.0,
    max_iterations: int = 20,
    tolerance_pct: float = 0.02,
    highpass_hz: float = DEFAULT_HIGHPASS_HZ,
    lowpass_hz: float | None = None,
    pad_s: float | None = None,
    update: str = "auto",
) -> Reconstruction:
    """Reconstruct the excitation by iterative RPC against a simulated vehicle.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Target: the measured unsprung acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    model : QuarterCar, NonlinearQuarterCar or VehicleModel, optional
        Used when no ``simulator`` is given (a protocol model is stepped from Python).
    simulator : callable, optional
        ``simulator(excitation_m) -> accel_m_s2`` at ``fs``; any model, nonlinear too.
    gain : float
        Relaxation factor of the drive update (0 < gain <= 1.5).
    max_iterations : int
    tolerance_pct : float
        Stop when RMS(target - response) <= tolerance_pct % of RMS(target).
    highpass_hz, lowpass_hz, pad_s : float
        Regularisation and padding of the inverse FRF (see :mod:`equiroad.methods.inverse.causal`).
    update : str
        How a drive is corrected from its error (module notes): ``"model"`` (default,
        ``"auto"`` is the same): the causal inverse of the quarter car, of a nonlinear
        one's linear part, or of a quarter car fitted to the identified FRF for a model
        known only by simulation; the whole record judged and corrected, nothing
        tapered. ``"frf"``: the identified FRF itself, as a rig does it (tapered ends).

    Returns
    -------
    Reconstruction
        ``details``: ``history`` (per iteration: ``iteration``, ``rms_error_pct``,
        ``correlation``), ``converged``, ``diverged``, ``best_iteration`` (the drive
        returned), ``iterations``, ``message``.
    """
    a = check_signal(accel, fs, "measured acceleration")
    cutoff = check_highpass(highpass_hz, fs)
    if cutoff is None:
        raise InputError("method 'rpc' needs a cut-off", "highpass_hz")
    highpass_hz = cutoff
    gain = check_field(RpcOptions, "gain", gain)  # the options' one definition
    max_iterations = check_field(RpcOptions, "max_iterations", max_iterations)
    tolerance_pct = check_field(RpcOptions, "tolerance_pct", tolerance_pct)
    if simulator is None:
        model = QuarterCar.paper() if model is None else model
        if isinstance(model, (QuarterCar, NonlinearQuarterCar)):

            def simulator(h: np.ndarray) -> np.ndarray:
                # the wheel alone: the four responses were ten copies of the record
                return simulate_accel_unsprung(h, fs, model)
        else:
            from equiroad.models.protocol import simulate_model

            def simulator(h: np.ndarray) -> np.ndarray:
                return simulate_model(model, h, fs)

    update = check_field(RpcOptions, "update", update)
    linear = _linear_part(model) if simulator is None or model is not None else None
    if update in ("auto", "model"):
        if linear is None:  # known only by simulation: a quarter car fitted to its FRF
            f_id, frf_z, coh = identify_frf(simulator, fs)
            linear = fit_quarter_car(f_id, frf_z, coh, fs)
        return _model_update_rpc(a, fs, model, simulator, linear, gain, int(max_iterations),
                                 tolerance_pct)  # fmt: skip
    inverse, pad, lowpass_hz = frf_inverse(simulator, fs, highpass_hz, lowpass_hz, pad_s)
    taper, error_weight, judged = rig_windows(a.size, fs)

    def correct(drive: np.ndarray, error: np.ndarray) -> np.ndarray:
        # taper the error's ends, as rig RPC does, so the correction's end effects
        # cannot feed back and grow from one iteration to the next
        weighted = double_integrate(error * error_weight, fs)[0]
        return drive + gain * apply_response(weighted, fs, inverse, pad) * taper

    first = apply_response(double_integrate(a, fs)[0], fs, inverse, pad) * taper
    drive, response, details = iterate(
        a, first, simulator, judged, correct, int(max_iterations), tolerance_pct
    )
    parameters = {
        "gain": gain, "max_iterations": int(max_iterations), "tolerance_pct": tolerance_pct,
        "highpass_hz": highpass_hz, "lowpass_hz": lowpass_hz,
    }  # fmt: skip
    return _result(a, fs, drive, response, model, parameters, details)


def _run(accel, fs, model, options: RpcOptions, progress, target=("accel_unsprung",)):
    if tuple(target) != ("accel_unsprung",) or hasattr(model, "responses"):
        # other targets, or a model from data (any of its responses, the wheel's too):
        # the drive corrected by the model's weighted inverse
        return _run_targets(accel, fs, model, options, tuple(target))
    if options.noise is not None:
        raise InputError("weighs several targets (--target): not for the wheel alone", "noise")
    return iterative_rpc(
        accel, fs, model, gain=1.0 if options.gain is None else options.gain,
        max_iterations=options.max_iterations,
        tolerance_pct=options.tolerance_pct, highpass_hz=options.highpass_hz,
        lowpass_hz=options.lowpass_hz, pad_s=options.pad_s, update=options.update,
    )  # fmt: skip


def _run_targets(accel, fs, model, options: RpcOptions, target: tuple[str, ...]):
    """RPC on other targets than the wheel acceleration (:mod:`equiroad.methods.rpc.targets`)."""
    from equiroad.methods.conditioning.noise import noise_levels
    from equiroad.methods.rpc.targets import TARGET_GAIN, target_rpc

    if options.update == "frf":
        raise InputError("is the wheel acceleration's on a quarter car only: other targets, "
                         "and a model from data, are corrected by the model's weighted "
                         "inverse", "update")  # fmt: skip
    if hasattr(model, "responses"):
        for name in target:
            model.row(name)  # a response the model from data does not map: refused
    y = np.asarray(accel, dtype=float)
    y = y[:, None] if y.ndim == 1 else y
    levels, _ = noise_levels(options.noise, target, [y[:, k] for k in range(y.shape[1])], fs)
    start = options.start or "moving"
    return target_rpc(
        y, fs, model, target, levels, moving=start == "moving",
        gain=TARGET_GAIN if options.gain is None else options.gain,
        max_iterations=options.max_iterations, tolerance_pct=options.tolerance_pct,
        highpass_hz=options.highpass_hz, lowpass_hz=options.lowpass_hz, pad_s=options.pad_s,
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="rpc",
    summary="iterative offline RPC against the model, as rigs do it",
    options=RpcOptions,
    run=_run,
    models="any vehicle model that can be simulated",
    targets=RESPONSE_NAMES,
    multi_target=True,
)
