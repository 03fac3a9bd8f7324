"""Iterative RPC's options (``method="rpc"``), each with one definition
(:func:`equiroad.options.option`): the registry, job files, the Python API and the
command line's help take them from here. A module of its own, light to import (no
numpy): the command line builds its flags' help from it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from equiroad.options import check_instance, option

__all__ = ["DEFAULT_HIGHPASS_HZ", "UPDATES", "RpcOptions"]

#: Low-frequency regularisation (Hz) of the inverse FRF.
DEFAULT_HIGHPASS_HZ = 0.3
#: How a drive is corrected: see :func:`~equiroad.methods.rpc.iterative.iterative_rpc`.
UPDATES = ("auto", "model", "frf")


@dataclass(frozen=True)
class RpcOptions:
    """Options of iterative offline RPC (``method="rpc"``).

    Attributes
    ----------
    gain : float | None
        Relaxation factor of the drive update, in (0, 1.5]: 1 for the wheel acceleration,
        :data:`~equiroad.methods.rpc.targets.TARGET_GAIN` for other targets by default.
    max_iterations : int
        Iterations at most.
    tolerance_pct : float
        Stop at this RMS error, % of the target RMS (%).
    highpass_hz : float
        Low-frequency regularisation (Hz).
    lowpass_hz : float | None
        Upper regularisation; 100 Hz or fs / 4 (Hz).
    pad_s : float | None
        Padding each side; 4 / highpass_hz by default (s).
    update : str
        How a drive is corrected: ``"model"`` (the quarter car's causal inverse, the
        whole record), ``"frf"`` (the identified FRF, tapered ends), ``"auto"``.
    noise : str | float | None
        Other targets: each one's noise RMS (or a share of its RMS), for their weights
        and the residual at which the iteration stops; estimated when None.
    start : str | None
        Other targets: ``"moving"`` (a mid-drive record, simulated from a lead-in and
        judged after 2 s) or ``"rest"``; from the record kind by default. (The wheel's
        causal inverse runs from rest.)
    """

    gain: float | None = option(
        None,
        "1",
        "relaxation of the drive update; 1, or 0.5 for other targets",
        above=0.0,
        maximum=1.5,
    )
    max_iterations: int = option(20, "", "iterations at most", minimum=1, maximum=10_000)
    tolerance_pct: float = option(
        0.02, "%", "stop at this RMS error, % of the target RMS", above=0.0, maximum=100.0
    )
    highpass_hz: float = option(
        DEFAULT_HIGHPASS_HZ, "Hz", "low-frequency regularisation", above=0.0
    )
    lowpass_hz: float | None = option(
        None, "Hz", "upper regularisation; 100 Hz or fs / 4", above=0.0
    )
    pad_s: float | None = option(
        None, "s", "padding each side; 4 / highpass_hz by default", minimum=0.0
    )
    update: str = option(
        "auto", "", "drive correction: model (causal inverse), frf, auto", choices=UPDATES
    )
    noise: str | float | Sequence[float] | Mapping[str, float] | None = option(
        None,
        "unit",
        "other targets: each one's noise RMS (or a share), for their weights",
        accepts='a noise RMS in the target\'s unit, a share like "3%", or one per target',
    )
    start: str | None = option(
        None,
        "",
        "other targets: moving (mid-drive) or rest; from the record kind",
        choices=("moving", "rest"),
    )

    def __post_init__(self) -> None:
        check_instance(self)
