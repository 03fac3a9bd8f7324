"""Spectral estimates used across equiroad: Welch PSD and H1 transfer functions."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "COHERENT_GAMMA2",
    "coherent_band",
    "cross_spectra_in_blocks",
    "hann_window",
    "octave_bands",
    "prewhitened_frf",
    "transfer_h1",
    "transfer_h1_mimo",
    "welch_in_blocks",
    "welch_psd",
    "welch_segment",
]


def welch_segment(n: int, fs: float, segment_s: float) -> int:
    """The samples per segment :func:`welch_psd` takes for ``segment_s`` on ``n`` samples.

    Parameters
    ----------
    n : int
        The record's samples.
    fs : float
        Sample rate (Hz).
    segment_s : float
        The segment asked for (s).
    """
    return int(min(n, max(16, round(segment_s * fs))))


_segment = welch_segment


def welch_psd(
    x: np.ndarray, fs: float, segment_s: float = 4.0, axis: int = -1
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD (units^2/Hz), Hann window, 50 % overlap.

    Parameters
    ----------
    x : array_like
        Signal.
    fs : float
        Sample rate (Hz).
    segment_s : float
        Segment length (s); the frequency resolution is about 1/segment_s Hz.
    axis : int
        Time axis.

    Returns
    -------
    f, pxx : ndarray
        Frequencies (Hz) and PSD.
    """
    x = np.asarray(x, dtype=float)
    nper = _segment(x.shape[axis], fs, segment_s)
    if x.ndim == 1:  # a mapped series' pages given back as it goes (a no-op in memory)
        from equiroad.working_arrays import release

        return welch_in_blocks(x, fs, nper, after_block=lambda: release(x))
    from scipy import signal

    return signal.welch(x, fs=fs, window="hann", nperseg=nper, axis=axis)


def hann_window(n: int) -> np.ndarray:
    """The periodic Hann window of ``n`` samples, ``scipy.signal.get_window("hann", n)``
    (without importing scipy.signal: a second of a command's start).

    Parameters
    ----------
    n : int
        Its length.
    """
    if n == 1:
        return np.ones(1)
    return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)


#: Segments per block of a long record's Welch estimate, at most.
_BLOCK_SEGMENTS = 64
#: Values of a block's segments at most (8 MB, and its spectra 8 MB): long segments
#: (16 s at 4 kHz) go fewer at a time, so a block's memory does not grow with the rate.
_BLOCK_VALUES = 1 << 20


