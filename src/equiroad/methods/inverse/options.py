"""The model inverse's options (``method="inverse"``), each with one definition
(:func:`equiroad.options.option`): the registry, batch configs, the Python API and the
command line's help take them from here. A module of its own, light to import (no numpy):
the command line builds its flags' help from it before any work.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from equiroad.options import check_instance, option

__all__ = ["LOWPASS_FORMS", "InverseOptions"]

#: How the causal inverse's optional low-pass runs.
LOWPASS_FORMS = ("zero-phase", "causal")


@dataclass(frozen=True)
class InverseOptions:
    """Options of the model inverse (``method="inverse"``).

    Attributes
    ----------
    form : str
        ``"causal"`` (default; :func:`~equiroad.methods.inverse.causal.causal_inverse`, one
        pass in time) or
        ``"spectral"`` (:func:`~equiroad.methods.inverse.causal.model_inverse`, in the
        frequency domain).
    lowpass_hz : float | None
        Causal form: an optional low-pass of the estimate for noisy data (off by
        default); spectral form: the upper regularisation, fs / 4 by default (Hz).
    lowpass_form : str
        Causal form: ``"zero-phase"`` (default) or ``"causal"`` low-pass.
    highpass_hz : float | None
        Spectral form only: its own low-frequency weight, 0.3 Hz by default (Hz).
    pad_s : float | None
        Spectral form only: padding each side; 8 s, or 4 / highpass_hz (s).
    noise : str | float | sequence | mapping | None
        With other targets than the wheel acceleration (always the spectral form,
        :func:`target_inverse`): each channel's noise RMS or share, which weighs them;
        estimated from each one's spectral floor by default.
    """

    form: str = option(
        "causal",
        "",
        "causal (one pass in time) or spectral (frequency domain)",
        choices=("causal", "spectral"),
    )
    lowpass_hz: float | None = option(
        None, "Hz", "low-pass for noisy data; off (causal), fs / 4 (spectral)", above=0.0
    )
    lowpass_form: str = option(
        "zero-phase", "", "zero-phase or causal low-pass (causal form)", choices=LOWPASS_FORMS
    )
    highpass_hz: float | None = option(
        None, "Hz", "spectral form: its own low weight; 0.3 by default", above=0.0
    )
    pad_s: float | None = option(None, "s", "spectral form: padding each side; 8 s", minimum=0.0)
    noise: str | float | Sequence[float] | Mapping[str, float] | None = option(
        None,
        "unit",
        "other targets: each one's noise RMS (or a share), for their weights",
        accepts='a noise RMS in the target\'s unit, a share like "3%", or one per target',
    )

    def __post_init__(self) -> None:
        check_instance(self)
