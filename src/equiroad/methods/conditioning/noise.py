"""The noise of a measured channel: given (an RMS, or a share of the channel's RMS) or
estimated from its spectral floor, and checked against that floor when given.

Every estimator and the trusted band read the noise from here; it holds no estimator (so
that the default reconstruction does not import the Kalman filter's libraries for it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from equiroad.analysis.spectra import welch_psd
from equiroad.errors import InputError

__all__ = [
    "NOISE_OVER_FLOOR",
    "NOISE_UNDER_FLOOR",
    "estimate_noise_rms",
    "noise_levels",
    "noise_rms_of_psd",
    "noise_segment",
    "parse_noise",
]


def parse_noise(noise: str | float | None, accel: np.ndarray) -> float | None:
    """Measurement-noise RMS (m/s^2) from ``0.05`` (m/s^2) or ``"3%"`` (of the RMS).

    Parameters
    ----------
    noise : str | float or None
        An RMS in m/s^2, or a share of the acceleration RMS like "3%"; None.
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    """
    return _level(noise, lambda: float(np.sqrt(np.mean(accel**2))))


def _level(noise, rms: Callable[[], float]) -> float | None:
    """:func:`parse_noise` with the channel's RMS asked for only by a share."""
    if noise is None:
        return None
    text = str(noise).strip()
    try:
        value = float(text[:-1]) / 100 * rms() if text.endswith("%") else float(text)
    except ValueError:
        raise InputError(
            f"expected an RMS in m/s^2 or a percentage like 3%, got {noise!r}", "noise"
        ) from None
    if not (math.isfinite(value) and value >= 0):
        raise InputError(f"must be a non-negative number, got {noise!r}", "noise")
    return value


def estimate_noise_rms(accel: np.ndarray, fs: float) -> float:
    """White-noise RMS (m/s^2) from the PSD floor between 0.3 and 0.45 of ``fs``.

    Assumes the road's content there is negligible beside the noise (tyre enveloping);
    it overestimates the noise where the road still excites the wheel at those rates.

    Parameters
    ----------
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    """
    return noise_rms_of_psd(*welch_psd(accel, fs, segment_s=noise_segment(accel.size) / fs), fs)


def noise_segment(samples: int) -> int:
    """The Welch segment (samples) :func:`estimate_noise_rms` takes on a record.

    Parameters
    ----------
    samples : int
        The record's length.
    """
    return min(samples, 4096)


def noise_rms_of_psd(freq: np.ndarray, psd: np.ndarray, fs: float) -> float:
    """:func:`estimate_noise_rms` from the record's Welch PSD (segment
    :func:`noise_segment`).

    Parameters
    ----------
    freq, psd : ndarray
        Frequencies (Hz) and PSD ((m/s^2)^2/Hz).
    fs : float
        Sample rate (Hz).
    """
    high = (freq >= 0.3 * fs) & (freq <= 0.45 * fs)
    return float(np.sqrt(np.median(psd[high]) * fs / 2)) if np.any(high) else 0.0


