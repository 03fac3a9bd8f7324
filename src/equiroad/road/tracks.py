"""The rear axle checked against the front: on one track the rear wheel rolls over the
front wheel's road one wheelbase later, so over distance the rear profile is the front
one shifted by the wheelbase. Their agreement, and the shift that fits best, judge a
four-wheel reconstruction (and its models and wheelbase) without a true road.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from equiroad.errors import InputError
from equiroad.road.speed import RoadProfile

__all__ = ["AGREEMENT_BAND", "axle_agreement"]

#: Wavenumbers (cycles/m) the agreement is judged in: the ISO 8608 band a profile of a
#: few hundred metres resolves, up to where tyres envelop.
AGREEMENT_BAND = (0.05, 2.0)
#: How far (m) around the wheelbase the best shift is searched.
_SEARCH_M = 1.0


def axle_agreement(front: RoadProfile, rear: RoadProfile, wheelbase_m: float) -> dict:
    """How well the rear profile repeats the front one a wheelbase later.

    Both profiles are band-passed to :data:`AGREEMENT_BAND` (zero-phase), the rear is
    read ``wheelbase_m`` further on, and over their overlap (standstills left out) the
    correlation and the RMS difference are computed; the shift with the highest
    correlation within ±1 m of the wheelbase is reported too.

    Parameters
    ----------
    front, rear : RoadProfile
        One track's front and rear profiles, mapped with the same (front axle's)
        distance.
    wheelbase_m : float
        The wheelbase (m).

    Returns
    -------
    dict
        ``correlation``, ``rms_difference_m``, ``rms_front_m``, ``relative_difference``
        (RMS difference over the front's RMS), ``best_shift_m`` and its
        ``best_correlation``, ``band_cycles_per_m``.
    """
    if not (np.isfinite(wheelbase_m) and wheelbase_m > 0):
        raise InputError(f"must be a positive length in m, got {wheelbase_m!r}", "wheelbase")
    spacing = front.spacing_m
    if abs(rear.spacing_m - spacing) > 1e-12:
        raise InputError("the front and rear profiles have different spacings")
    n = min(front.distance.size, rear.distance.size)
    shift = round(wheelbase_m / spacing)
    search = round(_SEARCH_M / spacing)
    if n - shift - search < 64:
        raise InputError(f"the profiles ({n * spacing:.3g} m) are too short for a "
                         f"{wheelbase_m:g} m wheelbase")  # fmt: skip
    sos = signal.butter(4, AGREEMENT_BAND, btype="bandpass", fs=1.0 / spacing, output="sos")
    f = signal.sosfiltfilt(sos, front.elevation[:n])
    r = signal.sosfiltfilt(sos, rear.elevation[:n])
    valid = np.ones(n, dtype=bool)
    for stop in (*front.standstills, *rear.standstills):
        valid &= ~((front.distance[:n] > stop.start_m - 5.0) &
                   (front.distance[:n] < stop.end_m + 5.0 + wheelbase_m))  # fmt: skip
    edge = round(10.0 / spacing)  # the band-pass's end transients
    valid[:edge] = valid[n - edge - shift - search :] = False

    def compare(lag: int) -> tuple[float, float]:
        a, b = f[: n - lag], r[lag:n]
        keep = valid[: n - lag]
        return float(np.corrcoef(a[keep], b[keep])[0, 1]), float(
            np.sqrt(np.mean((b[keep] - a[keep]) ** 2)))  # fmt: skip

    correlation, difference = compare(shift)
    lags = range(max(0, shift - search), shift + search + 1)
    scores = [compare(lag)[0] for lag in lags]
    best = int(np.argmax(scores))
    rms_front = float(np.sqrt(np.mean(f[: n - shift][valid[: n - shift]] ** 2)))
    return {
        "correlation": correlation,
        "rms_difference_m": difference,
        "rms_front_m": rms_front,
        "relative_difference": difference / rms_front if rms_front > 0 else None,
        "best_shift_m": lags[best] * spacing,
        "best_correlation": scores[best],
        "wheelbase_m": float(wheelbase_m),
        "band_cycles_per_m": list(AGREEMENT_BAND),
    }
