"""Virtual RPC on the whole car: the paper's loop with one PID controller per wheel, all
wheels on the one coupled model (:mod:`equiroad.models.vehicle`).

Each wheel's loop is the quarter car's (:func:`equiroad.methods.vrpc.loop.virtual_rpc`): its
first guess z_TE is its measured acceleration integrated twice, its error the first
guess less the model's wheel, its excitation h = z_TE + kp e + ki int(e) + kd e', its
rate likewise (explicit: the derivative term one internal step late, as the paper's;
implicit: the algebraic loop solved). The model is the whole car, stepped by zero-order
hold at the internal step, so each wheel's excitation moves the others through the body.

The coupled loop is linear in its state (the car's, and each wheel's integral, error and
acceleration error) and in each sample's input (per wheel the measurement, its slope to
the next sample, the first guess and its rate), so a sample's internal steps are one
affine map, read off by running the loop on a basis (:func:`coupled_sample_map`), as
the quarter car's lanes do, and without the states no output reads
(:func:`reduced_map`). ``kernel="steps"`` takes every internal step: the reference the
map is tested against.

A corner's loop may track another response at its corner than its wheel
(``tracked``): the body over it, or its travel (:data:`TRACKABLE`); its tracked position
is then another row of the car's coordinates (:func:`tracked_rows`) and the same map
runs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from equiroad.analysis.integration import double_integrate_into
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.methods.vrpc.common import (
    DIVERGENCE_FACTOR,
    PAPER_GAINS,
    check_gains,
    check_loop,
    internal_steps_per_sample,
)
from equiroad.working_arrays import SERIES_MAPPED_FROM

__all__ = [
    "GAIN_MARGIN",
    "KERNELS",
    "TRACKABLE",
    "corner_gains",
    "coupled_sample_map",
    "loop_radius",
    "reduced_map",
    "spectral_radius",
    "tracked_rows",
    "vehicle_vrpc",
]


class _Loop:
    """The coupled loop's pieces: the car's ZOH step and output rows, the gains."""

    def __init__(self, model, gains, fs: float, dt: float, loop: str,
                 tracked: tuple[str, ...] | None = None) -> None:  # fmt: skip
        from equiroad.models.discretize import zoh

        self.model = model
        self.gains = corner_gains(gains, len(model.corner_names))
        self.implicit = check_loop(loop) == "implicit"
        self.n_sub = internal_steps_per_sample(fs, dt)
        self.sample_dt = 1.0 / fs
        self.dt = self.sample_dt / self.n_sub
        a, b, _, _ = model.state_space()
        self.phi, self.gam = zoh(a, b, self.dt)
        self.nc = len(model.corner_names)
        n = a.shape[0] // 2
        # each loop's tracked position P = S q (the wheel's by default), and its
        # acceleration's rows of the state space (D: its own corner's h and h' only)
        self.track = tracked_rows(model, tracked)
        self.c_acc = self.track @ a[n:]
        self.d_acc = self.track @ b[n:]
        self.n = n
        self.size = a.shape[0]

    def substep(self, x, loop_state, inputs, tau):
        """One internal step from ``x`` (car, n x B), ``loop_state`` (3 nc x B: each
        wheel's integral, error, acceleration error) and the sample's ``inputs``
        (4 nc x B: a, a', z, z' per wheel), at ``tau`` s into the sample; every column
        a separate loop (B of them). Returns (x, loop_state, h, a_sim)."""
        nc = self.nc
        kp, ki, kd = (g[:, None] for g in self.gains)
        a0, slope, z0, v0 = (inputs[k * nc : (k + 1) * nc] for k in range(4))
        a_meas = a0 + slope * tau
        zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0))
        vp = v0 + tau * (a0 + 0.5 * tau * slope)
        e_int, e_prev, e_dd = (loop_state[k * nc : (k + 1) * nc] for k in range(3))
        e = zp - self.track @ x[: self.n]
        ed = vp - self.track @ x[self.n :]
        eig = e_int + 0.5 * self.dt * (e_prev + e)
        h = zp + kp * e + ki * eig + kd * ed
        d_h = np.diag(self.d_acc[:, :nc])[:, None]
        d_hd = np.diag(self.d_acc[:, nc:])[:, None]
        a_rest = self.c_acc @ x + d_h * h
        if self.implicit:
            hd = (vp + kp * ed + ki * e + kd * (a_meas - a_rest)) / (1.0 + kd * d_hd)
        else:
            hd = vp + kp * ed + ki * e + kd * e_dd
        a_sim = a_rest + d_hd * hd
        x_next = self.phi @ x + self.gam @ np.concatenate([h, hd])
        state_next = np.concatenate([eig, e, a_meas - a_sim])
        return x_next, state_next, h, a_sim


#: What a corner's loop can track, and the sign of P against the response: a travel
#: z_b - z_w is followed as z_w - z_b, which follows the road above the body's mode.
TRACKABLE = {"accel_unsprung": 1.0, "accel_sprung": 1.0, "suspension_deflection": -1.0}


def tracked_rows(model, tracked: tuple[str, ...] | None) -> np.ndarray:
    """The matrix S (corners x positions) of each corner's tracked position P = S q.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    tracked : tuple of str, optional
        Per corner (in corner order) the kind of response its loop tracks
        (:data:`TRACKABLE`); every wheel by default.
    """
    corners = model.corner_names
    nc = len(corners)
    nb = len(model._body_inertias())
    tracked = tracked or ("accel_unsprung",) * nc
    if len(tracked) != nc or any(kind not in TRACKABLE for kind in tracked):
        raise InputError(f"a loop per corner tracks one of {', '.join(TRACKABLE)} at its "
                         f"corner, got {tracked!r}", "targets")  # fmt: skip
    rows = np.zeros((nc, nb + nc))
    for i, ((x, y), kind) in enumerate(zip(model._positions(), tracked, strict=True)):
        body = np.zeros(nb + nc)
        body[:nb] = model.attachment(x, y)
        wheel = np.zeros(nb + nc)
        wheel[nb + i] = 1.0
        rows[i] = {"accel_unsprung": wheel, "accel_sprung": body,
                   "suspension_deflection": wheel - body}[kind]  # fmt: skip
    return rows


def corner_gains(gains, corners: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(kp, ki, kd)``, each one for every wheel or one per wheel (in corner order), as
    three arrays of one gain per wheel, checked.

    Parameters
    ----------
    gains : (kp, ki, kd)
        Each a number or a sequence of ``corners`` numbers.
    corners : int
        The car's corners.
    """
    out = []
    for name, value in zip(("kp", "ki", "kd"), gains, strict=True):
        values = np.atleast_1d(np.asarray(value, dtype=object))
        if values.size == 1:
            values = np.repeat(values, corners)
        if values.ndim != 1 or values.size != corners:
            raise InputError(f"gain {name} must be one number or one per corner ({corners}), "
                             f"got {value!r}")  # fmt: skip
        out.append(values)
    checked = [check_gains(p, i, d) for p, i, d in zip(*out, strict=True)]
    kp, ki, kd = (np.array(column) for column in zip(*checked, strict=True))
    return kp, ki, kd


def coupled_sample_map(model, gains, fs: float, dt: float, loop: str = "explicit",
                       tracked: tuple[str, ...] | None = None):  # fmt: skip
    """The coupled loop over one sample as ``(M, N, C, D)``: the state
    ``[car; per wheel integral, error, acceleration error]`` steps as ``M s + N u`` and
    the sample's outputs (every wheel's h, then its simulated acceleration) are
    ``C s + D u``, with u per wheel (a, a', z, z').

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    gains : (kp, ki, kd)
        Every wheel's PID gains, each one number or one per wheel.
    fs : float
        Sample rate (Hz).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    tracked : tuple of str, optional
        What each corner's loop tracks (:func:`tracked_rows`).
    """
    run = _Loop(model, gains, fs, dt, loop, tracked)
    n, nc = run.size, run.nc
    size, inputs = n + 3 * nc, 4 * nc
    basis = np.eye(size + inputs)
    x, state, u = basis[:n], basis[n:size], basis[size:]
    outputs = None
    for j in range(run.n_sub):
        x, state, h, a_sim = run.substep(x, state, u, j * run.dt)
        if j == 0:
            outputs = np.concatenate([h, a_sim])
    assert outputs is not None
    stepped = np.concatenate([x, state])
    return stepped[:, :size], stepped[:, size:], outputs[:, :size], outputs[:, size:]


def reduced_map(m: np.ndarray, n: np.ndarray, c: np.ndarray, d: np.ndarray):
    """The map without the states no output depends on: exact, since they never reach
    one. With ki = 0 (the paper's) each wheel's integral and the previous error that
    only feeds it drop out, 8 of the full car's 26 states, a third of a sample's cost.

    Parameters
    ----------
    m, n, c, d : ndarray
        The map of :func:`coupled_sample_map`.
    """
    used = np.any(c != 0.0, axis=0)
    while True:  # a state is used if a used state or an output reads it
        grown = used | np.any(m[used] != 0.0, axis=0)
        if np.array_equal(grown, used):
            break
        used = grown
    keep = np.flatnonzero(used)
    return (np.ascontiguousarray(m[np.ix_(keep, keep)]), np.ascontiguousarray(n[keep]),
            np.ascontiguousarray(c[:, keep]), d)  # fmt: skip


def loop_radius(model, gains, fs: float, dt: float = 1e-5, loop: str = "explicit",
                tracked: tuple[str, ...] | None = None) -> float:  # fmt: skip
    """The largest eigenvalue modulus of the loop's map over a sample, less the unit
    eigenvalues of states that feed nothing back (an unused integral): below 1 the loop
    settles, by that factor per sample; at or above 1 it diverges. Works for a quarter
    car's map too, given its matrix.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    gains : (kp, ki, kd)
        Every wheel's gains.
    fs : float
        Sample rate (Hz).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    tracked : tuple of str, optional
        What each corner's loop tracks (:func:`tracked_rows`).
    """
    m = coupled_sample_map(model, gains, fs, dt, loop, tracked)[0]
    return spectral_radius(m)


def spectral_radius(m: np.ndarray) -> float:
    """The largest eigenvalue modulus of a loop's map ``m``, less its unit eigenvalues.

    Parameters
    ----------
    m : ndarray
        The map over one sample (state to state).
    """
    eig = np.linalg.eigvals(m)
    moving = eig[np.abs(eig - 1.0) > 1e-7]
    return float(np.max(np.abs(moving))) if moving.size else 0.0


#: No first-order-hold term: the loop's map over a sample needs only the sample's input.
_NO_HOLD = np.zeros((0, 0))


def _inputs(measured: np.ndarray, fs: float, tracked: tuple[str, ...] | None = None):
    """Per sample (a, a', z, z') of every loop, (N, 4 nc), the first guesses z and the
    tracked accelerations: an acceleration integrated twice, a travel (as P, its sign
    turned) differenced twice (:data:`TRACKABLE`)."""
    from equiroad import working_arrays

    n, nc = measured.shape
    tracked = tracked or ("accel_unsprung",) * nc
    # one table (a long record's on a working file), each column written where it goes:
    # the inputs, and the first guesses and accelerations as views of it
    u = working_arrays.table_for(n, 4 * nc)
    accels, slope, z, v = (u[:, k * nc : (k + 1) * nc] for k in range(4))
    for i, kind in enumerate(tracked):
        if kind == "suspension_deflection":
            z[:, i] = TRACKABLE[kind] * measured[:, i]
            v[:, i] = np.gradient(z[:, i], 1.0 / fs, edge_order=2)
            accels[:, i] = np.gradient(v[:, i], 1.0 / fs, edge_order=2)
        else:  # a block at a time (a long record's columns are working files)
            for a, b in working_arrays.spans(n, working_arrays.BLOCK_ROWS):
                accels[a:b, i] = measured[a:b, i]
                working_arrays.release(u, measured)
            double_integrate_into(accels[:, i], fs, z[:, i], v[:, i], working_arrays.BLOCK_ROWS)
        slope[-1, i] = 0.0
        for a, b in working_arrays.spans(n - 1, working_arrays.BLOCK_ROWS):
            slope[a:b, i] = (accels[a + 1 : b + 1, i] - accels[a:b, i]) * fs
            working_arrays.release(u)
        working_arrays.release(u, measured)
    return u, z, accels


def _result(model, h: np.ndarray, simulated: np.ndarray, z: np.ndarray, accels: np.ndarray,
            gains, fs: float, step: float) -> dict[str, np.ndarray]:  # fmt: skip
    from equiroad import working_arrays

    peak = np.zeros(accels.shape[1])  # each column's largest magnitude, a block at a time
    for a, b in working_arrays.spans(accels.shape[0], working_arrays.BLOCK_ROWS):
        peak = np.maximum(peak, np.max(np.abs(accels[a:b]), axis=0))
        working_arrays.release(accels)
    limit = DIVERGENCE_FACTOR * np.maximum(peak, 1.0)
    # the first sample whose error is beyond the limit (or NaN), a block at a time
    k = working_arrays.first_where(
        accels.shape[0], lambda a, b: ~(np.abs(accels[a:b] - simulated[a:b]) <= limit).all(1),
        give_back=(accels, simulated),
    )  # fmt: skip
    if k is not None:
        kp, ki, kd = (float(np.max(g)) for g in gains)
        ratios = [c.unsprung_mass / c.tyre_damping for c in model.corners.values()
                  if c.tyre_damping > 0]  # fmt: skip
        bound = min(ratios) if ratios else float("inf")
        hint = (f"the derivative term reaches each tyre damper one step late, which bounds "
                f"kd below about the smallest m/c_t = {bound:.3g} of this car (the coupled "
                f"loop's bound is its corners' own; loop='implicit' removes it)")  # fmt: skip
        raise ReconstructionDiverged(kp, ki, kd, k / fs, step, hint=hint)
    out = {}
    for i, corner in enumerate(model.corner_names):  # (column-major: no copies)
        out[f"excitation_{corner}"] = _column(h[:, i])
        out[f"accel_simulated_{corner}"] = _column(simulated[:, i])
        # a copy: a view would hold the whole table of the loops' inputs
        out[f"preliminary_{corner}"] = working_arrays.offloaded(z[:, i], SERIES_MAPPED_FROM,
                                                                copy=True)  # fmt: skip
    return out


def _column(x: np.ndarray) -> np.ndarray:
    """A table's column as a contiguous ndarray: itself where it is (a column-major or
    mapped table's), else a copy."""
    return np.asarray(x) if x.flags.c_contiguous else np.ascontiguousarray(x)


#: How the loop steps: each sample as one map (default), or every internal step.
KERNELS = ("mapped", "steps")


def vehicle_vrpc(
    accels: Mapping[str, Any],
    fs: float,
    model: Any,
    kp: float | Sequence[float] | None = None,
    ki: float | Sequence[float] | None = None,
    kd: float | Sequence[float] | None = None,
    dt: float = 1e-5,
    loop: str = "explicit",
    kernel: str = "mapped",
    tracked: Mapping[str, str] | None = None,
) -> dict[str, np.ndarray]:
    """Virtual RPC with one PID loop per wheel on the whole car (module notes), from rest.

    Parameters
    ----------
    accels : mapping
        Corner -> its loop's measured response: its wheel's acceleration (m/s^2) by
        default, or what ``tracked`` names; all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    kp, ki, kd : float or sequence of float, optional
        Every wheel's gains, or one per wheel in corner order
        (:func:`~equiroad.tuning.vehicle_tuning.tune_vehicle_loops`). By default the
        paper's (25, 0, 0.194); with a loop tracking other than its wheel, the paper's
        halved until the loop is stable with twice them (:data:`GAIN_MARGIN`), as the
        quarter car's other targets are.
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    kernel : {"mapped", "steps"}
        ``"mapped"``: each sample's internal steps as one map (:func:`coupled_sample_map`);
        ``"steps"``: every internal step, in Python (the reference; slow: for tests).
    tracked : mapping, optional
        Corner -> the kind of response its loop tracks at that corner
        (:data:`TRACKABLE`: ``accel_unsprung``, the default; ``accel_sprung``, the body
        over the corner; ``suspension_deflection``, its travel, m).

    Returns
    -------
    dict
        Per corner ``excitation_<corner>`` (m), ``accel_simulated_<corner>`` (m/s^2, in
        the loop) and ``preliminary_<corner>`` (the first guess, m).

    Raises
    ------
    ReconstructionDiverged
        When a wheel's acceleration error exceeds 1000 times its measured peak.
    """
    from equiroad import working_arrays
    from equiroad.models.vehicle_simulate import outputs_in_blocks

    if kernel not in KERNELS:
        raise InputError(f"unknown kernel {kernel!r}; use one of: {', '.join(KERNELS)}", "kernel")
    kinds = None
    if tracked is not None:
        unknown = [c for c in tracked if c not in model.corner_names]
        if unknown:
            raise InputError(f"unknown corner {unknown[0]!r}", "tracked")
        kinds = tuple(tracked.get(c, "accel_unsprung") for c in model.corner_names)
        tracked_rows(model, kinds)  # checked before any work
    data = model.corner_columns(accels, fs, "response", "accels")
    u, z, tracked_accels = _inputs(data, fs, kinds)
    nc = data.shape[1]
    gains = _default_gains((kp, ki, kd), model, fs, dt, loop, kinds)
    if kernel == "steps":
        run = _Loop(model, gains, fs, dt, loop, kinds)
        h, simulated = _stepped(run, u)
        return _result(model, h, simulated, z, tracked_accels, run.gains, fs, run.dt)
    m, n_map, c, d = reduced_map(*coupled_sample_map(model, gains, fs, dt, loop, kinds))
    out = working_arrays.table_for(u.shape[0], c.shape[0])  # a long record's on disk
    state = np.zeros(m.shape[0])
    for start, y in outputs_in_blocks(m, n_map, _NO_HOLD, c, d, lambda a, b: u[a:b],
                                      u.shape[0], state):  # fmt: skip
        out[start : start + y.shape[0]] = y
        working_arrays.release(out, u)
    step = 1.0 / (fs * internal_steps_per_sample(fs, dt))
    checked = corner_gains(gains, nc)
    return _result(model, out[:, :nc], out[:, nc:], z, tracked_accels, checked, fs, step)


#: Other targets' default gains: the paper's halved until the loop is stable with this
#: many times them.
GAIN_MARGIN = 2.0


def _default_gains(gains, model, fs, dt, loop, kinds):
    """The gains given, or the defaults (see :func:`vehicle_vrpc`)."""
    paper = (PAPER_GAINS["kp"], PAPER_GAINS["ki"], PAPER_GAINS["kd"])
    if all(g is not None for g in gains):
        return gains
    if any(g is not None for g in gains):  # those given, the paper's for the rest
        return tuple(p if g is None else g for g, p in zip(gains, paper, strict=True))
    if kinds is None or all(k == "accel_unsprung" for k in kinds):
        return paper
    scale = 1.0
    for _ in range(30):
        trial = tuple(scale * GAIN_MARGIN * p for p in paper)
        if loop_radius(model, trial, fs, dt, loop, kinds) < 1.0:
            return tuple(scale * p for p in paper)
        scale *= 0.5
    raise InputError("no stable default gains for these targets: give kp, ki, kd", "targets")


def _stepped(run: _Loop, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every wheel's h and in-loop acceleration, taking every internal step."""
    n, nc = u.shape[0], run.nc
    x = np.zeros((run.size, 1))
    state = np.zeros((3 * nc, 1))
    h_out, a_out = np.empty((n, nc)), np.empty((n, nc))
    for k in range(n):
        inputs = u[k][:, None]
        for j in range(run.n_sub):
            x, state, h, a_sim = run.substep(x, state, inputs, j * run.dt)
            if j == 0:
                h_out[k], a_out[k] = h[:, 0], a_sim[:, 0]
                if k == n - 1:
                    break
    return h_out, a_out
