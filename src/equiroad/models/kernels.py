"""Compiled time-stepping kernels of the linear quarter car (the Virtual RPC loop's
are :mod:`equiroad.methods.vrpc.kernels`).

Nothing here allocates inside the time loop; states live in small arrays passed in and
out, so long records can be processed in chunks (for progress reporting) without
changing the result.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from equiroad._lazy import moved_names

__all__ = [
    "propagate_foh",
    "propagate_foh5",
    "propagate_foh_outputs",
]

#: The Virtual RPC loop's kernels, moved to :mod:`equiroad.methods.vrpc.kernels`: the old
#: spellings resolve there on first use, with a DeprecationWarning.
_MOVED = (
    "LANE_PARAMS",
    "MAP_PARAMS",
    "MAP_MM",
    "MAP_MN",
    "MAP_OC",
    "MAP_OD",
    "VRPC_STATE",
    "VRPC_STATE_SIZE",
    "vrpc_batch",
    "vrpc_chunk",
    "vrpc_lanes",
    "vrpc_lanes_mapped",
)


__getattr__ = moved_names(
    __name__,
    "equiroad.methods.vrpc.kernels",
    lambda name: name in _MOVED or name.startswith("LANE_"),
)


@njit(cache=True, nogil=True)
def propagate_foh(phi, gam0, gam1, u, x0, out_x):  # pragma: no cover - compiled
    """x[n+1] = phi x[n] + gam0 u[n] + gam1 u[n+1], for 4 states and 2 inputs.

    ``u`` has shape (N, 2), ``out_x`` (N, 4); ``out_x[0] = x0``.
    """
    n = u.shape[0]
    x0_, x1, x2, x3 = x0[0], x0[1], x0[2], x0[3]
    for k in range(n):
        out_x[k, 0] = x0_
        out_x[k, 1] = x1
        out_x[k, 2] = x2
        out_x[k, 3] = x3
        if k == n - 1:
            break
        h0, d0, h1, d1 = u[k, 0], u[k, 1], u[k + 1, 0], u[k + 1, 1]
        n0 = (
            phi[0, 0] * x0_
            + phi[0, 1] * x1
            + phi[0, 2] * x2
            + phi[0, 3] * x3
            + gam0[0, 0] * h0
            + gam0[0, 1] * d0
            + gam1[0, 0] * h1
            + gam1[0, 1] * d1
        )
        n1 = (
            phi[1, 0] * x0_
            + phi[1, 1] * x1
            + phi[1, 2] * x2
            + phi[1, 3] * x3
            + gam0[1, 0] * h0
            + gam0[1, 1] * d0
            + gam1[1, 0] * h1
            + gam1[1, 1] * d1
        )
        n2 = (
            phi[2, 0] * x0_
            + phi[2, 1] * x1
            + phi[2, 2] * x2
            + phi[2, 3] * x3
            + gam0[2, 0] * h0
            + gam0[2, 1] * d0
            + gam1[2, 0] * h1
            + gam1[2, 1] * d1
        )
        n3 = (
            phi[3, 0] * x0_
            + phi[3, 1] * x1
            + phi[3, 2] * x2
            + phi[3, 3] * x3
            + gam0[3, 0] * h0
            + gam0[3, 1] * d0
            + gam1[3, 0] * h1
            + gam1[3, 1] * d1
        )
        x0_, x1, x2, x3 = n0, n1, n2, n3


@njit(cache=True, nogil=True)
def propagate_foh5(phi, gam0, gam1, v, x_state, out_c, out_d, out_y):  # pragma: no cover
    """x[n+1] = phi x[n] + gam0 v[n] + gam1 v[n+1] for 5 states and one input, with the
    outputs y[n] = C x[n] + D v[n] (3 of them), over a block of M samples.

    ``phi`` has shape (5, 5), ``gam0``, ``gam1`` (5,), ``out_c`` (3, 5), ``out_d`` (3,),
    ``out_y`` (3, M); ``v`` has M + 1 values (the block and the next sample) or M (the
    block ends the record). ``x_state`` (5,) is x at the block's first sample, and
    becomes x at the next block's (unchanged past the record's end). Written out (the
    state in locals) so nothing allocates and the compiler keeps the state in registers.
    """
    m = out_y.shape[1]
    x0, x1, x2, x3, x4 = x_state[0], x_state[1], x_state[2], x_state[3], x_state[4]
    for k in range(m):
        v0 = v[k]
        for r in range(3):
            out_y[r, k] = (out_c[r, 0] * x0 + out_c[r, 1] * x1 + out_c[r, 2] * x2
                           + out_c[r, 3] * x3 + out_c[r, 4] * x4 + out_d[r] * v0)  # fmt: skip
        if k + 1 >= v.shape[0]:
            break
        v1 = v[k + 1]
        n0 = phi[0, 0] * x0 + phi[0, 1] * x1 + phi[0, 2] * x2 + phi[0, 3] * x3 + phi[0, 4] * x4
        n1 = phi[1, 0] * x0 + phi[1, 1] * x1 + phi[1, 2] * x2 + phi[1, 3] * x3 + phi[1, 4] * x4
        n2 = phi[2, 0] * x0 + phi[2, 1] * x1 + phi[2, 2] * x2 + phi[2, 3] * x3 + phi[2, 4] * x4
        n3 = phi[3, 0] * x0 + phi[3, 1] * x1 + phi[3, 2] * x2 + phi[3, 3] * x3 + phi[3, 4] * x4
        n4 = phi[4, 0] * x0 + phi[4, 1] * x1 + phi[4, 2] * x2 + phi[4, 3] * x3 + phi[4, 4] * x4
        x0 = n0 + gam0[0] * v0 + gam1[0] * v1
        x1 = n1 + gam0[1] * v0 + gam1[1] * v1
        x2 = n2 + gam0[2] * v0 + gam1[2] * v1
        x3 = n3 + gam0[3] * v0 + gam1[3] * v1
        x4 = n4 + gam0[4] * v0 + gam1[4] * v1
    x_state[0], x_state[1], x_state[2], x_state[3], x_state[4] = x0, x1, x2, x3, x4


@njit(cache=True, nogil=True)
def propagate_foh_outputs(phi, gam0, gam1, c, d, u, x_state, out_y):  # pragma: no cover
    """x[k+1] = phi x[k] + gam0 u[k] + gam1 u[k+1] and y[k] = C x[k] + D u[k], for any
    number of states, inputs and outputs, over a block of M samples.

    ``u`` has M + 1 rows (the block and the next sample) or M (the block ends the
    record); ``out_y`` (M, outputs); ``x_state`` (n,) is x at the block's first sample and
    becomes x at the next block's. Only the outputs are stored (no state history). An
    empty ``gam1`` (shape (0, 0)) makes it a plain map over a sample, x[k+1] = phi x[k] +
    gam0 u[k] (a loop's, :mod:`equiroad.methods.vrpc.vehicle`): ``u`` then has the
    block's M rows and the state steps past each.
    """
    m = out_y.shape[0]
    n = x_state.shape[0]
    n_in = u.shape[1]
    n_out = out_y.shape[1]
    hold = gam1.shape[0] > 0
    x = x_state.copy()
    nxt = np.empty(n)
    for k in range(m):
        for r in range(n_out):
            acc = 0.0
            for i in range(n):
                acc += c[r, i] * x[i]
            for j in range(n_in):
                acc += d[r, j] * u[k, j]
            out_y[k, r] = acc
        if hold and k + 1 >= u.shape[0]:
            break
        for r in range(n):
            acc = 0.0
            for i in range(n):
                acc += phi[r, i] * x[i]
            if hold:
                for j in range(n_in):
                    acc += gam0[r, j] * u[k, j] + gam1[r, j] * u[k + 1, j]
            else:
                for j in range(n_in):
                    acc += gam0[r, j] * u[k, j]
            nxt[r] = acc
        for r in range(n):
            x[r] = nxt[r]
    for r in range(n):
        x_state[r] = x[r]
