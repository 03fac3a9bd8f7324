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
gain; both passes are compiled loops. With the noise level given (an RMS in m/s^2 or a
share of the acceleration RMS like "3%") or without it, q is estimated by maximum
likelihood of the innovations. Without it the noise level is estimated first, from the
measurement's spectral floor between 0.3 and 0.45 times the sample rate, taken as white
(see :func:`estimate_noise_rms`): a joint maximum-likelihood estimate of q and r was
tried and is degenerate here, because the excitation rate enters the acceleration
directly (through the tyre damper) and, sampled, is nearly white itself, so the
likelihood explains noise as road.

The excitation's level and ramp are not observable from an acceleration (the response
has a double zero at s = 0): the smoother's estimate of them rests on the prior, and a
jump at the start (a sine starting with h' != 0) leaves an offset that fades only with
the leak (measured: 0.7 % of a 12 Hz sine's amplitude, 10 s later). Through
:func:`equiroad.reconstruct` the level, trend and low band are fixed as for every other
method (:mod:`equiroad.methods.conditioning`), and the smoother's own level is
high-passed at ``highpass_hz`` (default 0.1 Hz, the zero-phase weight of
:mod:`equiroad.methods.regularisation`) whatever the record.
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
from equiroad.methods.registry import Estimator, ProgressCallback, option
from equiroad.methods.regularisation import apply_response, check_highpass, highpass_weight
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "ESTIMATOR",
    "LEAK_HZ",
    "LEVEL_HIGHPASS_HZ",
    "LIKELIHOOD_SAMPLES",
    "SHAPING_CORNER_HZ",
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
#: Cut-off (Hz) of the high-pass that removes the unobservable level (module notes).
LEVEL_HIGHPASS_HZ = 0.1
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
    f[:4, :4] = a
    f[:4, 4] = b[:, 0]
    f[:4, 5] = b[:, 1]
    f[4, 4] = -alpha
    f[4, 5] = 1.0
    f[5, 5] = -beta
    l_vec = np.zeros(6)
    l_vec[5] = 1.0
    h = np.concatenate([c[0], d[0]])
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
def _filter(phi, gain, h, y, x_pred, x_filt, innov):  # pragma: no cover - compiled
    n = phi.shape[0]
    x = np.zeros(n)
    xp = np.zeros(n)
    for k in range(y.size):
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
def _smooth(closed_loop, h, s_inv, p_pred, x_pred, innov, x_smooth):  # pragma: no cover
    # modified Bryson-Frazier smoother: lambda_k = H' nu_k / S + L' lambda_(k+1) with
    # L = phi (I - K H); x_k|N = x_k|k-1 + P lambda_k (no inverse of P is needed)
    n_steps, n = x_pred.shape
    lam = np.zeros(n)
    nxt = np.zeros(n)
    for k in range(n_steps - 1, -1, -1):
        for i in range(n):
            acc = h[i] * innov[k] * s_inv
            for j in range(n):
                acc += closed_loop[j, i] * lam[j]
            nxt[i] = acc
        for i in range(n):
            lam[i] = nxt[i]
        for i in range(n):
            acc = x_pred[k, i]
            for j in range(n):
                acc += p_pred[i, j] * lam[j]
            x_smooth[k, i] = acc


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
    highpass_hz: float | None = LEVEL_HIGHPASS_HZ,
    progress: ProgressCallback | None = None,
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
        Cut-off (Hz) of the zero-phase high-pass applied to the smoothed excitation
        (see the module notes); None keeps the smoother's output as it is.
    progress : callable, optional
        ``progress(samples_done, samples_total)``: the likelihood search, then the
        filter and smoother.

    Returns
    -------
    Reconstruction
        ``parameters``: ``q`` (m^2/s^3 per rad/s ... the shaping noise density),
        ``noise_rms`` (m/s^2, given or estimated), ``noise_estimated``.
    """
    model = QuarterCar.paper() if model is None else model
    y = check_signal(accel, fs, "measured acceleration")
    noise_rms = parse_noise(noise, y)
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
        _filter(phi, gain, h, series, pred, filt, innov)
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
    s, p_pred, closed_loop = run(log_q, r, y, x_pred, x_filt, innov)
    if progress is not None:
        progress(7 * n // 8, n)
    x_smooth = np.empty((n, 6))
    _smooth(closed_loop, h, 1.0 / s, p_pred, x_pred, innov, x_smooth)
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
        High-pass of its unobservable level; None keeps it (Hz).
    """

    noise: str | float | None = option(
        None, "m/s^2", 'measurement-noise RMS, or a share like "3%"; estimated by default'
    )
    shaping_corner_hz: float = option(SHAPING_CORNER_HZ, "Hz", "corner of the road-rate model")
    highpass_hz: float | None = option(
        LEVEL_HIGHPASS_HZ, "Hz", "high-pass of its unobservable level; None keeps it"
    )

    def __post_init__(self) -> None:
        parse_noise(self.noise, np.ones(1))  # its form, before any file is read


def _run(accel, fs, model, options: KalmanOptions, progress) -> Reconstruction:
    return kalman_smoother(
        accel, fs, model, noise=options.noise, shaping_corner_hz=options.shaping_corner_hz,
        highpass_hz=options.highpass_hz, progress=progress,
    )  # fmt: skip


ESTIMATOR = Estimator(
    name="kalman",
    summary="a Kalman filter and RTS smoother on the quarter car with a road model (offline)",
    options=KalmanOptions,
    run=_run,
    accepts_model=lambda model: isinstance(model, QuarterCar),
    models="a linear model",
)
