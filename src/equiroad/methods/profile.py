"""A reconstruction over distance: :func:`to_profile` (``equiroad.to_profile``)."""

from __future__ import annotations

import dataclasses

import numpy as np

from equiroad.methods.result import Reconstruction
from equiroad.road.speed import DEFAULT_SPACING_M, LOW_SPEED_M_S, RoadProfile
from equiroad.road.speed import to_profile as _excitation_to_profile

__all__ = ["to_profile"]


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
        ``standstills``, ``anti_aliased`` (:mod:`equiroad.road.speed`).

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
    profile = _excitation_to_profile(
        result.excitation, result.fs, speed, spacing_m, low_speed_m_s, speed_name
    )
    if deenvelope_m is None:
        return profile
    from equiroad.road.envelope import deenvelope_moving_average

    elevation = deenvelope_moving_average(profile.elevation, spacing_m, deenvelope_m)
    return dataclasses.replace(profile, elevation=elevation, deenveloped_m=float(deenvelope_m))
