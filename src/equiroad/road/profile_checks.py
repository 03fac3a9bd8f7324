"""Plausibility of a road profile over distance, with the cause named.

The time-domain excitation has its checks (:mod:`equiroad.methods.evidence.plausibility`); a
profile gets its own, because the mapping onto distance can make what time hid: a
section driven slowly squeezes seconds of estimate into centimetres, and a standing
start or end puts the first or last sample metres from the grid's end.

- **slope**: the rise over the IRI's 250 mm baselength above :data:`MAX_SLOPE` (a kerb
  of 15 cm is 0.6) is no road's;
- **range**: a profile reconstructed from accelerations has no hills (the low band is
  cut), so a peak to peak above :data:`MAX_RECONSTRUCTED_PTP_M` is no road's either.

Each problem names its distance, and a standstill within :data:`NEAR_STOP_M` of it as
the likely cause.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from equiroad.working_arrays import release, spans

__all__ = ["MAX_RECONSTRUCTED_PTP_M", "MAX_SLOPE", "NEAR_STOP_M", "profile_problems"]

#: The steepest slope over 250 mm (m/m) a road profile has.
MAX_SLOPE = 1.0
#: The largest peak to peak (m) of a reconstructed profile (as for the excitation).
MAX_RECONSTRUCTED_PTP_M = 0.5
#: A problem this close (m) to a standstill is put down to it.
NEAR_STOP_M = 20.0
_BASE_M = 0.25


def profile_problems(
    distance: np.ndarray,
    elevation: np.ndarray,
    stops: Sequence[tuple[float, float]] = (),
    reconstructed: bool = True,
) -> list[str]:
    """Why a profile is no road's, each with where and the likely cause; [] if none.

    Parameters
    ----------
    distance, elevation : ndarray
        The profile (m), distance uniform and increasing.
    stops : sequence of (start_m, end_m)
        Standstills along it.
    reconstructed : bool
        A profile from accelerations (its range is checked too; a surveyed profile
        has hills).

    Returns
    -------
    list of str
    """
    x = np.asarray(distance, dtype=float)
    z = np.asarray(elevation, dtype=float)
    if x.size < 3:
        return []
    # a block at a time (a survey's profile of hours is a working file), the whole
    # profile's answers: the first non-finite point, the first steepest slope, the range
    for a, b in _spans(z.size):
        bad = ~np.isfinite(z[a:b])
        if np.any(bad):
            k = a + int(np.argmax(bad))
            release(z)
            return [f"it is not finite from {x[k]:.6g} m{_near(x[k], stops)}"]
    out = []
    dx = float((x[-1] - x[0]) / (x.size - 1))
    k = max(1, round(_BASE_M / dx))
    if x.size > k:
        steepest, worst = -1.0, 0
        for a, b in _spans(z.size - k):
            slope = np.abs(z[a + k : b + k] - z[a:b]) / (k * dx)
            j = int(np.argmax(slope))
            if slope[j] > steepest:
                steepest, worst = float(slope[j]), a + j
            release(z)
        if steepest > MAX_SLOPE:
            where = float(x[worst])
            out.append(f"a slope of {steepest:.3g} m/m over {k * dx:.3g} m at "
                       f"{where:.6g} m (no road's above {MAX_SLOPE:g})"
                       f"{_near(where, stops)}")  # fmt: skip
    low = min(float(np.min(z[a:b])) for a, b in _spans(z.size))
    high = max(float(np.max(z[a:b])) for a, b in _spans(z.size))
    release(z)
    if reconstructed and high - low > MAX_RECONSTRUCTED_PTP_M:
        middle = float(np.median(z))  # a copy, only for a profile that fails
        largest, at = -1.0, 0
        for a, b in _spans(z.size):
            excursion = np.abs(z[a:b] - middle)
            j = int(np.argmax(excursion))
            if excursion[j] > largest:
                largest, at = float(excursion[j]), a + j
        release(z)
        where = float(x[at])
        out.append(f"peak to peak {high - low:.4g} m > {MAX_RECONSTRUCTED_PTP_M:g} m, the "
                   f"largest excursion at {where:.6g} m{_near(where, stops)}")  # fmt: skip
    return out


#: Points looked at a time.
_BLOCK = 1 << 20


def _spans(size: int):
    return spans(size, _BLOCK)


def _near(where: float, stops: Sequence[tuple[float, float]]) -> str:
    for start, end in stops:
        if start - NEAR_STOP_M <= where <= end + NEAR_STOP_M:
            return (f", {max(0.0, min(abs(where - start), abs(where - end))):.3g} m from the "
                    f"standstill at {start:.6g}-{end:.6g} m: the car stood or crawled there, "
                    f"and its estimate is no profile")  # fmt: skip
    return ""
