"""Closed-loop frequency response and stability of the Virtual RPC loop (linear models).

For a linear model the paper's loop is linear and time-invariant. With G(s) the
excitation-to-wheel-displacement response and C(s) = kp + ki/s + kd s the PID, the
preliminary excitation is z_TE = G H, the twice-integrated error E = G (H - Ĥ) and
Ĥ = z_TE + C E, so the estimate follows the true excitation as

    T(s) = Ĥ/H = G (1 + C) / (1 + C G),    1 - T(s) = (1 - G) / (1 + C G).

That is the continuous-time oracle. :func:`discrete_loop` writes the loop exactly as the
compiled kernel runs it (one internal step dt, derivative term one step late) as a
discrete state-space system; its response tends to T as dt -> 0 and its spectral radius
decides stability at a finite step.
"""

from __future__ import annotations

import numpy as np

from equiroad.models.discretize import zoh
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "closed_loop_response",
    "derivative_gain_bound",
    "discrete_closed_loop_response",
    "discrete_loop",
    "pid_response",
    "spectral_radius",
    "stability_hint",
]


def pid_response(frequency_hz: np.ndarray, kp: float, ki: float, kd: float) -> np.ndarray:
    """C(jw) = kp + ki/(jw) + kd jw of the PID acting on the integrated error.

    Parameters
    ----------
    frequency_hz : ndarray
        Frequencies (Hz).
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    """
    s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return kp + (ki / s if ki else 0.0) + kd * s


def closed_loop_response(
    model: QuarterCar, frequency_hz: np.ndarray, kp: float, ki: float, kd: float
) -> np.ndarray:
    """Continuous-time response T(jw) from true to estimated excitation.

    Parameters
    ----------
    model : QuarterCar
    frequency_hz : array_like
        Frequencies (Hz).
    kp, ki, kd : float
        PID gains.

    Returns
    -------
    ndarray of complex
        T(jw); the steady-state estimate of a sine A sin(wt) is A|T| sin(wt + arg T).
    """
    g = model.frequency_response(frequency_hz)["unsprung_displacement"]
    c = pid_response(frequency_hz, kp, ki, kd)
    return g * (1.0 + c) / (1.0 + c * g)


