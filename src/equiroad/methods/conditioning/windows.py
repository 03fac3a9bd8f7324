"""Zero-phase filters and trends of long records, a window or a block at a time: the
conditioning's own steps (:mod:`equiroad.methods.conditioning.steps`) over series too long
to transform whole, to rounding of the whole record's numbers.

:class:`TrendFit` sums the Hann-weighted Legendre trend over blocks;
:class:`ZeroPhaseWindows` reads the whole-record filter's padded, circular record a
window at a time (:class:`HighpassWindows` for the low band, :class:`BandWindows` for the
trusted band); :func:`condition_excitation_parts` is
:meth:`~equiroad.methods.conditioning.steps.Conditioning.condition_excitation_parts` on
working arrays for a long series.
"""

from __future__ import annotations

import itertools

import numpy as np

from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import highpass_weight, padded_length
from equiroad.methods.conditioning.steps import (
    Conditioning,
    LowBandPart,
    MeanRemoval,
    _legendre_moments,
    _subtract_legendre,
)
from equiroad.working_arrays import BLOCK_ROWS, release, spans, table_for

__all__ = [
    "BAND_MARGIN_PERIODS",
    "HIGHPASS_MARGIN_PERIODS",
    "WINDOWED_FROM_SAMPLES",
    "BandWindows",
    "HighpassWindows",
    "TrendFit",
    "ZeroPhaseWindows",
    "band_filtered",
    "condition_excitation_parts",
    "condition_measurement",
    "highpass_by_windows",
    "reader",
]

#: Margin (periods of the cut-off) each side of a high-pass window. The weight's impulse
#: response decays as exp(-2 pi sin(pi / 8) f_c |t|), 2.40 e-folds per period: 16
#: periods leave 2e-17 of it outside the window.
HIGHPASS_MARGIN_PERIODS = 16.0
#: Margin (periods of the lower edge) each side of a band-filter window: the
#: Butterworth of order 4 forwards and backwards decays as fast.
BAND_MARGIN_PERIODS = 16.0


class TrendFit:
    """The Hann-weighted least-squares Legendre trend of a record given in blocks, for
    one channel or the L columns of (M, L) blocks at once.

    Parameters
    ----------
    total : int
        Samples in the whole record.
    degree : int
        Polynomial degree (0 to 3).
    lanes : int, optional
        Columns of the blocks; None for 1-D blocks of one channel.
    """

    def __init__(self, total: int, degree: int, lanes: int | None = None) -> None:
        self.total, self.degree, self.lanes = total, degree, lanes
        self._gram = np.zeros((degree + 1, degree + 1))
        self._rhs = np.zeros((lanes or 1, degree + 1))

    def add(self, x: np.ndarray, start: int) -> None:
        """Add a block.

        Parameters
        ----------
        x : ndarray, shape (M,) or (M, L)
            The block.
        start : int
            The record's index of its first sample.
        """
        block = np.asarray(x, dtype=float)
        block = np.ascontiguousarray(block[:, None] if block.ndim == 1 else block)
        _legendre_moments(block, self.degree, self._gram, self._rhs, start, self.total)

    def coefficients(self, less: float = 0.0, lane: int = 0) -> np.ndarray:
        """The trend's Legendre coefficients, of the record (or its column ``lane``) less
        the constant ``less``.

        The moments are linear in the record, and the constant's are the Gram matrix's
        first column (P0 = 1), so a mean found in the same pass can be taken off after.

        Parameters
        ----------
        less : float
            A constant taken off the record first (its mean, say).
        lane : int
            The column.
        """
        return np.linalg.solve(self._gram, self._rhs[lane] - less * self._gram[:, 0])

    def subtract(self, x: np.ndarray, start: int, coefficients: np.ndarray) -> np.ndarray:
        """A block less a trend.

        Parameters
        ----------
        x : ndarray, shape (M,)
            The block.
        start : int
            The record's index of its first sample.
        coefficients : ndarray
            The trend (:meth:`coefficients`).
        """
        out = np.empty(x.shape[0])
        _subtract_legendre(np.ascontiguousarray(x, dtype=float), coefficients, out, start,
                           self.total)  # fmt: skip
        return out


