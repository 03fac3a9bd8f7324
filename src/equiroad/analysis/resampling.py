"""Samples at irregular times put onto a uniform grid.

Loggers stamp samples with their own clocks: a 105 Hz channel logged as steps of 9 and
10 ms, a CAN channel whose messages arrive when the bus lets them. Every estimator needs
uniform samples, so such a record is put onto a uniform grid at a rate the user names
(``--resample HZ``), never silently. A cubic spline through the samples (the samples
kept where they are, their times as stamped) is read on a grid ``k`` times finer than
the rate asked for, ``k`` the smallest whole number that takes it to the samples' own
mean rate at least, and that grid is decimated by ``k`` with an anti-aliasing polyphase
filter: no content above the new Nyquist frequency folds into the band.

Two kinds of record look alike and are not. A logger whose clock is read to the
millisecond stamps uniform samples with rounded times: the stamps scatter within a
fraction of a step around a straight line, and the samples are uniform on that line
(taking the stamps at their word put 2 % into a quarter car's residual at 500 Hz with
stamps rounded to 0.1 ms). A channel sampled when a bus lets it is irregular in truth.
Where every stamp lies within :data:`CLOCK_JITTER_SHARE` of a step of the least-squares
line through them, the samples are taken as uniform on that line; else at their stamps.

A gap longer than :data:`MAX_GAP_STEPS` median steps is a dropout, not jitter: it is
refused with its time, as no interpolation knows what the channel did there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "CLOCK_JITTER_SHARE",
    "MAX_GAP_STEPS",
    "Resampled",
    "clock_line",
    "rounded_clock",
    "uniform_from_irregular",
]

#: A step longer than this many median steps is a gap (a dropout).
MAX_GAP_STEPS = 5.0
#: Stamps all within this share of a step of a straight line are a clock's rounding.
CLOCK_JITTER_SHARE = 0.3


@dataclass(frozen=True)
class Resampled:
    """Columns on a uniform grid, and how they got there.

    Attributes
    ----------
    start_s : float
        The grid's first time (s).
    columns : dict
        Name -> values on the grid.
    clock_rate_hz : float or None
        Where the stamps were a clock's rounding of uniform samples, their rate (Hz);
        None where the samples were taken at their stamps.
    jitter_s : float
        The stamps' largest distance from the straight line through them (s).
    """

    start_s: float
    columns: dict[str, np.ndarray]
    clock_rate_hz: float | None
    jitter_s: float

    def describe(self, fs: float) -> str:
        """One line for the user.

        Parameters
        ----------
        fs : float
            The rate (Hz) the columns were put onto.
        """
        if self.clock_rate_hz is not None:
            return (f"time stamps within {self.jitter_s * 1e3:.3g} ms of a uniform "
                    f"{self.clock_rate_hz:.6g} Hz clock: read as uniform there, resampled "
                    f"to {fs:g} Hz")  # fmt: skip
        return (f"irregular time stamps (up to {self.jitter_s * 1e3:.3g} ms off a uniform "
                f"clock): interpolated at their times onto {fs:g} Hz")  # fmt: skip


def clock_line(time_s: np.ndarray) -> tuple[float, float, float] | None:
    """Where increasing stamps are a clock's rounding of uniform samples (every one within
    :data:`CLOCK_JITTER_SHARE` of a step of the least-squares line through them, no gap):
    the line's rate (Hz), its first time (s) and the stamps' largest distance from it
    (s); else None.

    Parameters
    ----------
    time_s : ndarray
        The stamps (s).
    """
    t = np.asarray(time_s, dtype=float)
    if t.size < 4:
        return None
    step = np.diff(t)
    median = float(np.median(step))
    if np.any(step <= 0) or median <= 0 or np.any(step > MAX_GAP_STEPS * median):
        return None
    index = np.arange(t.size, dtype=float)
    slope, intercept = np.polyfit(index, t, 1)
    jitter = float(np.max(np.abs(t - (intercept + slope * index))))
    if slope <= 0 or jitter > CLOCK_JITTER_SHARE * slope:
        return None
    return 1.0 / float(slope), float(intercept), jitter


def rounded_clock(time_s: np.ndarray) -> tuple[float, float, float] | None:
    """:func:`clock_line` where the stamps are a clock's *rounding* and nothing else: their
    steps take a few values a quantum apart (9 and 10 ms: 1 ms) and none is further from
    the line than 0.6 of that quantum (a rounding is at most half of it). A glitch or a
    drift is not rounding, and is left to ``--resample``. Read without resampling.

    Parameters
    ----------
    time_s : ndarray
        The stamps (s).
    """
    line = clock_line(time_s)
    if line is None:
        return None
    values = np.unique(np.round(np.diff(np.asarray(time_s, dtype=float)), 9))
    if values.size > 8:
        return None  # no quantum: stamps of their own times
    quantum = float(np.min(np.diff(values))) if values.size > 1 else float(values[0])
    return line if line[2] <= 0.6 * quantum else None


def uniform_from_irregular(
    time_s: np.ndarray, columns: dict[str, np.ndarray], fs: float, source: str = "time"
) -> Resampled:
    """Columns sampled at increasing, irregular times, on a uniform grid at ``fs``.

    Parameters
    ----------
    time_s : ndarray
        The samples' times (s), increasing.
    columns : dict
        Name -> values at those times.
    fs : float
        The grid's rate (Hz).
    source : str
        Where the times come from, for errors.

    Returns
    -------
    Resampled
        The grid's first time (s, the first sample's, on the clock's line where the
        stamps were a clock's rounding) and each column on the grid, from the first
        sample to the last.

    Raises
    ------
    InputError
        For times that do not increase, or a gap (a dropout), each with its time.
    """
    t = np.asarray(time_s, dtype=float)
    if t.size < 4:
        raise InputError(f"{source}: fewer than 4 samples to resample")
    step = np.diff(t)
    back = np.flatnonzero(step <= 0)
    if back.size:
        k = int(back[0])
        raise InputError(f"{source}: not increasing at t = {t[k + 1]:.6g} s (after {t[k]:.6g} s)")
    median = float(np.median(step))
    gap = np.flatnonzero(step > MAX_GAP_STEPS * median)
    if gap.size:
        k = int(gap[0])
        raise InputError(
            f"{source}: a gap of {step[k]:.4g} s from t = {t[k]:.6g} s ({step[k] / median:.3g} "
            f"median steps): a dropout, which no resampling fills; cut the record there"
        )  # fmt: skip
    index = np.arange(t.size, dtype=float)
    slope, intercept = np.polyfit(index, t, 1)
    jitter = float(np.max(np.abs(t - (intercept + slope * index))))
    clock = jitter <= CLOCK_JITTER_SHARE * slope
    if clock:
        t = intercept + slope * index
    mean_rate = (t.size - 1) / (t[-1] - t[0])
    # no finer grid where the rate asked for is near the samples' own (a logger's jitter):
    # the little above its Nyquist frequency is not worth the filter's ripple
    factor = max(1, math.ceil(mean_rate / fs - 0.1))
    fine = fs * factor
    n = math.floor((t[-1] - t[0]) * fine + 1e-9) + 1
    grid = t[0] + np.arange(n) / fine
    from scipy import signal
    from scipy.interpolate import CubicSpline

    out = {}
    for name, values in columns.items():
        on_grid = CubicSpline(t, np.asarray(values, dtype=float))(grid)
        if factor > 1:
            on_grid = signal.resample_poly(on_grid, 1, factor)
        out[name] = on_grid
    return Resampled(float(t[0]), out, 1.0 / slope if clock else None, jitter)