def discrete_loop(
    model: QuarterCar, dt: float, kp: float, ki: float, kd: float, loop: str = "explicit"
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The loop as the kernel runs it: a discrete state-space system ``(A, B, C, D)``.

    ``loop="implicit"`` is the variant that solves h' from the current e'' exactly.

    State ``[z_M, z_M', z_m, z_m', ∫e(n-1), e(n-1), e''(n-1)]``; inputs
    ``[z_TE, z_TE', a_T]`` (preliminary excitation, its rate, measured acceleration) at
    each internal step of ``dt`` seconds; outputs ``[h, a_S]`` (estimated excitation,
    simulated acceleration). Built from the recurrence documented in
    :func:`equiroad.methods.vrpc.kernels.vrpc_chunk`.

    Parameters
    ----------
    model : QuarterCar
        The vehicle model.
    dt : float
        Internal step (s).
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    """
    a, b, c, d = model.state_space()
    phi, gam = zoh(a, b, dt)
    c_acc, d_acc = c[0], d[0]
    n = 7

    def row(*pairs: tuple[int, float]) -> np.ndarray:
        out = np.zeros(n)
        for index, value in pairs:
            out[index] += value
        return out

    # e = z_TE - z_m, e' = z_TE' - z_m', ∫e by the trapezoid rule
    e_x, e_w = row((2, -1.0)), np.array([1.0, 0.0, 0.0])
    ed_x, ed_w = row((3, -1.0)), np.array([0.0, 1.0, 0.0])
    ei_x, ei_w = row((4, 1.0), (5, dt / 2)) + dt / 2 * e_x, dt / 2 * e_w
    # h = z_TE + kp e + ki ∫e + kd e';  h' = z_TE' + kp e' + ki e + kd e''(n-1)
    h_x = kp * e_x + ki * ei_x + kd * ed_x
    h_w = np.array([1.0, 0.0, 0.0]) + kp * e_w + ki * ei_w + kd * ed_w
    if loop == "implicit":
        # h' (1 + kd d_h') = z_TE' + kp e' + ki e + kd (a_T - c x - d_h h)
        rest_x = np.concatenate([c_acc, np.zeros(3)]) + d_acc[0] * h_x
        rest_w = d_acc[0] * h_w
        scale = 1.0 / (1.0 + kd * d_acc[1])
        hd_x = (kp * ed_x + ki * e_x - kd * rest_x) * scale
        hd_w = (
            np.array([0.0, 1.0, 0.0])
            + kp * ed_w
            + ki * e_w
            + kd * (np.array([0.0, 0.0, 1.0]) - rest_w)
        ) * scale
    else:
        hd_x = kp * ed_x + ki * e_x + row((6, kd))
        hd_w = np.array([0.0, 1.0, 0.0]) + kp * ed_w + ki * e_w
    s_x = np.concatenate([c_acc, np.zeros(3)]) + d_acc[0] * h_x + d_acc[1] * hd_x
    s_w = d_acc[0] * h_w + d_acc[1] * hd_w
    am = np.vstack(
        [
            np.hstack([phi, np.zeros((4, 3))])
            + np.outer(gam[:, 0], h_x)
            + np.outer(gam[:, 1], hd_x),
            ei_x,
            e_x,
            -s_x,
        ]
    )
    bm = np.vstack(
        [
            np.outer(gam[:, 0], h_w) + np.outer(gam[:, 1], hd_w),
            ei_w,
            e_w,
            np.array([0.0, 0.0, 1.0]) - s_w,
        ]
    )
    return am, bm, np.vstack([h_x, s_x]), np.vstack([h_w, s_w])


def discrete_closed_loop_response(
    model: QuarterCar,
    frequency_hz: np.ndarray,
    kp: float,
    ki: float,
    kd: float,
    dt: float,
    loop: str = "explicit",
) -> np.ndarray:
    """Response from true to estimated excitation of the loop run at step ``dt``.

    The inputs are the exact preliminary excitation, its rate and the measured
    acceleration of a true excitation e^{jwt}: G, jw G and -w^2 G.

    Parameters
    ----------
    model : QuarterCar
        The vehicle model.
    frequency_hz : ndarray
        Frequencies (Hz).
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    dt : float
        Internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    am, bm, cm, dm = discrete_loop(model, dt, kp, ki, kd, loop)
    g = model.frequency_response(f)["unsprung_displacement"]
    jw = 2j * np.pi * f
    out = np.empty(f.shape, dtype=complex)
    eye = np.eye(am.shape[0])
    for i, (z, w) in enumerate(zip(np.exp(jw * dt), jw, strict=True)):
        inputs = np.array([1.0, w, w * w]) * g[i]
        state = np.linalg.solve(z * eye - am, bm @ inputs)
        out[i] = cm[0] @ state + dm[0] @ inputs
    return out.reshape(np.shape(frequency_hz))


def spectral_radius(
    model: QuarterCar, dt: float, kp: float, ki: float, kd: float, loop: str = "explicit"
) -> float:
    """Largest pole magnitude of the discrete loop; below 1 means stable.

    The double integration of the measurement happens before the loop (its poles at
    z = 1 are not in :func:`discrete_loop`). With ki = 0 the error integral is not fed
    back and leaves an unobservable pole at exactly 1, which is ignored here.

    Parameters
    ----------
    model, dt, kp, ki, kd, loop
        The loop, as :func:`discrete_loop` takes it.
    """
    am = discrete_loop(model, dt, kp, ki, kd, loop)[0]
    if ki == 0.0:
        am = np.delete(np.delete(am, 4, axis=0), 4, axis=1)
    return float(np.max(np.abs(np.linalg.eigvals(am))))


def derivative_gain_bound(model: QuarterCar) -> float:
    """Leading-order stability bound of the literal loop on kd: m / c_m.

    The derivative term reaches the tyre damper through h' one step late, and the tyre
    damper returns it into the acceleration error with gain c_m/m, so the error obeys
    e''[n] ≈ -kd (c_m/m) e''[n-1] + ...; it grows when kd c_m / m > 1. The exact bound
    at a finite step follows from :func:`spectral_radius`.

    Parameters
    ----------
    model : QuarterCar
        The vehicle model.
    """
    return model.unsprung_mass / model.tyre_damping if model.tyre_damping > 0 else np.inf


def stability_hint(model: QuarterCar, kd: float, implicit: bool) -> str:
    """What to try when the loop with derivative gain ``kd`` diverged on ``model``.

    Parameters
    ----------
    model : QuarterCar
        The linear quarter car.
    kd : float
        The derivative gain.
    implicit : bool
        Whether the loop was the implicit one (no one-step lag on the derivative term).
    """
    bound = derivative_gain_bound(model)
    if not implicit and kd >= 0.9 * bound:
        return (
            f"the derivative term reaches the tyre damper one step late, which bounds kd below "
            f"about m/c_m = {bound:.3g} for this model (loop='implicit' removes this bound)"
        )
    return "try smaller gains"
