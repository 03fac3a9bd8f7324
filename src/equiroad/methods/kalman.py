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
state), and the filter runs time-varying over the first :data:`START_S` seconds, with its
covariance, gain and innovation variance kept per step for the smoother, then on the
steady-state gain. Measured on compare's mid-drive record, first 2 s in band: 3.9 %
against 9.7 % from a zero state (a wider prior, 10^6 times the steady state, gave 31 %:
it frees the road states as much as the car's). With the noise level given (an RMS in m/s^2 or a
share of the acceleration RMS like "3%") or without it, q is estimated by maximum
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
(:func:`~equiroad.methods.inverse.causal_inverse`), plus the smoother's estimate of the
tyre deflection h - z_m, which the acceleration does observe. The conditioning of
:func:`equiroad.reconstruct` then fixes the level, trend and low band as for every
method (:mod:`equiroad.methods.conditioning`); a kerb's step survives, and the record's
known start from rest is used. Noise-free, what is left is 0.05 % of a sine's amplitude
(an offset of the smoothed deflection) on top of the inverse's own error. With
``level="prior"`` the smoother's own h is returned, optionally high-passed at
``highpass_hz`` (the zero-phase weight of :mod:`equiroad.methods.regularisation`; 0.1 Hz
was the default before: it erased a kerb's step, 100 % of its height).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import linalg, optimize

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.analysis.spectra import welch_psd
from equiroad.errors import InputError
from equiroad.methods.inverse import causal_inverse
from equiroad.methods.registry import Estimator, ProgressCallback, option
from equiroad.methods.regularisation import apply_response, check_highpass, highpass_weight
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "ESTIMATOR",
    "LEAK_HZ",
    "LEVELS",
    "LEVEL_HIGHPASS_HZ",
    "LIKELIHOOD_SAMPLES",
    "SHAPING_CORNER_HZ",
    "STARTS",
    "START_S",
    "KalmanOptions",
    "augmented_model",
    "discretise",
    "estimate_noise_rms",
    "kalman_smoother",
    "parse_noise",
]

#: Corner (Hz) of the excitation-rate shaping filter.
SHAPING_CORNER_HZ = 60.0
#: Leak (Hz) of the excitation state, below the useful band (see the module notes).
LEAK_HZ = 0.05
#: Samples (at most) on which the likelihood of q is judged: 65 s at 2 kHz.
LIKELIHOOD_SAMPLES = 2**17
#: A cut-off (Hz) for the optional high-pass of ``level="prior"`` (module notes).
LEVEL_HIGHPASS_HZ = 0.1
#: Length (s) of the time-varying start of the filter (module notes).
START_S = 10.0
START_INFLATION = 1.0
#: Where the excitation's level and ramp come from (module notes).
LEVELS = ("measured", "prior")
#: What the filter assumes of the state at the record's start (``start``).
STARTS = ("moving", "rest")
#: Lower bound of the noise variance relative to the measurement's variance.
_R_FLOOR = 1e-14


def parse_noise(noise: str | float | None, accel: np.ndarray) -> float | None:
    """Measurement-noise RMS (m/s^2) from ``0.05`` (m/s^2) or ``"3%"`` (of the RMS).

    Parameters
    ----------
    noise : str | float or None
        An RMS in m/s^2, or a share of the acceleration RMS like "3%"; None.
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    """
    if noise is None:
        return None
    text = str(noise).strip()
    try:
        if text.endswith("%"):
            value = float(text[:-1]) / 100 * float(np.sqrt(np.mean(accel**2)))
        else:
            value = float(text)
    except ValueError:
        raise InputError(
            f"expected an RMS in m/s^2 or a percentage like 3%, got {noise!r}", "noise"
        ) from None
    if not (math.isfinite(value) and value >= 0):
        raise InputError(f"must be a non-negative number, got {noise!r}", "noise")
    return value


