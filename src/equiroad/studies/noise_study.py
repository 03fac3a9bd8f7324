"""The paper's announced further work (Section 5): random ISO 8608 roads and noise.

For ISO 8608 roads of classes A-D driven at 10, 20 and 30 m/s, the model gives the
"measured" wheel acceleration; white Gaussian noise of 0, 1, 2 and 5 % of its RMS is
added, and in every noisy case also a sensor offset and a slow linear drift. Each
estimator reconstructs the excitation with and without the drift-removal high-pass
(:func:`equiroad.methods.vrpc.loop.condition_measurement`); the figures are the in-band
(0.5-25 Hz) RMS excitation error in % of the true excitation's in-band RMS, and the
correlation of the band-passed estimate with the band-passed truth (first second left
out, as in tuning), and the largest unfiltered error: the in-band figures are blind to
drift by construction (the band-pass removes it), the largest error is not. A clean case
(no noise, offset or drift) is the reference.

Beside the constant speeds, one drive at a varying speed (:data:`VARYING`): 5 → 30 m/s,
braking to a stop and standing, over an ISO profile of the same class. The linear model
does not care about speed; the estimators' conditioning does, because its drift removal
and low band are defined in time. For that drive the case also carries the profile's
error over distance (``profile_error_pct``: the estimate and the truth mapped onto
distance, 0.05-2 cycles/m, 10 m around the stop and at the ends left out).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_filter
from equiroad.constants import SETTLE_S
from equiroad.methods.reconstruct import reconstruct
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class, road_excitation

__all__ = [
    "CLASSES",
    "DRIFT_M_S3",
    "ESTIMATORS",
    "NOISE_PCT",
    "OFFSET_M_S2",
    "PROFILE_BAND",
    "SPEEDS_M_S",
    "VARYING",
    "VARYING_KNOTS",
    "NoiseCase",
    "estimators_of",
    "run_noise_study",
    "summarise",
]

CLASSES = ("A", "B", "C", "D")
#: The varying-speed drive: knots of time (fractions of the record) and speed (m/s):
#: 5 -> 30 m/s over the first third, braking to a stop by 80 %, standing to the end.
VARYING = "5-30-0"
VARYING_KNOTS = ((0.0, 1 / 3, 0.8, 1.0), (5.0, 30.0, 0.0, 0.0))
SPEEDS_M_S: tuple[float | str, ...] = (10.0, 20.0, 30.0, VARYING)
#: The band (cycles/m) of the varying drive's profile error.
PROFILE_BAND = (0.05, 2.0)
NOISE_PCT = (0.0, 1.0, 2.0, 5.0)
#: Sensor offset (m/s^2) and drift rate (m/s^2 per s) of the noisy cases.
OFFSET_M_S2 = 0.05
DRIFT_M_S3 = 0.002

#: The estimators compared: name -> keyword arguments of equiroad.reconstruct. The
#: high-pass is vrpc's drift removal and inverse/rpc's regularisation; kalman has none.
ESTIMATORS: dict[str, dict] = {
    "vrpc paper": {"method": "vrpc", "kp": 25.0, "ki": 0.0, "kd": 0.194, "loop": "explicit"},
    "vrpc kp 5000": {"method": "vrpc", "kp": 5000.0, "ki": 0.0, "kd": 0.0, "loop": "implicit"},
    "inverse": {"method": "inverse"},
    "rpc": {"method": "rpc"},
    "kalman": {"method": "kalman"},
}


def estimators_of(methods: list[str]) -> dict[str, dict]:
    """The study's estimator settings whose method is one of ``methods`` (registry names).

    Parameters
    ----------
    methods : list of str
        Registry method names.

    Raises
    ------
    InputError
        For a name that is no estimator of the study, listing the ones it has.
    """
    from equiroad.errors import InputError

    known = sorted({v["method"] for v in ESTIMATORS.values()})
    chosen = {k: v for k, v in ESTIMATORS.items() if v["method"] in methods}
    unknown = [m for m in methods if m not in known]
    if unknown or not methods:
        raise InputError(
            f"unknown {unknown[0] if unknown else 'empty list'!r}; choose from: {', '.join(known)}",
            "method",
        )
    return chosen


def _highpass_settings(settings: dict, cutoffs) -> list:
    """The high-pass settings that apply to an estimator (None means off/default)."""
    method = settings.get("method", "vrpc")
    if method in ("kalman", "inverse"):  # kalman's own is fixed; the causal inverse has none
        return [None]
    if method == "rpc":
        return [c for c in cutoffs if c is not None] or [None]
    return list(cutoffs)


@dataclass(frozen=True)
class NoiseCase:
    """One road, speed and noise level, reconstructed by one estimator setting.

    Attributes
    ----------
    iso_class : str
        Road class A-D.
    speed_m_s : float
        Speed (m/s); for the varying drive its mean.
    noise_pct : float
        Added white noise, % of the acceleration's RMS.
    offset_drift : bool
        A sensor offset and a linear drift were added too.
    estimator : str
        The study's label of the estimator setting.
    highpass_hz : float or None
        Drift-removal cut-off (Hz); None for off or the estimator's default.
    error_pct : float
        In-band RMS excitation error, % of the truth's in-band RMS.
    correlation : float
        Correlation of the band-passed estimate with the band-passed truth.
    max_abs_error_m : float
        Largest unfiltered excitation error (m) after the first second.
    wall_s : float
        Wall time (s) of the reconstruction.
    speed_profile : str
        ``"constant"`` or :data:`VARYING`.
    profile_error_pct : float or None
        The varying drive's profile error over distance, % of the true profile's RMS in
        :data:`PROFILE_BAND`; None at a constant speed.
    """

    iso_class: str
    speed_m_s: float
    noise_pct: float
    offset_drift: bool
    estimator: str
    highpass_hz: float | None
    error_pct: float
    correlation: float
    max_abs_error_m: float
    wall_s: float
    speed_profile: str = "constant"
    profile_error_pct: float | None = None


def _in_band(x: np.ndarray, fs: float) -> np.ndarray:
    return band_filter(x, fs, USEFUL_BAND_HZ)[round(SETTLE_S * fs) :]


def run_noise_study(
    model: QuarterCar | None = None,
    duration_s: float = 30.0,
    fs: float = 1000.0,
    highpass_hz: tuple[float | None, ...] = (None, 0.1, 0.3),
    seed: int = 0,
    classes=CLASSES,
    speeds=SPEEDS_M_S,
    noise_levels=NOISE_PCT,
    estimators: dict[str, dict] | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> list[NoiseCase]:
    """Run the study; return one :class:`NoiseCase` per combination.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    duration_s, fs : float
        Length (s) and sample rate (Hz) of each measurement.
    highpass_hz : tuple
        Cut-offs (Hz) of the drift-removal step to compare; None is "off".
    seed : int
        Seeds the roads and the noise.
    classes, speeds, noise_levels : sequences
        The grid of cases.
    estimators : dict, optional
        Name -> keyword arguments of :func:`equiroad.reconstruct`.
    progress : callable, optional
        ``progress(task, done, total)``.

    Returns
    -------
    list of NoiseCase
    """
    model = QuarterCar.paper() if model is None else model
    estimators = ESTIMATORS if estimators is None else estimators
    rng = np.random.default_rng(seed)
    scenarios = [("clean", 0.0, False)] + [(f"{p:g} %", p, True) for p in noise_levels]
    per_recording = sum(len(_highpass_settings(v, highpass_hz)) for v in estimators.values())
    total = len(classes) * len(speeds) * len(scenarios) * per_recording
    done = 0
    cases = []
    for k, letter in enumerate(classes):
        for speed in speeds:
            t, h, rate, v = _drive(speed, duration_s, fs, gd_of_class(letter), seed + k)
            clean = simulate(h, fs, model, excitation_rate=rate).accel_unsprung
            truth = _in_band(h, fs)
            settle = round(SETTLE_S * fs)
            for _, noise, disturbed in scenarios:
                accel = clean + rng.standard_normal(clean.size) * noise / 100 * np.std(clean)
                if disturbed:
                    accel = accel + OFFSET_M_S2 + DRIFT_M_S3 * t
                for name, settings in estimators.items():
                    for hp in _highpass_settings(settings, highpass_hz):
                        start = time.perf_counter()
                        options = dict(settings)
                        if hp is not None:  # None: the estimator's own default
                            options["highpass_hz"] = hp
                        rec = reconstruct(accel, fs, model, **options)
                        wall = time.perf_counter() - start
                        est = _in_band(rec.excitation, fs)
                        err = np.sqrt(np.mean((est - truth) ** 2)) / np.sqrt(np.mean(truth**2))
                        corr = float(np.corrcoef(est, truth)[0, 1])
                        worst = float(np.max(np.abs(rec.excitation - h)[settle:]))
                        varying = isinstance(speed, str)
                        cases.append(
                            NoiseCase(
                                letter,
                                float(np.mean(v)),
                                noise,
                                disturbed,
                                name,
                                hp,
                                100 * err,
                                corr,
                                worst,
                                wall,
                                VARYING if varying else "constant",
                                _profile_error(rec.excitation, h, v, fs) if varying else None,
                            )
                        )
                        done += 1
                        if progress is not None:
                            progress("noise study", done, total)
    return cases


def _drive(speed, duration_s, fs, gd, seed):
    """``(time, h, h', speed)`` of one road: at a constant speed, or the varying drive
    over an ISO profile of the same class (:func:`equiroad.road.drive.drive_profile`)."""
    if not isinstance(speed, str):
        t, h = road_excitation(float(speed), duration_s, fs, gd, seed=seed)
        h = fade_ends(t, h)
        return t, h, np.gradient(h, 1 / fs), np.full(t.size, float(speed))
    if speed != VARYING:
        from equiroad.errors import InputError

        raise InputError(f"must be a speed in m/s or {VARYING!r}, got {speed!r}", "speeds")
    from equiroad.road.drive import drive_profile
    from equiroad.road.iso8608 import road_profile

    knots_t = np.array(VARYING_KNOTS[0]) * duration_s
    knots_v = np.array(VARYING_KNOTS[1])
    t_speed = np.linspace(0.0, duration_s, round(10 * duration_s) + 1)
    v_speed = np.interp(t_speed, knots_t, knots_v)
    length = float(np.trapezoid(v_speed, t_speed)) + 1.0
    x, z = road_profile(length, 0.01, gd, seed=seed)
    z = z * np.clip(x / 5.0, 0.0, 1.0)  # from rest: the first 5 m fade in
    driven = drive_profile(x, z, fs, (t_speed, v_speed))
    v = np.interp(driven.time, t_speed, v_speed)
    return driven.time, driven.excitation, driven.excitation_rate, v


def _profile_error(estimate, truth, speed, fs) -> float:
    """RMS of the estimate's profile error over distance in :data:`PROFILE_BAND`, % of the
    true profile's (10 m at the ends and around stops left out)."""
    from scipy import signal

    from equiroad.road.speed import to_profile

    spacing = 0.05
    est, true = to_profile(estimate, fs, speed, spacing), to_profile(truth, fs, speed, spacing)
    sos = signal.butter(4, PROFILE_BAND, btype="bandpass", fs=1 / spacing, output="sos")
    n = min(est.distance.size, true.distance.size)
    error = signal.sosfiltfilt(sos, est.elevation[:n] - true.elevation[:n])
    reference = signal.sosfiltfilt(sos, true.elevation[:n])
    x = true.distance[:n]
    keep = (x > 10.0) & (x < x[-1] - 10.0)
    for stop in true.standstills:
        keep &= (x < stop.start_m - 10.0) | (x > stop.end_m + 10.0)
    if not np.any(keep):
        return float("nan")
    return float(100 * np.sqrt(np.mean(error[keep] ** 2) / np.mean(reference[keep] ** 2)))


def summarise(cases: list[NoiseCase]) -> list[dict]:
    """Mean error and correlation over roads and speeds, per scenario and estimator.

    Parameters
    ----------
    cases : list[NoiseCase]
        Every case of the study.
    """
    keys = []
    for c in cases:
        key = (c.speed_profile, c.noise_pct, c.offset_drift, c.estimator, c.highpass_hz)
        if key not in keys:
            keys.append(key)
    rows = []
    for profile, noise, disturbed, name, hp in keys:
        sel = [
            c
            for c in cases
            if (c.speed_profile, c.noise_pct, c.offset_drift, c.estimator, c.highpass_hz)
            == (profile, noise, disturbed, name, hp)
        ]
        profile_errors = [c.profile_error_pct for c in sel if c.profile_error_pct is not None]
        mean_profile_error = float(np.mean(profile_errors)) if profile_errors else None
        rows.append(
            {
                "speed_profile": profile,
                "mean_profile_error_pct": mean_profile_error,
                "noise_pct": noise,
                "offset_drift": disturbed,
                "estimator": name,
                "highpass_hz": hp,
                "mean_error_pct": float(np.mean([c.error_pct for c in sel])),
                "max_error_pct": float(np.max([c.error_pct for c in sel])),
                "mean_correlation": float(np.mean([c.correlation for c in sel])),
                "max_abs_error_m": float(np.max([c.max_abs_error_m for c in sel])),
                "cases": len(sel),
            }
        )
    return rows
