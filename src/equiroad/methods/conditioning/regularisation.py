"""Frequency-domain tools shared by the offline estimators (inverse, RPC)."""

from __future__ import annotations

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "HIGHPASS_ORDER",
    "apply_response",
    "apply_response_in_blocks",
    "check_highpass",
    "highpass_weight",
    "lowpass_weight",
    "padded_length",
]

#: Order of the Butterworth power response used as low-frequency regularisation.
HIGHPASS_ORDER = 4


def highpass_weight(frequency_hz: np.ndarray, cutoff_hz: float | None) -> np.ndarray:
    """Zero-phase high-pass weight 1 / (1 + (fc/f)^(2 order)) (a Butterworth power response).

    It is 0.5 at the cut-off, 1 - 6.6e-5 at 1 Hz for fc = 0.3 Hz, and falls as f^8 below
    the cut-off, which tames the 1/w^2 of inverting a double integration.

    Parameters
    ----------
    frequency_hz : ndarray
        Frequencies (Hz).
    cutoff_hz : float or None
        Cut-off (Hz); None for no weighting.
    """
    f = np.abs(np.asarray(frequency_hz, dtype=float))
    if cutoff_hz is None:
        return np.where(f > 0, 1.0, 0.0)
    with np.errstate(divide="ignore", over="ignore"):
        return np.where(f > 0, 1.0 / (1.0 + (cutoff_hz / f) ** (2 * HIGHPASS_ORDER)), 0.0)


def lowpass_weight(frequency_hz: np.ndarray, cutoff_hz: float | None) -> np.ndarray:
    """Zero-phase low-pass weight 1 / (1 + (f/fc)^(2 order)), the mirror of the high-pass.

    Parameters
    ----------
    frequency_hz : ndarray
        Frequencies (Hz).
    cutoff_hz : float or None
        Cut-off (Hz); None for no weighting.
    """
    f = np.abs(np.asarray(frequency_hz, dtype=float))
    if cutoff_hz is None:
        return np.ones(f.shape)
    return 1.0 / (1.0 + (f / cutoff_hz) ** (2 * HIGHPASS_ORDER))


def padded_length(n: int, fs: float, pad_s: float) -> int:
    """FFT length: the record plus ``pad_s`` of zeros each side, rounded up to 2^a 3^b 5^c.

    Parameters
    ----------
    n : int
        Record length (samples).
    fs : float
        Sample rate (Hz).
    pad_s : float
        Padding (s) each side.
    """
    from scipy.fft import next_fast_len

    return next_fast_len(n + 2 * int(np.ceil(pad_s * fs)))


def apply_response(
    x: np.ndarray, fs: float, response, pad_s: float, reflection: str = "odd",
    passes_above_hz: float | None = None,
) -> np.ndarray:  # fmt: skip
    """Filter ``x`` by a frequency response, non-causally, on a padded record.

    ``response(f)`` gives the complex response at the FFT frequencies (Hz). The record
    is extended by ``pad_s`` seconds each side by odd reflection about its end points
    (value and slope continue, so no step or kink is made), and the filter's tails and
    the circular wrap fall in the padding. Used on displacements. A finite record still
    has end effects within a few seconds of each end (measured: < 0.1 % of a sine's
    amplitude from 2 s after the start to 4 s before the end at 0.3 Hz regularisation).

    Parameters
    ----------
    x : ndarray
        The signal.
    fs : float
        Sample rate (Hz).
    response : object
        ``response(f_hz) -> complex``: the filter.
    pad_s : float
        Padding (s) each side.
    reflection : str
        ``"odd"`` (value and slope continue: for a filter that passes the low band) or
        ``"even"`` (a mirror image: for a high-pass, which an odd reflection pins to zero
        at the record's ends).
    passes_above_hz : float, optional
        Where the response is 1 to rounding above this frequency (a high-pass), only
        the bins below are weighted (the response is not evaluated on the others).
    """
    from scipy import fft

    n = x.size
    n_fft = padded_length(n, fs, pad_s)
    lead = (n_fft - n) // 2
    if reflection == "even":
        buf = np.pad(x, (lead, n_fft - n - lead), mode="symmetric")
    else:
        buf = np.pad(x, (lead, n_fft - n - lead), mode="reflect", reflect_type="odd")
    spectrum = fft.rfft(buf, overwrite_x=True, workers=_WORKERS)
    f = np.fft.rfftfreq(n_fft, 1.0 / fs)
    if passes_above_hz is None:
        spectrum *= response(f)
    else:
        k = int(np.searchsorted(f, passes_above_hz))
        spectrum[:k] *= response(f[:k])
    return fft.irfft(spectrum, n=n_fft, overwrite_x=True, workers=_WORKERS)[lead : lead + n]