def estimate_noise_rms(accel: np.ndarray, fs: float) -> float:
    """White-noise RMS (m/s^2) from the PSD floor between 0.3 and 0.45 of ``fs``.

    Assumes the road's content there is negligible beside the noise (tyre enveloping);
    it overestimates the noise where the road still excites the wheel at those rates.

    Parameters
    ----------
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    """
    freq, psd = welch_psd(accel, fs, segment_s=min(accel.size, 4096) / fs)
    high = (freq >= 0.3 * fs) & (freq <= 0.45 * fs)
    return float(np.sqrt(np.median(psd[high]) * fs / 2)) if np.any(high) else 0.0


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
    a, b, c, d = model.state_space()
    f = np.zeros((6, 6))
    # the car's inputs are h and h' = u - alpha h: with u alone as the rate, the tyre
    # damper saw an extra c_t alpha h, which the smoother matched with a tyre deflection
    # off by (c_t / k_t) alpha h (0.05 % of the amplitude at every frequency, measured)
    f[:4, :4] = a
    f[:4, 4] = b[:, 0] - alpha * b[:, 1]
    f[:4, 5] = b[:, 1]
    f[4, 4] = -alpha
    f[4, 5] = 1.0
    f[5, 5] = -beta
    l_vec = np.zeros(6)
    l_vec[5] = 1.0
    h = np.concatenate([c[0], [d[0, 0] - alpha * d[0, 1], d[0, 1]]])
    return f, l_vec, h


def discretise(f: np.ndarray, l_vec: np.ndarray, q: float, dt: float):
    """Exact transition and process-noise covariance (Van Loan).

    Parameters
    ----------
    f : ndarray
        Continuous state matrix F.
    l_vec : ndarray
        Noise input vector L.
    q : float
        Process-noise spectral density.
    dt : float
        Internal step (s).
    """
    n = f.shape[0]
    block = np.zeros((2 * n, 2 * n))
    block[:n, :n] = -f
    block[:n, n:] = q * np.outer(l_vec, l_vec)
    block[n:, n:] = f.T
    e = linalg.expm(block * dt)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi, 0.5 * (qd + qd.T)


@njit(cache=True, nogil=True)
def _filter(phi, gain, h, y, x_pred, x_filt, innov, x0, start):  # pragma: no cover
    # steady-state filter from sample ``start`` on, x0 the filtered state before it
    n = phi.shape[0]
    x = x0.copy()
    xp = np.zeros(n)
    for k in range(start, y.size):
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += phi[i, j] * x[j]
            xp[i] = acc
        nu = y[k]
        for i in range(n):
            nu -= h[i] * xp[i]
        innov[k] = nu
        for i in range(n):
            x_pred[k, i] = xp[i]
            x[i] = xp[i] + gain[i] * nu
            x_filt[k, i] = x[i]


