"""Compiled passes of the Kalman filter and smoother for p measured channels.

State dimension n (6 for the augmented quarter car), p measured channels (1 to 4). The
measurement matrix ``hm`` is (p, n), gains (n, p), innovation variances (p, p). Every
array is allocated by the caller; the loops allocate nothing per step.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["filter_start", "filter_steady", "smooth", "smoothed_variance"]


@njit(cache=True, nogil=True)
def _invert_spd(a, out, work):  # pragma: no cover - compiled
    # Gauss-Jordan on a small symmetric positive definite matrix (no pivoting needed)
    p = a.shape[0]
    for i in range(p):
        for j in range(p):
            work[i, j] = a[i, j]
            out[i, j] = 1.0 if i == j else 0.0
    for c in range(p):
        pivot = work[c, c]
        for j in range(p):
            work[c, j] /= pivot
            out[c, j] /= pivot
        for i in range(p):
            if i != c:
                factor = work[i, c]
                for j in range(p):
                    work[i, j] -= factor * work[c, j]
                    out[i, j] -= factor * out[c, j]


@njit(cache=True, nogil=True, inline="always")
def _innovate_and_store(hm, y, xp, rows, innov, x_pred, k):  # pragma: no cover - compiled
    # sample k's innovations against the prediction xp, and xp seen through rows
    for r in range(hm.shape[0]):
        nu = y[k, r]
        for i in range(xp.shape[0]):
            nu -= hm[r, i] * xp[i]
        innov[k, r] = nu
    for r in range(rows.shape[0]):
        acc = 0.0
        for i in range(xp.shape[0]):
            acc += rows[r, i] * xp[i]
        x_pred[k, r] = acc


@njit(cache=True, nogil=True)
def filter_steady(phi, gain, hm, y, x_pred, innov, x0, start, rows):  # pragma: no cover
    """Steady-state filter from sample ``start`` on; ``x0`` is the filtered state before it.

    Stores the predicted states seen through ``rows`` (q, n), ``x_pred`` (N, q): the
    states themselves for the identity, what a caller keeps of them otherwise (none for
    q = 0), and the innovations ``innov`` (N, p). Returns the last filtered state, from
    which the next block of the record goes on.
    """
    n = phi.shape[0]
    p = hm.shape[0]
    x = x0.copy()
    xp = np.zeros(n)
    for k in range(start, y.shape[0]):
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += phi[i, j] * x[j]
            xp[i] = acc
        _innovate_and_store(hm, y, xp, rows, innov, x_pred, k)
        for i in range(n):
            acc = xp[i]
            for r in range(p):
                acc += gain[i, r] * innov[k, r]
            x[i] = acc
    return x


@njit(cache=True, nogil=True)
def filter_start(phi, qd, hm, r_diag, p0, y, x_pred, innov, p_store, gains, s_inv_store,
                 p_steady, tolerance, rows):  # pragma: no cover  # fmt: skip
    """The time-varying filter from x = 0 with covariance ``p0``, for at most
    ``p_store.shape[0]`` samples: it stops once P_pred is within ``tolerance`` (relative,
    largest element) of ``p_steady``, so that the steady-state filter and smoother that
    follow are consistent with it. Stores each step's P_pred (m, n, n), gain (m, n, p)
    and inverse innovation covariance (m, p, p), and the predicted states seen through
    ``rows`` (as :func:`filter_steady`). Returns the last filtered state and the number
    of samples it ran."""
    n = phi.shape[0]
    p = hm.shape[0]
    m = p_store.shape[0]
    x = np.zeros(n)
    xp = np.zeros(n)
    cov = p0.copy()
    ph = np.zeros((n, p))
    s = np.zeros((p, p))
    s_inv = np.zeros((p, p))
    work = np.zeros((p, p))
    pf = np.zeros((n, n))
    tmp = np.zeros((n, n))
    scale = 0.0
    for i in range(n):
        for j in range(n):
            scale = max(scale, abs(p_steady[i, j]))
    for k in range(m):
        if k > 0:
            gap = 0.0
            for i in range(n):
                for j in range(n):
                    gap = max(gap, abs(cov[i, j] - p_steady[i, j]))
            if gap <= tolerance * scale:
                return x, k
        if k > 0:
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += phi[i, j] * x[j]
                xp[i] = acc
        # P H' (n, p) and S = H P H' + R
        for i in range(n):
            for r in range(p):
                acc = 0.0
                for j in range(n):
                    acc += cov[i, j] * hm[r, j]
                ph[i, r] = acc
        for a in range(p):
            for b in range(p):
                acc = r_diag[a] if a == b else 0.0
                for i in range(n):
                    acc += hm[a, i] * ph[i, b]
                s[a, b] = acc
        _invert_spd(s, s_inv, work)
        _innovate_and_store(hm, y, xp, rows, innov, x_pred, k)
        for i in range(n):
            for j in range(n):
                p_store[k, i, j] = cov[i, j]
            for r in range(p):
                acc = 0.0
                for b in range(p):
                    acc += ph[i, b] * s_inv[b, r]
                gains[k, i, r] = acc
            acc = xp[i]
            for r in range(p):
                acc += gains[k, i, r] * innov[k, r]
            x[i] = acc
        for a in range(p):
            for b in range(p):
                s_inv_store[k, a, b] = s_inv[a, b]
        # P_filt = P - K (P H')', then P_pred = phi P_filt phi' + Qd
        for i in range(n):
            for j in range(n):
                acc = cov[i, j]
                for r in range(p):
                    acc -= gains[k, i, r] * ph[j, r]
                pf[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for c in range(n):
                    acc += phi[i, c] * pf[c, j]
                tmp[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = qd[i, j]
                for c in range(n):
                    acc += tmp[i, c] * phi[j, c]
                cov[i, j] = acc
        # kept symmetric: the rounding of P - K H P otherwise grows an antisymmetric part
        # that, with two channels, took the recursion away within a few hundred steps
        for i in range(n):
            for j in range(i + 1, n):
                mean = 0.5 * (cov[i, j] + cov[j, i])
                cov[i, j] = mean
                cov[j, i] = mean
    return x, m


@njit(cache=True, nogil=True)
def smooth(closed_loop, hm, s_inv, p_pred, x_pred, innov, x_smooth, phi, p_store, gains,
           s_inv_store, rows, offset, lam):  # pragma: no cover  # fmt: skip
    """Modified Bryson-Frazier smoother.

    lambda_k = H' S_k^-1 nu_k + L_k' lambda_(k+1), L_k = phi (I - K_k H), and
    x_k|N = x_k|k-1 + P_k lambda_k (no inverse of P is needed). Steady state
    (``closed_loop`` = L, ``p_pred``, ``s_inv``) after the first ``p_store.shape[0]``
    samples, whose own K_k, P_k and S_k^-1 are stored. The states are seen through
    ``rows`` (q, n), as the filter stored ``x_pred`` (N, q): ``x_smooth`` (N, q) is
    rows x_k|N. It may be ``x_pred`` itself (each sample's smoothed state needs its own
    prediction alone).

    The arrays may be one block of the record, its first sample at ``offset``, the
    blocks taken last first: ``lam`` (n,) holds lambda of the sample after the block
    (zeros after the record's end) and is left holding the block's first.
    """
    n_steps = x_pred.shape[0]
    n = phi.shape[0]
    p = hm.shape[0]
    q = rows.shape[0]
    m = p_store.shape[0]
    seen = np.zeros((q, n))  # rows P, steady
    for r in range(q):
        for j in range(n):
            acc = 0.0
            for i in range(n):
                acc += rows[r, i] * p_pred[i, j]
            seen[r, j] = acc
    seen_k = np.zeros((q, n))
    nxt = np.zeros(n)
    w = np.zeros(n)
    weighted = np.zeros(p)
    kw = np.zeros(p)
    loop_t = np.ascontiguousarray(closed_loop.T)  # L' row by row: the same sums, in order
    # the steady samples (the record's after its stored start) first, without branches
    steady_from = min(max(m - offset, 0), n_steps)
    for k in range(n_steps - 1, steady_from - 1, -1):
        for a in range(p):
            acc = 0.0
            for b in range(p):
                acc += s_inv[a, b] * innov[k, b]
            weighted[a] = acc
        for i in range(n):
            acc = 0.0
            for a in range(p):
                acc += hm[a, i] * weighted[a]
            for j in range(n):
                acc += loop_t[i, j] * lam[j]
            nxt[i] = acc
        for i in range(n):
            lam[i] = nxt[i]
        for r in range(q):
            acc = x_pred[k, r]
            for j in range(n):
                acc += seen[r, j] * lam[j]
            x_smooth[k, r] = acc
    for k in range(steady_from - 1, -1, -1):  # the time-varying start, K_k, P_k, S_k^-1 own
        g = offset + k  # the sample's index in the record
        for a in range(p):
            acc = 0.0
            for b in range(p):
                acc += s_inv_store[g, a, b] * innov[k, b]
            weighted[a] = acc
        # L_k' lam = (I - K_k H)' phi' lam = w - H' (K_k' w), w = phi' lam
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += phi[j, i] * lam[j]
            w[i] = acc
        for a in range(p):
            acc = 0.0
            for i in range(n):
                acc += gains[g, i, a] * w[i]
            kw[a] = acc
        for i in range(n):
            acc = w[i]
            for a in range(p):
                acc += hm[a, i] * (weighted[a] - kw[a])
            nxt[i] = acc
        for i in range(n):
            lam[i] = nxt[i]
        for r in range(q):
            for j in range(n):
                acc = 0.0
                for i in range(n):
                    acc += rows[r, i] * p_store[g, i, j]
                seen_k[r, j] = acc
        for r in range(q):
            acc = x_pred[k, r]
            for j in range(n):
                acc += seen_k[r, j] * lam[j]
            x_smooth[k, r] = acc


@njit(cache=True, nogil=True)
def smoothed_variance(closed_loop, hm, s_inv, p_pred, phi, p_store, gains, s_inv_store,
                      index, out_var, offset, lam):  # pragma: no cover  # fmt: skip
    """Variance of state ``index`` under the smoother, at every sample (``out_var``).

    Lambda_k = H' S_k^-1 H + L_k' Lambda_(k+1) L_k (backward from 0) and
    P_k|N = P_k - P_k Lambda_k P_k, with the steady state after the stored start.
    ``out_var`` may be one block, its first sample at ``offset``, the blocks last first:
    ``lam`` (n, n) carries Lambda from one to the next (as :func:`smooth`'s lambda).
    """
    n_steps = out_var.shape[0]
    n = phi.shape[0]
    p = hm.shape[0]
    m = p_store.shape[0]
    nxt = np.zeros((n, n))
    lmat = np.zeros((n, n))
    tmp = np.zeros((n, n))
    hsh = np.zeros((n, n))
    column = np.zeros(n)
    for k in range(n_steps - 1, -1, -1):
        g = offset + k
        # L_k = phi (I - K_k H) (the steady closed loop after the start)
        if g >= m:
            for i in range(n):
                for j in range(n):
                    lmat[i, j] = closed_loop[i, j]
        else:
            for i in range(n):
                for j in range(n):
                    acc = phi[i, j]
                    for c in range(n):
                        kh = 0.0
                        for a in range(p):
                            kh += gains[g, c, a] * hm[a, j]
                        acc -= phi[i, c] * kh
                    lmat[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for a in range(p):
                    for b in range(p):
                        sv = s_inv[a, b] if g >= m else s_inv_store[g, a, b]
                        acc += hm[a, i] * sv * hm[b, j]
                hsh[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for c in range(n):
                    acc += lam[i, c] * lmat[c, j]
                tmp[i, j] = acc
        for i in range(n):
            for j in range(n):
                acc = hsh[i, j]
                for c in range(n):
                    acc += lmat[c, i] * tmp[c, j]
                nxt[i, j] = acc
        for i in range(n):
            for j in range(n):
                lam[i, j] = nxt[i, j]
        # P_k|N[index, index] = P[index, index] - (P Lambda P)[index, index]
        for c in range(n):
            column[c] = p_pred[c, index] if g >= m else p_store[g, c, index]
        quad = 0.0
        for i in range(n):
            for j in range(n):
                quad += column[i] * lam[i, j] * column[j]
        out_var[k] = column[index] - quad
