"""Kalman filter and Rauch-Tung-Striebel smoother on an augmented quarter-car state.

State [z_M, z_M', z_m, z_m', h, u] with h' = u - alpha h and u' = -beta u + w (w white,
spectral density q): the excitation's rate is a first-order Gauss-Markov process, so the
excitation's PSD falls as f^-2 (ISO 8608 waviness 2 at constant speed) between the leak
alpha / 2 pi (default 0.05 Hz) and the shaping corner beta / 2 pi (default 60 Hz, above
the useful band), and as f^-4 above. The leak is needed: a constant excitation with the
car riding on it at rest gives no acceleration, so without it the absolute level would
be an unobservable integrator and the Riccati equation would have no stabilising
solution. The
measurement is the wheel acceleration, a linear function of this state (its h' term is
c_m u / m), with white noise of variance r.

The model is discretised exactly at the sample rate (matrix exponential; Van Loan for the
process noise). The system is time-invariant, so the filter runs on its steady-state gain
(discrete algebraic Riccati equation) and the smoother on the matching steady-state RTS
gain; both passes are compiled loops. The record's start: from rest (``start="rest"``)
the filter starts from the zero state on its steady-state gain; mid-drive
(``start="moving"``, the default) the state is unknown, taken as a draw from the motion's
own covariance (the discrete Lyapunov solution, not the filter's much tighter steady
state), and the filter runs time-varying, with its covariance, gain and innovation
variance kept per step for the smoother, until its covariance is within
:data:`START_TOLERANCE` of the steady state (at most :data:`START_S` seconds), then on the
steady-state gain. (A fixed 10 s switched too early for a body acceleration, whose level
converges slowly: the steady smoother after the switch assumed a covariance the filter
did not have, 12 % in band against 0.19 %.) Measured on compare's mid-drive record,
first 2 s in band: 3.9 % against 9.7 % from a zero state (a wider prior, 10^6 times the
steady state, gave 31 %: it frees the road states as much as the car's). With the noise
level given (an RMS in m/s^2 or a share of the acceleration RMS like "3%") or without
it, q is estimated by maximum
likelihood of the innovations. Without it the noise level is estimated first, from the
measurement's spectral floor between 0.3 and 0.45 times the sample rate, taken as white
(see :func:`estimate_noise_rms`): a joint maximum-likelihood estimate of q and r was
tried and is degenerate here, because the excitation rate enters the acceleration
directly (through the tyre damper) and, sampled, is nearly white itself, so the
likelihood explains noise as road.

The excitation's level and ramp are not observable from an acceleration (the response
has a double zero at s = 0): the smoother's own estimate of them rests on its prior, and
a jump at the start (a sine starting with h' != 0) leaves a slow bowl that the leak
shapes (measured, noise-free: -8 % of a 25 Hz sine's amplitude at the start, +1.6 % at
10 s, -16 % at 30 s). By default (``level="measured"``) they come from the measurement
instead, as for every other estimator: the excitation is the wheel's displacement z_m,
the measurement integrated twice exactly as the causal inverse does
(:func:`~equiroad.methods.inverse.causal.causal_inverse`), plus the smoother's estimate of the
tyre deflection h - z_m, which the acceleration does observe. The conditioning of
:func:`equiroad.reconstruct` then fixes the level, trend and low band as for every
method (:mod:`equiroad.methods.conditioning.steps`); a kerb's step survives, and the record's
known start from rest is used. Noise-free, what is left is 0.05 % of a sine's amplitude
(an offset of the smoothed deflection) on top of the inverse's own error. With
``level="prior"`` the smoother's own h is returned, optionally high-passed at
``highpass_hz`` (the zero-phase weight of
:mod:`equiroad.methods.conditioning.regularisation`; 0.1 Hz was the default before: it
erased a kerb's step, 100 % of its height).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import linalg, optimize

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.conditioning.noise import (
    NOISE_OVER_FLOOR,
    NOISE_UNDER_FLOOR,
    estimate_noise_rms,
    noise_levels,
    noise_rms_of_psd,
    noise_segment,
    parse_noise,
)
from equiroad.methods.conditioning.regularisation import (
    apply_response,
    check_highpass,
    highpass_weight,
)
from equiroad.methods.inverse.causal import CausalInverse
from equiroad.methods.kalman.kernels import filter_start, filter_steady, smooth, smoothed_variance
from equiroad.methods.kalman.options import LEVELS, SHAPING_CORNER_HZ, STARTS, KalmanOptions
from equiroad.methods.kalman.riccati import filter_riccati
from equiroad.methods.registry import Estimator, ProgressCallback
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar, response_names
from equiroad.options import check_field
from equiroad.working_arrays import BLOCK_ROWS, SERIES_MAPPED_FROM, release, spans, table_for

__all__ = [
    "ESTIMATOR",
    "LEAK_HZ",
    "LEVELS",
    "LIKELIHOOD_SAMPLES",
    "NOISE_OVER_FLOOR",
    "NOISE_UNDER_FLOOR",
    "SHAPING_CORNER_HZ",
    "STARTS",
    "START_S",
    "START_TOLERANCE",
    "KalmanOptions",
    "KalmanPasses",
    "augmented_model",
    "central_stretch",
    "discretise",
    "estimate_noise_rms",
    "first_guess_log_q",
    "kalman_smoother",
    "likelihood_level",
    "measurement_rows",
    "noise_levels",
    "noise_rms_of_psd",
    "noise_segment",
    "parse_noise",
    "smooth_state_model",
]

#: Leak (Hz) of the excitation state, below the useful band (see the module notes).
LEAK_HZ = 0.05
#: Samples (at most) on which the likelihood of q is judged: 65 s at 2 kHz.
LIKELIHOOD_SAMPLES = 2**17
#: Longest time-varying start of the filter (s), and how close (relative) to the steady
#: state its covariance must come to end it sooner (module notes).
START_S = 60.0
START_TOLERANCE = 1e-6
START_INFLATION = 1.0
#: Lower bound of the noise variance relative to the measurement's variance.
_R_FLOOR = 1e-14


def augmented_model(model: QuarterCar, beta: float, alpha: float = 2 * np.pi * LEAK_HZ):
    """Continuous (F, L, H, D): x' = F x + L w, y = H x (acceleration).

    Parameters
    ----------
    model : QuarterCar
        The linear quarter car.
    beta : float
        Shaping-filter rate (1/s).
    alpha : float
        Leak rate (1/s).
    """
    a, b, _, _ = model.state_space()
    n = a.shape[0]  # 4 for the quarter car; a model from data's own order
    f = np.zeros((n + 2, n + 2))
    # the car's inputs are h and h' = u - alpha h: with u alone as the rate, the tyre
    # damper saw an extra c_t alpha h, which the smoother matched with a tyre deflection
    # off by (c_t / k_t) alpha h (0.05 % of the amplitude at every frequency, measured)
    f[:n, :n] = a
    f[:n, n] = b[:, 0] - alpha * b[:, 1]
    f[:n, n + 1] = b[:, 1]
    f[n, n] = -alpha
    f[n, n + 1] = 1.0
    f[n + 1, n + 1] = -beta
    l_vec = np.zeros(n + 2)
    l_vec[n + 1] = 1.0
    first = "accel_unsprung" if _maps(model, "accel_unsprung") else model.responses[0]  # type: ignore[attr-defined]
    return f, l_vec, measurement_rows(model, (first,), alpha)[0]


def _maps(model, name: str) -> bool:
    """Whether the model gives a response (a model from data maps some only)."""
    return name in getattr(model, "responses", RESPONSE_NAMES)


def discretise(f: np.ndarray, l_vec: np.ndarray, q: float, dt: float):
    """Exact transition and process-noise covariance (Van Loan).

    Parameters
    ----------
    f : ndarray
        Continuous state matrix F.
    l_vec : ndarray
        Noise input vector L, or the (n, n) spectral density per unit q (L L').
    q : float
        Process-noise spectral density.
    dt : float
        Internal step (s).
    """
    n = f.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -f
    shape = np.outer(l_vec, l_vec) if l_vec.ndim == 1 else l_vec
    block[:n, n:] = q * shape
    block[n:, n:] = f.T
    e = linalg.expm(block * dt)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi, 0.5 * (qd + qd.T)


def _stationary(phi, qd):
    """The state's covariance in steady motion (the process's own, not the filter's)."""
    p = linalg.solve_discrete_lyapunov(phi, qd)
    return 0.5 * (p + p.T)


def _steady_state(phi, qd, hm, r_diag):
    """Steady-state gain (n, p), innovation covariance inverse (p, p), P_pred, L."""
    r = np.diag(r_diag)
    p_pred = filter_riccati(phi, hm, qd, r)
    s = hm @ p_pred @ hm.T + r
    s_inv = np.linalg.inv(s)
    gain = p_pred @ hm.T @ s_inv
    closed_loop = phi @ (np.eye(phi.shape[0]) - gain @ hm)
    return gain, s, s_inv, p_pred, closed_loop


def measurement_rows(model: QuarterCar, targets, alpha: float = 2 * np.pi * LEAK_HZ) -> np.ndarray:
    """Rows (p, n + 2) of the augmented state's measurement for each target response.

    Parameters
    ----------
    model : QuarterCar
        The linear quarter car.
    targets : sequence of str
        Names from :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`.
    alpha : float
        Leak rate (1/s) of the road model (the car's input rate is u - alpha h).
    """
    _, _, c, d = model.state_space()
    rows = []
    for name in targets:
        if not _maps(model, name):
            model.row(name)  # type: ignore[attr-defined]  # refused, naming what it maps
        i = RESPONSE_NAMES.index(name)
        rows.append(np.concatenate([c[i], [d[i, 0] - alpha * d[i, 1], d[i, 1]]]))
    return np.array(rows)


def kalman_smoother(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    noise=None,
    shaping_corner_hz: float = SHAPING_CORNER_HZ,
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
    level: str | None = None,
    start: str = "moving",
    target: str | tuple[str, ...] = "accel_unsprung",
) -> Reconstruction:
    """Reconstruct the excitation with a Kalman filter and RTS smoother.

    Parameters
    ----------
    accel : array_like, shape (N,) or (N, p)
        The measured target response(s), one column per name in ``target``: by default
        the unsprung acceleration (m/s^2); ``accel_sprung`` (m/s^2),
        ``suspension_deflection`` (m, z_M - z_m) and ``tyre_force`` (N, dynamic, +
        compression) are the others.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        A linear model (Table 1 by default).
    noise : float or str or sequence or mapping, optional
        Measurement-noise RMS in each channel's unit, or a share of its RMS ("3%"); one
        for all, one per target, or ``{target: level}``; estimated from each channel's
        spectral floor when omitted.
    shaping_corner_hz : float
        Corner of the excitation-rate shaping filter (Hz).
    highpass_hz : float or None
        With ``level="prior"``: the cut-off (Hz) of a zero-phase high-pass applied to
        the smoothed excitation (see the module notes); None keeps it as it is.
    progress : callable, optional
        ``progress(samples_done, samples_total)``: the likelihood search, then the
        filter and smoother.
    level : str, optional
        ``"measured"``: the excitation is the wheel's displacement integrated from the
        measured wheel acceleration (as :func:`~equiroad.methods.inverse.causal.causal_inverse`
        does) plus the smoothed tyre deflection h - z_m; ``"prior"``: the smoother's own
        h, whose level and ramp rest on its road model (module notes). By default
        ``"measured"`` when the wheel acceleration is the only target, else
        ``"prior"``.
    start : str
        ``"moving"`` (default): the state at the start is unknown, a draw from the
        motion's own covariance, and the filter runs time-varying until it has settled
        (module notes); ``"rest"``: the car starts at rest (zero state, steady-state
        gain from the first sample). :func:`equiroad.reconstruct` sets it from the
        record's kind (mid-drive: moving; from rest and events: rest).
    target : str or tuple of str
        The measured response(s), in the order of ``accel``'s columns.

    Returns
    -------
    Reconstruction
        ``accel_measured`` and ``accel_simulated`` are the first target's measured and
        smoothed signals (in its unit). With ``level="prior"``,
        ``details["excitation_std"]`` is the smoother's standard deviation of h at each
        sample (m; P_k|N from the backward information recursion), a column
        ``excitation_std`` in the output: of the smoother's own h, before any
        conditioning (so it includes the unobservable level that a low band removes).
        ``parameters``: ``q`` (the shaping noise density), ``noise_rms`` (the first
        target's, given or estimated), ``noise_by_target``, ``noise_estimated``,
        ``targets``.
    """
    model = QuarterCar.paper() if model is None else model
    names = response_names(target)
    from_data = hasattr(model, "responses")  # a StateSpaceModel
    states = model.state_space()[0].shape[0]
    values = np.asarray(accel, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    if values.ndim != 2 or values.shape[1] != len(names):
        raise InputError(
            f"has shape {np.shape(accel)}: expected one column per target ({len(names)})",
            "measured",
        )
    columns = [check_signal(values[:, k], fs, f"measured {names[k]}") for k in range(len(names))]
    # one target: its column as it is (a copy of the record less)
    y = columns[0][:, None] if len(columns) == 1 else np.column_stack(columns)
    y = np.ascontiguousarray(y)
    if level is None:
        # the wheel's double integral is the best level only when nothing else is
        # measured: a body acceleration sees the low band better (class C, 1 % noise,
        # in band: wheel and body 0.015 mm with the smoother's own level, 0.129 mm with
        # the wheel's double integral; the body alone 0.017 mm)
        level = "measured" if names == ("accel_unsprung",) and not from_data else "prior"
    level = check_field(KalmanOptions, "level", level)
    if level == "measured" and from_data:
        raise InputError("needs the quarter car's tyre deflection; a model from data takes "
                         "level=prior", "level")  # fmt: skip
    if level == "measured" and "accel_unsprung" not in names:
        raise InputError("needs the wheel acceleration (accel_unsprung) as a target", "level")
    if level == "measured" and highpass_hz is not None:
        raise InputError("applies to level=prior only (the measured level has none)", "highpass_hz")
    start = check_field(KalmanOptions, "start", start)
    levels, noise_estimated = noise_levels(noise, names, columns, fs)
    beta = 2 * np.pi * shaping_corner_hz
    f, l_vec, _ = augmented_model(model, beta)
    hm = measurement_rows(model, names)
    r_diag = np.array([max(lv**2, _R_FLOOR * (float(np.var(c)) or 1.0))
                       for lv, c in zip(levels, columns, strict=True)])  # fmt: skip
    guide = columns[names.index("accel_unsprung")] if "accel_unsprung" in names else columns[0]
    # what the result keeps of the six states: the first target's response, and the
    # tyre's deflection h - z_m (measured level) or h itself (prior)
    kept = np.zeros((2, hm.shape[1]))
    kept[0] = hm[0]
    if level == "measured":
        kept[1, 4], kept[1, 2] = 1.0, -1.0
    else:
        kept[1, states] = 1.0
    x_kept, q, variance = smooth_state_model(
        y, fs, f, np.outer(l_vec, l_vec), hm, r_diag, beta, guide, start, progress,
        variance_of=states if level == "prior" else None, outputs=kept,
    )  # fmt: skip
    n = y.shape[0]
    details: dict[str, Any] = {}
    if variance is not None:  # the smoother's own standard deviation of h (module notes)
        details["excitation_std"] = np.sqrt(np.maximum(variance, 0.0))
    simulated = np.ascontiguousarray(x_kept[:, 0])
    excitation = np.ascontiguousarray(x_kept[:, 1])
    del x_kept
    if level == "measured":
        wheel_accel = columns[names.index("accel_unsprung")]
        # the causal inverse's wheel displacement alone (its h and h' let go at once)
        steps = CausalInverse(model, fs, wheel_accel.size).step(wheel_accel, np.zeros(0))
        preliminary = np.array(steps[0])
        del steps
        excitation += preliminary  # the wheel's integral plus the tyre's deflection
    else:
        preliminary = double_integrate(columns[0], fs)[0]
    if progress is not None:
        progress(n, n)
    if highpass_hz is not None:
        cutoff = float(highpass_hz)
        check_highpass(cutoff, fs)
        excitation = apply_response(
            excitation, fs, lambda f: highpass_weight(f, cutoff), 4.0 / cutoff
        )
    return Reconstruction(
        time=np.arange(n) / fs,
        excitation=excitation,
        accel_simulated=simulated,
        accel_measured=columns[0],
        preliminary_excitation=preliminary,
        method="kalman",
        parameters={
            "q": q,
            "noise_rms": math.sqrt(r_diag[0]),
            "noise_by_target": {nm: math.sqrt(v) for nm, v in zip(names, r_diag, strict=True)},
            "noise_estimated": noise_estimated,
            "shaping_corner_hz": shaping_corner_hz,
            "highpass_hz": highpass_hz,
            "level": level,
            "start": start,
            "targets": list(names),
        },
        model=model,
        details=details,
    )


def _variance_about_line(x: np.ndarray, block: int = 1 << 16) -> float:
    """The variance of ``x`` about its least-squares line over the sample index (as
    ``np.var(x - np.polyval(np.polyfit(k, x, 1), k))``), a block at a time (polyfit's
    design matrix and the residual were four copies of the record); a mapped ``x``'s
    pages are given back as it goes."""
    from equiroad.io.series_store import release

    n = x.size
    if n < 2:
        return 0.0
    k_mean = (n - 1) / 2.0
    spans = [(start, min(n, start + block)) for start in range(0, n, block)]
    total = dot = 0.0
    for start, stop in spans:
        part = x[start:stop]
        total += float(np.sum(part))
        dot += float(np.dot(np.arange(start, stop, dtype=float), part))
        release(x)
    x_mean = total / n
    slope = (dot - n * k_mean * x_mean) / (n * (n * n - 1) / 12.0)
    total = squares = 0.0
    for start, stop in spans:
        r = x[start:stop] - (x_mean + slope * (np.arange(start, stop) - k_mean))
        total += float(np.sum(r))
        squares += float(np.dot(r, r))
        release(x)
    return max(squares / n - (total / n) ** 2, 0.0)


def _likelihood_search(neg_log_likelihood, log_q0: float, half_width: float = 25.0) -> float:
    """The log q that minimises ``neg_log_likelihood`` within ``log_q0`` +- ``half_width``.

    A coarse scan first (every 5 in log q), then a bounded scalar search between the
    best point's neighbours: a search over the whole range alone ends in whichever
    valley its first points fall into when a level cannot be evaluated (returns 1e300)
    or the likelihood has a second valley. (Nelder-Mead took 1170 evaluations here.)
    """
    grid = np.linspace(log_q0 - half_width, log_q0 + half_width, 11)
    values = [neg_log_likelihood(float(x)) for x in grid]
    best = int(np.argmin(values))
    low, high = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    result = optimize.minimize_scalar(
        neg_log_likelihood, bounds=(float(low), float(high)), method="bounded",
        options={"xatol": 1e-3},
    )  # fmt: skip
    return float(result.x) if result.fun <= values[best] else float(grid[best])


def smooth_state_model(
    y: np.ndarray,
    fs: float,
    f: np.ndarray,
    noise_shape: np.ndarray,
    hm: np.ndarray,
    r_diag: np.ndarray,
    beta: float,
    guide: np.ndarray,
    start: str,
    progress: ProgressCallback | None = None,
    variance_of: int | None = None,
    outputs: np.ndarray | None = None,
) -> tuple[np.ndarray, float, np.ndarray | None]:
    """The smoothed states of a linear model x' = F x + w, y = H x + v: the process
    noise's level q by maximum likelihood, then the filter (time-varying from the
    motion's covariance for a record ``start="moving"``) and the smoother (module notes).
    The quarter car's and the whole car's Kalman estimators share it.

    Parameters
    ----------
    y : ndarray, shape (N, p)
        The measured channels.
    fs : float
        Sample rate (Hz).
    f : ndarray, shape (n, n)
        The continuous state matrix.
    noise_shape : ndarray, shape (n, n)
        The process noise's spectral density per unit q (L L' for one white input).
    hm : ndarray, shape (p, n)
        The measurement rows.
    r_diag : ndarray, shape (p,)
        The channels' noise variances.
    beta : float
        The road-rate shaping filter's rate (1/s), for the search's first guess.
    guide : ndarray
        A wheel acceleration (m/s^2) whose velocity's variance guesses q.
    start : {"moving", "rest"}
        What the filter assumes of the record's start.
    progress : callable, optional
        ``progress(samples_done, samples_total)``.
    variance_of : int, optional
        A state whose smoothed variance is returned too.
    outputs : ndarray, shape (q, n), optional
        Rows through which the smoothed states are returned (what the caller keeps of
        them: q columns instead of n copies of the record, each pass the same); the
        states themselves when None.

    Returns
    -------
    x_smooth : ndarray, shape (N, n) or (N, q)
    q : float
        The process noise's level found.
    variance : ndarray or None
        The smoothed variance of state ``variance_of`` at each sample.
    """
    n = y.shape[0]
    log_q0 = first_guess_log_q(_velocity(guide, fs), beta)
    q = likelihood_level(central_stretch(y), fs, f, noise_shape, hm, r_diag, log_q0,
                         progress, n)  # fmt: skip
    passes = KalmanPasses.of(f, noise_shape, q, fs, hm, r_diag, start, n, outputs)
    # the filter's and the smoother's rows on working files for a long record, a block
    # at a time with the passes' state carried (the same numbers: a single block's)
    x_pred = table_for(passes.rows.shape[0], n, SERIES_MAPPED_FROM).T
    innov = table_for(y.shape[1], n, SERIES_MAPPED_FROM).T
    first = max(BLOCK_ROWS, passes.start_samples)  # the time-varying start in the first
    blocks = [(0, min(n, first)), *spans(n, BLOCK_ROWS, first)]
    for a, b in blocks:
        passes.filter(np.ascontiguousarray(y[a:b]), x_pred[a:b], innov[a:b], a)
        release(y, x_pred, innov)
    if progress is not None:
        progress(7 * n // 8, n)
    # x_k|N = x_k|k-1 + P_k lambda_k needs x_k|k-1 at k alone: smoothed in place
    for a, b in reversed(blocks):
        passes.smooth(x_pred[a:b], innov[a:b], x_pred[a:b], a)
        release(x_pred, innov)
    del innov
    variance = None
    if variance_of is not None:
        variance = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
        for a, b in reversed(blocks):
            passes.variance(variance_of, variance[a:b], a)
            release(variance)
    return x_pred, q, variance


def _velocity(guide: np.ndarray, fs: float) -> np.ndarray:
    """``double_integrate(guide - np.mean(guide), fs)[1]`` (the trapezoid rule's running
    sum), a block at a time onto a working array where long: the same numbers (each
    block's sum continues from the last value, as one running sum does)."""
    n = guide.size
    mean = np.mean(guide)
    release(guide)
    t = 1.0 / fs
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    out[0] = 0.0
    for a, b in spans(n, BLOCK_ROWS, 1):
        accel = np.asarray(guide[a - 1 : b], dtype=float) - mean
        steps = 0.5 * t * (accel[:-1] + accel[1:])
        out[a:b] = np.cumsum(np.concatenate(([out[a - 1]], steps)))[1:]
        release(guide, out)
    return out


def central_stretch(y: np.ndarray) -> np.ndarray:
    """The central :data:`LIKELIHOOD_SAMPLES` rows of ``y`` (all of a shorter record), on
    which the likelihood of q is judged: its search then costs the same for any record,
    and the whole cost is linear.

    Parameters
    ----------
    y : ndarray, shape (N, p)
        The measured channels (a mapped array too: the stretch is a copy).
    """
    take = min(y.shape[0], LIKELIHOOD_SAMPLES)
    first = (y.shape[0] - take) // 2
    return np.array(y[first : first + take], dtype=float, order="C")


def first_guess_log_q(velocity: np.ndarray, beta: float) -> float:
    """The likelihood search's first guess of log q: a wheel's velocity stands for the
    excitation rate u, whose variance is q / (2 beta) for the shaping filter (any
    target's integral serves for a guess).

    Parameters
    ----------
    velocity : ndarray
        The integral (m/s) of a wheel acceleration less its mean.
    beta : float
        The shaping filter's rate (1/s).
    """
    return math.log(max(2 * beta * _variance_about_line(velocity), 1e-30))


def likelihood_level(
    y_fit: np.ndarray,
    fs: float,
    f: np.ndarray,
    noise_shape: np.ndarray,
    hm: np.ndarray,
    r_diag: np.ndarray,
    log_q0: float,
    progress: ProgressCallback | None = None,
    samples: int | None = None,
) -> float:
    """The process noise's level q by maximum likelihood of the steady filter's
    innovations on ``y_fit`` (module notes).

    Parameters
    ----------
    y_fit : ndarray, shape (M, p)
        The stretch judged (:func:`central_stretch`).
    fs : float
        Sample rate (Hz).
    f, noise_shape, hm, r_diag : ndarray
        As for :func:`smooth_state_model`.
    log_q0 : float
        The first guess (:func:`first_guess_log_q`).
    progress : callable, optional
        ``progress(done, samples)`` as the search goes.
    samples : int, optional
        The record's length, for the progress (``y_fit``'s by default).
    """
    dt = 1.0 / fs
    take, p = y_fit.shape
    size = f.shape[0]
    total = take if samples is None else samples
    fit_pred, fit_innov = np.empty((take, 0)), np.empty((take, p))  # innovations alone
    no_rows = np.zeros((0, size))
    evaluations = 0

    def neg_log_likelihood(log_q: float) -> float:
        nonlocal evaluations
        evaluations += 1
        if progress is not None:  # the search takes about 30 evaluations
            progress(min(evaluations, 30) * total // 40, total)
        try:
            phi, qd = discretise(f, noise_shape, math.exp(log_q), dt)
            gain, s, s_inv, _, _ = _steady_state(phi, qd, hm, r_diag)
        except (np.linalg.LinAlgError, ValueError):
            return 1e300
        filter_steady(phi, gain, hm, y_fit, fit_pred, fit_innov, np.zeros(size), 0, no_rows)
        sign, log_det = np.linalg.slogdet(s)
        if sign <= 0:
            return 1e300
        value = 0.5 * (take * log_det + float(np.sum((fit_innov @ s_inv) * fit_innov)))
        return value if math.isfinite(value) else 1e300

    return math.exp(_likelihood_search(neg_log_likelihood, log_q0))


@dataclass
class KalmanPasses:
    """The filter and smoother of one linear model at one process-noise level, run
    over a record in blocks: the filter's first to last, then the smoother's last to
    first, each carrying its state to the next (a record in memory is one block; the
    blocks give the same numbers, bit for bit).

    Make it with :meth:`of`. The filter's first block must hold
    :attr:`start_samples` samples at least (the time-varying start's longest).

    Attributes
    ----------
    phi, gain, hm, s_inv, p_pred, closed_loop : ndarray
        The discrete model, its steady-state gain, measurement rows, inverse innovation
        covariance, predicted covariance and closed loop phi (I - K H).
    qd : ndarray
        The discrete process noise.
    r_diag : ndarray
        The channels' noise variances.
    rows : ndarray, shape (q, n)
        What the passes keep of the states.
    start_samples : int
        The time-varying start's longest (0 from rest).
    """

    phi: np.ndarray
    gain: np.ndarray
    hm: np.ndarray
    s_inv: np.ndarray
    p_pred: np.ndarray
    closed_loop: np.ndarray
    qd: np.ndarray
    r_diag: np.ndarray
    rows: np.ndarray
    start_samples: int
    _start: tuple[np.ndarray, np.ndarray, np.ndarray] = dataclasses.field(init=False)
    _x: np.ndarray = dataclasses.field(init=False)
    _lam: np.ndarray = dataclasses.field(init=False)
    _lam_var: np.ndarray = dataclasses.field(init=False)

    def __post_init__(self) -> None:
        n, p = self.phi.shape[0], self.hm.shape[0]
        m = self.start_samples
        self._start = np.empty((m, n, n)), np.empty((m, n, p)), np.empty((m, p, p))
        self._x, self._lam, self._lam_var = np.zeros(n), np.zeros(n), np.zeros((n, n))

    @classmethod
    def of(cls, f: np.ndarray, noise_shape: np.ndarray, q: float, fs: float, hm: np.ndarray,
           r_diag: np.ndarray, start: str, samples: int,
           outputs: np.ndarray | None = None) -> KalmanPasses:  # fmt: skip
        """The passes of x' = F x + w (w of density q ``noise_shape``), y = H x + v.

        Parameters
        ----------
        f, noise_shape, hm, r_diag : ndarray
            As for :func:`smooth_state_model`.
        q : float
            The process noise's level.
        fs : float
            Sample rate (Hz).
        start : {"moving", "rest"}
            What the filter assumes of the record's start.
        samples : int
            The record's length.
        outputs : ndarray, optional
            As for :func:`smooth_state_model`.
        """
        phi, qd = discretise(f, noise_shape, q, 1.0 / fs)
        gain, _, s_inv, p_pred, closed_loop = _steady_state(phi, qd, hm, r_diag)
        rows = np.eye(f.shape[0]) if outputs is None else np.ascontiguousarray(outputs, float)
        # the state at the start is unknown (a record from mid-drive): the filter starts
        # from the motion's own covariance and runs time-varying until its covariance has
        # settled, then on the steady-state gain (module notes)
        m = min(samples, max(1, round(START_S * fs))) if start == "moving" else 0
        return cls(phi, gain, np.ascontiguousarray(hm, float), s_inv, p_pred, closed_loop,
                   qd, np.asarray(r_diag, float), rows, m)  # fmt: skip

    def filter(self, y: np.ndarray, x_pred: np.ndarray, innov: np.ndarray, offset: int) -> None:
        """Filter one block: its predicted states through :attr:`rows` into ``x_pred``
        (M, q) and its innovations into ``innov`` (M, p).

        Parameters
        ----------
        y : ndarray, shape (M, p)
            The block's measured channels.
        x_pred, innov : ndarray
            Where its results go (views of a mapped file too).
        offset : int
            The block's first sample in the record: 0 starts the record.
        """
        start = 0
        if offset == 0:
            self._x = np.zeros(self.phi.shape[0])
            if self.start_samples:
                if y.shape[0] < self.start_samples:
                    raise InputError(f"the first block holds {y.shape[0]} samples, the "
                                     f"start needs {self.start_samples}", "y")  # fmt: skip
                self._x, start = filter_start(
                    self.phi, self.qd, self.hm, self.r_diag, _stationary(self.phi, self.qd),
                    y, x_pred, innov, *self._start, self.p_pred, START_TOLERANCE, self.rows,
                )  # fmt: skip
                self._start = tuple(a[:start] for a in self._start)  # type: ignore[assignment]
        self._x = filter_steady(self.phi, self.gain, self.hm, y, x_pred, innov, self._x, start,
                                self.rows)  # fmt: skip
        self._lam[:] = 0.0
        self._lam_var[:] = 0.0

    def smooth(self, x_pred: np.ndarray, innov: np.ndarray, out: np.ndarray, offset: int) -> None:
        """Smooth one block, the record's last first: ``out`` (M, q) (``x_pred`` itself
        too) is rows x_k|N.

        Parameters
        ----------
        x_pred, innov : ndarray
            The block's filtered results.
        out : ndarray
            Where its smoothed states go.
        offset : int
            The block's first sample in the record.
        """
        smooth(self.closed_loop, self.hm, self.s_inv, self.p_pred, x_pred, innov, out, self.phi,
               *self._start, self.rows, offset, self._lam)  # fmt: skip

    def variance(self, index: int, out: np.ndarray, offset: int) -> None:
        """The smoothed variance of state ``index`` over one block, the record's last
        first, into ``out`` (M,).

        Parameters
        ----------
        index : int
            The state.
        out : ndarray
            Where it goes.
        offset : int
            The block's first sample in the record.
        """
        smoothed_variance(self.closed_loop, self.hm, self.s_inv, self.p_pred, self.phi,
                          *self._start, index, out, offset, self._lam_var)  # fmt: skip


def _run(accel, fs, model, options: KalmanOptions, progress, target=("accel_unsprung",)):
    return kalman_smoother(
        accel, fs, model, noise=options.noise, shaping_corner_hz=options.shaping_corner_hz,
        highpass_hz=options.highpass_hz, progress=progress, level=options.level,
        start=options.start or "moving", target=target,
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="kalman",
    summary="a Kalman filter and RTS smoother on the quarter car with a road model (offline)",
    options=KalmanOptions,
    run=_run,
    accepts_model=lambda model: isinstance(model, QuarterCar) or hasattr(model, "responses"),
    models="a linear model",
    targets=RESPONSE_NAMES,
    multi_target=True,
)
