"""Samples no sensor measured: a dropout of zeros, a held value, a clipped range, a
dead channel.

A measured acceleration is never exactly the same number many samples in a row: its
noise moves the last digits. A run of identical samples is a logger's doing: zeros where
the channel dropped out, the last value held over a gap, or the sensor's or the
amplifier's limit (a clipped signal sits on its extremes in many short plateaus). Each
is reported with its times, so that the user can cut or repair the record; none is a
road's.

- a **held run**: at least :data:`MIN_HELD_S` seconds and :data:`MIN_HELD_SAMPLES`
  samples of one value; at 0 a dropout, at the channel's extreme a clip, else a held
  value;
- **clipping**: the channel's largest (or smallest) value taken by at least
  :data:`CLIP_SHARE` of its samples in :data:`CLIP_RUNS` separate runs of two or more;
- a **dead channel**: one value all along.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["CLIP_RUNS", "CLIP_SHARE", "MIN_HELD_S", "MIN_HELD_SAMPLES", "BadSampleScan",
           "BadSamples", "bad_samples"]  # fmt: skip

#: A run of one value this long (s) and this many samples is no measurement.
MIN_HELD_S = 0.1
MIN_HELD_SAMPLES = 10
#: Clipping: the extreme taken by this share of the samples, in this many runs.
CLIP_SHARE = 1e-3
CLIP_RUNS = 3


@dataclass(frozen=True)
class BadSamples:
    """What in a channel no sensor measured.

    Attributes
    ----------
    dead : bool
        One value all along.
    held : list of (kind, start_s, end_s, value)
        Runs of one value: ``kind`` is ``"zeros"`` (a dropout), ``"clipped"`` (at the
        channel's extreme) or ``"held"``.
    clipped : list of (value, samples)
        An extreme the channel sits on (a sensor's or an amplifier's limit), and how many
        samples take it.
    """

    dead: bool
    held: list[tuple[str, float, float, float]]
    clipped: list[tuple[float, int]]

    @property
    def found(self) -> bool:
        """Whether anything was found."""
        return self.dead or bool(self.held) or bool(self.clipped)

    def lines(self, name: str, unit: str = "m/s^2") -> list[str]:
        """One line per finding, with its times, for the user.

        Parameters
        ----------
        name : str
            The channel, for the lines.
        unit : str
            The values' unit.
        """
        if self.dead:
            value = self.held[0][3] if self.held else float("nan")
            return [f"{name}: one value ({value:.6g} {unit}) all along: a dead channel"]
        out = []
        for value, count in self.clipped:
            out.append(f"{name}: clipped at {value:+.6g} {unit} ({count} samples on it): "
                       f"a sensor's limit; the road there is not measured")  # fmt: skip
        kinds = {"zeros": "held at 0 (a dropout)", "clipped": "held at the channel's extreme",
                 "held": "holding one value (a logger's gap)"}  # fmt: skip
        for kind in ("zeros", "held", "clipped"):
            runs = [r for r in self.held if r[0] == kind]
            if runs:
                total = sum(b - a for _, a, b, _ in runs)
                first = ", ".join(f"{a:.6g}-{b:.6g} s" for _, a, b, _ in runs[:3])
                more = f" and {len(runs) - 3} more" if len(runs) > 3 else ""
                out.append(f"{name}: {len(runs)} stretch{'es' if len(runs) > 1 else ''} "
                           f"{kinds[kind]}, {total:.3g} s in all: {first}{more}")  # fmt: skip
        return out


def bad_samples(values: np.ndarray, fs: float, start_s: float = 0.0) -> BadSamples:
    """Find the samples of a channel that no sensor measured (module notes).

    One compiled pass over the channel, with no temporary of its length (a mapped series
    is read a block at a time, its pages given back); :class:`BadSampleScan` takes a
    channel a block at a time.

    Parameters
    ----------
    values : ndarray
        The channel.
    fs : float
        Its sample rate (Hz).
    start_s : float
        The time of its first sample (s), for the times reported.

    Returns
    -------
    BadSamples
    """
    from equiroad import working_arrays

    scan = BadSampleScan(fs, start_s)
    size = int(np.shape(values)[0])
    for a, b in working_arrays.spans(size, working_arrays.BLOCK_ROWS):  # pages given back
        scan.add(values[a:b])
        working_arrays.release(values)
    return scan.result()


#: Long runs kept at most (their count is still known: the lines say the first ones).
_MAX_RUNS = 10_000

# the scan's integer state: long runs found, the open run's first sample, samples seen,
# samples on the largest and on the smallest value so far, their runs of two or more,
# whether a NaN was seen
_FOUND, _FIRST, _SEEN, _ON_HIGH, _ON_LOW, _RUNS_HIGH, _RUNS_LOW, _NAN = range(8)
# its float state: the open run's value, the largest and the smallest value so far
_VALUE, _HIGH, _LOW = range(3)


class BadSampleScan:
    """:func:`bad_samples` of a channel read a block at a time: the runs of one value
    carried over the blocks' edges, the extremes and the samples on them counted as
    they change, so that one pass finds what the whole channel at once does.

    Parameters
    ----------
    fs : float
        The channel's sample rate (Hz).
    start_s : float
        The time of its first sample (s), for the times reported.
    """

    def __init__(self, fs: float, start_s: float = 0.0) -> None:
        self.fs = float(fs)
        self.start_s = float(start_s)
        self._longest = max(MIN_HELD_SAMPLES, int(np.ceil(MIN_HELD_S * fs)))
        self._ints = np.zeros(8, dtype=np.int64)
        self._floats = np.array([np.nan, -np.inf, np.inf])
        self._runs = np.empty((_MAX_RUNS, 2), dtype=np.int64)
        self._values = np.empty(_MAX_RUNS)

    def add(self, values: np.ndarray) -> None:
        """Scan the channel's next samples.

        Parameters
        ----------
        values : ndarray
            The samples after those added so far.
        """
        x = np.asarray(values, dtype=float)
        _scan(x, self._longest, self._ints, self._floats, self._runs, self._values)

    def result(self) -> BadSamples:
        """What the samples added so far hold (the last run closed at their end)."""
        ints = self._ints.copy()
        floats = self._floats.copy()
        n = int(ints[_SEEN])
        if n == 0:
            return BadSamples(False, [], [])
        _close(ints[_FIRST], n - ints[_FIRST], floats[_VALUE], self._longest, ints, floats,
               self._runs, self._values)  # fmt: skip
        # np.max's extremes: a NaN anywhere makes them NaN (no clip, no dead channel)
        high, low = (np.nan, np.nan) if ints[_NAN] else (float(floats[_HIGH]), float(floats[_LOW]))
        start, fs = self.start_s, self.fs
        if high == low:
            return BadSamples(True, [("held", start, start + (n - 1) / fs, float(high))], [])
        held = []
        found = min(int(ints[_FOUND]), _MAX_RUNS)
        for (first, length), value in zip(self._runs[:found].tolist(),
                                          self._values[:found].tolist(), strict=True):  # fmt: skip
            kind = "zeros" if value == 0.0 else "clipped" if value in (high, low) else "held"
            held.append((kind, float(start + first / fs),
                         float(start + (first + length - 1) / fs), value))  # fmt: skip
        clipped = []
        if not ints[_NAN]:
            for extreme, count, count_runs in ((high, ints[_ON_HIGH], ints[_RUNS_HIGH]),
                                               (low, ints[_ON_LOW], ints[_RUNS_LOW])):  # fmt: skip
                if count >= max(CLIP_SHARE * n, 2 * CLIP_RUNS) and count_runs >= CLIP_RUNS:
                    clipped.append((extreme, int(count)))
        return BadSamples(False, held, clipped)


@njit(cache=True, nogil=True)
def _close(first, length, value, longest, ints, floats, runs, values):  # pragma: no cover
    """A run of ``value`` from sample ``first`` closed: kept if long, counted on the
    extremes (a new extreme restarts its counts)."""
    if length >= longest:
        found = ints[_FOUND]
        if found < runs.shape[0]:
            runs[found, 0] = first
            runs[found, 1] = length
            values[found] = value
        ints[_FOUND] = found + 1
    if value != value:
        ints[_NAN] = 1
        return
    several = 1 if length >= 2 else 0
    _count_on_extreme(value, length, several, 1.0, floats, _HIGH, ints, _ON_HIGH, _RUNS_HIGH)
    _count_on_extreme(value, length, several, -1.0, floats, _LOW, ints, _ON_LOW, _RUNS_LOW)


@njit(cache=True, nogil=True, inline="always")
def _count_on_extreme(value, length, several, sign, floats, extreme, ints, on,
                      runs):  # pragma: no cover  # fmt: skip
    """A run of ``value`` counted on the largest (``sign`` 1) or smallest (-1) value so
    far: a new extreme restarts the counts."""
    if sign * value > sign * floats[extreme]:
        floats[extreme] = value
        ints[on] = length
        ints[runs] = several
    elif value == floats[extreme]:
        ints[on] += length
        ints[runs] += several


@njit(cache=True, nogil=True)
def _scan(x, longest, ints, floats, runs, values):  # pragma: no cover - compiled
    """The runs of one value in the next samples ``x``, the open run carried in the
    state (module constants) from the samples before and left open at the end."""
    seen = ints[_SEEN]
    first = ints[_FIRST]
    value = floats[_VALUE]
    for i in range(x.size):
        v = x[i]
        k = seen + i
        if k > 0:
            if v == value:
                continue
            _close(first, k - first, value, longest, ints, floats, runs, values)
        first = k
        value = v
    ints[_SEEN] = seen + x.size
    ints[_FIRST] = first
    floats[_VALUE] = value