def noise_levels(noise, names, columns, fs, warn: bool = True, *,
                 spectra: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                 rms: Sequence[float] | None = None) -> tuple[list[float], bool]:  # fmt: skip
    """Noise RMS of each measured channel (in its unit), and whether any was estimated.

    A level given that is more than :data:`NOISE_OVER_FLOOR` times, or less than
    :data:`NOISE_UNDER_FLOOR` of, the channel's spectral floor (the estimate it would
    have) is warned of (an :class:`~equiroad.errors.InputWarning`), with ``warn``.

    Parameters
    ----------
    noise : str or float or sequence or mapping or None
        One level for all, one per channel, or ``{name: level}``; each an RMS or a share
        of the channel's RMS ("3%"); None: from the channel's spectral floor
        (:func:`estimate_noise_rms`).
    names : sequence of str
        The channels' response names.
    columns : sequence of ndarray
        The channels (read only for what ``spectra`` and ``rms`` do not give).
    fs : float
        Sample rate (Hz).
    warn : bool
        Warn of given levels that disagree with the data.
    spectra : sequence of (freq, psd), optional
        Each channel's Welch PSD at :func:`noise_segment`, when it is known (a record
        streamed in blocks has it from them).
    rms : sequence of float, optional
        Each channel's RMS, when it is known.
    """
    if isinstance(noise, Mapping):
        unknown = [k for k in noise if k not in names]
        if unknown:
            raise InputError(f"no measured channel {unknown[0]!r} (targets: {', '.join(names)})",
                             "noise")  # fmt: skip
        given = [noise.get(name) for name in names]
    elif isinstance(noise, (list, tuple)):
        if len(noise) != len(names):
            raise InputError(f"{len(noise)} levels for {len(names)} targets", "noise")
        given = list(noise)
    else:
        given = [noise] * len(names)
    levels, estimated = [], False
    for k, (name, value, column) in enumerate(zip(names, given, columns, strict=True)):

        def spectrum(column=column, k=k) -> tuple[np.ndarray, np.ndarray]:
            if spectra is not None:
                return spectra[k]
            return welch_psd(column, fs, segment_s=noise_segment(column.size) / fs)

        def root_mean_square(column=column, k=k) -> float:
            return rms[k] if rms is not None else float(np.sqrt(np.mean(column**2)))

        level = _level(value, root_mean_square)
        if level is None:
            level, estimated = noise_rms_of_psd(*spectrum(), fs), True
        elif warn:
            _check_given_noise(name, value, level, spectrum(), root_mean_square(), fs)
        levels.append(level)
    return levels, estimated


#: A given noise level this many times the spectral floor of its channel, or less than
#: :data:`NOISE_UNDER_FLOOR` of it, is warned of (:func:`noise_levels`). The floor holds
#: the noise and whatever road is left at 0.3-0.45 fs, so a level above it cannot be the
#: noise; one far below it is wrong only where the floor is white (else the road is still
#: there, at a low sample rate). 1.6 rather than 2: the case that called for this warning
#: (1 % given for 0.5 %) sits at 2.0, and right levels read 0.01-1.17 of the floor (ISO
#: classes A-E, 10 and 30 m/s, 0.5-5 % noise, 100 Hz-2 kHz, every response).
NOISE_OVER_FLOOR = 1.6
NOISE_UNDER_FLOOR = 0.5


def _check_given_noise(name: str, given, level: float, spectrum, rms: float, fs: float) -> None:
    """Warn when a given noise level disagrees with the channel's own spectral floor."""
    import warnings

    from equiroad.errors import InputWarning

    freq, psd = spectrum
    floor = noise_rms_of_psd(freq, psd, fs)
    if not (floor > 0 and math.isfinite(floor) and rms > 0):
        return
    ratio = level / floor
    if ratio < NOISE_UNDER_FLOOR:
        # below the floor is wrong only where the floor is the noise's, flat (white):
        # where it falls across its band, it is the road's (a low sample rate)
        low = np.median(psd[(freq >= 0.3 * fs) & (freq <= 0.35 * fs)])
        high = np.median(psd[(freq >= 0.4 * fs) & (freq <= 0.45 * fs)])
        if not (high > 0 and low / high < 1.5):
            return
    elif ratio <= NOISE_OVER_FLOOR:
        return
    said = (f"{name}: the noise given ({given}) is {ratio:.2g}x the noise floor its data "
            f"show at 0.3-0.45 of the sample rate ({100 * floor / rms:.3g} % of its RMS, "
            f"{floor:.3g} in its unit)")  # fmt: skip
    if ratio > NOISE_OVER_FLOOR:
        why = "it cannot be the noise: leave the noise level out to have it estimated"
    else:
        why = (
            "the floor is white, so it is the noise: leave the noise level out to have it estimated"
        )
    warnings.warn(f"{said}: {why}", InputWarning, stacklevel=4)