def welch_in_blocks(
    x: np.ndarray,
    fs: float,
    segment: int,
    segments_per_block: int = _BLOCK_SEGMENTS,
    after_block: Callable[[], None] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Welch's PSD (Hann, half overlap, each segment's mean removed, one-sided density),
    ``scipy.signal.welch``'s estimate to rounding, a block of segments at a time.

    The segments are views of the record (no copy of it), transformed a block at a time
    in one 2-D FFT, so memory does not grow with ``x`` (a mapped series is read block by
    block) and none of scipy's per-segment machinery runs: an hour at 1 kHz in about a
    sixth of scipy's time (its STFT held every segment at once: about 170 MB).

    Parameters
    ----------
    x : ndarray, shape (N,)
        The signal (a mapped array is read block by block).
    fs : float
        Sample rate (Hz).
    segment : int
        Samples per segment, at most N.
    segments_per_block : int
        Segments transformed at once, at most (fewer where they hold more than
        :data:`_BLOCK_VALUES` values).
    after_block : callable, optional
        Called after each block (a caller's mapped series gives its pages back there).

    Returns
    -------
    freq, psd : ndarray
    """
    from scipy import fft

    window, step, count = _segments(x.shape[0], segment)
    segments_per_block = max(1, min(segments_per_block, _BLOCK_VALUES // segment))
    total = np.zeros(segment // 2 + 1)
    if count * segment < _COMPILED_FROM:
        _sum_power(x, step, count, window, segments_per_block, total)
    else:
        from equiroad.analysis.welch_kernels import add_power

        for spectrum in _segment_spectra(x, step, count, window, segments_per_block):
            add_power(spectrum, total)
            if after_block is not None:
                after_block()
    return fft.rfftfreq(segment, 1 / fs), _density(total, count, fs, window)


def _segments(n: int, segment: int) -> tuple[np.ndarray, int, int]:
    """The Hann window, the step (scipy's default half overlap) and the count of the
    segments of a record of ``n`` samples."""
    window = hann_window(segment)
    step = segment - segment // 2
    count = (n - segment) // step + 1
    if count < 1:
        raise InputError(f"must be at most the record's {n} samples, got {segment}",
                         "segment")  # fmt: skip
    return window, step, count


def _density(total: np.ndarray, count: int, fs: float, window: np.ndarray) -> np.ndarray:
    """Summed periodograms as scipy's one-sided density (its mean over the segments)."""
    density = total / (count * fs * float(np.sum(window**2)))
    segment = window.size
    density[1 : -1 if segment % 2 == 0 else None] *= 2.0
    return density


class _Column:
    """One column of a (possibly mapped) table, sliced by rows as a 1-D series: a block's
    rows copied, not the column."""

    def __init__(self, table: np.ndarray, column: int) -> None:
        self._table, self._column = table, column
        self.shape = (table.shape[0],)

    def __getitem__(self, rows: slice) -> np.ndarray:
        return self._table[rows, self._column]


def _segment_spectra(x, step: int, count: int, window: np.ndarray, segments_per_block: int):
    """The spectra of ``x``'s segments (each less its mean, windowed), a block of
    segments at a time, through the compiled windowing into one reused buffer."""
    from scipy import fft

    from equiroad.analysis.welch_kernels import window_segments

    segment = window.size
    buffer = np.empty((min(segments_per_block, count), segment))
    for first in range(0, count, segments_per_block):
        last = min(first + segments_per_block, count)
        block = np.ascontiguousarray(x[first * step : (last - 1) * step + segment], dtype=float)
        windowed = buffer[: last - first]
        window_segments(block, step, window, windowed)
        yield fft.rfft(windowed, axis=1)


#: Samples transformed (segments times their length) from which the compiled passes
#: pay for loading them.
_COMPILED_FROM = 1 << 20


def _sum_power(x, step, count, window, segments_per_block, total) -> None:
    """:func:`welch_in_blocks`'s power sum in numpy (a short record)."""
    for spectrum in _numpy_segment_spectra(x, step, count, window, segments_per_block):
        total += np.sum(spectrum.real**2 + spectrum.imag**2, axis=0)


def _numpy_segment_spectra(x, step: int, count: int, window: np.ndarray,
                           segments_per_block: int):  # fmt: skip
    """:func:`_segment_spectra` in numpy (no compiling for a short record)."""
    from numpy.lib.stride_tricks import sliding_window_view
    from scipy import fft

    segment = window.size
    for first in range(0, count, segments_per_block):
        last = min(first + segments_per_block, count)
        block = np.asarray(x[first * step : (last - 1) * step + segment], dtype=float)
        segments = sliding_window_view(block, segment)[::step]
        windowed = (segments - segments.mean(axis=1, keepdims=True)) * window
        yield fft.rfft(windowed, axis=1, overwrite_x=True)


def cross_spectra_in_blocks(
    x: np.ndarray,
    y: np.ndarray,
    fs: float,
    segment: int,
    segments_per_block: int = _BLOCK_SEGMENTS,
    give_back: Sequence[Any] = (),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Welch's auto and cross spectra of two records (``scipy.signal.welch`` and
    ``csd``'s estimates to rounding: Hann, half overlap, each segment's mean removed,
    one-sided density), a block of segments at a time: memory that does not grow with
    the records (mapped ones are read block by block).

    Parameters
    ----------
    x, y : ndarray, shape (N,)
        The two records, on the same samples.
    fs : float
        Sample rate (Hz).
    segment : int
        Samples per segment, at most N.
    segments_per_block : int
        Segments transformed at once.
    give_back : sequence of ndarray
        Mapped arrays read, their pages given back after each block.

    Returns
    -------
    freq, pxx, pyy, pxy : ndarray
        Frequencies (Hz), the two densities and the cross density (``conj(X) Y``).
    """
    from scipy import fft

    from equiroad.working_arrays import release

    window, step, count = _segments(x.shape[0], segment)
    spectra = _numpy_segment_spectra if count * segment < _COMPILED_FROM else _segment_spectra
    bins = segment // 2 + 1
    pxx, pyy, pxy = np.zeros(bins), np.zeros(bins), np.zeros(bins, dtype=complex)
    both = (spectra(v, step, count, window, segments_per_block) for v in (x, y))
    for sx, sy in zip(*both, strict=True):
        pxx += np.sum(sx.real**2 + sx.imag**2, axis=0)
        pyy += np.sum(sy.real**2 + sy.imag**2, axis=0)
        pxy += np.sum(np.conj(sx) * sy, axis=0)
        release(*give_back)
    scaled = [_density(total, count, fs, window) for total in (pxx, pyy)]
    cross = pxy / (count * fs * float(np.sum(window**2)))
    cross[1 : -1 if segment % 2 == 0 else None] *= 2.0
    return fft.rfftfreq(segment, 1 / fs), scaled[0], scaled[1], cross


def transfer_h1(
    x: np.ndarray, y: np.ndarray, fs: float, segment_s: float = 4.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H1 estimate of the transfer function from ``x`` to ``y`` and its coherence.

    H1 = P_xy / P_xx (Welch cross and auto spectra, Hann window, 50 % overlap); it is
    unbiased by noise on the output ``y``.

    Parameters
    ----------
    x, y : array_like, shape (N,)
        Input and output, on the same samples.
    fs : float
        Sample rate (Hz).
    segment_s : float
        Welch segment length (s).

    Returns
    -------
    f, h1, coherence : ndarray
        Frequencies (Hz), complex transfer estimate, magnitude-squared coherence.
    """
    x = x if isinstance(x, np.ndarray) else np.asarray(x, dtype=float)
    y = y if isinstance(y, np.ndarray) else np.asarray(y, dtype=float)
    nper = _segment(x.size, fs, segment_s)
    f, pxx, pyy, pxy = cross_spectra_in_blocks(x, y, fs, nper, give_back=(x, y))
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = pxy / pxx
        coherence = np.abs(pxy) ** 2 / (pxx * pyy)
    return f, h1, coherence


#: The coherence a bin must reach (smoothed) to be in the coherent band, and the bins a
#: running median smooths over.
COHERENT_GAMMA2 = 0.5
COHERENCE_SMOOTH_BINS = 5


def coherent_band(
    frequency_hz: np.ndarray,
    coherence: np.ndarray,
    limits_hz: tuple[float, float] = (0.0, np.inf),
    threshold: float = COHERENT_GAMMA2,
) -> tuple[float, float] | None:
    """The band where a frequency response is coherent: the one rule of every command.

    The coherence is smoothed by a running median of :data:`COHERENCE_SMOOTH_BINS` bins (a
    single bin's dip or spike is the estimate's scatter, not the system), and the band is
    the widest run, in octaves, of bins at or above ``threshold`` within ``limits_hz``.

    Parameters
    ----------
    frequency_hz, coherence : ndarray
        The bins and their magnitude-squared coherence.
    limits_hz : (float, float)
        Where the band may lie (Hz).
    threshold : float
        The least smoothed coherence (0.5: half the output's power is the input's).

    Returns
    -------
    (float, float) or None
        The band's edges (Hz), or None where no bin is coherent.
    """
    from scipy.ndimage import median_filter

    f = np.asarray(frequency_hz, dtype=float)
    gamma = np.nan_to_num(np.asarray(coherence, dtype=float), nan=0.0)
    smooth = median_filter(gamma, size=COHERENCE_SMOOTH_BINS, mode="nearest")
    inside = (f >= limits_hz[0]) & (f <= limits_hz[1]) & (f > 0) & (smooth >= threshold)
    edges = np.diff(np.concatenate([[0], inside.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    if starts.size == 0:
        return None
    widths = np.log2(f[stops] / f[starts]) + 1e-9 * (stops - starts)
    k = int(np.argmax(widths))
    return float(f[starts[k]]), float(f[stops[k]])


def octave_bands(low: float, high: float, fraction: int = 1) -> list[tuple[float, float]]:
    """Consecutive 1/``fraction``-octave bands from ``low`` up to ``high``.

    Band edges are ``low * 2**(k / fraction)``; the last band ends at the first edge at
    or above ``high`` (within 1 %), so the bands cover ``[low, high]``.

    Parameters
    ----------
    low : float
        Lowest band edge.
    high : float
        Highest frequency to cover.
    fraction : int
        Bands per octave.
    """
    if not (0 < low < high) or fraction < 1:
        raise InputError(
            f"needs 0 < low < high and fraction >= 1, got {low!r}, {high!r}, {fraction!r}", "low"
        )
    edges = [low]
    while edges[-1] < high / 1.01:
        edges.append(low * 2.0 ** (len(edges) / fraction))
    return list(itertools.pairwise(edges))


def transfer_h1_mimo(
    x: np.ndarray, y: np.ndarray, fs: float, segment_s: float = 4.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H1 estimate of the transfer matrix from inputs ``x`` to outputs ``y``, and each
    output's multiple coherence.

    H1 = S_yx S_xx^-1 per frequency (Welch cross spectra, Hann window, 50 % overlap),
    unbiased by noise on the outputs; the inputs must not be fully correlated (a rig's
    uncorrelated random drives). The multiple coherence of output i is
    (H S_xx H^H)_ii / S_yy,ii: the share of its power the inputs explain.

    Parameters
    ----------
    x : array_like, shape (N, m)
        Inputs, one column each.
    y : array_like, shape (N, p)
        Outputs, on the same samples.
    fs : float
        Sample rate (Hz).
    segment_s : float
        Welch segment length (s).

    Returns
    -------
    f : ndarray
        Frequencies (Hz).
    h1 : ndarray, shape (frequencies, p, m)
        Complex transfer matrix.
    coherence : ndarray, shape (frequencies, p)
        Multiple coherence of each output.
    """
    from scipy import fft

    from equiroad.working_arrays import release

    x = x if isinstance(x, np.ndarray) and x.dtype == float else np.asarray(x, dtype=float)
    y = y if isinstance(y, np.ndarray) and y.dtype == float else np.asarray(y, dtype=float)
    nper = _segment(x.shape[0], fs, segment_s)
    m, p = x.shape[1], y.shape[1]
    window, step, count = _segments(x.shape[0], nper)
    spectra = _numpy_segment_spectra if count * nper < _COMPILED_FROM else _segment_spectra
    bins = nper // 2 + 1
    sxx = np.zeros((bins, m, m), complex)  # E[X_i X_j^*], scipy's csd(x_j, x_i)
    syx = np.zeros((bins, p, m), complex)  # E[Y_k X_i^*], csd(x_i, y_k)
    syy = np.zeros((bins, p))
    columns = [spectra(np.ascontiguousarray(v[:, j]) if count * nper < _COMPILED_FROM
                       else _Column(v, j), step, count, window, _BLOCK_SEGMENTS)
               for v, width in ((x, m), (y, p)) for j in range(width)]  # fmt: skip
    for blocks in zip(*columns, strict=True):
        xs, ys = np.stack(blocks[:m], axis=-1), np.stack(blocks[m:], axis=-1)  # (s, bins, .)
        sxx += np.einsum("sbi,sbj->bij", xs, xs.conj())
        syx += np.einsum("sbk,sbi->bki", ys, xs.conj())
        syy += np.sum(ys.real**2 + ys.imag**2, axis=0)
        release(x, y)
    f = fft.rfftfreq(nper, 1 / fs)
    h1 = np.empty_like(syx)
    coherence = np.zeros((f.size, p))
    for b in range(f.size):
        try:
            h1[b] = np.linalg.solve(sxx[b].T, syx[b].T).T
        except np.linalg.LinAlgError:
            h1[b] = np.nan
            continue
        explained = np.einsum("pi,ij,pj->p", h1[b], sxx[b], h1[b].conj()).real
        with np.errstate(divide="ignore", invalid="ignore"):
            coherence[b] = np.where(syy[b] > 0, explained / syy[b], 0.0)
    return f, h1, coherence


#: The prewhitened H1's Welch segment (s) unless told (the black-box fit's).
PREWHITENED_SEGMENT_S = 8.0


def prewhitened_frf(
    h: np.ndarray,
    y: np.ndarray,
    fs: float,
    band: tuple[float, float] | None,
    segment_s: float = PREWHITENED_SEGMENT_S,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H1 from the excitation's second difference, turned back into the response to h
    (a road's displacement falls as 1/f^2 and more: the Hann window's leakage from
    below put the body's H1 23 % off in 0.5-1 Hz), with its coherence; within ``band``
    when given.

    Parameters
    ----------
    h : ndarray
        The excitation (m).
    y : ndarray
        The response, on the same samples.
    fs : float
        Sample rate (Hz).
    band : (float, float) or None
        The bins kept (Hz); all without.
    segment_s : float
        Welch segment (s), at most a third of the record.

    Returns
    -------
    f, h1, gamma : ndarray
        Bins (Hz), the response per metre of h (complex) and the coherence.
    """
    from equiroad import working_arrays

    h = h if isinstance(h, np.ndarray) and h.dtype == float else np.asarray(h, dtype=float)
    # a block at a time into a working array: a long record's on disk, not in memory
    curvature = working_arrays.table_for(h.size - 2, 1)[:, 0]
    for a, b in working_arrays.spans(h.size - 2, working_arrays.BLOCK_ROWS):
        curvature[a:b] = (h[a + 2 : b + 2] - 2.0 * h[a + 1 : b + 1] + h[a:b]) * fs**2
        working_arrays.release(curvature, h)
    segment = min(segment_s, h.size / fs / 3.0)
    y = y if isinstance(y, np.ndarray) and y.dtype == float else np.asarray(y, dtype=float)
    f, h1, gamma = transfer_h1(curvature, y[1:-1], fs, segment_s=segment)
    h1 = h1 * -((2.0 * fs * np.sin(np.pi * f / fs)) ** 2)
    if band is None:
        return f, h1, gamma
    inside = (f >= band[0]) & (f <= band[1])
    return f[inside], h1[inside], gamma[inside]
