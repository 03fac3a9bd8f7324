"""The held-out check: channels that were not targets, re-simulated from the estimate.

With no true road to compare against, a reconstruction of a real drive is judged by what
it predicts of the measured channels it did not use: the model driven open loop by the
estimated excitation (as :func:`~equiroad.methods.assessment.open_loop_accel` does, the
same model) gives every response, and each held-out channel is compared with its
measurement, both with their means removed (a static load, an offset or gravity is
not what the estimate predicts): RMS error, correlation, the in-band (0.5-25 Hz) error
in % of the measured in-band RMS, and the pseudo-damage ratio (rainflow, a Basquin
slope) that rig software reports for a drive.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.analysis.fatigue import DEFAULT_DAMAGE_SLOPE, damage_ratio
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import RESPONSE_NAMES

__all__ = ["validate"]


def validate(
    rec: Reconstruction,
    held_out: Mapping[str, np.ndarray],
    damage_slope: float = DEFAULT_DAMAGE_SLOPE,
) -> dict[str, dict[str, float]]:
    """Re-simulate ``rec`` and compare it with measured channels it did not use.

    Parameters
    ----------
    rec : Reconstruction
        A reconstruction whose model the package can simulate (a quarter car).
    held_out : mapping
        Response name (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`) -> its
        measured history in SI (on the reconstruction's samples).
    damage_slope : float
        Basquin slope of the pseudo-damage ratio.

    Returns
    -------
    dict
        Name -> ``rms_error`` (the channel's unit), ``correlation``,
        ``in_band_error_pct``, ``damage_ratio`` (re-simulated over measured).

    Raises
    ------
    InputError
        For an unknown response, a length that differs from the estimate's, a target
        given as held out, or a model that cannot be re-simulated.
    """
    from equiroad.methods.assessment import can_resimulate, open_loop_accel

    if not can_resimulate(rec.model):
        raise InputError("needs a model the package can simulate (a quarter car)", "validate")
    if not (np.isfinite(damage_slope) and damage_slope > 0):
        raise InputError(f"must be a positive number, got {damage_slope!r}", "damage_slope")
    targets = rec.parameters.get("targets") or ["accel_unsprung"]
    moving = rec.conditioning.get("record") == "mid-drive"
    out: dict[str, dict[str, float]] = {}
    for name, values in held_out.items():
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"unknown response {name!r}; choose from: {', '.join(RESPONSE_NAMES)}", "validate"
            )
        if name in targets:
            raise InputError(f"{name!r} is a target: validate against another channel", "validate")
        measured = np.asarray(values, dtype=float)
        if measured.shape != rec.excitation.shape:
            raise InputError(
                f"{name}: {measured.size} samples, the estimate {rec.excitation.size}", "validate"
            )
        simulated = open_loop_accel(rec.excitation, rec.fs, rec.model, moving=moving, target=name)
        out[name] = _compare(simulated - simulated.mean(), measured - measured.mean(), rec.fs,
                             damage_slope)  # fmt: skip
    return out


def _compare(simulated: np.ndarray, measured: np.ndarray, fs: float, slope: float) -> dict:
    error = simulated - measured
    in_band = float(band_rms(measured, fs))
    spread = float(np.std(simulated) * np.std(measured))
    result: dict[str, Any] = {
        "rms_error": float(np.sqrt(np.mean(error**2))),
        "correlation": float(np.mean(simulated * measured) / spread) if spread > 0 else 0.0,
        "in_band_error_pct": 100 * float(band_rms(error, fs)) / in_band if in_band > 0 else None,
        "damage_ratio": damage_ratio(simulated, measured, slope),
    }
    return result
