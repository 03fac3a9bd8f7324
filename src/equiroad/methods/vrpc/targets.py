"""Virtual RPC on another measured response than the wheel acceleration.

The paper's loop is a black box: the model's output against the measured output. Each
target of the quarter car is the second derivative of a combination of positions,
P = p_M z_M + p_m z_m, or that combination itself:

==========================  ==================================  ===================
target                      P                                   measured -> P''
==========================  ==================================  ===================
``accel_unsprung``          z_m (the paper's)                   a_m
``accel_sprung``            z_M                                 a_M
``tyre_force``              (M z_M + m z_m) / (M + m), the      F / (M + m): the
                            centre of mass                      dynamic balance
                                                                F = M a_M + m a_m
``suspension_deflection``   z_m - z_M, minus the measured       (P itself, and its
                            deflection: it follows the road     derivatives by
                            above the body's mode               differences)
==========================  ==================================  ===================

The loop then runs unchanged on P in place of z_m: z_TE is the measured P (twice
integrated for an acceleration), e = z_TE - P of the model, h = z_TE + PID(e). The
compiled kernel tracks states 2 and 3, so the model is written in the coordinates
[q, q', P, P'] (q the other position) by an exact change of state basis.

The loop's stability depends on the target's response G = P / h. With Table 1's car
and Table 2's gains the loop is stable for the wheel, the travel and the tyre force
and unstable for the body (a closed-loop pole at +1.4 1/s): the body's response falls
as 1/s^3 above the wheel hop, so the gain crosses over where its phase is past -180
degrees. The default gains for another target are Table 2's, halved until the
continuous loop is stable with twice them (a gain margin of at least 2).
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from equiroad.errors import InputError
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "ACCELERATION_TARGETS",
    "GAIN_MARGIN",
    "closed_loop_stable",
    "position_combination",
    "target_coordinates",
    "target_gains",
    "tracked_measurement",
]

#: Targets the loop twice-integrates (accelerations and the tyre force).
ACCELERATION_TARGETS = ("accel_unsprung", "accel_sprung", "tyre_force")
#: The default gains for another target keep the loop stable at this many times them.
GAIN_MARGIN = 2.0
#: Halvings of Table 2's gains tried at most.
_MAX_HALVINGS = 12


def position_combination(model: QuarterCar, target: str) -> tuple[float, float]:
    """(p_M, p_m) of the position P = p_M z_M + p_m z_m the loop tracks for ``target``.

    Parameters
    ----------
    model : QuarterCar
        The linear car (its masses weigh the centre of mass).
    target : str
        A name of :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`.
    """
    big, small = model.sprung_mass, model.unsprung_mass
    return {
        "accel_unsprung": (0.0, 1.0),
        "accel_sprung": (1.0, 0.0),
        "tyre_force": (big / (big + small), small / (big + small)),
        "suspension_deflection": (-1.0, 1.0),
    }[target]


def tracked_measurement(measured: np.ndarray, model: QuarterCar, target: str):
    """What the loop compares with P'' (m/s^2), or with P itself for the travel.

    Parameters
    ----------
    measured : ndarray
        The measured target (SI).
    model : QuarterCar
        The car (its masses for the tyre force).
    target : str
        The target.

    Returns
    -------
    kind : str
        ``"acceleration"`` with P'' (the measured acceleration, or the tyre force over
        M + m), or ``"position"`` with P = minus the deflection (m).
    values : ndarray
        Those values.
    """
    y = np.asarray(measured, dtype=float)
    if target == "tyre_force":
        return "acceleration", y / (model.sprung_mass + model.unsprung_mass)
    if target == "suspension_deflection":
        return "position", -y
    return "acceleration", y


def target_coordinates(phi, gam, c, d, model: QuarterCar, target: str):
    """The discrete model in coordinates [q, q', P, P'] and the output row of P''.

    Parameters
    ----------
    phi, gam : ndarray
        The step's state transition (4, 4) and input matrix (4, 2), state
        [z_M, z_M', z_m, z_m'].
    c, d : ndarray
        The model's output matrices (rows: wheel and body accelerations first).
    model : QuarterCar
        The car.
    target : str
        The target.

    Returns
    -------
    phi, gam, c_acc, d_acc : ndarray
        phi' = T phi T^-1, gam' = T gam and P'' = c_acc x' + d_acc (h, h').
    """
    p_body, p_wheel = position_combination(model, target)
    if p_wheel == 0.0:  # P is the body's position: q is the wheel's
        basis = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [p_body, 0, 0, 0], [0, p_body, 0, 0.0]])
    else:
        basis = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [p_body, 0, p_wheel, 0],
                          [0, p_body, 0, p_wheel]], dtype=float)  # fmt: skip
    inverse = np.linalg.inv(basis)
    c_acc = (p_body * c[1] + p_wheel * c[0]) @ inverse
    d_acc = p_body * d[1] + p_wheel * d[0]
    return basis @ phi @ inverse, basis @ gam, c_acc, d_acc


def _response_polynomials(model: QuarterCar, target: str) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of G(s) = P / h (with h' = s h)."""
    a, b, _, _ = model.state_space()
    p_body, p_wheel = position_combination(model, target)
    row = np.array([[p_body, 0.0, p_wheel, 0.0]])
    num0, den = signal.ss2tf(a, b[:, [0]], row, np.zeros((1, 1)))
    num1, _ = signal.ss2tf(a, b[:, [1]], row, np.zeros((1, 1)))
    num = np.polyadd(num0[0], np.polymul(num1[0], [1.0, 0.0]))
    # ss2tf leaves rounding residue (1e-14) in the leading coefficients, which would
    # be spurious roots far out
    num = np.where(np.abs(num) > 1e-10 * np.max(np.abs(num)), num, 0.0)
    return np.trim_zeros(num, "f"), np.asarray(den, dtype=float).ravel()


def closed_loop_stable(model: QuarterCar, target: str, kp: float, ki: float, kd: float) -> bool:
    """Whether the continuous loop 1 + C(s) G(s) = 0 has all its roots in the left half
    plane (a root at 0 from ki = 0 excepted), C = kp + ki / s + kd s.

    Parameters
    ----------
    model : QuarterCar
    target : str
    kp, ki, kd : float
        The gains.
    """
    num, den = _response_polynomials(model, target)
    characteristic = np.polyadd(np.polymul(den, [1.0, 0.0]), np.polymul([kd, kp, ki], num))
    roots = np.roots(np.trim_zeros(characteristic, "f"))
    if ki == 0:
        roots = roots[np.abs(roots) > 1e-9 * max(1.0, float(np.max(np.abs(roots))))]
    return bool(np.all(roots.real < 0))


def target_gains(model: QuarterCar, target: str, kp: float, ki: float, kd: float):
    """The gains for ``target``: ``(kp, ki, kd)`` halved until the loop is stable with
    :data:`GAIN_MARGIN` times them, and the number of halvings.

    Parameters
    ----------
    model : QuarterCar
        The linear car.
    target : str
        The target.
    kp, ki, kd : float
        The gains to start from (Table 2's by default in the estimator).

    Returns
    -------
    gains : tuple of float
        ``(kp, ki, kd)`` used.
    halvings : int
        How many times they were halved.

    Raises
    ------
    InputError
        When no halving within 12 makes the loop stable.
    """
    for halvings in range(_MAX_HALVINGS + 1):
        scale = 0.5**halvings
        gains = (kp * scale, ki * scale, kd * scale)
        if closed_loop_stable(model, target, *(GAIN_MARGIN * g for g in gains)):
            return gains, halvings
    raise InputError(
        f"no stable gains for target {target!r} found by halving ({kp:g}, {ki:g}, {kd:g}) "
        f"{_MAX_HALVINGS} times; give kp, ki, kd", "target",
    )  # fmt: skip
