"""Error figures used to compare estimates with the truth."""

from __future__ import annotations

import numpy as np

from equiroad.analysis.checks import USEFUL_BAND_HZ

__all__ = [
    "BAND_FILTER_ORDER",
    "band_filter",
    "band_rms",
    "band_sos",
]

#: Order of the Butterworth band-pass behind :func:`band_rms` (applied forwards and
#: backwards, so the magnitude response is squared and the phase is zero).
BAND_FILTER_ORDER = 4


def band_filter(x: np.ndarray, fs: float, band_hz=USEFUL_BAND_HZ, axis: int = -1) -> np.ndarray:
    """Zero-phase Butterworth band-pass (order 4, forwards and backwards) of ``x``.

    The upper edge is dropped (high-pass only) when it is at or above Nyquist.

    Parameters
    ----------
    x : array_like
        Signal(s), sampled along ``axis``.
    fs : float
        Sample rate (Hz).
    band_hz : (float, float)
        Band edges (Hz).
    axis : int
        Time axis.
    """
    from scipy import signal  # here: it costs a second to import, and few need it

    return signal.sosfiltfilt(band_sos(fs, band_hz), np.asarray(x, dtype=float), axis=axis)


def band_sos(fs: float, band_hz=USEFUL_BAND_HZ) -> np.ndarray:
    """The second-order sections of :func:`band_filter`'s Butterworth (a high-pass where
    the upper edge is at or above the Nyquist frequency).

    Parameters
    ----------
    fs : float
        Sample rate (Hz).
    band_hz : (float, float)
        Band edges (Hz).
    """
    from scipy import signal

    low, high = band_hz
    if high >= 0.5 * fs:
        return signal.butter(BAND_FILTER_ORDER, low, btype="highpass", fs=fs, output="sos")
    return signal.butter(BAND_FILTER_ORDER, [low, high], btype="bandpass", fs=fs, output="sos")


def band_rms(
    x: np.ndarray, fs: float, band_hz=USEFUL_BAND_HZ, settle_s: float = 0.0, axis: int = -1
) -> np.ndarray:
    """RMS of ``x`` within a band, ignoring the first ``settle_s`` seconds.

    ``x`` is band-passed with :func:`band_filter` over the whole record, then the RMS is
    taken over the samples from ``settle_s`` on (the loop's start-up transient).

    Parameters
    ----------
    x : array_like
        Signal(s), sampled along ``axis``.
    fs : float
        Sample rate (Hz).
    band_hz : (float, float)
        Band edges (Hz).
    settle_s : float
        Leading time (s) left out of the RMS.
    axis : int
        Time axis.
    """
    filtered = np.moveaxis(band_filter(x, fs, band_hz, axis=axis), axis, -1)
    start = min(round(settle_s * fs), filtered.shape[-1] - 1)
    return np.sqrt(np.mean(filtered[..., start:] ** 2, axis=-1))
