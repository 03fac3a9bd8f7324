"""The body's transmissibility from the wheel, a_M / a_m = (c s + k2) / (s^2 + c s + k2)
per unit sprung mass, and its filter over a record of any length.

The filter is the continuous response applied in frequency (exact for a band-limited
record: a first-order hold's own error at 100 Hz put k2 2.5 % and c 4.9 % off). A record
of up to half of :data:`MAX_GRID` samples is filtered in one transform, zero-padded to
twice its length. A longer one by overlap-save, a half-grid of outputs per FFT, so that
memory does not grow with the record: the impulse response on the grid is two-sided
(the band limit rings before the damper's step at lag 0, falling as 1/lag), and is cut
a quarter grid each side. What the cut leaves out: the body's mode after 2^18 samples
(65.5 s at 4 kHz: e^-33 of it at c = 1 /s, the mode decaying at c/2) and the ringing's
1/lag tail beyond (c dt / (pi lag) a tap, weighing the record's content towards the
Nyquist frequency). The grid's size is memory: 2^21 held 148 MB more at 1 h than 2^20.
Either way a record read whole or in blocks gives the same numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

import numpy as np

__all__ = ["MAX_GRID", "TransmissibilityFilter", "grid_size", "transmissibility", "transmitted"]

#: The largest FFT grid (samples): a half-grid of outputs per transform.
MAX_GRID = 1 << 20


def transmissibility(f: np.ndarray, k2: float, c: float) -> np.ndarray:
    """a_M / a_m = (c s + k2) / (s^2 + c s + k2) per unit sprung mass, at ``f`` (Hz).

    Parameters
    ----------
    f : ndarray
        Frequencies (Hz).
    k2, c : float
        Suspension stiffness and damping per unit sprung mass (1/s^2, 1/s).
    """
    s = 2j * np.pi * np.asarray(f, dtype=float)
    return (c * s + k2) / (s**2 + c * s + k2)


def grid_size(n: int) -> int:
    """The FFT grid for a record of ``n`` samples: twice it or more (a power of two, the
    whole record in one transform), at most :data:`MAX_GRID`.

    Parameters
    ----------
    n : int
        The record's samples.
    """
    return int(min(MAX_GRID, 1 << int(np.ceil(np.log2(max(2 * n, 4))))))


class TransmissibilityFilter:
    """The transmissibility of several (k2, c) applied to one wheel acceleration, a
    half-grid of outputs at a time (one forward FFT of the wheel for all of them).

    Parameters
    ----------
    read : callable
        ``read(a, b)``: samples ``[a, b)`` of the wheel's acceleration (m/s^2).
    n : int
        The record's samples.
    fs : float
        Sample rate (Hz).
    """

    def __init__(self, read: Callable[[int, int], np.ndarray], n: int, fs: float) -> None:
        self._read, self.n, self.fs = read, n, fs
        self.grid = grid_size(n)
        self.whole = n <= self.grid // 2  # one transform, the response uncut
        self.lag = 0 if self.whole else self.grid // 4  # taps each side
        self.block = n if self.whole else self.grid // 2  # outputs per transform

    def _spectrum(self, k2: float, c: float) -> np.ndarray:
        from scipy import fft

        grid = self.grid
        response = transmissibility(fft.rfftfreq(grid, 1.0 / self.fs), k2, c)
        if self.whole:
            return response
        taps = fft.irfft(response, grid)
        taps[self.lag : grid - self.lag] = 0.0  # a quarter grid each side of lag 0
        return fft.rfft(taps)

    def blocks(self, parameters: Sequence[tuple[float, float]]) -> Iterator[tuple[int, list]]:
        """``(first sample, [the body's acceleration for each (k2, c)])`` block by block.

        Parameters
        ----------
        parameters : sequence of (float, float)
            The (k2, c) pairs (1/s^2, 1/s).
        """
        from scipy import fft

        spectra = [self._spectrum(k2, c) for k2, c in parameters]
        window = np.empty(self.grid)
        for start in range(0, self.n, self.block):
            first = start - self.lag  # the window's first sample in the record
            window[:] = 0.0
            lo, hi = max(first, 0), min(first + self.grid, self.n)
            window[lo - first : hi - first] = self._read(lo, hi)
            wheel = fft.rfft(window)
            count = min(self.block, self.n - start)
            # each output copied out of its transform's grid (twice its size)
            yield start, [fft.irfft(wheel * s, self.grid)[self.lag : self.lag + count].copy()
                          for s in spectra]  # fmt: skip


def transmitted(wheel: np.ndarray, fs: float, k2: float, c: float) -> np.ndarray:
    """The body's acceleration (m/s^2) a wheel acceleration gives through the
    transmissibility of k2 and c (per unit sprung mass), from rest.

    Parameters
    ----------
    wheel : ndarray
        The wheel's acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    k2, c : float
        Suspension stiffness and damping per unit sprung mass (1/s^2, 1/s).
    """
    wheel = np.asarray(wheel, dtype=float)
    out = np.empty(wheel.size)
    pipe = TransmissibilityFilter(lambda a, b: wheel[a:b], wheel.size, fs)
    for start, (body,) in pipe.blocks([(k2, c)]):
        out[start : start + body.size] = body
    return out
