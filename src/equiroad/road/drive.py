"""Distance to time: a road profile driven at a speed or a speed history.

The wheel's distance is the integral of the speed, x(t) = ∫ v dt; the excitation is the
profile there, h(t) = z(x(t)), and its rate h'(t) = v(t) z'(x(t)), both from the profile
taken as linear between its points (as OpenCRG evaluates it). The tyre's enveloping is
applied over distance, before the mapping, so a moving average over the contact length
stays one contact length at every speed (a filter in time would change with the speed).
Where the car stands, h' = 0 and h holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from equiroad.errors import InputError
from equiroad.road.envelope import envelope_lowpass, envelope_moving_average
from equiroad.road.speed import distance_travelled, speed_at_samples

__all__ = ["ENVELOPES", "DrivenExcitation", "drive_profile"]

#: The tyre enveloping forms: a moving average over the contact length, or its
#: zero-phase low-pass twin with the same -3 dB point.
ENVELOPES = ("moving-average", "lowpass")


@dataclass(frozen=True)
class DrivenExcitation:
    """A profile driven over: the stable ``drive`` output.

    Attributes
    ----------
    time : ndarray
        Time (s) from 0.
    excitation : ndarray
        h (m), relative to the profile's first point.
    excitation_rate : ndarray
        h' (m/s).
    distance : ndarray
        The wheel's distance along the profile (m).
    """

    time: np.ndarray
    excitation: np.ndarray
    excitation_rate: np.ndarray
    distance: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """``time``, ``excitation``, ``excitation_rate``: what ``simulate`` reads."""
        return {"time": self.time, "excitation": self.excitation,
                "excitation_rate": self.excitation_rate}  # fmt: skip


def drive_profile(
    distance_m: np.ndarray,
    elevation_m: np.ndarray,
    fs: float,
    speed: float | tuple[np.ndarray, np.ndarray],
    envelope_m: float | None = None,
    envelope: str = "moving-average",
) -> DrivenExcitation:
    """Drive a profile at a constant speed or a speed history, sampled at ``fs``.

    Parameters
    ----------
    distance_m, elevation_m : ndarray
        The profile: increasing distances (m) and elevations (m).
    fs : float
        Sample rate (Hz).
    speed : float or (time_s, speed_m_s)
        A constant speed (m/s): the record ends at the profile's end. Or a speed
        history (checked as :func:`~equiroad.road.speed.speed_at_samples` does): the
        record runs over its time span and stops where the profile ends.
    envelope_m : float, optional
        Tyre contact length (m) for the enveloping.
    envelope : str
        ``"moving-average"`` or ``"lowpass"`` (:data:`ENVELOPES`).

    Returns
    -------
    DrivenExcitation
    """
    x = np.asarray(distance_m, dtype=float)
    z = np.asarray(elevation_m, dtype=float)
    if x.ndim != 1 or x.shape != z.shape or x.size < 2:
        raise InputError("needs at least two points of distance and elevation", "profile")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        raise InputError("has a value that is not a number", "profile")
    if np.any(np.diff(x) <= 0):
        k = int(np.argmax(np.diff(x) <= 0))
        raise InputError(f"distance does not increase at point {k + 1} ({x[k + 1]:g} m)",
                         "profile")  # fmt: skip
    if not (np.isfinite(fs) and fs > 0):
        raise InputError(f"must be positive, got {fs!r}", "fs")
    z = z - z[0]
    if envelope_m is not None:
        form = str(envelope).strip().lower()
        if form not in ENVELOPES:
            raise InputError(f"must be {' or '.join(ENVELOPES)}, got {envelope!r}", "envelope")
        spacing = float(np.median(np.diff(x)))
        if np.ptp(np.diff(x)) > 1e-6 * spacing:
            # the enveloping needs a uniform spacing: the profile resampled at its median
            grid = x[0] + spacing * np.arange(int(np.floor((x[-1] - x[0]) / spacing)) + 1)
            x, z = grid, np.interp(grid, x, z)
        filtered = envelope_moving_average if form == "moving-average" else envelope_lowpass
        z = filtered(z, spacing, envelope_m)
    length = x[-1] - x[0]
    if isinstance(speed, tuple):
        t_speed = np.asarray(speed[0], dtype=float)
        n = int(np.floor((t_speed[-1] - t_speed[0]) * fs + 1e-9)) + 1
        v = speed_at_samples((t_speed - t_speed[0], np.asarray(speed[1], dtype=float)), fs, n)
    else:
        value = float(speed)
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"must be a positive speed in m/s, got {speed!r}", "speed")
        n = int(np.floor(length / value * fs + 1e-9)) + 1
        v = np.full(n, value)
    along = distance_travelled(v, fs)
    inside = along <= length
    if not np.all(inside):
        n = int(np.argmin(inside))  # the profile's end: the record stops there
        along, v = along[:n], v[:n]
    where = x[0] + along
    h = np.interp(where, x, z)
    segment = np.clip(np.searchsorted(x, where, side="right") - 1, 0, x.size - 2)
    slope = (z[segment + 1] - z[segment]) / (x[segment + 1] - x[segment])
    return DrivenExcitation(np.arange(along.size) / fs, h, v * slope, along)
