"""Tyre enveloping: the contact patch averages the profile over its length.

A moving average of length L has the response sin(pi n L) / (pi n L) (first zero at
n = 1/L); its equivalent low-pass here is a zero-phase Butterworth of order 2 (applied
forwards and backwards) with the same -3 dB point, n_c = 0.443 / L.
"""

from __future__ import annotations

import numpy as np
from scipy import signal
from scipy.ndimage import uniform_filter1d

from equiroad.errors import InputError

__all__ = [
    "MOVING_AVERAGE_CUTOFF",
    "envelope_lowpass",
    "envelope_moving_average",
]

#: -3 dB point of a moving average of unit length (cycles per length).
MOVING_AVERAGE_CUTOFF = 0.4429
_LOWPASS_ORDER = 2


def _window(spacing_m: float, contact_length_m: float) -> int:
    if not (np.isfinite(contact_length_m) and contact_length_m > 0):
        raise InputError(
            f"contact length must be positive, got {contact_length_m!r}", "contact_length_m"
        )
    return max(1, round(contact_length_m / spacing_m))


def envelope_moving_average(
    elevation: np.ndarray, spacing_m: float, contact_length_m: float, axis: int = -1
) -> np.ndarray:
    """Centred moving average over ``contact_length_m`` (edges: nearest value repeated).

    Parameters
    ----------
    elevation : array_like
        Profile heights (m), sampled along ``axis``.
    spacing_m : float
        Sample spacing (m).
    contact_length_m : float
        Tyre contact length (m).
    axis : int
        Distance axis.
    """
    size = _window(spacing_m, contact_length_m)
    return uniform_filter1d(np.asarray(elevation, dtype=float), size, axis=axis, mode="nearest")


def envelope_lowpass(
    elevation: np.ndarray, spacing_m: float, contact_length_m: float, axis: int = -1
) -> np.ndarray:
    """Zero-phase low-pass with the moving average's -3 dB point, 0.443 / length.

    Parameters
    ----------
    elevation : array_like
        Profile heights (m), sampled along ``axis``.
    spacing_m : float
        Sample spacing (m).
    contact_length_m : float
        Tyre contact length (m).
    axis : int
        Distance axis.
    """
    _window(spacing_m, contact_length_m)
    cutoff = MOVING_AVERAGE_CUTOFF / contact_length_m
    nyquist = 0.5 / spacing_m
    if cutoff >= nyquist:
        return np.array(elevation, dtype=float)
    # run forwards and backwards the response is |H|^2: design each pass for -1.5 dB at
    # the cut-off, i.e. (n/n_design)^(2 order) = sqrt(2) - 1
    design = cutoff / (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * _LOWPASS_ORDER))
    if design >= nyquist:
        return np.array(elevation, dtype=float)
    sos = signal.butter(_LOWPASS_ORDER, design, fs=1.0 / spacing_m, output="sos")
    return signal.sosfiltfilt(sos, np.asarray(elevation, dtype=float), axis=axis)
