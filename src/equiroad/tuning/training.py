"""Training cases for tuning: a true excitation and the acceleration it causes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

from equiroad.analysis.checks import USEFUL_BAND_HZ, check_signal
from equiroad.analysis.excitations import fade_ends
from equiroad.constants import FADE_S
from equiroad.errors import InputError
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate

__all__ = [
    "TrainingCase",
    "default_training_case",
    "road_like_excitation",
    "training_case_from_files",
]


@dataclass(frozen=True)
class TrainingCase:
    """A known excitation (m) and the measured wheel acceleration (m/s^2), same samples.

    Attributes
    ----------
    excitation : ndarray
        True excitation (m).
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    source : str
        Where the case came from.
    """

    excitation: np.ndarray
    accel: np.ndarray
    fs: float
    source: str


#: The longest training case (s): a grid runs it once per gain set.
MAX_TRAINING_S = 600.0


def road_like_excitation(
    duration_s: float = 30.0,
    fs: float = 1000.0,
    amplitude_m: float = 0.01,
    band_hz: tuple[float, float] = USEFUL_BAND_HZ,
    seed: int = 0,
    fade_in_s: float = FADE_S,
) -> np.ndarray:
    """A seeded random road-like excitation.

    Integrated white noise (a displacement PSD falling as f^-2, like an ISO 8608 road
    of waviness 2 seen at constant speed), band-passed to ``band_hz`` (zero-phase
    Butterworth, order 4), faded in and out over ``fade_in_s`` with half cosines so the
    car starts at rest and the record has no jump at either end (which also keeps the
    analytic tuning's spectrum free of leakage), and scaled to a peak of
    ``amplitude_m``.

    Parameters
    ----------
    duration_s : float
        Length (s).
    fs : float
        Sample rate (Hz).
    amplitude_m : float
        Peak excitation (m).
    band_hz : tuple[float, float]
        Band (Hz).
    seed : int
        Random seed.
    fade_in_s : float
        Fade length (s) at each end.
    """
    rng = np.random.default_rng(seed)
    n = round(duration_s * fs) + 1
    h = np.cumsum(rng.standard_normal(n)) / fs
    sos = signal.butter(4, band_hz, btype="bandpass", fs=fs, output="sos")
    h = signal.sosfiltfilt(sos, h)
    h = fade_ends(np.arange(n) / fs, h, fade_in_s)
    return h * (amplitude_m / np.max(np.abs(h)))


def default_training_case(
    model: QuarterCar | None = None,
    duration_s: float = 30.0,
    fs: float = 1000.0,
    amplitude_m: float = 0.01,
    seed: int = 0,
) -> TrainingCase:
    """The default training case: :func:`road_like_excitation` through the model.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    duration_s : float
        Length (s).
    fs : float
        Sample rate (Hz).
    amplitude_m : float
        Peak excitation (m).
    seed : int
        Random seed.
    """
    model = QuarterCar.paper() if model is None else model
    import math

    if not (math.isfinite(duration_s) and 0 < duration_s <= MAX_TRAINING_S):
        raise InputError(f"must be up to {MAX_TRAINING_S:g} s, got {duration_s!r}", "duration_s")
    if not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise InputError(f"must be a whole number >= 0, got {seed!r}", "seed")
    h = road_like_excitation(duration_s, fs, amplitude_m, seed=seed)
    accel = simulate(h, fs, model, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    return TrainingCase(h, accel, fs, f"road-like random, seed {seed}, {duration_s:g} s")


def training_case_from_files(
    excitation_path: str | Path, measured_path: str | Path, column: str = "accel_unsprung"
) -> TrainingCase:
    """A user's pair: the true excitation CSV and the measured acceleration CSV.

    Parameters
    ----------
    excitation_path : str or Path
        CSV with ``time`` and ``excitation`` (m).
    measured_path : str or Path
        CSV with ``time`` and the acceleration column (m/s^2).
    column : str
        The acceleration column.

    Raises
    ------
    InputError
        When the files differ in length or sample rate, or a column is missing.
    """
    from equiroad.io.csv import read_csv

    truth = read_csv(excitation_path)
    meas = read_csv(measured_path)
    fs_t, fs_m = truth.sample_rate(), meas.sample_rate()
    h, a = truth.column("excitation"), meas.column(column)
    if h.size != a.size:
        raise InputError(
            f"{measured_path}: {a.size} samples but {excitation_path} has {h.size}; "
            "the training pair must cover the same samples"
        )
    if abs(fs_t - fs_m) > 1e-6 * fs_t:
        raise InputError(
            f"{measured_path}: sample rate {fs_m:g} Hz but {excitation_path} has {fs_t:g} Hz"
        )
    check_signal(a, fs_m, f"{measured_path}: column {column!r}")
    return TrainingCase(h, a, fs_t, f"{excitation_path} + {measured_path}")
