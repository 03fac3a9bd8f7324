"""Checks of sampled signals shared by every estimator and command."""

from __future__ import annotations

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "MAX_RATE_HZ",
    "MIN_SAMPLES",
    "USEFUL_BAND_HZ",
    "check_sample_rate",
    "check_signal",
]

#: The band the paper calls significant for ride comfort, safety and fatigue (Hz).
USEFUL_BAND_HZ = (0.5, 25.0)
#: The highest sample rate (Hz) a file may give a channel: above, its time base is wrong
#: (an RPC III DELTA_T of 1e-320 gave an infinite rate).
MAX_RATE_HZ = 1e7
#: Fewest samples a reconstruction accepts.
MIN_SAMPLES = 8


def check_signal(values: np.ndarray, fs: float, name: str = "signal") -> np.ndarray:
    """Validate a uniformly sampled signal and return it as a float64 array.

    Parameters
    ----------
    values : array_like, shape (N,)
        The samples.
    fs : float
        Sample rate (Hz).
    name : str
        What the signal is, for the message.

    Raises
    ------
    InputError
        When the signal is not 1-D, too short, holds NaN or inf, or ``fs`` is not
        positive or too low for the 0.5-25 Hz band (Nyquist below 25 Hz).
    """
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: not a numeric array ({exc})") from None
    if x.ndim != 1:
        raise InputError(f"{name}: expected a 1-D signal, got shape {x.shape}")
    if x.size < MIN_SAMPLES:
        raise InputError(f"{name}: {x.size} samples, at least {MIN_SAMPLES} are needed")
    from equiroad import working_arrays

    # a block at a time: a long record's mapped samples are not made resident at once
    bad = working_arrays.first_where(x.size, lambda a, b: ~np.isfinite(x[a:b]),
                                     working_arrays.BLOCK_ROWS, (x,))  # fmt: skip
    if bad is not None:
        raise InputError(f"{name}: sample {bad} is {float(x[bad])} (NaN or inf)")
    check_sample_rate(fs, name)
    return x


def check_sample_rate(fs: float, name: str = "signal") -> float:
    """Validate a sample rate (Hz) against the 0.5-25 Hz band.

    Parameters
    ----------
    fs : float
        Sample rate (Hz).
    name : str
        What the rate belongs to, for the message.
    """
    if not (isinstance(fs, (int, float, np.floating)) and np.isfinite(fs) and fs > 0):
        raise InputError(f"{name}: sample rate must be a positive number, got {fs!r}")
    if fs < 2 * USEFUL_BAND_HZ[1]:
        raise InputError(
            f"{name}: sample rate {fs:g} Hz is too low for the {USEFUL_BAND_HZ[0]:g}-"
            f"{USEFUL_BAND_HZ[1]:g} Hz band (at least {2 * USEFUL_BAND_HZ[1]:g} Hz needed)"
        )
    return float(fs)
