"""One error hierarchy for equiroad.

Every error a user can cause by their input is an :class:`InputError` or
:class:`ConfigError`; the command line turns these into one line on stderr and exit
code 2. A computation that fails (an unstable reconstruction loop) raises
:class:`ReconstructionDiverged`, exit code 1. An optional package that is not installed
raises :class:`MissingDependency`, whose message gives the ``pip install`` line.

Library messages name the Python parameter (``highpass_hz: ...``): an error raised for
one parameter carries its name in ``parameter``, and the command line, which knows its
own flags, puts the flag in its place (:func:`equiroad.cli.errors.user_message`).
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "EquiroadError",
    "InputError",
    "InputWarning",
    "Interrupted",
    "MissingDependency",
    "ReconstructionDiverged",
    "TuningFailed",
]


class EquiroadError(Exception):
    """Base class of every error equiroad raises on purpose.

    Attributes
    ----------
    exit_code : int
        The command line's exit code for this error (1 computation, 2 input).
    """

    exit_code = 1


class InputError(EquiroadError, ValueError):
    """Bad input data or arguments: the message names the file, field and value.

    Parameters
    ----------
    message : str
        What is wrong, with the value. Without ``parameter`` it names its subject itself
        (a file and a field, say).
    parameter : str, optional
        The Python parameter at fault (``"highpass_hz"``); the message is then shown as
        ``"highpass_hz: " + message``, and the command line shows its flag instead.
    """

    exit_code = 2

    def __init__(self, message: str, parameter: str | None = None):
        self.parameter = parameter
        self.detail = message
        super().__init__(f"{parameter}: {message}" if parameter else message)


class ConfigError(InputError):
    """A bad model or configuration file: the message names the file and key.

    Parameters
    ----------
    message : str
        What is wrong, naming the file and key.
    parameter : str, optional
        The Python parameter at fault, as for :class:`InputError`.
    """


class MissingDependency(EquiroadError, ImportError):
    """An optional package that this feature needs is not installed.

    Parameters
    ----------
    package : str
        The import name of the missing package (``"h5py"``).
    extra : str
        The equiroad extra that installs it (``"hdf5"``).
    feature : str
        What needs it (``"HDF5 files"``), said first.
    display : str, optional
        The package's name as people know it (``"Dask"`` for ``distributed``).
    """

    exit_code = 2

    def __init__(self, package: str, extra: str, feature: str, display: str | None = None):
        self.package, self.extra, self.feature, self.display = package, extra, feature, display
        self.install = f'pip install "equiroad[{extra}]"'
        super().__init__(f"{feature}: {display or package} is not installed ({self.install})")

    def about(self, path: object) -> MissingDependency:
        """The same error, its message naming the file that needs the package.

        Parameters
        ----------
        path : str or Path
            The file.
        """
        named = MissingDependency(self.package, self.extra, f"{path}: {self.feature}",
                                  self.display)  # fmt: skip
        named.feature = self.feature
        return named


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

    Parameters
    ----------
    kp, ki, kd : float
        The PID gains of the loop.
    time_s : float
        Time (s) at which the divergence was detected.
    dt : float
        Internal time step (s).
    hint : str
        What to try instead, appended to the message.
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


class Interrupted(EquiroadError):
    """Work stopped by a signal (SIGINT, SIGTERM) after what it finished was kept.

    The exit code is 128 + the signal's number (130 for SIGINT, 143 for SIGTERM), as a
    shell reports a process a signal ended.

    Parameters
    ----------
    message : str
        What was interrupted, what was kept and how to go on.
    signum : int
        The signal.
    """

    def __init__(self, message: str, signum: int):
        self.signum = signum
        self.exit_code = 128 + signum
        super().__init__(message)


class TuningFailed(EquiroadError, ArithmeticError):
    """No gain set of a tuning grid gave a stable loop (exit code 1)."""

    exit_code = 1


class InputWarning(UserWarning):
    """A documented repair or assumption in a user's data (a header value that wins over
    a contradicting one, a default applied): ``warnings.warn(InputWarning(message))``.

    The command line prints each as one ``equiroad: warning: ...`` line; a library user
    sees it as a Python warning, and can make it an error with ``warnings.simplefilter``.
    """
