"""Exact integration of sampled signals taken as linear between samples."""

from __future__ import annotations

import numpy as np

__all__ = [
    "double_integrate",
]


def double_integrate(accel: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Integrate an acceleration twice from rest.

    The acceleration is taken as linear between samples (the same interpolation the
    reconstruction loop uses), so both integrals are exact for it: the rate by the
    trapezoid rule and the displacement by the matching cubic rule.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Acceleration (m/s^2) at uniform samples.
    fs : float
        Sample rate (Hz).

    Returns
    -------
    displacement, velocity : ndarray
        Displacement (m) and velocity (m/s) at the samples, both zero at the first one.
    """
    a = np.asarray(accel, dtype=float)
    t = 1.0 / fs
    velocity = np.empty_like(a)
    displacement = np.empty_like(a)
    velocity[0] = 0.0
    displacement[0] = 0.0
    np.cumsum(0.5 * t * (a[:-1] + a[1:]), out=velocity[1:])
    np.cumsum(t * velocity[:-1] + t * t * (2.0 * a[:-1] + a[1:]) / 6.0, out=displacement[1:])
    return displacement, velocity
