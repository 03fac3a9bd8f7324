"""International Roughness Index (Sayers 1986, World Bank Technical Paper 46; ASTM E1926).

The Golden Car (per unit sprung mass: k1 = 653, k2 = 63.3, c = 6.0 1/s^2 and 1/s,
mu = 0.15) runs over the profile at 80 km/h. Following the reference algorithm, the
profile is smoothed by a 250 mm moving average and differenced in one go: the slope
input is (y[i+k] - y[i]) / (k dx) with k = max(1, round(0.25 / dx)); the state
transition over one sample (dt = dx / V) is exact (matrix exponential); the car starts
with both masses on the average slope of the first 11 m and at rest; the IRI is the mean
rectified suspension slope |Z1 - Z3|, in m/km.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.linalg import expm

from equiroad.errors import InputError
from equiroad.working_arrays import first_where, spans

__all__ = [
    "BASE_LENGTH_M",
    "GAP_FACTOR",
    "INIT_LENGTH_M",
    "SPEED_M_S",
    "IriResult",
    "golden_car_transition",
    "international_roughness_index",
    "uniform_profile",
]

K1, K2, C, MU = 653.0, 63.3, 6.0, 0.15
SPEED_M_S = 80.0 / 3.6
BASE_LENGTH_M = 0.25
INIT_LENGTH_M = 11.0
#: A spacing step larger than this many times the median is a gap (an error).
GAP_FACTOR = 5.0


def golden_car_transition(dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discrete state transition ``ST`` and input vector ``PR`` for spacing ``dx``.

    Parameters
    ----------
    dx : float
        Profile spacing (m).
    """
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-K2, -C, K2, C],
            [0.0, 0.0, 0.0, 1.0],
            [K2 / MU, C / MU, -(K1 + K2) / MU, -C / MU],
        ]
    )
    b = np.array([0.0, 0.0, 0.0, K1 / MU])
    st = expm(a * dx / SPEED_M_S)
    pr = np.linalg.solve(a, (st - np.eye(4)) @ b)
    return st, pr


@njit(cache=True, nogil=True)
def _rectified_sums(st, pr, y, k, kdx, z, out, first, last, total):  # pragma: no cover
    """The running sum of the rectified slope |Z1 - Z3| into ``out[first:last]`` from
    ``total`` (returned), the slope input ``(y[i + k] - y[i]) / kdx`` made as it goes
    and the car's state ``z`` carried in place: a block at a time, numpy's sequential
    cumulative sum's numbers."""
    z1, z2, z3, z4 = z[0], z[1], z[2], z[3]
    for i in range(first, last):
        s = (y[i + k] - y[i]) / kdx
        n1 = st[0, 0] * z1 + st[0, 1] * z2 + st[0, 2] * z3 + st[0, 3] * z4 + pr[0] * s
        n2 = st[1, 0] * z1 + st[1, 1] * z2 + st[1, 2] * z3 + st[1, 3] * z4 + pr[1] * s
        n3 = st[2, 0] * z1 + st[2, 1] * z2 + st[2, 2] * z3 + st[2, 3] * z4 + pr[2] * s
        n4 = st[3, 0] * z1 + st[3, 1] * z2 + st[3, 2] * z3 + st[3, 3] * z4 + pr[3] * s
        z1, z2, z3, z4 = n1, n2, n3, n4
        total += abs(z1 - z3)
        out[i] = total
    z[0], z[1], z[2], z[3] = z1, z2, z3, z4
    return total


#: Points of a profile looked at a time.
_BLOCK = 1 << 20


def _spans(size: int):
    return spans(size, _BLOCK)


def _first(size: int, wrong, *mapped: np.ndarray) -> int | None:
    """The first index where the block mask ``wrong(start, stop)`` holds, or None; the
    pages of the ``mapped`` arrays it reads given back after each block."""
    return first_where(size, wrong, _BLOCK, mapped)


@dataclass(frozen=True)
class IriResult:
    """IRI of a profile: overall, per segment and cumulative (m/km).

    Attributes
    ----------
    iri : float
        IRI over the whole profile (m/km).
    segments : list of dict
        ``start_m``, ``end_m``, ``iri`` (m/km) per segment.
    distance : ndarray
        Distance (m) of the cumulative IRI.
    cumulative : ndarray
        IRI (m/km) from the start to each distance.
    spacing_m : float
        Spacing (m) the IRI was computed at.
    resampled : bool
        True when the profile was resampled onto a uniform spacing.
    """

    iri: float
    segments: list[dict]
    distance: np.ndarray = field(repr=False)
    cumulative: np.ndarray = field(repr=False)
    spacing_m: float = 0.0
    resampled: bool = False

    def summary(self) -> dict:
        """JSON shape: ``iri`` and ``segments`` (list of {start_m, end_m, iri})."""
        return {
            "iri": self.iri,
            "segments": self.segments,
            "spacing_m": self.spacing_m,
            "resampled": self.resampled,
        }