class ZeroPhaseWindows:
    """A zero-phase frequency weight over a padded record
    (:func:`~equiroad.methods.conditioning.regularisation.apply_response`'s), window by
    window.

    The whole-record filter pads the record by a reflection to an FFT length and filters
    that circularly; a window reads the same padded, circular record (:meth:`runs`,
    :meth:`window`) from a margin before its first sample to a margin after its last,
    filters it and keeps its middle (:meth:`apply`).

    Parameters
    ----------
    total : int
        Samples in the record.
    fs : float
        Sample rate (Hz).
    weight : callable
        ``weight(f_hz)``: the filter's real, zero-phase response.
    pad_s : float
        The whole-record filter's padding (s) each side.
    margin_s : float
        Each window's margin (s): where the weight's impulse response has fallen below
        rounding.
    reflection : str
        ``"even"`` (the mirror image) or ``"odd"`` (value and slope continue about the
        end samples, the edge sample not repeated).
    """

    def __init__(self, total: int, fs: float, weight, pad_s: float, margin_s: float,
                 reflection: str = "even") -> None:  # fmt: skip
        if reflection not in ("even", "odd"):
            raise InputError(f"must be even or odd, got {reflection!r}", "reflection")
        self.reflection, self.weight = reflection, weight
        self.total, self.fs = total, fs
        self.n_fft = padded_length(total, fs, pad_s)
        self.lead = (self.n_fft - total) // 2
        longest = total if reflection == "even" else total - 1  # one reflection's reach
        if self.lead > longest or self.n_fft - total - self.lead > longest:
            raise InputError(f"{total} samples: a record shorter than its padding is filtered "
                             f"whole", "total")  # fmt: skip
        self.margin = int(np.ceil(margin_s * fs))

    def runs(self, start: int, stop: int) -> list[tuple[int, int, bool]]:
        """The record's ranges ``(first, last + 1, reversed)`` that, read in order (a
        reversed one backwards), make the window of the output samples [start, stop).

        Parameters
        ----------
        start, stop : int
            The output samples.
        """
        n, lead = self.total, self.lead
        trail_end = lead + n + (self.n_fft - n - lead)  # = n_fft
        runs: list[tuple[int, int, bool]] = []
        j, hi = start - self.margin, stop + self.margin
        while j < hi:
            p = (j + lead) % self.n_fft  # where the padded, circular record is
            if p < lead:  # the mirror before the record: x[lead - 1 - p] downwards
                length = min(hi - j, lead - p)
                runs.append((lead - 1 - p - length + 1, lead - p, True))
            elif p < lead + n:
                length = min(hi - j, lead + n - p)
                runs.append((p - lead, p - lead + length, False))
            else:  # the mirror after it: x[n - 1 - q] downwards
                q = p - lead - n
                length = min(hi - j, trail_end - p)
                runs.append((n - q - length, n - q, True))
            j += length
        return runs

    def window(self, read, start: int, stop: int) -> np.ndarray:
        """The padded, circular record from a margin before ``start`` to a margin after
        ``stop``, read by ``read(first, last)`` (the record's samples), for
        :meth:`apply`.

        Parameters
        ----------
        read : callable
            ``read(first, last)``: the record's samples ``[first, last)``.
        start, stop : int
            The output samples.
        """
        if self.reflection == "even":
            return np.concatenate([read(a, b)[::-1] if reverse else read(a, b)
                                   for a, b, reverse in self.runs(start, stop)])  # fmt: skip
        # odd reflection (np.pad's "reflect", odd): before the record 2 x[0] - x[lead - p],
        # after it 2 x[n-1] - x[n-1-q], q from 1, the edge sample not repeated
        n, lead, n_fft = self.total, self.lead, self.n_fft
        head, tail = float(read(0, 1)[0]), float(read(n - 1, n)[0])
        parts = []
        j, hi = start - self.margin, stop + self.margin
        while j < hi:
            p = (j + lead) % n_fft
            if p < lead:
                length = min(hi - j, lead - p)
                top = lead - p
                parts.append(2.0 * head - read(top - length + 1, top + 1)[::-1])
            elif p < lead + n:
                length = min(hi - j, lead + n - p)
                parts.append(read(p - lead, p - lead + length))
            else:
                length = min(hi - j, n_fft - p)
                top = n - 1 - (p - lead - n + 1)
                parts.append(2.0 * tail - read(top - length + 1, top + 1)[::-1])
            j += length
        return np.concatenate(parts)

    def apply(self, window: np.ndarray, start: int, stop: int) -> np.ndarray:
        """The output samples [start, stop) from the window :meth:`runs` described.

        The window is filtered circularly, zero-padded to a fast FFT length: its wrap and
        its padding fall in its margins, beyond the impulse response's reach.

        Parameters
        ----------
        window : ndarray
            The samples of :meth:`runs`, in order.
        start, stop : int
            The output samples.
        """
        from scipy import fft

        n = fft.next_fast_len(window.size, real=True)
        f = np.fft.rfftfreq(n, 1.0 / self.fs)
        y = fft.irfft(fft.rfft(window, n=n) * self.weight(f), n=n)
        return y[self.margin : self.margin + stop - start]


