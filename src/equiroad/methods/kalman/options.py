"""The Kalman smoother's options (``method="kalman"``), each with one definition
(:func:`equiroad.options.option`): the registry, job files, the Python API and the
command line's help take them from here. A module of its own, light to import (no numpy
until an instance is checked): the command line builds its flags' help from it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from equiroad.errors import InputError
from equiroad.options import check_instance, option

__all__ = ["LEVELS", "SHAPING_CORNER_HZ", "STARTS", "KalmanOptions"]

#: Corner (Hz) of the excitation-rate shaping filter.
SHAPING_CORNER_HZ = 60.0
#: Where the excitation's level and ramp come from (the smoother's module notes).
LEVELS = ("measured", "prior")
#: What the filter assumes of the state at the record's start (``start``).
STARTS = ("moving", "rest")


@dataclass(frozen=True)
class KalmanOptions:
    """Options of the Kalman filter and RTS smoother (``method="kalman"``).

    Attributes
    ----------
    noise : str | float | None
        Measurement-noise RMS in the target's unit, or a share like "3%" (or one per
        target, or ``{target: level}``); estimated by default.
    shaping_corner_hz : float
        Corner of the road-rate model (Hz).
    highpass_hz : float | None
        With ``level="prior"``: a high-pass of its unobservable level; off (Hz).
    level : str | None
        ``"measured"`` (the wheel's displacement from the measurement, as for the causal
        inverse, plus the smoothed tyre deflection) or ``"prior"`` (the smoother's own);
        None: measured when the wheel acceleration is the only target, else prior.
    start : str | None
        ``"moving"`` (the initial state unknown) or ``"rest"``; None: ``"moving"``, and
        :func:`equiroad.reconstruct` sets it from the record's kind.
    """

    noise: str | float | Sequence[float] | Mapping[str, float] | None = option(
        None,
        "unit",
        'noise RMS in the target\'s unit, or a share like "3%"; estimated',
        accepts='a noise RMS in the target\'s unit, a share like "3%", or one per target',
    )
    shaping_corner_hz: float = option(
        SHAPING_CORNER_HZ, "Hz", "corner of the road-rate model", above=0.0
    )
    highpass_hz: float | None = option(
        None, "Hz", "level=prior: a high-pass of its unobservable level; off", above=0.0
    )
    level: str | None = option(
        None,
        "",
        "measured (double integral, as inverse) or prior; measured for the wheel alone",
        choices=LEVELS,
    )
    start: str | None = option(
        None,
        "",
        "moving (unknown state) or rest; from the record kind by default",
        choices=STARTS,
    )

    def __post_init__(self) -> None:
        check_instance(self)
        if self.noise is None or isinstance(self.noise, (str, int, float)):
            import numpy as np

            from equiroad.methods.conditioning.noise import parse_noise

            parse_noise(self.noise, np.ones(1))  # its form, before any file is read
        if self.highpass_hz is not None and self.level != "prior":
            raise InputError("applies to level=prior only", "highpass_hz")
