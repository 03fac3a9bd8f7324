"""Analytic tuning of Virtual RPC for linear models, from the closed-loop response.

For a linear model the loop's estimate is a linear response to the true excitation (see
:mod:`equiroad.methods.vrpc.response`), so the grid's error of any gain set follows
from the training excitation's spectrum H(f) without simulating: the band-passed error
spectrum is (1 - T) H |B|^2, with |B|^2 the zero-phase band filter's response, and
Parseval gives its RMS.

T is the response of the loop as it is stepped (the discrete state-space form at the
internal step dt, evaluated on 400 frequencies and interpolated), not the continuous
T(jw): with high gains the loop's change per internal step is no longer small (kd k_m
dt / m approaches 1) and the two differ widely; at the paper's gains they agree to
1e-3. A gain set then costs a few milliseconds, so scipy.optimize can search the ranges
continuously. The start-up transient (the first second is left out of the simulated
error) is neglected; the tuned gains are checked by one simulation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.metrics import BAND_FILTER_ORDER, band_rms
from equiroad.constants import SETTLE_S
from equiroad.errors import InputError, TuningFailed
from equiroad.methods.vrpc.loop import (
    PAPER_DT,
    Loop,
    check_loop,
    internal_steps_per_sample,
    virtual_rpc,
)
from equiroad.methods.vrpc.response import (
    derivative_gain_bound,
    discrete_closed_loop_response,
    pid_response,
    spectral_radius,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.tuning.grid import GridResult, on_border
from equiroad.tuning.ranges import PAPER_RANGES, GainRange, parse_ranges
from equiroad.tuning.training import TrainingCase

__all__ = [
    "AnalyticTuning",
    "analytic_error",
    "analytic_tune",
    "stability_margins",
]

#: Frequencies at which the discrete loop response is evaluated, then interpolated.
_RESPONSE_POINTS = 400


@dataclass(frozen=True)
class _Spectrum:
    frequency_hz: np.ndarray
    weighted: np.ndarray  # H(f) |B(f)|^2 with the one-sided Parseval weights folded in
    wheel: np.ndarray  # G(jw) = z_m / h
    n: int
    model: QuarterCar
    dt: float | None
    loop: str


def _spectrum(
    model: QuarterCar, case: TrainingCase, band_hz=USEFUL_BAND_HZ, dt=PAPER_DT, loop="explicit"
) -> _Spectrum:
    n = case.excitation.size
    h = np.fft.rfft(case.excitation)
    f = np.fft.rfftfreq(n, 1 / case.fs)
    sos = signal.butter(BAND_FILTER_ORDER, band_hz, btype="bandpass", fs=case.fs, output="sos")
    _, b = signal.sosfreqz(sos, worN=f, fs=case.fs)
    keep = np.abs(b) ** 2 > 1e-8
    weight = np.full(f.size, np.sqrt(2.0))
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    wheel = model.frequency_response(f[keep])["unsprung_displacement"]
    return _Spectrum(
        f[keep], (h * np.abs(b) ** 2 * weight)[keep], wheel, n, model, dt, check_loop(loop)
    )


def _error_response(spec: _Spectrum, kp: float, ki: float, kd: float) -> np.ndarray:
    """1 - T at the spectrum's frequencies: discrete loop (interpolated) or continuous."""
    f = spec.frequency_hz
    if spec.dt is None:
        c = pid_response(f, kp, ki, kd)
        return (1.0 - spec.wheel) / (1.0 + c * spec.wheel)
    lo = max(f[0], 1e-3)
    coarse = np.unique(np.concatenate([[f[0]], np.geomspace(lo, f[-1], _RESPONSE_POINTS)]))
    t_d = discrete_closed_loop_response(spec.model, coarse, kp, ki, kd, spec.dt, spec.loop)
    err = 1.0 - t_d
    return np.interp(f, coarse, err.real) + 1j * np.interp(f, coarse, err.imag)