class HighpassWindows(ZeroPhaseWindows):
    """:func:`~equiroad.methods.conditioning.steps.zero_phase_highpass` window by window
    (:class:`ZeroPhaseWindows` with its weight, its padding and a margin of
    :data:`HIGHPASS_MARGIN_PERIODS`).

    Parameters
    ----------
    total : int
        Samples in the record.
    fs : float
        Sample rate (Hz).
    cutoff_hz : float
        Cut-off (Hz).
    reflection : str
        ``"even"`` (the mirror image: ``zero_phase_highpass``'s padding) or ``"odd"``
        (the padding of
        :func:`~equiroad.methods.conditioning.regularisation.apply_response`, which
        kalman's ``highpass_hz`` filters with).
    """

    def __init__(self, total: int, fs: float, cutoff_hz: float, reflection: str = "even") -> None:
        from equiroad.methods.conditioning.steps import PAD_PERIODS

        self.cutoff = float(cutoff_hz)
        super().__init__(total, fs, lambda f: highpass_weight(f, self.cutoff),
                         PAD_PERIODS / self.cutoff, HIGHPASS_MARGIN_PERIODS / self.cutoff,
                         reflection)  # fmt: skip


#: From this many samples :func:`highpass_by_windows` filters window by window.
WINDOWED_FROM_SAMPLES = 1 << 20


def highpass_by_windows(read, size: int, fs: float, cutoff_hz: float,
                        mapped_from: int | None = None) -> np.ndarray:  # fmt: skip
    """:func:`~equiroad.methods.conditioning.steps.zero_phase_highpass` of a series given
    by ``read(start, stop)``: whole where it is short, else window by window
    (:class:`HighpassWindows`, to rounding) into a working table, so that a long
    record's filter holds a window, not the record and its padded spectrum.

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: the series' samples ``[start, stop)``.
    size : int
        Its length.
    fs : float
        Sample rate (Hz), or samples per metre.
    cutoff_hz : float
        Cut-off (Hz, or cycles per metre).
    mapped_from : int, optional
        The size (values) from which the output is a working file
        (:func:`~equiroad.working_arrays.table_for`'s).
    """
    from equiroad.methods.conditioning.steps import zero_phase_highpass
    from equiroad.working_arrays import release, table_for

    windows = None
    if size >= WINDOWED_FROM_SAMPLES:
        try:
            windows = HighpassWindows(size, fs, cutoff_hz)
        except InputError:  # shorter than its padding: whole
            windows = None
    if windows is None:
        return zero_phase_highpass(read(0, size), fs, cutoff_hz)
    out = table_for(size, 1, mapped_from)[:, 0]
    block = max(WINDOWED_FROM_SAMPLES, 2 * windows.margin)  # the margins a third at most
    for s in range(0, size, block):
        e = min(size, s + block)
        out[s:e] = windows.apply(windows.window(read, s, e), s, e)
        release(out)
    return out