@njit(cache=True, nogil=True)
def _filter_start(phi, qd, h, r, p0, y, x_pred, innov, p_store, gains, s_store):  # pragma: no cover
    # the time-varying filter over the first p_store.shape[0] samples, from x = 0 with
    # covariance p0; stores each step's P_pred, gain and innovation variance and returns
    # the last filtered state
    n = phi.shape[0]
    m = p_store.shape[0]
    x = np.zeros(n)
    xp = np.zeros(n)
    p = p0.copy()
    ph = np.zeros(n)
    pf = np.zeros((n, n))
    tmp = np.zeros((n, n))
    for k in range(m):
        if k > 0:
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += phi[i, j] * x[j]
                xp[i] = acc
        s = r
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += p[i, j] * h[j]
            ph[i] = acc
            s += h[i] * acc
        s_store[k] = s
        nu = y[k]
        for i in range(n):
            nu -= h[i] * xp[i]
        innov[k] = nu
        for i in range(n):
            x_pred[k, i] = xp[i]
            gains[k, i] = ph[i] / s
            x[i] = xp[i] + gains[k, i] * nu
            for j in range(n):
                p_store[k, i, j] = p[i, j]
        # P_filt = P - P h h' P / S, then P_pred = phi P_filt phi' + Qd
        for i in range(n):
            for j in range(n):
                pf[i, j] = p[i, j] - ph[i] * ph[j] / s
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for c in range(n):
                    acc += phi[i, c] * pf[c, j]
                tmp[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = qd[i, j]
                for c in range(n):
                    acc += tmp[i, c] * phi[j, c]
                p[i, j] = acc
    return x


@njit(cache=True, nogil=True)
def _smooth(closed_loop, h, s_inv, p_pred, x_pred, innov, x_smooth, phi, p_store, gains,
            s_store):  # pragma: no cover  # fmt: skip
    # modified Bryson-Frazier smoother: lambda_k = H' nu_k / S_k + L_k' lambda_(k+1) with
    # L_k = phi (I - K_k H); x_k|N = x_k|k-1 + P_k lambda_k (no inverse of P is needed).
    # Steady state (closed_loop = L, p_pred, s_inv) after the first p_store.shape[0]
    # samples, whose own K_k, P_k and S_k are stored.
    n_steps, n = x_pred.shape
    m = p_store.shape[0]
    lam = np.zeros(n)
    nxt = np.zeros(n)
    w = np.zeros(n)
    for k in range(n_steps - 1, -1, -1):
        if k >= m:
            for i in range(n):
                acc = h[i] * innov[k] * s_inv
                for j in range(n):
                    acc += closed_loop[j, i] * lam[j]
                nxt[i] = acc
        else:
            # L_k' lam = (I - K_k h)' phi' lam = w - h (K_k . w), w = phi' lam
            kw = 0.0
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += phi[j, i] * lam[j]
                w[i] = acc
                kw += gains[k, i] * acc
            for i in range(n):
                nxt[i] = h[i] * (innov[k] / s_store[k] - kw) + w[i]
        for i in range(n):
            lam[i] = nxt[i]
        for i in range(n):
            acc = x_pred[k, i]
            if k >= m:
                for j in range(n):
                    acc += p_pred[i, j] * lam[j]
            else:
                for j in range(n):
                    acc += p_store[k, i, j] * lam[j]
            x_smooth[k, i] = acc


def _stationary(phi, qd):
    """The state's covariance in steady motion (the process's own, not the filter's)."""
    p = linalg.solve_discrete_lyapunov(phi, qd)
    return 0.5 * (p + p.T)


def _steady_state(phi, qd, h, r):
    p_pred = linalg.solve_discrete_are(phi.T, h[:, None], qd, np.array([[r]]))
    p_pred = 0.5 * (p_pred + p_pred.T)
    s = float(h @ p_pred @ h + r)
    gain = p_pred @ h / s
    closed_loop = phi @ (np.eye(phi.shape[0]) - np.outer(gain, h))
    return gain, s, p_pred, closed_loop


def kalman_smoother(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    noise: str | float | None = None,
    shaping_corner_hz: float = SHAPING_CORNER_HZ,
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
    level: str = "measured",
    start: str = "moving",
) -> Reconstruction:
    """Reconstruct the excitation with a Kalman filter and RTS smoother.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        A linear model (Table 1 by default).
    noise : float or str, optional
        Measurement-noise RMS in m/s^2, or a share of the acceleration RMS ("3%");
        estimated from the data (maximum likelihood) when omitted.
    shaping_corner_hz : float
        Corner of the excitation-rate shaping filter (Hz).
    highpass_hz : float or None
        With ``level="prior"``: the cut-off (Hz) of a zero-phase high-pass applied to
        the smoothed excitation (see the module notes); None keeps it as it is.
    progress : callable, optional
        ``progress(samples_done, samples_total)``: the likelihood search, then the
        filter and smoother.
    level : str
        ``"measured"`` (default): the excitation is the wheel's displacement integrated
        from the measurement (as :func:`~equiroad.methods.inverse.causal_inverse` does)
        plus the smoothed tyre deflection h - z_m; ``"prior"``: the smoother's own h,
        whose level and ramp rest on its road model (module notes).
    start : str
        ``"moving"`` (default): the state at the start is unknown, a draw from the
        motion's own covariance, and the filter runs time-varying over the first
        :data:`START_S`; ``"rest"``: the car starts at rest (zero state, steady-state
        gain from the first sample). :func:`equiroad.reconstruct` sets it from the
        record's kind (mid-drive: moving; from rest and events: rest).

    Returns
    -------
    Reconstruction
        ``parameters``: ``q`` (m^2/s^3 per rad/s ... the shaping noise density),
        ``noise_rms`` (m/s^2, given or estimated), ``noise_estimated``.
    """
    model = QuarterCar.paper() if model is None else model
    y = check_signal(accel, fs, "measured acceleration")
    noise_rms = parse_noise(noise, y)
    if level not in LEVELS:
        raise InputError(f"must be {' or '.join(LEVELS)}, got {level!r}", "level")
    if level == "measured" and highpass_hz is not None:
        raise InputError("applies to level=prior only (the measured level has none)", "highpass_hz")
    if start not in STARTS:
        raise InputError(f"must be {' or '.join(STARTS)}, got {start!r}", "start")
    beta = 2 * np.pi * shaping_corner_hz
    f, l_vec, h = augmented_model(model, beta)
    dt = 1.0 / fs
    var_y = float(np.var(y)) or 1.0
    n = y.size
    # the likelihood of q is judged on a central stretch of at most LIKELIHOOD_SAMPLES,
    # so that its search costs the same for any record and the whole cost is linear
    take = min(n, LIKELIHOOD_SAMPLES)
    first = (n - take) // 2
    y_fit = np.ascontiguousarray(y[first : first + take])
    fit_pred, fit_filt, fit_innov = np.empty((take, 6)), np.empty((take, 6)), np.empty(take)
    evaluations = 0

    def run(log_q: float, r: float, series, pred, filt, innov):
        phi, qd = discretise(f, l_vec, math.exp(log_q), dt)
        gain, s, p_pred, closed_loop = _steady_state(phi, qd, h, r)
        _filter(phi, gain, h, series, pred, filt, innov, np.zeros(6), 0)
        return s, p_pred, closed_loop

    def neg_log_likelihood(log_q: float) -> float:
        nonlocal evaluations
        evaluations += 1
        if progress is not None:  # the search takes about 30 evaluations
            progress(min(evaluations, 30) * n // 40, n)
        r = max(noise_level**2, _R_FLOOR * var_y)
        try:
            s, _, _ = run(log_q, r, y_fit, fit_pred, fit_filt, fit_innov)
        except (np.linalg.LinAlgError, ValueError):
            return 1e300
        value = 0.5 * (take * math.log(s) + float(np.dot(fit_innov, fit_innov)) / s)
        return value if math.isfinite(value) else 1e300

    # first guess: the wheel's velocity stands for the excitation rate u, whose variance
    # is q / (2 beta) for the shaping filter; noise 1 % of the acceleration RMS
    velocity = double_integrate(y - np.mean(y), fs)[1]
    velocity = velocity - np.polyval(np.polyfit(np.arange(n), velocity, 1), np.arange(n))
    log_q0 = math.log(max(2 * beta * float(np.var(velocity)), 1e-30))
    noise_estimated = noise_rms is None
    noise_level = estimate_noise_rms(y, fs) if noise_rms is None else noise_rms
    # one parameter: a bounded scalar search (Nelder-Mead took 1170 evaluations here)
    result = optimize.minimize_scalar(
        neg_log_likelihood, bounds=(log_q0 - 25.0, log_q0 + 25.0), method="bounded",
        options={"xatol": 1e-3},
    )  # fmt: skip
    log_q = float(result.x)
    r = max(noise_level**2, _R_FLOOR * var_y)
    x_pred, x_filt, innov = np.empty((n, 6)), np.empty((n, 6)), np.empty(n)
    phi, qd = discretise(f, l_vec, math.exp(log_q), dt)
    gain, s, p_pred, closed_loop = _steady_state(phi, qd, h, r)
    # the state at the start is unknown (a record from mid-drive): the filter starts from
    # a wide prior and runs time-varying until its covariance has settled, then on the
    # steady-state gain (module notes)
    m = min(n, max(1, round(START_S * fs))) if start == "moving" else 0
    p_store, gains, s_store = np.empty((m, 6, 6)), np.empty((m, 6)), np.empty(m)
    x_last = np.zeros(6)
    if m:
        x_last = _filter_start(phi, qd, h, r, _stationary(phi, qd), y, x_pred, innov,
                               p_store, gains, s_store)  # fmt: skip
    _filter(phi, gain, h, y, x_pred, x_filt, innov, x_last, m)
    if progress is not None:
        progress(7 * n // 8, n)
    x_smooth = np.empty((n, 6))
    _smooth(closed_loop, h, 1.0 / s, p_pred, x_pred, innov, x_smooth, phi, p_store, gains,
            s_store)  # fmt: skip
    if level == "measured":
        wheel = causal_inverse(y, fs, model).preliminary_excitation
        excitation = wheel + (x_smooth[:, 4] - x_smooth[:, 2])
    else:
        excitation = np.ascontiguousarray(x_smooth[:, 4])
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
        accel_simulated=x_smooth @ h,
        accel_measured=y,
        preliminary_excitation=double_integrate(y, fs)[0],
        method="kalman",
        parameters={
            "q": math.exp(log_q),
            "noise_rms": math.sqrt(r),
            "noise_estimated": noise_estimated,
            "shaping_corner_hz": shaping_corner_hz,
            "highpass_hz": highpass_hz,
            "level": level,
            "start": start,
        },
        model=model,
    )


@dataclass(frozen=True)
class KalmanOptions:
    """Options of the Kalman filter and RTS smoother (``method="kalman"``).

    Attributes
    ----------
    noise : str | float | None
        Measurement-noise RMS, or a share like "3%"; estimated by default (m/s^2).
    shaping_corner_hz : float
        Corner of the road-rate model (Hz).
    highpass_hz : float | None
        With ``level="prior"``: a high-pass of its unobservable level; off (Hz).
    level : str
        ``"measured"`` (the wheel's displacement from the measurement, as for the causal
        inverse, plus the smoothed tyre deflection) or ``"prior"`` (the smoother's own).
    start : str | None
        ``"moving"`` (the initial state unknown) or ``"rest"``; None: ``"moving"``, and
        :func:`equiroad.reconstruct` sets it from the record's kind.
    """

    noise: str | float | None = option(
        None, "m/s^2", 'measurement-noise RMS, or a share like "3%"; estimated by default'
    )
    shaping_corner_hz: float = option(SHAPING_CORNER_HZ, "Hz", "corner of the road-rate model")
    highpass_hz: float | None = option(
        None, "Hz", "level=prior: a high-pass of its unobservable level; off"
    )
    level: str = option("measured", "", "measured (double integral, as inverse) or prior")
    start: str | None = option(
        None, "", "moving (unknown state) or rest; from the record kind by default"
    )

    def __post_init__(self) -> None:
        parse_noise(self.noise, np.ones(1))  # its form, before any file is read
        level = str(self.level).strip().lower()
        if level not in LEVELS:
            raise InputError(f"must be {' or '.join(LEVELS)}, got {self.level!r}", "level")
        object.__setattr__(self, "level", level)
        if level == "measured" and self.highpass_hz is not None:
            raise InputError("applies to level=prior only", "highpass_hz")
        if self.start is not None:
            start = str(self.start).strip().lower()
            if start not in STARTS:
                raise InputError(f"must be {' or '.join(STARTS)}, got {self.start!r}", "start")
            object.__setattr__(self, "start", start)


def _run(accel, fs, model, options: KalmanOptions, progress) -> Reconstruction:
    return kalman_smoother(
        accel, fs, model, noise=options.noise, shaping_corner_hz=options.shaping_corner_hz,
        highpass_hz=options.highpass_hz, progress=progress, level=options.level,
        start=options.start or "moving",
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="kalman",
    summary="a Kalman filter and RTS smoother on the quarter car with a road model (offline)",
    options=KalmanOptions,
    run=_run,
    accepts_model=lambda model: isinstance(model, QuarterCar),
    models="a linear model",
)