def _errors(spec: _Spectrum, kp, ki, kd) -> np.ndarray:
    """Band RMS error (m) of gain sets (broadcast arrays) by Parseval."""
    kp, ki, kd = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in (kp, ki, kd)))
    out = np.empty(kp.shape)
    for idx in np.ndindex(kp.shape):
        err = _error_response(spec, kp[idx], ki[idx], kd[idx]) * spec.weighted
        out[idx] = np.sqrt(np.sum(np.abs(err) ** 2)) / spec.n
    return out


def analytic_error(
    model: QuarterCar,
    case: TrainingCase,
    kp,
    ki,
    kd,
    dt: float | None = PAPER_DT,
    loop: str = "explicit",
    band_hz=USEFUL_BAND_HZ,
) -> np.ndarray:
    """Band RMS excitation error (m) of gain sets, from the loop response and the case.

    ``kp, ki, kd`` broadcast against each other; the result has their shape. With
    ``dt=None`` the continuous T(jw) is used instead of the loop stepped at ``dt``.

    Parameters
    ----------
    model : QuarterCar
        The linear model.
    case : TrainingCase
        The training excitation.
    kp, ki, kd : array_like
        Gain sets.
    dt : float or None
        Internal step (s) of the discrete loop; None for the continuous response.
    loop : {"explicit", "implicit"}
        Loop variant.
    band_hz : (float, float)
        Band (Hz) of the error.
    """
    return _errors(_spectrum(model, case, band_hz, dt, loop), kp, ki, kd)


def stability_margins(model: QuarterCar, kp: float, ki: float, kd: float, dt: float, loop: str):
    """Margins of a gain set: discrete spectral radius, kd against its bound, and the
    gain and phase margins of the open loop C(jw) G(jw) (the loop is 1 + C G).

    Parameters
    ----------
    model : QuarterCar
        The vehicle model.
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    dt : float
        Internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    """
    f = np.logspace(-2, np.log10(0.45 / dt), 20_000)
    open_loop = pid_response(f, kp, ki, kd) * model.frequency_response(f)["unsprung_displacement"]
    phase = np.unwrap(np.angle(open_loop))
    mag = np.abs(open_loop)
    gain_margin = np.inf
    crossings = np.flatnonzero(np.diff(np.sign(phase + np.pi)))
    if crossings.size:
        gain_margin = float(1.0 / np.max(mag[crossings]))
    phase_margin = np.inf
    unity = np.flatnonzero(np.diff(np.sign(mag - 1.0)))
    if unity.size:
        phase_margin = float(np.degrees(np.pi + np.min(phase[unity])))
    radius = spectral_radius(model, dt, kp, ki, kd, loop)
    bound = derivative_gain_bound(model) if loop == "explicit" else None
    return {
        "spectral_radius": radius,
        "stable": bool(radius < 1.0),
        "kd_bound": bound,
        "kd_over_bound": None if bound is None else kd / bound,
        "gain_margin": gain_margin,
        "phase_margin_deg": phase_margin,
    }


@dataclass(frozen=True)
class AnalyticTuning:
    """Analytically tuned gains, the analytic error grid and the check by simulation.

    Attributes
    ----------
    grid : GridResult
        The analytic error over the grid.
    gains : dict
        The optimised ``kp``, ``ki``, ``kd``.
    error : float
        Their analytic band RMS error (m).
    simulated_error : float
        Their band RMS error (m) when the loop is simulated.
    margins : dict
        Spectral radius, kd against its bound, gain and phase margins.
    """

    grid: GridResult
    gains: dict
    error: float
    simulated_error: float
    margins: dict

    def summary(self) -> dict:
        """Plain data with ``best`` (the optimised gains), the grid's shape and margins."""
        out = self.grid.summary()
        out["best"] = self.gains | {
            "error_m": self.error,
            "error": self.error,
            "error_pct": 100 * self.error / self.grid.reference_rms,
        }
        out["on_border"] = on_border(self.gains, self.grid.kp, self.grid.ki, self.grid.kd)
        out["grid_best"] = self.grid.best()
        out["simulated_error_m"] = self.simulated_error
        out["simulated_error"] = self.simulated_error
        out["simulated_error_pct"] = 100 * self.simulated_error / self.grid.reference_rms
        out["margins"] = self.margins
        return out


