"""Deterministic test excitations (paper Section 4) with their exact rates."""

from __future__ import annotations

import numpy as np

from equiroad.constants import FADE_S

__all__ = [
    "fade_ends",
    "linear_chirp",
    "sine",
]


def fade_ends(time_s: np.ndarray, values: np.ndarray, fade_s: float = FADE_S) -> np.ndarray:
    """``values`` faded in and out with half cosines over ``fade_s`` at each end.

    A simulated road then starts and ends at rest (the car starts at rest, and the record
    has no jump at either end). ``values`` is not modified.

    Parameters
    ----------
    time_s : array_like, shape (N,)
        Sample times (s).
    values : array_like, shape (N,)
        The signal to fade.
    fade_s : float
        Length (s) of each fade.
    """
    t = np.asarray(time_s, dtype=float)
    ramp = np.clip(np.minimum(t - t[0], t[-1] - t) / max(fade_s, 1e-12), 0.0, 1.0)
    return np.asarray(values, dtype=float) * (0.5 - 0.5 * np.cos(np.pi * ramp))


def sine(
    amplitude_m: float, frequency_hz: float, duration_s: float, fs: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """h = A sin(2 pi f t) from t = 0; returns ``(time, h, h')``.

    Parameters
    ----------
    amplitude_m : float
        Amplitude A (m).
    frequency_hz : float
        Frequency f (Hz).
    duration_s : float
        Length (s); the record has ``round(duration_s * fs) + 1`` samples.
    fs : float
        Sample rate (Hz).
    """
    t = np.arange(round(duration_s * fs) + 1) / fs
    w = 2 * np.pi * frequency_hz
    return t, amplitude_m * np.sin(w * t), amplitude_m * w * np.cos(w * t)


def linear_chirp(
    amplitude_m: float, f0_hz: float, f1_hz: float, duration_s: float, fs: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A linear sweep from ``f0_hz`` to ``f1_hz`` over ``duration_s``; ``(time, h, h')``.

    The phase is 2 pi (f0 t + (f1 - f0) t^2 / (2 T)), so the instantaneous frequency at
    time t is f0 + (f1 - f0) t / T.

    Parameters
    ----------
    amplitude_m : float
        Amplitude (m).
    f0_hz, f1_hz : float
        Start and end frequency (Hz).
    duration_s : float
        Sweep length T (s).
    fs : float
        Sample rate (Hz).
    """
    t = np.arange(round(duration_s * fs) + 1) / fs
    rate = (f1_hz - f0_hz) / duration_s
    phase = 2 * np.pi * (f0_hz * t + 0.5 * rate * t * t)
    freq = f0_hz + rate * t
    return t, amplitude_m * np.sin(phase), amplitude_m * 2 * np.pi * freq * np.cos(phase)
