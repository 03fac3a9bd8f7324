"""The steady-state Kalman filter's discrete algebraic Riccati equation, solved so that it
does not depend on which scipy release is installed.

scipy's ``solve_discrete_are`` (a generalised Schur method) refuses some of the Kalman
estimators' problems outright ("the problem is very ill-conditioned") at isolated process
noise levels, and which levels depends on the release and its LAPACK: on one machine the
quarter car's suspension-travel target failed at q = 0.07, 4.0 and 10.8 of a search over
50 decades. The likelihood search then met a wall of 1e300 between two valleys and ended
in the wrong one (the travel's road 2.6 % off in band where 0.8 % is found otherwise).

Here the Schur solution is kept where its residual is small, and the structured doubling
algorithm (Chu, Fan and Lin, Linear Algebra Appl. 396, 2005, 55-80) stands in where it
fails or is inaccurate: an iteration on the symplectic pencil that converges quadratically
for a stabilisable and detectable pair, with no reordering to fail. The better residual
of the two is taken; neither small enough is an error the caller handles.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

__all__ = ["ACCEPTED_RESIDUAL", "doubling_dare", "filter_riccati", "riccati_residual"]

#: Largest relative residual of a solution that is used (see :func:`riccati_residual`).
ACCEPTED_RESIDUAL = 1e-6
#: Residual below which scipy's solution is taken without trying the doubling.
_GOOD_RESIDUAL = 1e-9


def riccati_residual(
    p: np.ndarray, phi: np.ndarray, hm: np.ndarray, qd: np.ndarray, r: np.ndarray
) -> float:
    """Relative residual of the filter's Riccati equation at ``p``.

    P = phi P phi' - phi P H' (H P H' + R)^-1 H P phi' + Qd, residual relative to max|P|.

    Parameters
    ----------
    p : ndarray, shape (n, n)
        The candidate predicted covariance.
    phi, hm, qd, r : ndarray
        Transition (n, n), measurement rows (m, n), process noise (n, n) and measurement
        noise (m, m) covariances.

    Returns
    -------
    float
        max |rhs - P| / max |P| (inf for a non-finite P).
    """
    if not np.all(np.isfinite(p)):
        return float("inf")
    cross = phi @ p @ hm.T
    s = hm @ p @ hm.T + r
    rhs = phi @ p @ phi.T - cross @ np.linalg.solve(s, cross.T) + qd
    scale = float(np.max(np.abs(p))) or 1.0
    return float(np.max(np.abs(rhs - p))) / scale


def doubling_dare(
    phi: np.ndarray, hm: np.ndarray, qd: np.ndarray, r: np.ndarray, max_iter: int = 100
) -> np.ndarray:
    """The filter's steady predicted covariance by the structured doubling algorithm.

    In the control form X = A' X A - A' X B (R + B' X B)^-1 B' X A + Q with A = phi',
    B = H': A_0 = A, G_0 = B R^-1 B', H_0 = Q, then
    W = I + G_k H_k, A_k+1 = A_k W^-1 A_k, G_k+1 = G_k + A_k W^-1 G_k A_k',
    H_k+1 = H_k + A_k' H_k W^-1 A_k; H_k tends to X.

    Parameters
    ----------
    phi, hm, qd, r : ndarray
        As for :func:`riccati_residual`.
    max_iter : int
        Doublings at most (each doubles the horizon: 100 is far beyond any settling).

    Returns
    -------
    ndarray, shape (n, n)
        The last iterate (its residual tells whether it converged).
    """
    n = phi.shape[0]
    eye = np.eye(n)
    a = np.array(phi.T, dtype=float)
    g = hm.T @ np.linalg.solve(r, hm)
    h = np.array(qd, dtype=float)
    last_change = np.inf
    for _ in range(max_iter):
        w = eye + g @ h
        w_a = np.linalg.solve(w, a)
        w_g = np.linalg.solve(w, g)
        h_next = h + a.T @ h @ w_a
        g = g + a @ w_g @ a.T
        a = a @ w_a
        h_next = 0.5 * (h_next + h_next.T)
        g = 0.5 * (g + g.T)
        change = float(np.max(np.abs(h_next - h)))
        h = h_next
        if not np.isfinite(change):
            break
        scale = float(np.max(np.abs(h))) or 1.0
        # converged, or rounding has stopped it improving after it had converged
        if change <= 1e-14 * scale or (change >= last_change and change <= 1e-8 * scale):
            break
        last_change = change
    return h


def filter_riccati(phi: np.ndarray, hm: np.ndarray, qd: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The steady-state predicted covariance of the Kalman filter (module notes).

    Parameters
    ----------
    phi, hm, qd, r : ndarray
        As for :func:`riccati_residual`.

    Returns
    -------
    ndarray, shape (n, n)
        Symmetric P with a relative residual below :data:`ACCEPTED_RESIDUAL`.

    Raises
    ------
    numpy.linalg.LinAlgError
        When neither method reaches it.
    """
    best, best_residual = None, float("inf")
    try:
        p = linalg.solve_discrete_are(phi.T, hm.T, qd, r)
        best, best_residual = 0.5 * (p + p.T), riccati_residual(p, phi, hm, qd, r)
    except (np.linalg.LinAlgError, ValueError):
        pass
    if best_residual > _GOOD_RESIDUAL:
        with np.errstate(all="ignore"):
            try:
                p = doubling_dare(phi, hm, qd, r)
                residual = riccati_residual(p, phi, hm, qd, r)
            except np.linalg.LinAlgError:
                residual = float("inf")
        if residual < best_residual:
            best, best_residual = p, residual
    if best is None or not best_residual <= ACCEPTED_RESIDUAL:
        raise np.linalg.LinAlgError(
            f"the Riccati equation has no accurate solution (residual {best_residual:.1e})"
        )
    return best
