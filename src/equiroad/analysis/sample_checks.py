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

__all__ = ["CLIP_RUNS", "CLIP_SHARE", "MIN_HELD_S", "MIN_HELD_SAMPLES", "BadSamples",
           "bad_samples"]  # fmt: skip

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
    is read as it goes).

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
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return BadSamples(False, [], [])
    longest = max(MIN_HELD_SAMPLES, int(np.ceil(MIN_HELD_S * fs)))
    high, low = float(np.max(x)), float(np.min(x))
    if high == low:
        return BadSamples(True, [("held", start_s, start_s + (x.size - 1) / fs, float(x[0]))], [])
    runs = np.empty((_MAX_RUNS, 2), dtype=np.int64)
    found, on_extreme, extreme_runs = _runs(x, longest, high, low, runs)
    held = []
    for first, length in runs[: min(found, _MAX_RUNS)].tolist():
        value = float(x[first])
        kind = "zeros" if value == 0.0 else "clipped" if value in (high, low) else "held"
        held.append((kind, float(start_s + first / fs),
                     float(start_s + (first + length - 1) / fs), value))  # fmt: skip
    clipped = []
    for k, extreme in enumerate((high, low)):
        count, count_runs = int(on_extreme[k]), int(extreme_runs[k])
        if count >= max(CLIP_SHARE * x.size, 2 * CLIP_RUNS) and count_runs >= CLIP_RUNS:
            clipped.append((extreme, count))
    return BadSamples(False, held, clipped)


#: Long runs kept at most (their count is still known: the lines say the first ones).
_MAX_RUNS = 10_000


@njit(cache=True, nogil=True)
def _runs(x, longest, high, low, runs):  # pragma: no cover - compiled
    """The runs of one value at least ``longest`` long (first sample, length) into
    ``runs``; how many samples sit on the largest and the smallest value, and in how many
    runs of two or more. Returns (long runs found, on_extreme, extreme_runs)."""
    found = 0
    on_extreme = np.zeros(2, dtype=np.int64)
    extreme_runs = np.zeros(2, dtype=np.int64)
    first = 0
    n = x.size
    for i in range(1, n + 1):
        if i < n and x[i] == x[first]:
            continue
        length = i - first
        value = x[first]
        if length >= longest:
            if found < runs.shape[0]:
                runs[found, 0] = first
                runs[found, 1] = length
            found += 1
        for k in range(2):
            if value == (high if k == 0 else low):
                on_extreme[k] += length
                if length >= 2:
                    extreme_runs[k] += 1
        first = i
    return found, on_extreme, extreme_runs
