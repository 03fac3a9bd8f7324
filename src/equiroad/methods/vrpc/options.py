"""Virtual RPC's options (``method="vrpc"``), each with one definition
(:func:`equiroad.options.option`): the registry, batch configs, the Python API and the
command line's help take them from here. A module of its own, light to import (no numpy,
no numba): the command line builds its flags' help from it before any work.
"""

from __future__ import annotations

from dataclasses import dataclass

from equiroad.constants import LOOPS, PAPER_DT_S, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.options import check_instance, option

__all__ = ["VrpcOptions"]


@dataclass(frozen=True)
class VrpcOptions:
    """Options of the Virtual RPC estimator (``method="vrpc"``).

    Attributes
    ----------
    kp : float
        Proportional gain on the twice-integrated error (1).
    ki : float
        Integral gain (1/s).
    kd : float
        Derivative gain (s).
    dt : float
        Largest internal step of the loop (s).
    loop : str
        Explicit (the paper's) or implicit (kd unbounded).
    highpass_hz : float | None
        Drift-removal cut-off; off (the paper's) (Hz).
    """

    kp: float = option(PAPER_KP, "1", "proportional gain on the twice-integrated error")
    ki: float = option(PAPER_KI, "1/s", "integral gain")
    kd: float = option(PAPER_KD, "s", "derivative gain")
    dt: float = option(PAPER_DT_S, "s", "largest internal step of the loop", above=0.0)
    loop: str = option(
        "explicit", "", "explicit (the paper's) or implicit (kd unbounded)", choices=LOOPS
    )
    highpass_hz: float | None = option(
        None, "Hz", "drift-removal cut-off; off (the paper's)", above=0.0
    )

    def __post_init__(self) -> None:
        check_instance(self)  # when the options are made, before any file is read
