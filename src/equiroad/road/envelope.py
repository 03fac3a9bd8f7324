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
    "DEENVELOPE_BAND",
    "MOVING_AVERAGE_CUTOFF",
    "deenvelope_moving_average",
    "deenvelope_weight",
    "envelope_lowpass",
    "envelope_moving_average",
]

#: -3 dB point of a moving average of unit length (cycles per length).
MOVING_AVERAGE_CUTOFF = 0.4429
_LOWPASS_ORDER = 2
#: The moving average is inverted up to DEENVELOPE_BAND[0] / L, where its response is
#: still 0.5 (a gain of 2 at most), and the inverse fades out (half cosine) to zero at
#: DEENVELOPE_BAND[1] / L, short of its first zero at 1 / L: past that the response is
#: too small to invert without amplifying whatever noise lies there.
DEENVELOPE_BAND = (0.6, 0.8)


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
    elevation, spacing_m, contact_length_m, axis
        The profile, as :func:`envelope_moving_average` takes it.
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


def deenvelope_moving_average(
    elevation: np.ndarray, spacing_m: float, contact_length_m: float
) -> np.ndarray:
    """Invert a moving average over ``contact_length_m`` within its invertible band.

    Per wavenumber n the profile is divided by the average's response sinc(n L) up to
    :data:`DEENVELOPE_BAND` [0] / L (a gain of at most 2) and faded to nothing by
    DEENVELOPE_BAND[1] / L: the result is the profile the tyre enveloped, band-limited
    to waves longer than about 1.25 L. The record is mirrored at its ends (no step in
    the FFT's period).

    Parameters
    ----------
    elevation : array_like
        The enveloped profile (m) at ``spacing_m``.
    spacing_m : float
        Sample spacing (m).
    contact_length_m : float
        The moving average's length L (m): the tyre's contact length.
    """
    _window(spacing_m, contact_length_m)
    z = np.asarray(elevation, dtype=float)
    mirrored = np.concatenate([z, z[::-1]])
    n = np.fft.rfftfreq(mirrored.size, spacing_m)
    inverse = deenvelope_weight(n, contact_length_m)
    return np.fft.irfft(np.fft.rfft(mirrored) * inverse, n=mirrored.size)[: z.size]


def deenvelope_weight(wavenumber_per_m: np.ndarray, contact_length_m: float) -> np.ndarray:
    """The inverse of a moving average over ``contact_length_m`` within its invertible
    band, per wavenumber (:func:`deenvelope_moving_average`'s weight).

    Parameters
    ----------
    wavenumber_per_m : ndarray
        Wavenumbers (cycles/m).
    contact_length_m : float
        The moving average's length L (m).
    """
    x = np.asarray(wavenumber_per_m, dtype=float) * contact_length_m
    low, high = DEENVELOPE_BAND
    fade = np.clip((x - low) / (high - low), 0.0, 1.0)
    weight = 0.5 + 0.5 * np.cos(np.pi * fade)
    return np.where(x < high, weight / np.sinc(np.minimum(x, high)), 0.0)