def apply_response_in_blocks(
    read, n: int, fs: float, response, pad_s: float, reflection: str = "odd",
    passes_above_hz: float | None = None, mapped_from: int | None = None,
    give_back: tuple = (),
) -> np.ndarray:  # fmt: skip
    """:func:`apply_response` of a record given by ``read(start, stop)``, on working
    files: the padded record written a block at a time, its whole transform taken out of
    core (:func:`~equiroad.analysis.large_fft.apply_response_out_of_core`): the same
    numbers to rounding (1e-15 of the peak), memory that does not grow with the record.

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: the record's samples ``[start, stop)``.
    n : int
        Its length.
    fs, response, pad_s, reflection, passes_above_hz
        As for :func:`apply_response`.
    mapped_from : int, optional
        The size (values) from which its arrays are working files (0: always; a
        streamed run's, whose other series are).
    give_back : tuple of ndarray
        Mapped arrays ``read`` reads, their pages given back after each block.

    Returns
    -------
    ndarray, shape (n,)
        The filtered record (a working array's view).
    """
    from equiroad import working_arrays
    from equiroad.analysis.large_fft import apply_response_out_of_core

    n_fft = padded_length(n, fs, pad_s)
    lead = (n_fft - n) // 2
    trail = n_fft - n - lead
    if lead >= n or trail >= n:  # a padding longer than the record: reflected again, whole
        return apply_response(np.asarray(read(0, n), dtype=float), fs, response, pad_s,
                              reflection, passes_above_hz)  # fmt: skip
    padded = working_arrays.table_for(n_fft, 1, mapped_from)[:, 0]
    for a, b in working_arrays.spans(n, working_arrays.BLOCK_ROWS):
        padded[lead + a : lead + b] = read(a, b)
        working_arrays.release(padded, *give_back)
    head, tail = np.asarray(read(0, lead + 1), dtype=float), np.asarray(read(n - trail - 1, n))
    if reflection == "even":  # np.pad's "symmetric"
        padded[:lead] = head[:lead][::-1]
        padded[lead + n :] = tail[1:][::-1]
    else:  # np.pad's "reflect", odd: the edge sample not repeated
        padded[:lead] = (2.0 * head[0] - head[1:])[::-1]
        padded[lead + n :] = (2.0 * tail[-1] - tail[:-1])[::-1]
    filtered = apply_response_out_of_core(padded, fs, response, passes_above_hz, mapped_from)
    del padded
    return filtered[lead : lead + n]


#: Threads of one FFT (the machines have two cores).
_WORKERS = 2


def check_highpass(
    cutoff_hz: float | None, fs: float, parameter: str = "highpass_hz"
) -> float | None:
    """Validate a regularisation cut-off (Hz): None, or between 0 and Nyquist.

    Parameters
    ----------
    cutoff_hz : float or None
        Cut-off (Hz); None for no weighting.
    fs : float
        Sample rate (Hz).
    parameter : str
        The parameter named in the error.
    """
    if cutoff_hz is None:
        return None
    if not (np.isfinite(cutoff_hz) and 0 < cutoff_hz < 0.5 * fs):
        raise InputError(
            f"cut-off must be between 0 and {0.5 * fs:g} Hz, got {cutoff_hz!r}", parameter
        )
    return float(cutoff_hz)