def uniform_profile(
    distance: np.ndarray, elevation: np.ndarray, source: str = "profile"
) -> tuple[np.ndarray, np.ndarray, bool]:
    """Check a profile; resample irregular spacing onto the median spacing (warning).

    Parameters
    ----------
    distance : ndarray
        Distance (m).
    elevation : ndarray
        Elevation (m).
    source : str
        What the data is, for messages.

    Raises
    ------
    InputError
        For NaN or inf, distance not increasing, or a gap (a step more than 5 times the
        median spacing), naming the position.
    """
    x = np.asarray(distance, dtype=float)
    y = np.asarray(elevation, dtype=float)
    if x.size < 4:
        raise InputError(f"{source}: {x.size} points, at least 4 are needed")
    # each check a block at a time (a survey's profile of hours is a working file)
    for name, values in (("distance", x), ("elevation", y)):
        i = _first(values.size, lambda a, b, v=values: ~np.isfinite(v[a:b]), values)
        if i is not None:
            where = f"distance {x[i]:g} m" if np.isfinite(x[i]) else "distance unknown"
            raise InputError(f"{source}: {name} is {values[i]} at point {i} ({where})")
    i = _first(x.size - 1, lambda a, b: np.diff(x[a : b + 1]) <= 0, x)
    if i is not None:
        raise InputError(f"{source}: distance not increasing at {x[i + 1]:g} m (after {x[i]:g} m)")
    from equiroad.analysis.time_steps import median_step

    median = median_step(x)  # np.median(np.diff(x)), without the steps' series
    i = _first(x.size - 1, lambda a, b: np.diff(x[a : b + 1]) > GAP_FACTOR * median, x)
    if i is not None:
        raise InputError(
            f"{source}: gap of {x[i + 1] - x[i]:g} m between {x[i]:g} m and {x[i + 1]:g} m "
            f"(usual spacing {median:g} m)"
        )
    tolerance = 1e-6 * median + 1e-9
    uniform = _first(x.size - 1, lambda a, b: np.abs(np.diff(x[a : b + 1]) - median) > tolerance, x)
    if uniform is None:
        return x, y, False
    step = np.diff(x)
    warnings.warn(
        f"{source}: irregular spacing ({step.min():g}-{step.max():g} m); resampled linearly "
        f"onto {median:g} m",
        stacklevel=2,
    )
    grid = x[0] + np.arange(int(np.floor((x[-1] - x[0]) / median + 1e-9)) + 1) * median
    return grid, np.interp(grid, x, y), True


def international_roughness_index(
    distance: np.ndarray,
    elevation: np.ndarray,
    segment_m: float | None = None,
    source: str = "profile",
) -> IriResult:
    """IRI (m/km) of a longitudinal profile.

    Parameters
    ----------
    distance, elevation : array_like
        Profile (m, m). Irregular spacing is resampled with a warning.
    segment_m : float, optional
        Segment length (m) for per-segment values (the car runs on continuously).
    source : str
        Name used in messages.

    Returns
    -------
    IriResult
        ``cumulative[i]`` is the IRI from the start to ``distance[i]``, the end of the
        i-th slope baselength.
    """
    x, y, resampled = uniform_profile(distance, elevation, source)
    dx = float((x[-1] - x[0]) / (x.size - 1))
    k = max(1, round(BASE_LENGTH_M / dx))
    if x.size <= k:
        raise InputError(f"{source}: shorter than the 250 mm slope baselength")
    init = min(round(INIT_LENGTH_M / dx), x.size - 1)
    s0 = (y[init] - y[0]) / (x[init] - x[0])
    st, pr = golden_car_transition(dx)
    # the rectified slope's running sum, then the cumulative IRI in its place: one
    # profile-length series (a working file for a long one), made a block at a time
    from equiroad.working_arrays import release, table_for

    count = x.size - k
    sums = table_for(count, 1)[:, 0]
    state, total = np.array([s0, 0.0, s0, 0.0]), 0.0
    for a, b in _spans(count):
        total = _rectified_sums(st, pr, y, k, float(k * dx), state, sums, a, b, total)
        release(y, sums)
    ends = x[k:]
    segments = []
    if segment_m is not None:
        if not (np.isfinite(segment_m) and segment_m > 0):
            raise InputError(f"must be a positive length in m, got {segment_m!r}", "segment_m")
        # one cumulative sum and the segments' edges by bisection: linear in the
        # segments (a mask per segment was 41x the whole profile's IRI on 100 km)

        def before(j: int) -> float:  # the sum of the first j rectified slopes
            return float(sums[j - 1]) if j else 0.0

        pieces = max(1, math.ceil((x[-1] - x[0]) / segment_m - 1e-9))
        starts = x[0] + segment_m * np.arange(pieces)
        first = np.searchsorted(ends, starts + 1e-9, side="right")
        last = np.searchsorted(ends, starts + segment_m + 1e-9, side="right")
        release(x)  # the bisections touch every page of a long profile's distance
        for count_done, (start, i, j) in enumerate(zip(starts, first.tolist(), last.tolist(),
                                                       strict=True)):  # fmt: skip
            if count_done % 1024 == 1023:
                release(sums)  # the sums read at the segments' edges, pages and all
            if j > i:
                mean = (before(j) - before(i)) / (j - i)
                segments.append({"start_m": float(start),
                                 "end_m": float(min(start + segment_m, x[-1])),
                                 "iri": float(mean * 1e3)})  # fmt: skip
        release(sums, x)
    cumulative = sums  # numpy's np.cumsum(r) / np.arange(1, r.size + 1) * 1e3, in place
    for a, b in _spans(count):
        cumulative[a:b] = cumulative[a:b] / np.arange(a + 1, b + 1) * 1e3
        release(cumulative)
    return IriResult(float(cumulative[-1]), segments, ends, cumulative, dx, resampled)
