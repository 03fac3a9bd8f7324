"""A frequency response applied to a record too long to transform in memory: the FFT of
the whole record, out of core.

The record of N = N1 N2 samples is a row-major N1 x N2 table on a working file; its
transform is the four-step one (Bailey, "FFTs in external or hierarchical memory", J.
Supercomputing 4, 1990): FFTs of length N1 down the columns, a twiddle W_N^(n2 k1), FFTs
of length N2 along the rows, which leaves bin k1 + N1 k2 at (k1, k2). The response
multiplies each bin where it lies, and the inverse runs the same steps back (rows, the
conjugate twiddle, columns), so the spectrum is never reordered. Each pass holds a block
of columns or rows: memory does not grow with the record, and the numbers are the
whole record's ``irfft(rfft(x) * response)`` to rounding.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from equiroad import working_arrays

__all__ = ["ROWS", "apply_response_out_of_core", "factor_pair", "synthesise_out_of_core"]

#: Columns (or rows) transformed at once: a few MB a block.
_COLUMNS = 256
#: The most rows of the table the record is laid out in (:func:`factor_pair`).
ROWS = 512


def factor_pair(n: int, rows: int = ROWS) -> tuple[int, int]:
    """``(n1, n2)`` with ``n1 * n2 == n``: ``n1`` the largest divisor up to ``rows`` and
    the root of ``n``.

    Few rows, not the root: a pass down the columns reads a few values of every row, and
    the kernel maps 64 kB of a file around each page a read touches (its fault-around),
    so the pass holds about ``n1`` x 64 kB whatever the record's length (at the root,
    3125 rows for three hours at 1 kHz held 330 MB). The rows grow instead, and a pass
    along them holds one at least: 1.8 MB for eight hours at 4 kHz.

    Parameters
    ----------
    n : int
        The length.
    rows : int
        The most rows.
    """
    for n1 in range(min(rows, math.isqrt(n)), 0, -1):
        if n % n1 == 0:
            return n1, n // n1
    return 1, n  # pragma: no cover - 1 divides everything


def apply_response_out_of_core(
    padded: np.ndarray,
    fs: float,
    response: Callable[[np.ndarray], np.ndarray],
    passes_above_hz: float | None = None,
    mapped_from: int | None = None,
) -> np.ndarray:
    """``irfft(rfft(padded) * response(f), n)`` of a long real record, on working
    tables, a block of columns or rows at a time.

    Parameters
    ----------
    padded : ndarray, shape (N,)
        The record (a working array, say); overwritten with nothing, read only.
    fs : float
        Sample rate (Hz).
    response : callable
        ``response(f_hz)``: the complex response at frequencies from 0 to fs / 2.
    passes_above_hz : float, optional
        Where the response is 1 to rounding above this frequency, the bins above are
        left as they are (as :func:`~equiroad.methods.conditioning.regularisation.
        apply_response` leaves them).
    mapped_from : int, optional
        The size (values) from which its tables are working files
        (:func:`~equiroad.working_arrays.table_for`'s; 0: always).

    Returns
    -------
    ndarray, shape (N,)
        The filtered record, on a working array.
    """
    from scipy import fft

    n = padded.size
    n1, n2 = factor_pair(n)
    table = padded.reshape(n1, n2)  # a view: sample n2 * r + c at (r, c)
    spectrum = _complex_table(n1, n2, mapped_from)
    rows = np.arange(n1)[:, None]
    for a, b in working_arrays.spans(n2, _COLUMNS):  # down the columns, then the twiddle
        block = fft.fft(np.asarray(table[:, a:b], dtype=float), axis=0)
        block *= _twiddle(rows, np.arange(a, b)[None, :], n, -1)
        spectrum[:, a:b] = block
        working_arrays.release(spectrum, padded)
    columns = np.arange(n2)[None, :]
    # along the rows, weighted, and back
    for a, b in working_arrays.spans(n1, max(1, _COLUMNS * n1 // n2)):  # ~ n1 x 256 values
        block = fft.fft(np.asarray(spectrum[a:b]), axis=1)
        block *= _bin_weights(np.arange(a, b)[:, None] + n1 * columns, n, fs, response,
                              passes_above_hz)  # fmt: skip
        spectrum[a:b] = _rows_back(block, a, b, columns, n)
        working_arrays.release(spectrum)
    return _columns_back(spectrum, n, mapped_from)


def synthesise_out_of_core(
    real_parts: Callable[[int, int], np.ndarray],
    coefficients: Callable[[int, int, np.ndarray], np.ndarray],
    n: int,
    mapped_from: int | None = None,
) -> np.ndarray:
    """``np.fft.irfft(c, n)`` of a half spectrum ``c`` given a block of bins at a time,
    on working tables: a long record drawn from a spectrum (a random road of a given
    PSD) with neither its spectrum nor the record in memory.

    The bins are asked for twice, in order, as a random generator draws them: every
    bin's real part first, then each block's whole coefficients given the real parts
    drawn for it (so that the imaginary parts come next, and both can be scaled). Bin
    0's imaginary part, and bin n / 2's for an even ``n``, are dropped, as irfft drops
    them. The numbers are irfft's to rounding (the four-step transform's).

    Parameters
    ----------
    real_parts : callable
        ``real_parts(a, b)``: the real parts of bins [a, b) (float).
    coefficients : callable
        ``coefficients(a, b, real)``: bins [a, b)'s complex coefficients, given the
        ``real`` parts ``real_parts`` gave for them.
    n : int
        The record's length; its half spectrum has n // 2 + 1 bins.
    mapped_from : int, optional
        The size (values) from which its tables are working files (0: always).

    Returns
    -------
    ndarray, shape (n,)
        The record, on a working array.
    """
    n1, n2 = factor_pair(n)
    spectrum = _complex_table(n1, n2, mapped_from)
    bins = n // 2 + 1
    step = n1 * max(1, _BINS // n1)  # whole columns of the table a block
    for a, b in working_arrays.spans(bins, step):
        _put(spectrum, a, b, np.asarray(real_parts(a, b), dtype=float), n)
        working_arrays.release(spectrum)
    for a, b in working_arrays.spans(bins, step):
        real = _taken(spectrum, a, b).real
        _put(spectrum, a, b, np.asarray(coefficients(a, b, real), dtype=complex), n)
        working_arrays.release(spectrum)
    columns = np.arange(n2)[None, :]
    for a, b in working_arrays.spans(n1, max(1, _COLUMNS * n1 // n2)):
        spectrum[a:b] = _rows_back(np.asarray(spectrum[a:b]), a, b, columns, n)
        working_arrays.release(spectrum)
    return _columns_back(spectrum, n, mapped_from)


#: Bins a block of :func:`synthesise_out_of_core` draws (rounded to whole columns).
_BINS = 1 << 18


def _taken(spectrum: np.ndarray, a: int, b: int) -> np.ndarray:
    """Bins [a, b) of the four-step table (bin k at row k % n1, column k // n1)."""
    n1 = spectrum.shape[0]
    if a % n1 == 0 and b % n1 == 0:  # whole columns: a block, not a gather
        return np.asarray(spectrum[:, a // n1 : b // n1]).T.ravel()
    k = np.arange(a, b)
    return spectrum[k % n1, k // n1]


def _put(spectrum: np.ndarray, a: int, b: int, values: np.ndarray, n: int) -> None:
    """Bins [a, b) of a real record's spectrum set to ``values``, and their mirrors
    n - k to the conjugates (irfft's Hermitian extension: bin 0's imaginary part, and
    bin n / 2's for an even n, dropped)."""
    n1, n2 = spectrum.shape
    values = values.astype(complex)
    if a % n1 == 0 and b % n1 == 0 and 2 * (b - 1) < n:
        # whole columns below n / 2: written as blocks (bin j n1 + r at row r, column j;
        # its mirror at row n1 - r, column n2 - 1 - j, or row 0, column n2 - j for r = 0)
        c0, c1 = a // n1, b // n1
        if a == 0:
            values[0] = values[0].real
        table = values.reshape(c1 - c0, n1)
        spectrum[:, c0:c1] = table.T
        spectrum[1:, n2 - c1 : n2 - c0] = np.conj(table[::-1, ::-1][:, : n1 - 1]).T
        first = max(c0, 1)
        spectrum[0, n2 - np.arange(first, c1)] = np.conj(table[first - c0 :, 0])
        return
    k = np.arange(a, b)
    edge = (k == 0) | (2 * k == n)
    values[edge] = values[edge].real
    spectrum[k % n1, k // n1] = values
    mirrored = ~edge
    m = n - k[mirrored]
    spectrum[m % n1, m // n1] = np.conj(values[mirrored])


def _rows_back(block: np.ndarray, a: int, b: int, columns: np.ndarray, n: int) -> np.ndarray:
    """Rows [a, b) of the four-step table taken back along the rows, the conjugate
    twiddle applied: what the columns' inverse transforms take."""
    from scipy import fft

    block = fft.ifft(block, axis=1)
    block *= _twiddle(np.arange(a, b)[:, None], columns, n, 1)
    return block


def _columns_back(spectrum: np.ndarray, n: int, mapped_from: int | None) -> np.ndarray:
    """The record from the table :func:`_rows_back` left: the columns' inverse
    transforms, their real parts laid out in the record's order."""
    from scipy import fft

    n1, n2 = spectrum.shape
    out = working_arrays.table_for(n, 1, mapped_from)[:, 0]
    result = out.reshape(n1, n2)
    for a, b in working_arrays.spans(n2, _COLUMNS):  # down the columns, back
        result[:, a:b] = fft.ifft(np.asarray(spectrum[:, a:b]), axis=0).real
        working_arrays.release(spectrum, out)
    return out


def _twiddle(rows: np.ndarray, columns: np.ndarray, n: int, sign: int) -> np.ndarray:
    """exp(sign 2 pi i r c / n), the product reduced modulo n first (integers): the
    angle within one turn, where the whole product's would carry 1e-12 of rounding."""
    turns = (rows.astype(np.int64) * columns.astype(np.int64)) % n
    return np.exp(sign * 2j * np.pi * (turns / n))


def _complex_table(rows: int, columns: int, mapped_from: int | None) -> np.ndarray:
    """A row-major complex (rows, columns) table: mapped from a working file when long."""
    real = working_arrays.table_for(2 * rows * columns, 1, mapped_from)[:, 0]
    return real.view(complex).reshape(rows, columns)


def _bin_weights(k: np.ndarray, n: int, fs: float, response, passes_above_hz) -> np.ndarray:
    """Each bin's factor: the response at its frequency, its conjugate for the bins above
    n / 2 (a real record's spectrum is Hermitian), and its real part at 0 and n / 2
    (irfft reads only the real part there)."""
    mirrored = np.minimum(k, n - k)
    f = mirrored * (fs / n)
    weights = np.ones(k.shape, dtype=complex)
    inside = np.ones(k.shape, dtype=bool) if passes_above_hz is None else f < passes_above_hz
    if np.any(inside):
        weights[inside] = np.asarray(response(f[inside]), dtype=complex)
    weights = np.where(k > n - k, np.conj(weights), weights)
    real_only = (k == 0) | (2 * k == n)
    weights[real_only] = weights[real_only].real
    return weights
