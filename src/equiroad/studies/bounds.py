"""What each measured response can tell of the road: Wiener bounds and useful bands.

For a road of displacement PSD S_h (an ISO 8608 class at a speed) and measured responses
y_i = T_i(f) h + n_i with white noises of PSD S_ni = 2 sigma_i^2 / fs (one-sided), the
smallest error PSD any linear estimator can reach is

    S_e = S_h / (1 + S_h sum_i |T_i|^2 / S_ni),

which for one channel is S_h S_n / (S_h |T|^2 + S_n). The signal-to-noise ratio
SNR(f) = S_h sum_i |T_i|^2 / S_ni says where a target sees the road: its useful band is
where SNR >= 1 (the best estimate there keeps at least half of the road's power). The
body acceleration sees the road well below the wheel-hop frequency and barely above it;
the suspension deflection not at all at 0 Hz.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import signal

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.metrics import BAND_FILTER_ORDER
from equiroad.models.quarter_car import QuarterCar
from equiroad.road.iso8608 import SPATIAL_BAND, displacement_psd

__all__ = ["road_psd", "snr", "useful_band", "wiener_bound_for", "wiener_error_psd"]

_GRID_POINTS = 400_000


def _grid(fs: float) -> np.ndarray:
    return np.linspace(fs / 2e6, fs / 2, _GRID_POINTS)


def road_psd(f: np.ndarray, gd_n0: float, speed_m_s: float) -> np.ndarray:
    """One-sided temporal PSD (m^2/Hz) of an ISO 8608 road at a constant speed.

    Parameters
    ----------
    f : ndarray
        Frequencies (Hz).
    gd_n0 : float
        G_d(n0) (m^3).
    speed_m_s : float
        Speed (m/s).
    """
    n = f / speed_m_s
    inside = (n >= SPATIAL_BAND[0]) & (n <= SPATIAL_BAND[1])
    return np.where(inside, displacement_psd(n, gd_n0) / speed_m_s, 0.0)


def snr(
    model: QuarterCar, targets: Sequence[str], noise_rms: Sequence[float], fs: float,
    f: np.ndarray, s_h: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """S_h sum_i |T_i|^2 / S_ni at ``f``.

    Parameters
    ----------
    model : QuarterCar
        The linear model.
    targets : sequence of str
        Measured responses (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`).
    noise_rms : sequence of float
        Each one's white-noise RMS (in its unit).
    fs : float
        Sample rate (Hz).
    f, s_h : ndarray
        Frequencies (Hz) and the road's PSD there (m^2/Hz).
    """
    response = model.frequency_response(f)
    total = np.zeros_like(f)
    for name, sigma in zip(targets, noise_rms, strict=True):
        s_n = 2.0 * float(sigma) ** 2 / fs
        total += np.abs(response[name]) ** 2 / max(s_n, 1e-300)
    return s_h * total


def wiener_error_psd(
    model: QuarterCar, targets: Sequence[str], noise_rms: Sequence[float], fs: float,
    f: np.ndarray, s_h: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """The smallest error PSD (m^2/Hz) of a linear estimate from ``targets``.

    Parameters
    ----------
    model, targets, noise_rms, fs, f, s_h
        As for :func:`snr`.
    """
    return s_h / (1.0 + snr(model, targets, noise_rms, fs, f, s_h))


def useful_band(
    model: QuarterCar, targets: Sequence[str], noise_rms: Sequence[float], fs: float,
    gd_n0: float, speed_m_s: float, within_hz: tuple[float, float] = USEFUL_BAND_HZ,
) -> tuple[float, float] | None:  # fmt: skip
    """Where the targets see the road (SNR >= 1), within ``within_hz``: its lowest and
    highest frequency (Hz), or None where they see it nowhere there.

    Parameters
    ----------
    model, targets, noise_rms, fs
        As for :func:`snr`.
    gd_n0 : float
        The road's G_d(n0) (m^3).
    speed_m_s : float
        Speed (m/s).
    within_hz : (float, float)
        The band searched (the useful band of the whole method by default).
    """
    f = np.geomspace(within_hz[0], within_hz[1], 2000)
    seen = snr(model, targets, noise_rms, fs, f, road_psd(f, gd_n0, speed_m_s)) >= 1.0
    if not np.any(seen):
        return None
    return float(f[seen][0]), float(f[seen][-1])


def wiener_bound_for(
    model: QuarterCar, targets: Sequence[str], noise_rms: Sequence[float], fs: float,
    gd_n0: float, speed_m_s: float, band_hz: tuple[float, float] = USEFUL_BAND_HZ,
) -> float:  # fmt: skip
    """Smallest RMS excitation error (m) in ``band_hz`` of any linear estimator.

    The error PSD is weighted by the band filter of the metric (Butterworth of order
    :data:`~equiroad.analysis.metrics.BAND_FILTER_ORDER`, applied forwards and backwards:
    abs(B)^4) and integrated over frequency.

    Parameters
    ----------
    model, targets, noise_rms, fs
        As for :func:`snr`.
    gd_n0 : float
        The road's G_d(n0) (m^3).
    speed_m_s : float
        Speed (m/s).
    band_hz : (float, float)
        The band of the error figure (Hz).
    """
    f = _grid(fs)
    s_e = wiener_error_psd(model, targets, noise_rms, fs, f, road_psd(f, gd_n0, speed_m_s))
    sos = signal.butter(BAND_FILTER_ORDER, band_hz, btype="bandpass", fs=fs, output="sos")
    _, b = signal.sosfreqz(sos, worN=f, fs=fs)
    return float(np.sqrt(np.trapezoid(s_e * np.abs(b) ** 4, f)))
