"""A reconstruction over distance: :func:`to_profile` (``equiroad.to_profile``)."""

from __future__ import annotations

import dataclasses

import numpy as np

from equiroad.methods.conditioning.steps import (
    PROFILE_TIME_CUT_SHARE,
    LowBandPart,
)
from equiroad.methods.result import Reconstruction
from equiroad.road.profile_checks import profile_problems
from equiroad.road.speed import DEFAULT_SPACING_M, LOW_SPEED_M_S, RoadProfile, speed_at_samples
from equiroad.road.speed import to_profile as _excitation_to_profile

__all__ = ["profile_of", "to_profile"]


def to_profile(
    result: Reconstruction,
    speed: float | tuple[np.ndarray, np.ndarray] | np.ndarray,
    spacing_m: float = DEFAULT_SPACING_M,
    low_speed_m_s: float = LOW_SPEED_M_S,
    speed_name: str = "speed",
    deenvelope_m: float | None = None,
) -> RoadProfile:
    """The reconstructed excitation over distance, at a uniform spacing.

    Parameters
    ----------
    result : Reconstruction
        A reconstruction (its ``excitation`` at its ``fs``).
    speed : float, (time_s, speed_m_s) or ndarray
        A constant speed (m/s), a speed channel at its own rate with its times from the
        record's start, or the speed at each sample.
    spacing_m : float
        The profile's spacing (m); 0.05 m by default.
    low_speed_m_s : float
        Below this speed (1 m/s by default) a section contributes no profile.
    speed_name : str
        Where the speed comes from, for errors.
    deenvelope_m : float, optional
        A tyre contact length (m): its moving average is inverted within its invertible
        band (:func:`~equiroad.road.envelope.deenvelope_moving_average`).

    Returns
    -------
    RoadProfile
        ``distance``, ``elevation`` (the enveloped profile: what the tyre felt),
        ``standstills``, ``anti_aliased`` (:mod:`equiroad.road.speed`), and
        ``low_band_per_m``: where the estimate had a low band (mid-drive), it is applied
        over distance instead, at ``low_band_hz`` over the median moving speed, so that
        near a stop the profile keeps its long waves (:mod:`equiroad.methods.conditioning.steps`).

    Examples
    --------
    >>> import numpy as np, equiroad
    >>> fs = 1000.0
    >>> t = np.arange(20000) / fs
    >>> h = 0.003 * np.sin(2 * np.pi * 2.0 * t)
    >>> rec = equiroad.reconstruct(equiroad.simulate(h, fs).accel_unsprung, fs,
    ...                            conditioning=equiroad.Conditioning("from-rest"))
    >>> road = equiroad.to_profile(rec, speed=10.0, spacing_m=0.1)
    >>> round(float(road.distance[-1]), 1), road.spacing_m
    (199.9, 0.1)
    """
    return profile_of(result.excitation, result.fs, result.low_band, speed, spacing_m,
                      low_speed_m_s, speed_name, deenvelope_m)  # fmt: skip


def profile_of(
    excitation: np.ndarray,
    fs: float,
    low_band: LowBandPart | None,
    speed: float | tuple[np.ndarray, np.ndarray] | np.ndarray,
    spacing_m: float = DEFAULT_SPACING_M,
    low_speed_m_s: float = LOW_SPEED_M_S,
    speed_name: str = "speed",
    deenvelope_m: float | None = None,
) -> RoadProfile:
    """:func:`to_profile` of an excitation given by its parts: a whole car's corner.

    Parameters
    ----------
    excitation : ndarray
        The conditioned estimate (m).
    fs : float
        Sample rate (Hz).
    low_band : LowBandPart or None
        What the conditioning's low band took out (None: no low band).
    speed, spacing_m, low_speed_m_s, speed_name, deenvelope_m
        As for :func:`to_profile`.
    """
    if low_band is None:
        profile = _excitation_to_profile(excitation, fs, speed, spacing_m, low_speed_m_s,
                                         speed_name)  # fmt: skip
    else:
        profile = _band_over_distance(excitation, fs, low_band, speed, spacing_m,
                                      low_speed_m_s, speed_name)  # fmt: skip
    from equiroad.io.series_store import release

    release(excitation)  # a long record's mapped estimate: its pages read back, given back
    if deenvelope_m is None:
        return profile
    from equiroad.methods.streaming import deenvelope_by_windows

    # a long profile's inverse window by window: the whole one's FFT held four copies
    elevation = deenvelope_by_windows(profile.elevation, spacing_m, float(deenvelope_m))
    return dataclasses.replace(profile, elevation=elevation, deenveloped_m=float(deenvelope_m))


def _band_over_distance(excitation: np.ndarray, fs: float, part: LowBandPart, speed,
                        spacing_m: float, low_speed_m_s: float,
                        speed_name: str) -> RoadProfile:  # fmt: skip
    """The profile with the low band applied over distance: the time record's own band
    put back, cut at a share of it in time (the drift over a stop kept in bounds),
    mapped, and cut at the band over the median moving speed."""
    from equiroad.analysis.time_steps import median_of
    from equiroad.methods.streaming import highpass_by_windows
    from equiroad.working_arrays import release

    # a long record's filters go window by window, its series on working files: the
    # whole record's zero-phase filters held its padded spectrum, ten copies of a wheel
    x = np.asarray(excitation, dtype=float)

    def unbanded(a: int, b: int) -> np.ndarray:
        values = x[a:b] + part.between_samples(a, b)
        release(x)
        return values

    h = highpass_by_windows(unbanded, x.size, fs, PROFILE_TIME_CUT_SHARE * part.cutoff_hz)
    profile = _excitation_to_profile(h, fs, speed, spacing_m, low_speed_m_s, speed_name)
    release(h)
    del h
    if isinstance(speed, np.ndarray) and speed.ndim == 1 and speed.size == x.size:
        v = speed
    else:
        v = speed_at_samples(speed, fs, x.size, speed_name)
    block = 1 << 20

    def moving(a: int, b: int) -> np.ndarray:
        values = np.maximum(np.asarray(v[a:b], dtype=float), 0.0)
        release(v)
        return values[values >= low_speed_m_s]

    # np.median(v[v >= low]), selected without the moving speeds' copy
    per_m = part.cutoff_hz / median_of(lambda: (moving(a, min(x.size, a + block))
                                                for a in range(0, x.size, block)))  # fmt: skip
    if profile.distance.size * spacing_m * per_m < 1.0:
        # shorter than one period of the cut: the time record's band is all there is
        return _excitation_to_profile(excitation, fs, speed, spacing_m, low_speed_m_s,
                                      speed_name)  # fmt: skip
    elevation = profile.elevation

    def along(a: int, b: int) -> np.ndarray:
        values = np.array(elevation[a:b])
        release(elevation)
        return values

    z = highpass_by_windows(along, elevation.size, 1.0 / spacing_m, per_m)
    stops = [(st.start_m, st.end_m) for st in profile.standstills]
    return dataclasses.replace(
        profile,
        elevation=z,
        low_band_per_m=per_m,
        problems=profile_problems(profile.distance, z, stops=stops),
    )
