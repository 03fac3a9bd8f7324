"""The held-out check: channels that were not targets, re-simulated from the estimate.

With no true road to compare against, a reconstruction of a real drive is judged by what
it predicts of the measured channels it did not use: the model driven open loop by the
estimated excitation (as :func:`~equiroad.methods.evidence.assessment.open_loop_accel` does, the
same model) gives every response, and each held-out channel is compared with its
measurement, both with their means removed (a static load, an offset or gravity is
not what the estimate predicts): RMS error, correlation, the in-band (0.5-25 Hz) error
in % of the measured in-band RMS, and the pseudo-damage ratio (rainflow, a Basquin
slope) that rig software reports for a drive. A mid-drive record is judged after its
first :data:`MID_DRIVE_SETTLE_S` seconds: the re-simulation starts from a lead-in, not in
the car's state, and its start-up transient is not the estimate's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.analysis.fatigue import DEFAULT_DAMAGE_SLOPE, damage_ratio
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import response_names

__all__ = ["MID_DRIVE_SETTLE_S", "compare_series", "validate"]

#: Seconds left out at the start of a mid-drive record's check (the re-simulation's own
#: start-up: the body's transient lasts about two of its periods).
MID_DRIVE_SETTLE_S = 2.0


def validate(
    rec: Reconstruction,
    held_out: Mapping[str, np.ndarray],
    damage_slope: float = DEFAULT_DAMAGE_SLOPE,
    series: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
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
    series : dict, optional
        When given, filled with name -> ``(measured, re-simulated)``, both with their
        means removed (for a figure).

    Returns
    -------
    dict
        Name -> ``rms_error`` (the channel's unit), ``correlation``,
        ``in_band_error_pct``, ``damage_ratio`` (re-simulated over measured) and
        ``judged_from_s`` (mid-drive the first :data:`MID_DRIVE_SETTLE_S` are left out:
        the re-simulation's start-up transient).

    Raises
    ------
    InputError
        For an unknown response, a length that differs from the estimate's, a target
        given as held out, or a model that cannot be re-simulated.
    """
    from equiroad.methods.evidence.assessment import can_resimulate, open_loop_accel

    if not can_resimulate(rec.model):
        raise InputError("needs a model the package can simulate (a quarter car)", "validate")
    if not (np.isfinite(damage_slope) and damage_slope > 0):
        raise InputError(f"must be a positive number, got {damage_slope!r}", "damage_slope")
    targets = rec.parameters.get("targets") or ["accel_unsprung"]
    moving = rec.conditioning.get("record") == "mid-drive"
    out: dict[str, dict[str, float]] = {}
    for name, values in held_out.items():
        response_names(name, "validate")
        if name in targets:
            raise InputError(f"{name!r} is a target: validate against another channel", "validate")
        measured = np.asarray(values, dtype=float)
        if measured.shape != rec.excitation.shape:
            raise InputError(
                f"{name}: {measured.size} samples, the estimate {rec.excitation.size}", "validate"
            )
        simulated = open_loop_accel(rec.excitation, rec.fs, rec.model, moving=moving, target=name)
        simulated, measured = simulated - simulated.mean(), measured - measured.mean()
        # mid-drive the re-simulation starts on a lead-in, not in the car's real state:
        # its start-up transient is the check's, not the estimate's, and is left out
        start = min(round(MID_DRIVE_SETTLE_S * rec.fs), measured.size // 4) if moving else 0
        out[name] = compare_series(simulated[start:], measured[start:], rec.fs, damage_slope)
        out[name]["judged_from_s"] = float(start / rec.fs)
        if series is not None:
            series[name] = (measured, simulated)
    return out


def compare_series(
    simulated: np.ndarray, measured: np.ndarray, fs: float, slope: float = DEFAULT_DAMAGE_SLOPE
) -> dict[str, Any]:
    """A held-out channel's figures: its re-simulation against its measurement.

    Parameters
    ----------
    simulated, measured : ndarray
        The two histories, as judged (means removed, start left out).
    fs : float
        Sample rate (Hz).
    slope : float
        Basquin slope of the pseudo-damage ratio.

    Returns
    -------
    dict
        ``rms_error``, ``correlation``, ``in_band_error_pct`` (0.5-25 Hz) and
        ``damage_ratio``.
    """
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
