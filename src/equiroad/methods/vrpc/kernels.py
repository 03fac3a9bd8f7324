"""Compiled kernels of the Virtual RPC loop on the linear quarter car: one channel
stepping every internal step as the paper takes them (:func:`vrpc_chunk`), several
channels of one model (:func:`vrpc_batch`), and the lanes of several models stepped
(:func:`vrpc_lanes`) or each sample's internal steps composed into one affine map
(:func:`vrpc_lanes_mapped`). Nothing allocates inside the time loop; the loop's state
lives in small arrays passed in and out, so a record can be processed in chunks without
changing the result. (They lived in ``equiroad.models.kernels``; only the Virtual RPC
package uses them.)
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "LANE_PARAMS",
    "MAP_PARAMS",
    "VRPC_STATE",
    "VRPC_STATE_SIZE",
    "vrpc_batch",
    "vrpc_chunk",
    "vrpc_lanes",
    "vrpc_lanes_mapped",
]

#: Layout of the Virtual RPC loop state array: the model's states, the integral of the
#: excitation error, the error and the acceleration error of the previous internal step.
VRPC_STATE = ("z_sprung", "v_sprung", "z_unsprung", "v_unsprung", "e_int", "e_prev", "e_ddot_prev")
VRPC_STATE_SIZE = len(VRPC_STATE)


@njit(cache=True, nogil=True)
def vrpc_chunk(
    phi,
    gam,
    c_acc,
    d_acc,
    accel,
    z_pre,
    v_pre,
    sample_dt,
    n_sub,
    kp,
    ki,
    kd,
    implicit,
    state,
    k_start,
    k_stop,
    out_h,
    out_accel,
    accel_limit,
):  # pragma: no cover - compiled
    """Run the Virtual RPC loop over samples ``k_start..k_stop-1``.

    Per internal step n (time t_n, step dt = sample_dt / n_sub)::

        e_n    = z_TE - z_m,n,  e'_n = z_TE' - z_m,n'     (a_T - a_S integrated twice)
        ∫e_n   = ∫e_(n-1) + dt (e_(n-1) + e_n) / 2
        h_n    = z_TE + kp e_n + ki ∫e_n + kd e'_n        (corrected excitation)
        h'_n   = z_TE' + kp e'_n + ki e_n + kd e''_(n-1)  (its rate; e'' one step late)
        a_S,n  = c_acc . x_n + d_acc . (h_n, h'_n)        (simulated wheel acceleration)
        e''_n  = a_T(t_n) - a_S,n
        x_(n+1) = phi x_n + gam (h_n, h'_n)               (exact ZOH step of the model)

    With ``implicit`` true, h' uses the current e''_n instead: the algebraic loop
    h' -> tyre damper -> a_S -> e'' -> h' is solved exactly at each step,
    h'_n = (z_TE' + kp e' + ki e + kd (a_T - a_S without its h' term)) / (1 + kd c_m/m),
    which removes the one-step delay and with it the bound kd < m/c_m.

    The double integral of e'' = a_T - a_S from rest is z_TE - z_m exactly, because z_TE
    is the exact double integral of the (linearly interpolated) measurement and z_m the
    model's own displacement; using it instead of two numerical integrators keeps the
    error integrals consistent with the model (no drifting integration constants).
    ``z_pre``, ``v_pre`` (z_TE, z_TE') are cubic and quadratic between samples; ``h``
    and ``a_S`` are recorded at the sample times.

    Returns the sample index at which ``|e''|`` exceeded ``accel_limit`` (or became
    non-finite), or -1 when the chunk finished normally; ``state`` is updated in place.
    """
    n_samples = accel.shape[0]
    dt = sample_dt / n_sub
    half_dt = 0.5 * dt
    p00, p01, p02, p03 = phi[0, 0], phi[0, 1], phi[0, 2], phi[0, 3]
    p10, p11, p12, p13 = phi[1, 0], phi[1, 1], phi[1, 2], phi[1, 3]
    p20, p21, p22, p23 = phi[2, 0], phi[2, 1], phi[2, 2], phi[2, 3]
    p30, p31, p32, p33 = phi[3, 0], phi[3, 1], phi[3, 2], phi[3, 3]
    g00, g01, g10, g11 = gam[0, 0], gam[0, 1], gam[1, 0], gam[1, 1]
    g20, g21, g30, g31 = gam[2, 0], gam[2, 1], gam[3, 0], gam[3, 1]
    c0, c1, c2, c3 = c_acc[0], c_acc[1], c_acc[2], c_acc[3]
    dh, dd = d_acc[0], d_acc[1]
    x0, x1, x2, x3 = state[0], state[1], state[2], state[3]
    ei, e_prev, edd_prev = state[4], state[5], state[6]
    diverged = -1
    for k in range(k_start, k_stop):
        a0 = accel[k]
        z0 = z_pre[k]
        v0 = v_pre[k]
        last = k == n_samples - 1
        slope = 0.0 if last else (accel[k + 1] - a0) / sample_dt
        for j in range(n_sub):
            tau = j * dt
            a_meas = a0 + slope * tau
            zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
            vp = v0 + tau * (a0 + 0.5 * tau * slope)
            e = zp - x2
            ed = vp - x3
            ei += half_dt * (e_prev + e)
            h = zp + kp * e + ki * ei + kd * ed
            a_rest = c0 * x0 + c1 * x1 + c2 * x2 + c3 * x3 + dh * h
            if implicit:
                hd = (vp + kp * ed + ki * e + kd * (a_meas - a_rest)) / (1.0 + kd * dd)
            else:
                hd = vp + kp * ed + ki * e + kd * edd_prev
            a_sim = a_rest + dd * hd
            edd = a_meas - a_sim
            if j == 0:
                out_h[k] = h
                out_accel[k] = a_sim
                if not (abs(edd) <= accel_limit):
                    diverged = k
                    break
                if last:
                    break
            n0 = p00 * x0 + p01 * x1 + p02 * x2 + p03 * x3 + g00 * h + g01 * hd
            n1 = p10 * x0 + p11 * x1 + p12 * x2 + p13 * x3 + g10 * h + g11 * hd
            n2 = p20 * x0 + p21 * x1 + p22 * x2 + p23 * x3 + g20 * h + g21 * hd
            n3 = p30 * x0 + p31 * x1 + p32 * x2 + p33 * x3 + g30 * h + g31 * hd
            x0, x1, x2, x3 = n0, n1, n2, n3
            e_prev = e
            edd_prev = edd
        if diverged >= 0:
            break
    state[0], state[1], state[2], state[3] = x0, x1, x2, x3
    state[4], state[5], state[6] = ei, e_prev, edd_prev
    return diverged


# FMA contraction only (no other fast-math flags: NaN checks must keep working); it
# changes rounding by ~1e-16 relative and roughly halves the time per gain-set step.
@njit(cache=True, nogil=True, fastmath={"contract"})
def vrpc_batch(
    phi,
    gam,
    c_acc,
    d_acc,
    accel,
    z_pre,
    v_pre,
    sample_dt,
    n_sub,
    kp,
    ki,
    kd,
    implicit,
    out_h,
    accel_limit,
    diverged_at,
):  # pragma: no cover - compiled
    """Run the loop of :func:`vrpc_chunk` for G gain sets at once, from rest.

    ``kp, ki, kd`` have shape (G,), ``out_h`` (G, N) receives the excitation estimates at
    the samples and ``diverged_at`` (G,) the first sample at which a set's acceleration
    error exceeded ``accel_limit`` (-1 when it never did). A diverged set is frozen
    (its states zeroed and its gains set to 0 in a private copy) so it cannot overflow;
    its later estimates are meaningless and must be discarded by the caller.

    The gain sets sit innermost, in arrays, so the compiler can vectorise across them
    while the shared per-step work (interpolating the measurement) is done once.
    """
    n_samples = accel.shape[0]
    n_sets = kp.shape[0]
    dt = sample_dt / n_sub
    half_dt = 0.5 * dt
    p00, p01, p02, p03 = phi[0, 0], phi[0, 1], phi[0, 2], phi[0, 3]
    p10, p11, p12, p13 = phi[1, 0], phi[1, 1], phi[1, 2], phi[1, 3]
    p20, p21, p22, p23 = phi[2, 0], phi[2, 1], phi[2, 2], phi[2, 3]
    p30, p31, p32, p33 = phi[3, 0], phi[3, 1], phi[3, 2], phi[3, 3]
    g00, g01, g10, g11 = gam[0, 0], gam[0, 1], gam[1, 0], gam[1, 1]
    g20, g21, g30, g31 = gam[2, 0], gam[2, 1], gam[3, 0], gam[3, 1]
    c0, c1, c2, c3 = c_acc[0], c_acc[1], c_acc[2], c_acc[3]
    dh, dd = d_acc[0], d_acc[1]
    w = 1.0 if implicit else 0.0
    gp = kp.copy()
    gi = ki.copy()
    gd = kd.copy()
    scale = np.empty(n_sets)
    for g in range(n_sets):
        scale[g] = 1.0 / (1.0 + w * gd[g] * dd)
        diverged_at[g] = -1
    x0 = np.zeros(n_sets)
    x1 = np.zeros(n_sets)
    x2 = np.zeros(n_sets)
    x3 = np.zeros(n_sets)
    ei = np.zeros(n_sets)
    e_prev = np.zeros(n_sets)
    edd_prev = np.zeros(n_sets)
    h_now = np.zeros(n_sets)
    for k in range(n_samples):
        a0 = accel[k]
        z0 = z_pre[k]
        v0 = v_pre[k]
        last = k == n_samples - 1
        slope = 0.0 if last else (accel[k + 1] - a0) / sample_dt
        for j in range(n_sub):
            tau = j * dt
            a_meas = a0 + slope * tau
            zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
            vp = v0 + tau * (a0 + 0.5 * tau * slope)
            for g in range(n_sets):
                y0, y1, y2, y3 = x0[g], x1[g], x2[g], x3[g]
                e = zp - y2
                ed = vp - y3
                eig = ei[g] + half_dt * (e_prev[g] + e)
                h = zp + gp[g] * e + gi[g] * eig + gd[g] * ed
                a_rest = c0 * y0 + c1 * y1 + c2 * y2 + c3 * y3 + dh * h
                late = w * (a_meas - a_rest) + (1.0 - w) * edd_prev[g]
                hd = (vp + gp[g] * ed + gi[g] * e + gd[g] * late) * scale[g]
                edd = a_meas - (a_rest + dd * hd)
                h_now[g] = h
                x0[g] = p00 * y0 + p01 * y1 + p02 * y2 + p03 * y3 + g00 * h + g01 * hd
                x1[g] = p10 * y0 + p11 * y1 + p12 * y2 + p13 * y3 + g10 * h + g11 * hd
                x2[g] = p20 * y0 + p21 * y1 + p22 * y2 + p23 * y3 + g20 * h + g21 * hd
                x3[g] = p30 * y0 + p31 * y1 + p32 * y2 + p33 * y3 + g30 * h + g31 * hd
                ei[g] = eig
                e_prev[g] = e
                edd_prev[g] = edd
            if j == 0:
                for g in range(n_sets):
                    out_h[g, k] = h_now[g]
                    if diverged_at[g] < 0 and not (abs(edd_prev[g]) <= accel_limit):
                        diverged_at[g] = k
                        gp[g] = 0.0
                        gi[g] = 0.0
                        gd[g] = 0.0
                        scale[g] = 1.0
                        x0[g] = x1[g] = x2[g] = x3[g] = 0.0
                        ei[g] = e_prev[g] = edd_prev[g] = 0.0
                if last:
                    break


#: Columns of a lane's row in the parameter array of :func:`vrpc_lanes`: the ZOH
#: matrices (phi row-major, then gam), the acceleration output row (c, then d), the
#: gains and the implicit loop's scale 1 / (1 + kd d_hd).
LANE_PHI, LANE_GAM, LANE_C, LANE_D, LANE_GAINS, LANE_SCALE = 0, 16, 24, 28, 30, 33
LANE_PARAMS = 34


# FMA contraction only, as in vrpc_batch: the lanes differ from vrpc_chunk by rounding.
@njit(cache=True, nogil=True, fastmath={"contract"})
def vrpc_lanes(
    params,
    accel,
    z_pre,
    v_pre,
    accel_next,
    record_ends,
    sample_dt,
    n_sub,
    implicit,
    state,
    out_h,
    out_accel,
    accel_limit,
    diverged_at,
    k_offset,
):  # pragma: no cover - compiled
    """The loop of :func:`vrpc_chunk` for L channels at once (lanes), each with its own
    model and gains, over one block of M samples.

    One channel's internal step is about fifty dependent multiply-adds; independent
    lanes in one loop keep more of them in flight (measured: 12.2 ns per step for one
    lane, 9.7 for two, 9.0 per lane-step for four). Lanes are rows (a lane's parameters
    and state together); the compiler does not vectorise across so few lanes, so callers
    give each core a group of lanes.

    Shapes: ``params`` (L, :data:`LANE_PARAMS`), a lane per row (see :data:`LANE_PHI`);
    ``accel``, ``z_pre``, ``v_pre``, ``out_h``, ``out_accel`` (M, L); ``accel_next``
    (L,) the measurement at the sample after the block (for the last sample's slope),
    unused when ``record_ends`` (the block ends the record); ``accel_limit`` (L,);
    ``state`` (L, 7) in the layout of :data:`VRPC_STATE`, updated in place.
    ``diverged_at`` (L,) receives the record's sample index (block index +
    ``k_offset``) at which a lane's acceleration error exceeded its limit; that lane is
    then frozen (states and gains zeroed in a private copy) so it cannot overflow.
    """
    n_samples, n_lanes = accel.shape
    dt = sample_dt / n_sub
    half_dt = 0.5 * dt
    p = params.copy()
    x = state.copy()
    for g in range(n_lanes):
        if diverged_at[g] >= 0:
            p[g, LANE_GAINS : LANE_GAINS + 3] = 0.0
            p[g, LANE_SCALE] = 1.0
    a0 = np.empty(n_lanes)
    z0 = np.empty(n_lanes)
    v0 = np.empty(n_lanes)
    slope = np.empty(n_lanes)
    for k in range(n_samples):
        last = record_ends and k == n_samples - 1
        for g in range(n_lanes):
            a0[g] = accel[k, g]
            z0[g] = z_pre[k, g]
            v0[g] = v_pre[k, g]
            if last:
                slope[g] = 0.0
            elif k == n_samples - 1:
                slope[g] = (accel_next[g] - a0[g]) / sample_dt
            else:
                slope[g] = (accel[k + 1, g] - a0[g]) / sample_dt
        for j in range(n_sub):
            tau = j * dt
            for g in range(n_lanes):
                q = p[g]
                xs = x[g]
                sl = slope[g]
                a_meas = a0[g] + sl * tau
                zp = z0[g] + tau * (v0[g] + tau * (0.5 * a0[g] + tau * sl / 6.0))
                vp = v0[g] + tau * (a0[g] + 0.5 * tau * sl)
                y0, y1, y2, y3 = xs[0], xs[1], xs[2], xs[3]
                kp, ki, kd = q[LANE_GAINS], q[LANE_GAINS + 1], q[LANE_GAINS + 2]
                e = zp - y2
                ed = vp - y3
                eig = xs[4] + half_dt * (xs[5] + e)
                h = zp + kp * e + ki * eig + kd * ed
                a_rest = (q[LANE_C] * y0 + q[LANE_C + 1] * y1 + q[LANE_C + 2] * y2
                          + q[LANE_C + 3] * y3 + q[LANE_D] * h)  # fmt: skip
                if implicit:  # the same branch every step: predicted
                    hd = (vp + kp * ed + ki * e + kd * (a_meas - a_rest)) * q[LANE_SCALE]
                else:
                    hd = vp + kp * ed + ki * e + kd * xs[6]
                a_sim = a_rest + q[LANE_D + 1] * hd
                if j == 0:
                    out_h[k, g] = h
                    out_accel[k, g] = a_sim
                xs[0] = (q[0] * y0 + q[1] * y1 + q[2] * y2 + q[3] * y3
                         + q[16] * h + q[17] * hd)  # fmt: skip
                xs[1] = (q[4] * y0 + q[5] * y1 + q[6] * y2 + q[7] * y3
                         + q[18] * h + q[19] * hd)  # fmt: skip
                xs[2] = (q[8] * y0 + q[9] * y1 + q[10] * y2 + q[11] * y3
                         + q[20] * h + q[21] * hd)  # fmt: skip
                xs[3] = (q[12] * y0 + q[13] * y1 + q[14] * y2 + q[15] * y3
                         + q[22] * h + q[23] * hd)  # fmt: skip
                xs[4] = eig
                xs[5] = e
                xs[6] = a_meas - a_sim
            if j == 0:
                for g in range(n_lanes):
                    if diverged_at[g] < 0 and not (abs(x[g, 6]) <= accel_limit[g]):
                        diverged_at[g] = k + k_offset
                        p[g, LANE_GAINS : LANE_GAINS + 3] = 0.0
                        p[g, LANE_SCALE] = 1.0
                        x[g, :] = 0.0
                if last:
                    break
    state[:, :] = x


#: Columns of a lane's row in the parameter array of :func:`vrpc_lanes_mapped`: the
#: loop's map over one sample, state to state (7 x 7, row-major), input to state (7 x 4),
#: state to outputs (2 x 7) and input to outputs (2 x 4). The input is the sample's
#: (a, a', z, z'): its measurement, the measurement's slope to the next sample and the
#: first guess with its rate; the outputs are the excitation and the simulated
#: acceleration at the sample.
MAP_MM, MAP_MN, MAP_OC, MAP_OD = 0, 49, 77, 91
MAP_PARAMS = 99


@njit(cache=True, nogil=True)
def vrpc_lanes_mapped(
    maps,
    accel,
    z_pre,
    v_pre,
    accel_next,
    record_ends,
    sample_dt,
    state,
    out_h,
    out_accel,
    accel_limit,
    diverged_at,
    k_offset,
):  # pragma: no cover - compiled
    """:func:`vrpc_lanes` with each lane's internal steps over a sample composed into one
    linear map (``maps`` (L, :data:`MAP_PARAMS`), see :data:`MAP_MM`).

    A linear model's loop is linear in its state and in the sample's (a, a', z, z')
    (the measurement is linear between samples, the first guess its cubic), so its
    ``n_sub`` internal steps are one affine map, the same at every sample: about 100
    multiply-adds per sample in place of 50 per internal step. Shapes and the
    divergence rule as for :func:`vrpc_lanes`; a diverged lane's later outputs are zero.
    """
    n_samples, n_lanes = accel.shape
    u = np.empty(4)
    x = np.empty(7)
    for g in range(n_lanes):
        m = maps[g]
        for i in range(7):
            x[i] = state[g, i]
        frozen = diverged_at[g] >= 0
        for k in range(n_samples):
            if frozen:
                out_h[k, g] = 0.0
                out_accel[k, g] = 0.0
                continue
            a0 = accel[k, g]
            u[0] = a0
            if record_ends and k == n_samples - 1:
                u[1] = 0.0
            elif k == n_samples - 1:
                u[1] = (accel_next[g] - a0) / sample_dt
            else:
                u[1] = (accel[k + 1, g] - a0) / sample_dt
            u[2] = z_pre[k, g]
            u[3] = v_pre[k, g]
            for r in range(2):
                acc = 0.0
                for i in range(7):
                    acc += m[MAP_OC + 7 * r + i] * x[i]
                for i in range(4):
                    acc += m[MAP_OD + 4 * r + i] * u[i]
                if r == 0:
                    out_h[k, g] = acc
                else:
                    out_accel[k, g] = acc
            if not (abs(a0 - out_accel[k, g]) <= accel_limit[g]):
                diverged_at[g] = k + k_offset
                frozen = True
                for i in range(7):
                    x[i] = 0.0
                continue
            x0, x1, x2, x3, x4, x5, x6 = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
            for r in range(7):
                row = MAP_MM + 7 * r
                acc = (m[row] * x0 + m[row + 1] * x1 + m[row + 2] * x2 + m[row + 3] * x3
                       + m[row + 4] * x4 + m[row + 5] * x5 + m[row + 6] * x6)  # fmt: skip
                col = MAP_MN + 4 * r
                x[r] = (acc + m[col] * u[0] + m[col + 1] * u[1] + m[col + 2] * u[2]
                        + m[col + 3] * u[3])  # fmt: skip
        for i in range(7):
            state[g, i] = x[i]
