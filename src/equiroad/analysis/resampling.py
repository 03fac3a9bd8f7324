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

from equiroad import working_arrays
from equiroad.analysis.time_steps import first_step, median_step, steps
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
    median = median_step(t)
    wrong = first_step(t, lambda step: (step <= 0) | (step > MAX_GAP_STEPS * median))
    if median <= 0 or wrong is not None:
        return None
    slope, intercept, jitter = _line(t)
    if slope <= 0 or jitter > CLOCK_JITTER_SHARE * slope:
        return None
    return 1.0 / slope, intercept, jitter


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
    values = np.zeros(0)
    for step in steps(np.asarray(time_s, dtype=float)):
        values = np.union1d(values, np.unique(np.round(step, 9)))
        if values.size > 8:
            return None  # no quantum: stamps of their own times
    quantum = float(np.min(np.diff(values))) if values.size > 1 else float(values[0])
    return line if line[2] <= 0.6 * quantum else None


def _blocks(size: int):
    """The items ``[0, size)`` a block of :data:`~equiroad.working_arrays.BLOCK_ROWS` at
    a time (read as it is called: tests make the blocks small)."""
    return working_arrays.spans(size, working_arrays.BLOCK_ROWS)


def _line(t: np.ndarray) -> tuple[float, float, float]:
    """The least-squares line ``intercept + slope * k`` through the stamps ``t[k]``
    (``np.polyfit(k, t, 1)`` to rounding, from sums about the means a block at a time)
    and the stamps' largest distance from it (s): ``(slope, intercept, jitter)``."""
    n = t.size
    blocks = list(_blocks(n))
    mean_t = sum(float(np.sum(t[a:b])) for a, b in blocks) / n
    mean_k = 0.5 * (n - 1)
    spread = n * (n * n - 1.0) / 12.0  # sum of (k - mean_k)^2
    moment = 0.0
    for a, b in blocks:
        moment += float(np.dot(np.arange(a, b) - mean_k, t[a:b] - mean_t))
        working_arrays.release(t)
    slope = moment / spread
    intercept = mean_t - slope * mean_k
    jitter = 0.0
    for a, b in blocks:
        jitter = max(jitter, float(np.max(np.abs(t[a:b] - (intercept + slope * np.arange(a, b))))))
        working_arrays.release(t)
    return slope, intercept, jitter


def uniform_from_irregular(
    time_s: np.ndarray, columns: dict[str, np.ndarray], fs: float, source: str = "time"
) -> Resampled:
    """Columns sampled at increasing, irregular times, on a uniform grid at ``fs``.

    Every pass goes a block at a time, and every record-length series is a working
    array (:mod:`equiroad.working_arrays`): the not-a-knot spline's slopes solved and
    read onto the grid in compiled passes (:mod:`equiroad.analysis.spline_kernels`,
    scipy's ``CubicSpline`` to rounding), the finer grid decimated by
    :func:`~equiroad.analysis.polyphase.resample_rational` (``resample_poly``'s numbers).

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
    n = t.size
    if n < 4:
        raise InputError(f"{source}: fewer than 4 samples to resample")
    k = first_step(t, lambda step: step <= 0)
    if k is not None:
        raise InputError(f"{source}: not increasing at t = {t[k + 1]:.6g} s (after {t[k]:.6g} s)")
    median = median_step(t)
    k = first_step(t, lambda step: step > MAX_GAP_STEPS * median)
    if k is not None:
        step = float(t[k + 1] - t[k])
        raise InputError(
            f"{source}: a gap of {step:.4g} s from t = {t[k]:.6g} s ({step / median:.3g} "
            f"median steps): a dropout, which no resampling fills; cut the record there"
        )  # fmt: skip
    slope, intercept, jitter = _line(t)
    clock = jitter <= CLOCK_JITTER_SHARE * slope
    # the knots from the grid's origin (a clock's line: uniform there)
    origin = intercept if clock else float(t[0])
    knots = working_arrays.table_for(n, 1)[:, 0]
    for a, b in _blocks(n):
        knots[a:b] = slope * np.arange(a, b) if clock else t[a:b] - origin
        working_arrays.release(t, knots)
    span = float(knots[-1] - knots[0])
    mean_rate = (n - 1) / span
    # no finer grid where the rate asked for is near the samples' own (a logger's jitter):
    # the little above its Nyquist frequency is not worth the filter's ripple
    factor = max(1, math.ceil(mean_rate / fs - 0.1))
    fine = fs * factor
    size = math.floor(span * fine + 1e-9) + 1
    out = {name: _on_grid(knots, np.asarray(values, dtype=float), fine, size, factor)
           for name, values in columns.items()}  # fmt: skip
    return Resampled(origin, out, 1.0 / slope if clock else None, jitter)


def _on_grid(knots: np.ndarray, y: np.ndarray, fine: float, size: int, factor: int) -> np.ndarray:
    """The spline through ``(knots, y)`` at ``k / fine`` for ``k < size``, decimated by
    ``factor`` (a block at a time, onto working arrays)."""
    import functools

    from equiroad.analysis.polyphase import resample_rational
    from equiroad.analysis.spline_kernels import evaluate_on_grid, not_a_knot_slopes

    upper = working_arrays.table_for(knots.size, 1)[:, 0]
    slopes = working_arrays.table_for(knots.size, 1)[:, 0]
    give_back = functools.partial(working_arrays.release, knots, y, upper, slopes)
    not_a_knot_slopes(knots, y, upper, slopes, working_arrays.BLOCK_ROWS, give_back)
    del upper
    grid = working_arrays.table_for(size, 1)[:, 0]
    for a, b in _blocks(size):
        evaluate_on_grid(knots, y, slopes, 1.0 / fine, a, grid[a:b])
        working_arrays.release(knots, y, slopes, grid)
    return resample_rational(grid, 1, factor) if factor > 1 else grid
