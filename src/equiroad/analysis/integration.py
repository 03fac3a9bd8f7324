"""Exact integration of sampled signals taken as linear between samples."""

from __future__ import annotations

import numpy as np

__all__ = [
    "double_integrate",
    "double_integrate_into",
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


def double_integrate_into(
    accel: np.ndarray,
    fs: float,
    displacement: np.ndarray,
    velocity: np.ndarray,
    block: int = 1 << 20,
) -> None:
    """:func:`double_integrate` a block at a time into ``displacement`` and ``velocity``
    (working arrays, say): the same numbers, each block's running sums continued from
    the last values as one running sum continues them; a mapped series' pages given
    back as it goes.

    Parameters
    ----------
    accel : ndarray, shape (N,)
        The acceleration (m/s^2), read a block at a time.
    fs : float
        Its rate (Hz).
    displacement, velocity : ndarray, shape (N,)
        Where the integrals go.
    block : int
        Samples a block.
    """
    from equiroad.working_arrays import release

    n = accel.shape[0]
    t = 1.0 / fs
    velocity[0] = 0.0
    displacement[0] = 0.0
    for start in range(1, n, block):
        stop = min(n, start + block)
        a = np.asarray(accel[start - 1 : stop], dtype=float)
        steps = 0.5 * t * (a[:-1] + a[1:])
        v = np.cumsum(np.concatenate(([velocity[start - 1]], steps)))
        velocity[start:stop] = v[1:]
        moves = t * v[:-1] + t * t * (2.0 * a[:-1] + a[1:]) / 6.0
        displacement[start:stop] = np.cumsum(np.concatenate(([displacement[start - 1]], moves)))[1:]
        release(accel, displacement, velocity)
