"""Exact discretisation of linear state-space models (matrix exponential)."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

__all__ = [
    "foh",
    "zoh",
]


def zoh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation: ``x[n+1] = phi x[n] + gam u[n]``.

    Exact when the input is held constant over each step of ``dt`` seconds.

    Parameters
    ----------
    a : ndarray
        State matrix.
    b : ndarray
        Input matrix.
    dt : float
        Internal step (s).
    """
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a
    block[:n, n:] = b
    e = expm(block * dt)
    return e[:n, :n], e[:n, n:]


def foh(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First-order-hold discretisation: ``x[n+1] = phi x[n] + gam0 u[n] + gam1 u[n+1]``.

    Exact when the input is linear between samples ``dt`` seconds apart.

    Parameters
    ----------
    a : ndarray
        State matrix.
    b : ndarray
        Input matrix.
    dt : float
        Internal step (s).
    """
    n, m = b.shape
    block = np.zeros((n + 2 * m, n + 2 * m))
    block[:n, :n] = a * dt
    block[:n, n : n + m] = b * dt
    block[n : n + m, n + m :] = np.eye(m)
    e = expm(block)
    phi, f_u, f_v = e[:n, :n], e[:n, n : n + m], e[:n, n + m :]
    # C-contiguous copies: the compiled passes index them every sample (a view of the
    # block, in expm's F order, made the causal inverse's pass 1.5x slower)
    contiguous = np.ascontiguousarray
    return contiguous(phi), contiguous(f_u - f_v), contiguous(f_v)
