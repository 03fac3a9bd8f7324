"""Filters of a series read a block at a time, giving the whole series' numbers: scipy's
zero-phase ``sosfiltfilt`` with its state carried over the blocks (:func:`sosfiltfilt_into`),
and the band RMS of :func:`~equiroad.analysis.metrics.band_rms` of a long series
(:func:`band_rms_in_blocks`), each series held in a working array
(:mod:`equiroad.working_arrays`), not in memory.
"""

from __future__ import annotations

import numpy as np

from equiroad import working_arrays
from equiroad.errors import InputError

__all__ = ["band_filtered", "band_rms_in_blocks", "sosfiltfilt_into"]


def sosfiltfilt_into(
    sos: np.ndarray, read, size: int, out: np.ndarray, block: int, give_back=None
) -> None:
    """``scipy.signal.sosfiltfilt(sos, x)`` (its default odd padding) of a series given by
    ``read(start, stop)``, into ``out`` (a mapped working array, say), a block at a time:
    the forward pass with its state carried, then the backward pass over the blocks in
    reverse. The same recurrence in the same order as scipy's: the same numbers.

    Parameters
    ----------
    sos : ndarray
        The filter's second-order sections.
    read : callable
        ``read(start, stop)``: the series' samples ``[start, stop)``.
    size : int
        Its length (more than the padding, three taps' worth).
    out : ndarray, shape (size,)
        Written with the filtered series.
    block : int
        Samples per block.
    give_back : callable, optional
        Called after each block (mapped arrays' pages given back).
    """
    from scipy import signal

    sections = sos.shape[0]
    taps = 2 * sections + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    edge = 3 * taps  # scipy's padlen
    if size <= edge:
        raise InputError(f"{size} samples: at least {edge + 1} are needed", "size")
    zi = signal.sosfilt_zi(sos)
    first, last = float(read(0, 1)[0]), float(read(size - 1, size)[0])
    before = 2.0 * first - read(1, edge + 1)[::-1]  # odd extension, as scipy's odd_ext
    after = 2.0 * last - read(size - edge - 1, size - 1)[::-1]
    spans = [(s, min(size, s + block)) for s in range(0, size, block)]
    _, state = signal.sosfilt(sos, before, zi=zi * before[0])
    for s, e in spans:
        out[s:e], state = signal.sosfilt(sos, read(s, e), zi=state)
        if give_back is not None:
            give_back()
    tail, _ = signal.sosfilt(sos, after, zi=state)
    _, state = signal.sosfilt(sos, tail[::-1], zi=zi * tail[-1])
    for s, e in reversed(spans):
        back, state = signal.sosfilt(sos, out[s:e][::-1], zi=state)
        out[s:e] = back[::-1]
        if give_back is not None:
            give_back()


def band_rms_in_blocks(read, size: int, fs: float, band_hz=None, give_back=()) -> float:
    """:func:`~equiroad.analysis.metrics.band_rms` of a series given by ``read(start,
    stop)``: its zero-phase band filter (:func:`sosfiltfilt_into`, scipy's numbers) into a
    working array, and the RMS summed a block at a time.

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: the series' samples ``[start, stop)``.
    size : int
        Its length.
    fs : float
        Sample rate (Hz).
    band_hz : (float, float), optional
        Band edges (Hz); the useful band by default.
    give_back : sequence of ndarray
        Mapped arrays ``read`` reads, their pages given back after each block.
    """
    from equiroad.analysis.checks import USEFUL_BAND_HZ

    filtered = band_filtered(read, size, fs, USEFUL_BAND_HZ if band_hz is None else band_hz,
                             give_back)  # fmt: skip
    total = 0.0
    for a, b in working_arrays.spans(size, working_arrays.BLOCK_ROWS):
        total += float(np.dot(filtered[a:b], filtered[a:b]))
        working_arrays.release(filtered)
    return float(np.sqrt(total / size))


def band_filtered(read, size: int, fs: float, band_hz, give_back=(),
                  out: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """:func:`~equiroad.analysis.metrics.band_filter` of a series given by ``read(start,
    stop)`` (:func:`sosfiltfilt_into`: scipy's numbers), a block at a time into a working
    array: a long record's on disk, not in memory.

    Parameters
    ----------
    read, size, fs, band_hz, give_back
        As for :func:`band_rms_in_blocks` (the band given, not defaulted).
    out : ndarray, optional
        Where to write it (a working table's column); a new working array by default.
    """
    from equiroad.analysis.metrics import band_sos

    filtered = working_arrays.table_for(size, 1)[:, 0] if out is None else out
    sosfiltfilt_into(band_sos(fs, band_hz), read, size, filtered, working_arrays.BLOCK_ROWS,
                     lambda: working_arrays.release(filtered, *give_back))  # fmt: skip
    return filtered