class BandWindows:
    """The zero-phase band filter of :func:`~equiroad.analysis.metrics.band_filter`,
    window by window: each window reaches a margin beyond its block (not beyond the
    record, whose ends the filter pads as it would the whole).

    Parameters
    ----------
    total : int
        Samples in the record.
    fs : float
        Sample rate (Hz).
    band_hz : (float, float)
        The band edges (Hz), as for ``band_filter``.
    """

    def __init__(self, total: int, fs: float, band_hz: tuple[float, float]) -> None:
        self.total, self.fs, self.band = total, fs, band_hz
        self.margin = int(np.ceil(BAND_MARGIN_PERIODS / band_hz[0] * fs))

    def span(self, start: int, stop: int) -> tuple[int, int]:
        """The record's range to read for the output samples [start, stop).

        Parameters
        ----------
        start, stop : int
            The output samples.
        """
        return max(0, start - self.margin), min(self.total, stop + self.margin)

    def apply(self, window: np.ndarray, start: int, stop: int) -> np.ndarray:
        """The filtered samples [start, stop) from the window of :meth:`span`.

        Parameters
        ----------
        window : ndarray
            The record's samples in :meth:`span`.
        start, stop : int
            The output samples.
        """
        from equiroad.analysis.metrics import band_filter

        first, _ = self.span(start, stop)
        return band_filter(window, self.fs, self.band)[start - first : stop - first]


def condition_excitation_parts(
    conditioning: Conditioning,
    excitation: np.ndarray,
    fs: float,
    mapped_from: int | None = None,
    with_part: bool = True,
) -> tuple[np.ndarray, LowBandPart | None]:
    """:meth:`Conditioning.condition_excitation_parts
    <equiroad.methods.conditioning.steps.Conditioning.condition_excitation_parts>` of a
    series, from :data:`WINDOWED_FROM_SAMPLES` samples a block or a window at a time: the
    trend summed over blocks (:class:`TrendFit`) and taken off into a working table, the
    low band filtered window by window (:func:`highpass_by_windows`), its removed part
    gathered a block at a time. The whole record's numbers to rounding; a shorter series
    is conditioned whole, as the conditioning does it.

    Parameters
    ----------
    conditioning : Conditioning
        The conditioning.
    excitation : ndarray
        The estimator's excitation (m): a mapped working array, say (read a block at a
        time, its pages given back).
    fs : float
        Sample rate (Hz).
    mapped_from : int, optional
        The size (values) from which the outputs are working files.
    with_part : bool
        Whether a long series' removed part is gathered (else None: the band's draws
        need only the road).

    Returns
    -------
    conditioned : ndarray
        The conditioned excitation (m).
    part : LowBandPart or None
        What the low band took out (None with no band).
    """
    n = excitation.size
    if n < WINDOWED_FROM_SAMPLES:
        return conditioning.condition_excitation_parts(excitation, fs)
    h = _detrended(excitation, conditioning.trend_degree, mapped_from)
    cutoff = conditioning.low_band_hz
    if cutoff is None:
        return h, None

    banded = highpass_by_windows(reader(h), n, fs, float(cutoff), mapped_from)
    if not with_part:
        return banded, None
    index = LowBandPart.kept_samples(n, fs, float(cutoff))
    values = np.empty(index.size)
    # the kept samples of a block of the record's pages at a time
    bounds = np.searchsorted(index, np.arange(0, n + BLOCK_ROWS, BLOCK_ROWS))
    for a, b in itertools.pairwise(bounds):
        values[a:b] = h[index[a:b]] - banded[index[a:b]]
        release(h, banded)
    return banded, LowBandPart(float(cutoff), float(fs), int(n), index, values)


