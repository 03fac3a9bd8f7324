"""The black-box vehicle-model protocol that Virtual RPC and iterative RPC use.

A model has a state, advances it over a step with the excitation h and its rate h' held
(``step``), and tells the unsprung (wheel) acceleration for its current state and given
inputs (``accel_unsprung``, which may depend on the inputs directly: the tyre damper).
``reset`` returns it to rest at static equilibrium; ``get_state``/``set_state`` save and
restore it. Optionally ``wheel_motion()`` returns the wheel's displacement and velocity
(m, m/s): Virtual RPC then takes the error's double integral exactly as z_TE - z_m, as the
compiled kernels do; without it the error is integrated numerically.

Any Python object with these methods works; being called once per internal step from
Python, it is much slower than the compiled models (about 1-3 microseconds of Python per
call, so a 30 s record at the paper's 1e-5 s step takes tens of seconds).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from equiroad.models.discretize import zoh
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "LinearQuarterCarModel",
    "VehicleModel",
    "simulate_model",
]


@runtime_checkable
class VehicleModel(Protocol):
    """What a model must offer to be used by the estimators."""

    def reset(self) -> None:
        """Return to rest at static equilibrium."""

    def step(self, excitation: float, excitation_rate: float, dt: float) -> None:
        """Advance ``dt`` seconds with h (m) and h' (m/s) held.

        Parameters
        ----------
        excitation : float
            h (m), held over the step.
        excitation_rate : float
            h' (m/s), held over the step.
        dt : float
            Step (s).
        """

    def accel_unsprung(self, excitation: float, excitation_rate: float) -> float:
        """Wheel acceleration (m/s^2) for the current state and these inputs.

        Parameters
        ----------
        excitation : float
            h (m).
        excitation_rate : float
            h' (m/s).
        """

    def get_state(self) -> np.ndarray:
        """A copy of the state."""

    def set_state(self, state: np.ndarray) -> None:
        """Restore a state from :meth:`get_state`.

        Parameters
        ----------
        state : ndarray
            A state from :meth:`get_state`.
        """


class LinearQuarterCarModel:
    """The linear quarter car behind the protocol (exact step for held inputs).

    Parameters
    ----------
    params : QuarterCar
    """

    def __init__(self, params: QuarterCar | None = None):
        self.params = QuarterCar.paper() if params is None else params
        self._a, self._b, c, d = self.params.state_space()
        self._c, self._d = c[0], d[0]
        self._cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.x = np.zeros(4)

    def reset(self) -> None:
        """Rest at static equilibrium."""
        self.x = np.zeros(4)

    def step(self, excitation: float, excitation_rate: float, dt: float) -> None:
        """Exact step with the inputs held over ``dt``.

        Parameters
        ----------
        excitation : float
            h (m), held over the step.
        excitation_rate : float
            h' (m/s), held over the step.
        dt : float
            Step (s).
        """
        if dt not in self._cache:
            self._cache[dt] = zoh(self._a, self._b, dt)
        phi, gam = self._cache[dt]
        self.x = phi @ self.x + gam @ np.array([excitation, excitation_rate])

    def accel_unsprung(self, excitation: float, excitation_rate: float) -> float:
        """Wheel acceleration (m/s^2).

        Parameters
        ----------
        excitation : float
            h (m).
        excitation_rate : float
            h' (m/s).
        """
        return float(self._c @ self.x + self._d[0] * excitation + self._d[1] * excitation_rate)

    def wheel_motion(self) -> tuple[float, float]:
        """Wheel displacement (m) and velocity (m/s)."""
        return float(self.x[2]), float(self.x[3])

    def get_state(self) -> np.ndarray:
        """A copy of [z_M, z_M', z_m, z_m']."""
        return self.x.copy()

    def set_state(self, state: np.ndarray) -> None:
        """Restore [z_M, z_M', z_m, z_m'].

        Parameters
        ----------
        state : ndarray, shape (4,)
            [z_M, z_M', z_m, z_m'] (m, m/s).
        """
        self.x = np.array(state, dtype=float)


def simulate_model(
    model: VehicleModel,
    excitation: np.ndarray,
    fs: float,
    excitation_rate: np.ndarray | None = None,
    steps_per_sample: int = 10,
) -> np.ndarray:
    """Wheel acceleration of a protocol model driven by a sampled excitation, from rest.

    Each sample interval is split into ``steps_per_sample`` steps; each step holds h and
    h' at their (linearly interpolated) values at its midpoint, which is second-order
    accurate in the step.

    Parameters
    ----------
    model : VehicleModel
        Any object with the protocol's methods.
    excitation : ndarray
        Excitation h (m).
    fs : float
        Sample rate (Hz).
    excitation_rate : ndarray, optional
        Its rate h' (m/s); by central differences when None.
    steps_per_sample : int
        Model steps per sample.
    """
    h = np.asarray(excitation, dtype=float)
    hd = np.gradient(h, 1.0 / fs) if excitation_rate is None else np.asarray(excitation_rate, float)
    dt = 1.0 / (fs * steps_per_sample)
    out = np.empty(h.size)
    model.reset()
    for k in range(h.size):
        out[k] = model.accel_unsprung(h[k], hd[k])
        if k == h.size - 1:
            break
        for j in range(steps_per_sample):
            w = (j + 0.5) / steps_per_sample
            model.step((1 - w) * h[k] + w * h[k + 1], (1 - w) * hd[k] + w * hd[k + 1], dt)
    return out
