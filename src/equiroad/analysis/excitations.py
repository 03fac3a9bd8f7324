"""Deterministic test excitations (paper Section 4) with their exact rates."""

from __future__ import annotations

import numpy as np

from equiroad.constants import FADE_S

__all__ = [
    "event_excitation",
    "event_profile",
    "fade_ends",
    "linear_chirp",
    "profile_excitation",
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


def _rounded_step(x: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """0 -> 1 over ``length`` as a half cosine (0 for x < 0, 1 beyond), and its slope."""
    if length <= 0:
        return (x >= 0).astype(float), np.zeros_like(x)
    phase = np.pi * np.clip(x / length, 0.0, 1.0)
    inside = (x > 0) & (x < length)
    return 0.5 - 0.5 * np.cos(phase), np.where(inside, 0.5 * np.pi / length * np.sin(phase), 0.0)


def event_profile(
    kind: str, x_m: np.ndarray, height_m: float, length_m: float, rounding_m: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """A durability event over distance: elevation (m) and its slope (m/m).

    Parameters
    ----------
    kind : {"bump", "pothole", "kerb"}
        ``"bump"``: a raised cosine, h = H (1 - cos(2 pi x / L)) / 2 over 0 <= x <= L.
        ``"pothole"``: a dip of depth H and length L whose edges are rounded with half
        cosines over ``rounding_m`` each (flat bottom between them).
        ``"kerb"``: a step up of H at x = 0, its edge rounded with a half cosine over
        ``rounding_m`` (the elevation stays H after it); ``length_m`` is not used.
    x_m : array_like
        Distance (m) from the event's start.
    height_m : float
        Height H (m) of the bump or kerb, depth of the pothole (positive).
    length_m : float
        Length L (m) of the bump or pothole.
    rounding_m : float
        Length (m) of each rounded edge of a pothole or kerb; 0 for a sharp edge.

    Returns
    -------
    elevation, slope : ndarray
        h(x) in m and dh/dx.
    """
    x = np.asarray(x_m, dtype=float)
    if kind == "bump":
        inside = (x >= 0) & (x <= length_m)
        w = 2 * np.pi / length_m
        h = np.where(inside, 0.5 * height_m * (1 - np.cos(w * x)), 0.0)
        return h, np.where(inside, 0.5 * height_m * w * np.sin(w * x), 0.0)
    if kind == "pothole":
        r = min(rounding_m, 0.5 * length_m)
        down, d_down = _rounded_step(x, r)
        up, d_up = _rounded_step(x - (length_m - r), r)
        return -height_m * (down - up), -height_m * (d_down - d_up)
    if kind == "kerb":
        step, d_step = _rounded_step(x, rounding_m)
        return height_m * step, height_m * d_step
    from equiroad.errors import InputError

    raise InputError(f"unknown event {kind!r}; use bump, pothole or kerb", "kind")


def event_excitation(
    kind: str,
    height_m: float,
    length_m: float,
    speed_m_s: float,
    fs: float,
    duration_s: float,
    start_s: float = 1.0,
    rounding_m: float = 0.0,
    envelope_m: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A durability event driven over at a constant speed: ``(time, h, h')``.

    Parameters
    ----------
    kind : {"bump", "pothole", "kerb"}
        The event (see :func:`event_profile`).
    height_m, length_m : float
        Its height or depth (m) and length (m).
    speed_m_s : float
        Vehicle speed (m/s).
    fs : float
        Sample rate (Hz).
    duration_s : float
        Record length (s).
    start_s : float
        When the wheel reaches the event (s); the car is at rest before.
    rounding_m : float
        Edge rounding (m) of a pothole or kerb.
    envelope_m : float, optional
        Tyre contact length (m): the tyre sees the event averaged over it (a centred
        moving average, applied to h and h' alike, so h' stays the rate of h).

    Returns
    -------
    time, h, h_rate : ndarray
        Time (s), excitation (m) and its rate (m/s), exact without enveloping.
    """
    t = np.arange(round(duration_s * fs) + 1) / fs
    h, slope = event_profile(kind, speed_m_s * (t - start_s), height_m, length_m, rounding_m)
    rate = speed_m_s * slope
    if envelope_m:
        h, rate = _envelope(h, rate, envelope_m, speed_m_s, fs)
    return t, h, rate


def profile_excitation(
    distance_m: np.ndarray,
    elevation_m: np.ndarray,
    speed_m_s: float,
    fs: float,
    duration_s: float,
    start_s: float = 1.0,
    envelope_m: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A measured elevation profile driven over at a constant speed: ``(time, h, h')``.

    The profile is taken as linear between its points (as OpenCRG evaluates it) and
    relative to its first point; before it the road is flat at that level (the car
    rests), after it flat at the last one.

    Parameters
    ----------
    distance_m, elevation_m : array_like
        The profile: increasing distances (m) and elevations (m).
    speed_m_s : float
        Vehicle speed (m/s).
    fs : float
        Sample rate (Hz).
    duration_s : float
        Record length (s).
    start_s : float
        When the wheel reaches the profile's start (s).
    envelope_m : float, optional
        Tyre contact length (m): a centred moving average of h and h' alike, as in
        :func:`event_excitation`.

    Returns
    -------
    time, h, h_rate : ndarray
        Time (s), excitation (m), and its rate (m/s): the speed times the slope of the
        segment the wheel is on.
    """
    x = np.asarray(distance_m, dtype=float)
    z = np.asarray(elevation_m, dtype=float) - float(elevation_m[0])
    t = np.arange(round(duration_s * fs) + 1) / fs
    along = speed_m_s * (t - start_s)
    h = np.interp(along, x, z)
    segment = np.clip(np.searchsorted(x, along, side="right") - 1, 0, x.size - 2)
    slope = (z[segment + 1] - z[segment]) / (x[segment + 1] - x[segment])
    inside = (along >= x[0]) & (along < x[-1])
    rate = np.where(inside, speed_m_s * slope, 0.0)
    if envelope_m:
        h, rate = _envelope(h, rate, envelope_m, speed_m_s, fs)
    return t, h, rate


def _envelope(h: np.ndarray, rate: np.ndarray, envelope_m: float, speed_m_s: float, fs: float):
    """h and h' averaged over the tyre's contact length (a centred moving average)."""
    from scipy.ndimage import uniform_filter1d

    from equiroad.errors import InputError

    if not (np.isfinite(envelope_m) and envelope_m > 0):
        raise InputError(f"must be a positive length in m, got {envelope_m!r}", "envelope_m")
    size = max(1, round(envelope_m * fs / speed_m_s))
    return uniform_filter1d(h, size, mode="nearest"), uniform_filter1d(rate, size, mode="nearest")
