"""The band a reconstruction can be trusted in, from the measurement itself.

A measured response is y_i = T_i h + n_i. Where its PSD stands above its noise floor,
S_yi - S_ni = |T_i|^2 S_h, so SNR_i(f) = (S_yi - S_ni) / S_ni is the channel's signal-to-
noise ratio without knowing the road or trusting the model. Together the channels see
the road with SNR = sum_i SNR_i (the weighted least-squares combination), and the band
where SNR >= 1 is where the best linear estimate keeps at least half of the road's power:
the band the result trusts. It is the data's version of the useful band that
:mod:`equiroad.studies.bounds` computes from a road class and the model
(``tests/methods/evidence/test_band.py`` compares the two).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from equiroad.analysis.spectra import welch_psd

__all__ = [
    "TRUSTED_FROM_HZ",
    "band_of_snr",
    "measured_snr",
    "segment_s",
    "snr_of_spectra",
    "trusted_band",
]

#: The band searched starts here (Hz) and ends at 0.45 fs.
TRUSTED_FROM_HZ = 0.1
#: Bins (0.125 Hz each) over which the SNR is averaged before its band is read.
_SMOOTH_BINS = 9
#: Welch segment (s) of the PSDs: 0.125 Hz resolution, 2 s records still give 3 segments.
_SEGMENT_S = 8.0


def measured_snr(
    columns: Sequence[np.ndarray], noise_rms: Sequence[float], fs: float
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and sum_i (S_yi - S_ni) / S_ni of the measured channels.

    Parameters
    ----------
    columns : sequence of ndarray
        The measured channels (each in its unit), equally long.
    noise_rms : sequence of float
        Each one's white-noise RMS (its unit).
    fs : float
        Sample rate (Hz).
    """
    spectra = []
    for y in columns:
        y = np.asarray(y, dtype=float)
        # each segment's mean is removed by the estimate: the record's needs no removing
        spectra.append(welch_psd(y, fs, segment_s=segment_s(y.size, fs)))
    return snr_of_spectra(spectra, noise_rms, fs)


def segment_s(samples: int, fs: float) -> float:
    """The Welch segment (s) of a record for the SNR.

    Parameters
    ----------
    samples : int
        The record's length.
    fs : float
        Sample rate (Hz).
    """
    return min(_SEGMENT_S, samples / fs / 3)


def snr_of_spectra(
    spectra: Sequence[tuple[np.ndarray, np.ndarray]], noise_rms: Sequence[float], fs: float
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`measured_snr` from the channels' Welch PSDs ``(f, S_y)`` (each with the
    segment of :func:`segment_s`).

    Parameters
    ----------
    spectra : sequence of (ndarray, ndarray)
        Each channel's frequencies (Hz) and PSD.
    noise_rms : sequence of float
        Each one's white-noise RMS (its unit).
    fs : float
        Sample rate (Hz).
    """
    total = None
    f = spectra[0][0]
    for (_, s_y), sigma in zip(spectra, noise_rms, strict=True):
        s_n = max(2.0 * float(sigma) ** 2 / fs, 1e-300)
        ratio = np.maximum(s_y - s_n, 0.0) / s_n
        total = ratio if total is None else total + ratio
    assert total is not None
    return f, total


def trusted_band(
    columns: Sequence[np.ndarray], noise_rms: Sequence[float], fs: float,
    low_cut_hz: float | None = None,
) -> tuple[float, float] | None:  # fmt: skip
    """The lowest and highest frequency (Hz) where the channels together see the road
    (SNR >= 1), or None where they see it nowhere.

    Parameters
    ----------
    columns, noise_rms, fs
        As for :func:`measured_snr`.
    low_cut_hz : float, optional
        The reconstruction's own low cut (its conditioning): nothing below is trusted.
    """
    return band_of_snr(*measured_snr(columns, noise_rms, fs), fs, low_cut_hz)


def band_of_snr(
    f: np.ndarray, ratio: np.ndarray, fs: float, low_cut_hz: float | None = None
) -> tuple[float, float] | None:
    """:func:`trusted_band` from the SNR of :func:`measured_snr` (or
    :func:`snr_of_spectra`).

    Parameters
    ----------
    f, ratio : ndarray
        Frequencies (Hz) and the summed SNR.
    fs : float
        Sample rate (Hz).
    low_cut_hz : float, optional
        As for :func:`trusted_band`.
    """
    # a Welch estimate of a noise floor scatters by ~20 % per bin: smoothed over
    # _SMOOTH_BINS and taken as the run of SNR >= 1 around its peak, a bin of noise far
    # above the band does not stretch it (one did, to 163 Hz, on a band ending at 57 Hz)
    bins = max(1, min(_SMOOTH_BINS, ratio.size))  # a record of a few samples has fewer
    ratio = np.convolve(ratio, np.ones(bins) / bins, mode="same")
    low = max(TRUSTED_FROM_HZ, low_cut_hz or 0.0, f[1] if f.size > 1 else 0.0)
    inside = (f >= low) & (f <= 0.45 * fs)
    seen = inside & (ratio >= 1.0)
    if not np.any(seen):
        return None
    peak = int(np.argmax(np.where(inside, ratio, -np.inf)))
    first, last = peak, peak
    while first > 0 and seen[first - 1]:
        first -= 1
    while last < f.size - 1 and seen[last + 1]:
        last += 1
    return float(f[first]), float(f[last])