def analytic_tune(
    case: TrainingCase,
    model: QuarterCar | None = None,
    kp_range: GainRange | str = PAPER_RANGES["kp"],
    ki_range: GainRange | str = PAPER_RANGES["ki"],
    kd_range: GainRange | str = PAPER_RANGES["kd"],
    dt: float = PAPER_DT,
    loop: Loop = "explicit",
) -> AnalyticTuning:
    """Tune the gains analytically within the ranges.

    The analytic error is evaluated on the whole grid (instantly), then minimised with
    L-BFGS-B inside the ranges' box from the best grid point. Gain sets whose discrete
    loop is unstable at ``dt`` (spectral radius >= 1) are excluded. The optimum is then
    simulated once to give its error in the time domain.

    Parameters
    ----------
    case : TrainingCase
        The training excitation and measurement.
    model : QuarterCar, optional
        The paper's car by default.
    kp_range, ki_range, kd_range : GainRange or str
        The box (``"low:high:count"``).
    dt : float
        Internal step (s).
    loop : {"explicit", "implicit"}
        Loop variant.

    Returns
    -------
    AnalyticTuning
    """
    model = QuarterCar.paper() if model is None else model
    if not isinstance(model, QuarterCar):
        raise InputError("analytic tuning needs a linear model (its closed-loop response)", "model")
    check_loop(loop)
    ranges = parse_ranges(kp_range, ki_range, kd_range)
    start = time.perf_counter()
    n_sub = internal_steps_per_sample(case.fs, dt)
    step = 1.0 / (case.fs * n_sub)
    spec = _spectrum(model, case, dt=step, loop=loop)
    kp, ki, kd = (r.values() for r in ranges)
    mesh = np.meshgrid(kp, ki, kd, indexing="ij")
    errors = _errors(spec, *mesh)
    radius = np.vectorize(lambda p, i, d: spectral_radius(model, step, p, i, d, loop))(*mesh)
    unstable = radius >= 1.0
    errors[unstable] = np.nan
    reference = float(band_rms(case.excitation, case.fs, USEFUL_BAND_HZ, SETTLE_S))
    lows = np.array([r.low for r in ranges])
    spans = np.array([max(r.high - r.low, 0.0) for r in ranges])

    def cost(u: np.ndarray) -> float:
        gains = lows + u * spans
        if spectral_radius(model, step, gains[0], gains[1], gains[2], loop) >= 1.0:
            return 1e3 * reference
        return float(_errors(spec, *gains)[0])

    if np.all(unstable):
        raise TuningFailed(
            "every gain set of the grid is unstable at this internal step: widen or lower the "
            "gain ranges"
        )
    i, j, k = np.unravel_index(np.nanargmin(errors), errors.shape)
    u0 = np.array(
        [
            (v - lo) / sp if sp > 0 else 0.0
            for v, lo, sp in zip((kp[i], ki[j], kd[k]), lows, spans, strict=True)
        ]
    )
    res = optimize.minimize(cost, u0, method="L-BFGS-B", bounds=[(0.0, 1.0)] * 3)
    best_u = res.x if res.fun <= cost(u0) else u0
    gains = lows + best_u * spans
    best = {"kp": float(gains[0]), "ki": float(gains[1]), "kd": float(gains[2])}
    wall = time.perf_counter() - start
    rec = virtual_rpc(
        case.accel, case.fs, model, kp=best["kp"], ki=best["ki"], kd=best["kd"], dt=dt, loop=loop
    )
    simulated = float(band_rms(rec.excitation - case.excitation, case.fs, USEFUL_BAND_HZ, SETTLE_S))
    diverged = np.full(errors.shape, np.nan)
    grid = GridResult(kp, ki, kd, errors, diverged, reference, loop, float(rec.parameters["dt"]),
                      case.source, wall, method="analytic")  # fmt: skip
    margins = stability_margins(
        model, gains[0], gains[1], gains[2], float(rec.parameters["dt"]), loop
    )
    return AnalyticTuning(grid, best, float(cost(best_u)), simulated, margins)
