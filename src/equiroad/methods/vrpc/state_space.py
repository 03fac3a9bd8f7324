"""Virtual RPC on a model from data (:class:`~equiroad.models.state_space.StateSpaceModel`),
where its loop's stability can be shown.

The paper's loop tracks a position: P, the double integral of the target acceleration
y = C x + D h + E h' of the model, against z_TE, the measured acceleration a_T integrated
twice. With the error e = z_TE - P the excitation is

    h  = z_TE + kp e + ki int(e) + kd e',
    h' = z_TE' + kp e' + ki e + kd e'',   e'' = a_T - y,

and h' reaches y through E (a tyre damper's c_t h' / m): an algebraic loop, solved
exactly, h' (1 + kd E) = z_TE' + kp e' + ki e + kd (a_T - C x - D h) (the quarter car's
``loop="implicit"``). Everything is linear, so the loop is one linear system in the
state [x; P; P'; z_TE; z_TE'; int(e)] driven by a_T alone (z_TE and z_TE' are its
integrals). It is discretised exactly at the sample rate for a_T linear between samples,
as the compiled loop interpolates it; no internal step is needed.

**Stability shown**: the loop's poles, the eigenvalues of that system without the two
reference integrators (which only feed it) and without int(e) when ki = 0 (it feeds
nothing). With every pole's real part below zero the loop settles; otherwise it is
refused, naming the pole. Table 2's gains are the wheel's; when they are not given
they are halved until the loop is stable with :data:`~equiroad.methods.vrpc.targets.
GAIN_MARGIN` times them, as for a quarter car's other targets.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction

__all__ = ["closed_loop", "loop_poles", "stable_gains", "virtual_rpc_state_space"]

#: The targets the loop can track: accelerations, whose double integral is a position.
TRACKED = ("accel_unsprung", "accel_sprung")
#: Halvings of the gains tried at most.
_MAX_HALVINGS = 12


def closed_loop(model: Any, target: str, kp: float, ki: float, kd: float):
    """The loop as a linear system ``X' = A X + B a_T`` with outputs ``h = H X`` and
    ``y = Y X + Yd a_T`` (module notes).

    Parameters
    ----------
    model : StateSpaceModel
        The model from data.
    target : str
        The tracked acceleration (one of its responses).
    kp, ki, kd : float
        The PID gains.

    Returns
    -------
    a, b, h, y, yd : ndarray
        The system's matrices; the state is ``[x (n); P; P'; z_TE; z_TE'; int(e)]``.
    """
    k = model.row(target)
    n = model.order
    size = n + 5
    ip, iv, iz, iw, ie = n, n + 1, n + 2, n + 3, n + 4
    c = np.zeros(size)
    c[:n] = model.c[k]
    d, e_gain = float(model.d[k]), float(model.e[k])
    unit = np.eye(size)
    err = unit[iz] - unit[ip]  # e = z_TE - P
    err_rate = unit[iw] - unit[iv]  # e' = z_TE' - P'
    h = unit[iz] + kp * err + ki * unit[ie] + kd * err_rate
    denominator = 1.0 + kd * e_gain
    if abs(denominator) < 1e-9:
        raise InputError(f"1 + kd E = {denominator:.3g}: the loop's algebraic loop has no "
                         f"solution for this kd", "kd")  # fmt: skip
    # h' = (z_TE' + kp e' + ki e + kd (a_T - C x - D h)) / (1 + kd E): its state part
    # and its a_T part
    rate = (unit[iw] + kp * err_rate + ki * err - kd * (c + d * h)) / denominator
    rate_input = kd / denominator
    y = c + d * h + e_gain * rate
    yd = e_gain * rate_input
    a = np.zeros((size, size))
    b = np.zeros(size)
    a[:n] = model.a @ np.eye(n, size) + np.outer(model.b, h)
    a[ip] = unit[iv]
    a[iv], b[iv] = y, yd
    a[iz] = unit[iw]
    b[iw] = 1.0
    a[ie] = err
    return a, b, h, y, yd


def loop_poles(model: Any, target: str, kp: float, ki: float, kd: float) -> np.ndarray:
    """The loop's poles (1/s): the eigenvalues of :func:`closed_loop`'s system without
    the reference integrators, without int(e) when ki = 0, and without the modes the
    measurement cannot reach.

    Parameters
    ----------
    model, target, kp, ki, kd
        As for :func:`closed_loop`.
    """
    a, b = closed_loop(model, target, kp, ki, kd)[:2]
    n = model.order
    keep = list(range(n + 2)) + ([n + 4] if ki != 0 else [])
    loop = a[np.ix_(keep, keep)]
    # what drives the loop: the measurement, directly and through z_TE, z_TE'
    drive = np.column_stack([b[keep], a[np.ix_(keep, [n + 2, n + 3])]])
    values, left = np.linalg.eig(loop.T)
    # a mode no input reaches stays at rest (Popov-Belevitch-Hautus): where the model's
    # response has its double zero at 0, P - z and P' - z' of a wheel it also holds are
    # such modes, at 0; they are left out
    reach = np.linalg.norm(left.conj().T @ drive, axis=1)
    scale = np.linalg.norm(drive) * np.linalg.norm(left, axis=0)
    return values[reach > 1e-9 * np.maximum(scale, 1e-300)]


def stable_gains(model: Any, target: str, kp: float, ki: float, kd: float,
                 margin: float) -> tuple[tuple[float, float, float], int]:  # fmt: skip
    """``(kp, ki, kd)`` halved until the loop is stable with ``margin`` times them, and
    the number of halvings.

    Parameters
    ----------
    model : StateSpaceModel
        The model from data.
    target : str
        The tracked acceleration.
    kp, ki, kd : float
        The gains to start from.
    margin : float
        The loop must be stable at this many times the gains returned.

    Raises
    ------
    InputError
        When no halving within 12 makes it stable.
    """
    for halvings in range(_MAX_HALVINGS + 1):
        gains = tuple(g * 0.5**halvings for g in (kp, ki, kd))
        if np.max(loop_poles(model, target, *(margin * g for g in gains)).real) < 0:
            return (gains[0], gains[1], gains[2]), halvings
    raise InputError(f"no stable loop on the model from data for {target!r} by halving "
                     f"({kp:g}, {ki:g}, {kd:g}) {_MAX_HALVINGS} times; use kalman, inverse "
                     f"or rpc", "target")  # fmt: skip


def virtual_rpc_state_space(
    measured: np.ndarray,
    fs: float,
    model: Any,
    target: str,
    gains: tuple[float, float, float],
    highpass_hz: float | None = None,
    note: str | None = None,
) -> Reconstruction:
    """Virtual RPC through a model from data (module notes).

    Parameters
    ----------
    measured : ndarray
        The target as measured (m/s^2).
    fs : float
        Sample rate (Hz).
    model : StateSpaceModel
        The model from data.
    target : str
        The tracked acceleration, one of the model's responses.
    gains : (kp, ki, kd)
        The PID gains.
    highpass_hz : float, optional
        As for :func:`equiroad.methods.vrpc.loop.virtual_rpc`.
    note : str, optional
        Where the gains came from, for the parameters.

    Returns
    -------
    Reconstruction
        ``parameters``: the gains, ``loop`` (continuous, exact at the sample rate),
        ``slowest_pole_1_s`` (the largest real part of the loop's poles).

    Raises
    ------
    InputError
        For a target it cannot track, or gains whose loop is not stable (the pole named).
    """
    from equiroad.methods.vrpc.common import preliminary_excitation
    from equiroad.models.discretize import foh
    from equiroad.models.vehicle_simulate import propagate_outputs

    if target not in TRACKED:
        raise InputError(f"vrpc tracks an acceleration ({', '.join(TRACKED)}) of a model "
                         f"from data, not {target!r}; use kalman, inverse or rpc",
                         "target")  # fmt: skip
    model.row(target)
    kp, ki, kd = (float(g) for g in gains)
    poles = loop_poles(model, target, kp, ki, kd)
    slowest = poles[int(np.argmax(poles.real))]
    if slowest.real >= 0:
        raise InputError(f"({kp:g}, {ki:g}, {kd:g}): the loop through the model from data is "
                         f"not stable (a pole at {slowest.real:.3g} {slowest.imag:+.3g}j 1/s); "
                         f"give smaller gains, or leave them to the default", "kp")  # fmt: skip
    a_meas, z_pre, v_pre = preliminary_excitation(
        check_signal(measured, fs, f"measured {target}"), fs, highpass_hz
    )
    a, b, h_row, y_row, yd = closed_loop(model, target, kp, ki, kd)
    phi, gam0, gam1 = foh(a, b[:, None], 1.0 / fs)
    state = np.zeros(a.shape[0])
    state[model.order + 2], state[model.order + 3] = z_pre[0], v_pre[0]
    out = propagate_outputs(phi, gam0, gam1, np.ascontiguousarray(np.stack([h_row, y_row])),
                            np.array([[0.0], [yd]]), np.ascontiguousarray(a_meas[:, None]),
                            state)  # fmt: skip
    parameters: dict[str, Any] = {
        "kp": kp, "ki": ki, "kd": kd, "loop": "continuous, exact at the sample rate",
        "highpass_hz": highpass_hz, "targets": [target],
        "slowest_pole_1_s": float(slowest.real),
    }  # fmt: skip
    if note:
        parameters["gains_from"] = note
    return Reconstruction(
        time=np.arange(a_meas.size) / fs,
        excitation=out[:, 0],
        accel_simulated=out[:, 1],
        accel_measured=a_meas,
        preliminary_excitation=z_pre,
        method="vrpc",
        parameters=parameters,
        model=model,
    )
