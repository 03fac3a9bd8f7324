"""Rational resampling with a polyphase FIR filter, a block of output at a time.

A uniformly sampled series at ``fs`` onto ``fs * up / down`` (``up`` and ``down``
coprime): zeros stuffed between the samples (``up``), an anti-aliasing low-pass, every
``down``-th point kept. Output ``m`` is

    y[m] = sum_i x[i] h[c + m down - i up]

over the samples ``i`` the filter reaches, the filter ``h`` (length ``2 c + 1``) centred
on the output's own time, ``m / (fs up / down)``, and zero beyond the record's ends.
The filter is ``scipy.signal.resample_poly``'s default (a Kaiser window, beta 5, cut-off
at the lower Nyquist frequency, ``10 * max(up, down)`` taps each side, gain ``up``), so
the numbers are ``resample_poly``'s to rounding.

``resample_poly`` holds the stuffed-and-filtered series and the input's padded copy, a
few copies of the record; here each output is its own sum in one compiled pass, so a
record of hours is resampled a block at a time, onto a working file
(:mod:`equiroad.working_arrays`), with the same numbers whatever the blocks.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from equiroad import working_arrays

__all__ = ["PolyphaseFilter", "polyphase_into", "resample_rational"]


@njit(cache=True, nogil=True)
def polyphase_into(x, x_first, h, up, down, centre, m_first, n_input, out):  # pragma: no cover
    """Outputs ``m_first, m_first + 1, ...`` of the polyphase resampling into ``out``
    (one each), from ``x``: the input's samples ``x_first, x_first + 1, ...`` (every
    sample an output reaches that lies in ``[0, n_input)``)."""
    taps = h.size
    for q in range(out.size):
        position = centre + (m_first + q) * down  # the output on the stuffed grid
        # the samples i with 0 <= position - i up < taps, inside the record
        first = max(0, -((taps - 1 - position) // up))
        last = min(n_input - 1, position // up)
        total = 0.0
        for i in range(first, last + 1):
            total += x[i - x_first] * h[position - i * up]
        out[q] = total


class PolyphaseFilter:
    """The filter of a rational resampling from ``fs`` to ``fs * up / down``.

    Parameters
    ----------
    up, down : int
        The ratio's terms (reduced here).

    Attributes
    ----------
    up, down : int
        The reduced ratio.
    taps : ndarray
        The filter (``resample_poly``'s default), times ``up``.
    centre : int
        Its middle tap.
    """

    def __init__(self, up: int, down: int) -> None:
        from scipy import signal

        g = math.gcd(int(up), int(down))
        self.up, self.down = int(up) // g, int(down) // g
        rate = max(self.up, self.down)
        if rate == 1:  # the same rate: the samples themselves
            self.centre, self.taps = 0, np.ones(1)
            return
        self.centre = 10 * rate
        self.taps = signal.firwin(2 * self.centre + 1, 1.0 / rate, window=("kaiser", 5.0))
        self.taps *= self.up

    def outputs(self, n_input: int) -> int:
        """How many samples ``n_input`` samples become: ``ceil(n_input up / down)``.

        Parameters
        ----------
        n_input : int
            The input's samples.
        """
        return -(-n_input * self.up // self.down)

    def inputs_for(self, m_first: int, m_stop: int, n_input: int) -> tuple[int, int]:
        """The input samples ``[first, stop)`` that outputs ``[m_first, m_stop)`` reach.

        Parameters
        ----------
        m_first, m_stop : int
            The outputs.
        n_input : int
            The input's samples.
        """
        low = self.centre + m_first * self.down - (self.taps.size - 1)
        high = self.centre + (m_stop - 1) * self.down
        first = max(0, -(-low // self.up))
        return first, max(first, min(n_input, high // self.up + 1))

    def into(self, read, n_input: int, out: np.ndarray, m_first: int = 0) -> None:
        """Outputs ``m_first ...`` (as many as ``out`` holds) into ``out``, the input
        read by ``read(first, stop)`` (its samples ``[first, stop)``).

        Parameters
        ----------
        read : callable
            The input's samples ``[first, stop)`` as an array.
        n_input : int
            The input's samples.
        out : ndarray
            Where the outputs go.
        m_first : int
            The first output.
        """
        first, stop = self.inputs_for(m_first, m_first + out.size, n_input)
        x = np.ascontiguousarray(read(first, stop), dtype=float)
        polyphase_into(x, first, self.taps, self.up, self.down, self.centre, m_first,
                       n_input, out)  # fmt: skip


def resample_rational(
    values: np.ndarray, up: int, down: int, block: int | None = None
) -> np.ndarray:
    """``values`` (uniform samples) resampled by ``up / down``: the numbers of
    ``scipy.signal.resample_poly(values, up, down)`` to rounding, a block of output at a
    time onto a working array when long (the input's pages given back as it goes).

    Parameters
    ----------
    values : ndarray
        The samples (a mapped array too).
    up, down : int
        The ratio.
    block : int, optional
        Outputs a pass (:data:`~equiroad.working_arrays.BLOCK_ROWS` by default): the
        same numbers whatever it is.
    """
    resampler = PolyphaseFilter(up, down)
    n = int(values.shape[0])
    size = resampler.outputs(n)
    out = working_arrays.table_for(size, 1)[:, 0]
    for a, b in working_arrays.spans(size, block or working_arrays.BLOCK_ROWS):
        resampler.into(lambda first, stop: values[first:stop], n, out[a:b], a)
        working_arrays.release(values, out)
    return out