def condition_measurement(
    conditioning: Conditioning,
    accel: np.ndarray,
    acceleration: bool = True,
    mapped_from: int | None = None,
) -> tuple[np.ndarray, MeanRemoval]:
    """:meth:`Conditioning.condition_measurement
    <equiroad.methods.conditioning.steps.Conditioning.condition_measurement>` of a series,
    from :data:`WINDOWED_FROM_SAMPLES` samples a block at a time into a working table
    (its mean and line summed over blocks: the whole record's numbers to rounding).

    Parameters
    ----------
    conditioning : Conditioning
        The conditioning.
    accel : ndarray
        The measured acceleration (m/s^2), or another response (``acceleration``
        False).
    acceleration : bool
        Whether ``accel`` is an acceleration (1 g in its mean is then gravity).
    mapped_from : int, optional
        The size (values) from which the output is a working file.
    """
    n = accel.size
    if n < WINDOWED_FROM_SAMPLES:
        return conditioning.condition_measurement(accel, acceleration)
    total = 0.0
    for a, b in spans(n, BLOCK_ROWS):
        total += float(np.sum(accel[a:b]))
        release(accel)
    removal = conditioning.mean_removal(total / n, acceleration)
    removed = removal.removed_m_s2
    out = table_for(n, 1, mapped_from)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):  # the mean taken off before the line is fitted, as in memory
        out[a:b] = np.asarray(accel[a:b], dtype=float) - removed
        release(accel, out)
    if conditioning.detrends_measurement:
        out = _detrended(out, 1, mapped_from)
    return out, removal


def band_filtered(
    read, size: int, fs: float, band_hz: tuple[float, float], mapped_from: int | None = None
) -> np.ndarray:
    """:func:`~equiroad.analysis.metrics.band_filter` of a series given by
    ``read(start, stop)``: from :data:`WINDOWED_FROM_SAMPLES` samples a block at a time
    into a working table (the filter forwards with its state carried, then backwards:
    scipy's numbers, :func:`~equiroad.analysis.blockwise_filters.sosfiltfilt_into`),
    whole where shorter.

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: the series' samples ``[start, stop)``.
    size : int
        Its length.
    fs : float
        Sample rate (Hz).
    band_hz : (float, float)
        The band's edges (Hz).
    mapped_from : int, optional
        The size (values) from which the output is a working file.
    """
    from equiroad.analysis.blockwise_filters import sosfiltfilt_into
    from equiroad.analysis.metrics import band_filter, band_sos

    if size < WINDOWED_FROM_SAMPLES:
        return band_filter(read(0, size), fs, band_hz)
    out = table_for(size, 1, mapped_from)[:, 0]
    sosfiltfilt_into(band_sos(fs, band_hz), read, size, out, WINDOWED_FROM_SAMPLES,
                     lambda: release(out))  # fmt: skip
    return out


def reader(x: np.ndarray):
    """``read(a, b)``: a copy of ``x[a:b]``, a mapped series' pages given back, for the
    windows' and the blockwise filters' readers.

    Parameters
    ----------
    x : ndarray
        The series (a working array, say).
    """

    def read(a: int, b: int) -> np.ndarray:
        values = np.array(x[a:b])
        release(x)
        return values

    return read


def _detrended(x: np.ndarray, degree: int, mapped_from: int | None) -> np.ndarray:
    """``x`` less its Hann-weighted trend of ``degree`` (:func:`~equiroad.methods.
    conditioning.steps.remove_trend`; -1: a copy), a block at a time into a working
    table."""
    n = x.size
    fit = TrendFit(n, degree) if 0 <= degree < n else None
    if fit is not None:
        for a, b in spans(n, BLOCK_ROWS):
            fit.add(x[a:b], a)
            release(x)
        coefficients = fit.coefficients()
    out = table_for(n, 1, mapped_from)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = x[a:b] if fit is None else fit.subtract(x[a:b], a, coefficients)
        release(x, out)
    return out
