"""One error hierarchy for equiroad.

Every error a user can cause by their input is an :class:`InputError` or
:class:`ConfigError`; the command line turns these into one line on stderr and exit
code 2. A computation that fails (an unstable reconstruction loop) raises
:class:`ReconstructionDiverged`, exit code 1.
"""

from __future__ import annotations


class EquiroadError(Exception):
    """Base class of every error equiroad raises on purpose."""

    exit_code = 1


class InputError(EquiroadError, ValueError):
    """Bad input data or arguments: the message names the file, field and value."""

    exit_code = 2


class ConfigError(InputError):
    """A bad model or configuration file: the message names the file and key."""


class ReconstructionDiverged(EquiroadError, ArithmeticError):
    """A reconstruction loop became unstable while it ran.

    Attributes
    ----------
    kp, ki, kd : float
        The PID gains of the loop.
    time_s : float
        Time (s) of the measured signal at which the divergence was detected.
    dt : float
        Internal time step (s) of the loop.
    """

    exit_code = 1

    def __init__(self, kp: float, ki: float, kd: float, time_s: float, dt: float, hint: str = ""):
        self.kp, self.ki, self.kd, self.time_s, self.dt = kp, ki, kd, time_s, dt
        message = (
            f"Virtual RPC diverged at t = {time_s:.6g} s with kp={kp:g}, ki={ki:g}, kd={kd:g} "
            f"(internal step dt={dt:g} s): the loop is unstable for these gains"
        )
        if hint:
            message += f"; {hint}"
        super().__init__(message)
