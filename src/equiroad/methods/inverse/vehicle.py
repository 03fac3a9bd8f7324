"""The causal inverse of a half or full car (:mod:`equiroad.models.vehicle`): every
corner's road from every wheel's measured acceleration, in one pass in time.

The quarter car's causal inverse (:func:`equiroad.methods.inverse.causal.causal_inverse`)
generalised. Each wheel's acceleration, taken as linear between samples, is integrated
twice to its motion z_i; the body follows the wheels through its own equations (the
body rows of M q'' + C q' + K q, which no road enters: heave, pitch and roll driven by
every suspension and anti-roll bar); each wheel's equation then gives its tyre force::

    F_i = m_i a_i + (suspension and bar forces on the wheel)   (N)

and the tyre, c_t u' + k_t u = F with u = h - z, gives the road h = z + u (time
constant c_t / k_t; with an undamped tyre u = F / k_t). These form one linear system
driven by the four accelerations, discretised exactly (first-order hold), so the estimate
is exact for piecewise-linear measurements from rest; the samples are first corrected
for their straight-line interpolation as the quarter car's are
(:func:`~equiroad.methods.inverse.causal.interpolation_corrected`).

The body's state is not observable from the wheels' accelerations (any body motion is
matched by other roads) and starts at rest: its transient fades within a few seconds,
as the quarter car's does.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["vehicle_inverse", "vehicle_inverse_system"]


def vehicle_inverse_system(model: Any) -> tuple[Any, ...]:
    """The inverse as a linear system ``(A, B, C, D, x_rest)`` driven by the wheels'
    accelerations (one per corner, in :attr:`corner_names` order).

    State: the wheels' z and z', the body's coordinates and their rates, and u = h - z
    of each damped tyre. Outputs: every corner's h, then its h' (the undamped tyres'
    rates are zero here: left to the re-simulation's differences), then its z.
    ``x_rest(a0)`` is the state at rest carrying the first sample's wheel inertia.

    Parameters
    ----------
    model : HalfCar or FullCar
        The vehicle.
    """
    mass, damping, stiffness, bk, bc = model.second_order()
    nc = len(model.corner_names)
    n = mass.shape[0]
    nb = n - nc
    corners = list(model.corners.values())
    k_t = np.array([c.tyre_stiffness for c in corners])
    c_t = np.array([c.tyre_damping for c in corners])
    damped = np.flatnonzero(c_t > 0)
    nu = damped.size
    # state layout
    iz, iv, ip, iw, iu = 0, nc, 2 * nc, 2 * nc + nb, 2 * nc + 2 * nb
    size = iu + nu
    a = np.zeros((size, size))
    b = np.zeros((size, nc))
    a[iz:iv, iv:ip] = np.eye(nc)
    b[iv:ip] = np.eye(nc)
    body_inv = np.linalg.inv(mass[:nb, :nb])
    # the body rows: M_bb p'' = -(C_bb p' + K_bb p + C_bw z' + K_bw z)
    a[ip:iw, iw:iu] = np.eye(nb)
    a[iw:iu, ip:iw] = -body_inv @ stiffness[:nb, :nb]
    a[iw:iu, iw:iu] = -body_inv @ damping[:nb, :nb]
    a[iw:iu, iz:iv] = -body_inv @ stiffness[:nb, nb:]
    a[iw:iu, iv:ip] = -body_inv @ damping[:nb, nb:]
    # the tyre forces F = M_ww a + C_wb p' + (C_ww - C_t) z' + K_wb p + (K_ww - K_t) z
    f_x = np.zeros((nc, size))
    f_x[:, ip:iw] = stiffness[nb:, :nb]
    f_x[:, iw:iu] = damping[nb:, :nb]
    f_x[:, iz:iv] = stiffness[nb:, nb:] - np.diag(k_t)
    f_x[:, iv:ip] = damping[nb:, nb:] - np.diag(c_t)
    f_a = mass[nb:, nb:]
    del bk, bc
    for j, tyre in enumerate(damped.tolist()):  # u' = (F - k_t u) / c_t
        a[iu + j] = f_x[tyre] / c_t[tyre]
        a[iu + j, iu + j] -= k_t[tyre] / c_t[tyre]
        b[iu + j] = f_a[tyre] / c_t[tyre]
    c_out = np.zeros((3 * nc, size))
    d_out = np.zeros((3 * nc, nc))
    for i in range(nc):
        c_out[i, iz + i] = 1.0
        c_out[2 * nc + i, iz + i] = 1.0
        if i in damped:
            where = int(np.flatnonzero(damped == i)[0])
            c_out[i, iu + where] = 1.0  # h = z + u
            c_out[nc + i] = a[iu + where]  # h' = z' + u'
            c_out[nc + i, iv + i] += 1.0
            d_out[nc + i] = b[iu + where]
        else:  # h = z + F / k_t, algebraic
            c_out[i] += f_x[i] / k_t[i]
            d_out[i] = f_a[i] / k_t[i]

    def x_rest(a0: np.ndarray) -> np.ndarray:
        x = np.zeros(size)
        force = f_a @ a0  # at rest only the wheels' inertia loads the tyres
        for j, i in enumerate(damped):
            x[iu + j] = force[i] / k_t[i]
        return x

    return a, b, c_out, d_out, x_rest


def vehicle_inverse(
    accels: Mapping[str, Any],
    fs: float,
    model: Any,
    outputs: tuple[str, ...] = ("excitation", "excitation_rate", "wheel"),
) -> dict[str, np.ndarray]:
    """Every corner's road from every wheel's acceleration, from rest.

    Parameters
    ----------
    accels : mapping
        Corner -> its wheel's vertical acceleration (m/s^2), all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The vehicle.
    outputs : tuple of str
        Which series to give (each its own output row: a few are the same numbers as
        all, in a fraction of the memory).

    Returns
    -------
    dict
        ``excitation_<corner>`` (m), ``excitation_rate_<corner>`` (m/s; None-like zeros
        for an undamped tyre) and ``wheel_<corner>`` (the twice-integrated wheel, m),
        those of ``outputs``; a long record's mapped from working files
        (:func:`~equiroad.working_arrays.table_for`), resident only while used.
    """
    from equiroad import working_arrays
    from equiroad.errors import InputError
    from equiroad.models.discretize import foh
    from equiroad.models.vehicle_simulate import outputs_in_blocks

    kinds = ("excitation", "excitation_rate", "wheel")  # the system's output rows, in order
    unknown = [kind for kind in outputs if kind not in kinds]
    if unknown:
        raise InputError(f"must be among {', '.join(kinds)}, got {unknown[0]!r}", "outputs")
    corners = model.corner_names
    accel = model.corner_columns(accels, fs, "acceleration", "accels")
    a, b, c, d, x_rest = vehicle_inverse_system(model)
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    n = accel.shape[0]
    names = [f"{kind}_{corner}" for kind in kinds for corner in corners]
    rows = [k for k, name in enumerate(names) if name.rsplit("_", 1)[0] in outputs]
    # a long record's outputs on working files, resident only while used
    table = working_arrays.table_for(n, len(rows))
    result = {names[k]: np.asarray(table[:, j]) for j, k in enumerate(rows)}  # (not memmaps)

    def corrected(first: int, stop: int) -> np.ndarray:
        # interpolation_corrected's numbers a block at a time (a sample either side)
        lo, hi = max(0, first - 1), min(n, stop + 1)
        x = np.asarray(accel[lo:hi], dtype=float)
        out = x.copy()
        if x.shape[0] > 2:  # the window's own edges are the record's, or not read
            out[1:-1] += (2.0 * x[1:-1] - x[:-2] - x[2:]) / 12.0
        return out[first - lo : first - lo + (stop - first)]

    state = x_rest(np.asarray(accel[0], dtype=float))
    for start, y in outputs_in_blocks(phi, gam0, gam1, c[rows], d[rows], corrected, n, state):
        table[start : start + y.shape[0]] = y
        working_arrays.release(table, accel)
    return result
