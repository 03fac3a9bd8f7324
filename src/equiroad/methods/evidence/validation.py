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

The figures are summed a block at a time (:func:`compare_series`), so a streamed
record's check (:mod:`equiroad.workflows.streamed_validation`, its re-simulation in
blocks) reads the same figures from working files, without the record in memory.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad import working_arrays
from equiroad.analysis.fatigue import DEFAULT_DAMAGE_SLOPE, RainflowDamage
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import response_names

__all__ = ["MID_DRIVE_SETTLE_S", "check_held_out", "compare_series", "judged_from", "validate"]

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
    from equiroad.methods.evidence.assessment import open_loop_accel

    moving = check_held_out(rec, held_out, damage_slope)
    out: dict[str, dict[str, float]] = {}
    for name, values in held_out.items():
        measured = np.asarray(values, dtype=float)
        simulated = open_loop_accel(rec.excitation, rec.fs, rec.model, moving=moving, target=name)
        simulated, measured = simulated - simulated.mean(), measured - measured.mean()
        start = judged_from(moving, rec.fs, measured.size)
        out[name] = compare_series(simulated[start:], measured[start:], rec.fs, damage_slope)
        out[name]["judged_from_s"] = float(start / rec.fs)
        if series is not None:
            series[name] = (measured, simulated)
    return out


def check_held_out(rec: Any, held_out: Mapping[str, Any], damage_slope: float) -> bool:
    """What :func:`validate` refuses, checked: a model it cannot re-simulate, a bad slope,
    an unknown response, a target, a length other than the estimate's; whether the
    record starts mid-drive returned.

    Parameters
    ----------
    rec : Reconstruction or StoredReconstruction
        The estimate.
    held_out : mapping
        Response name -> its measured history (an array, or anything with a ``size``).
    damage_slope : float
        Basquin slope of the pseudo-damage ratio.
    """
    from equiroad.methods.evidence.assessment import can_resimulate

    if not can_resimulate(rec.model):
        raise InputError("needs a model the package can simulate (a quarter car)", "validate")
    if not (np.isfinite(damage_slope) and damage_slope > 0):
        raise InputError(f"must be a positive number, got {damage_slope!r}", "damage_slope")
    targets = rec.parameters.get("targets") or ["accel_unsprung"]
    for name, values in held_out.items():
        response_names(name, "validate")
        if name in targets:
            raise InputError(f"{name!r} is a target: validate against another channel", "validate")
        if int(np.size(values)) != int(rec.excitation.size):
            raise InputError(
                f"{name}: {np.size(values)} samples, the estimate {rec.excitation.size}",
                "validate",
            )  # fmt: skip
    return rec.conditioning.get("record") == "mid-drive"


def judged_from(moving: bool, fs: float, size: int) -> int:
    """The first sample judged: mid-drive (``moving``) the re-simulation starts on a
    lead-in, not in the car's real state, and its start-up transient (the first
    :data:`MID_DRIVE_SETTLE_S`, at most a quarter of the record) is the check's, not the
    estimate's.

    Parameters
    ----------
    moving : bool
        The record starts mid-drive.
    fs : float
        Sample rate (Hz).
    size : int
        The record's samples.
    """
    return min(round(MID_DRIVE_SETTLE_S * fs), size // 4) if moving else 0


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
    from equiroad.analysis.blockwise_filters import band_rms_in_blocks

    n = int(simulated.shape[0])
    blocks = list(working_arrays.spans(n, working_arrays.BLOCK_ROWS))
    mean_s = mean_m = 0.0
    for a, b in blocks:
        mean_s += float(np.sum(simulated[a:b])) / n
        mean_m += float(np.sum(measured[a:b])) / n
        working_arrays.release(simulated, measured)
    squared_error = cross = spread_s = spread_m = 0.0
    damage_s, damage_m = RainflowDamage(slope), RainflowDamage(slope)
    for a, b in blocks:
        s, m = np.asarray(simulated[a:b], dtype=float), np.asarray(measured[a:b], dtype=float)
        error = s - m
        squared_error += float(np.dot(error, error))
        cross += float(np.dot(s, m))
        spread_s += float(np.dot(s - mean_s, s - mean_s))
        spread_m += float(np.dot(m - mean_m, m - mean_m))
        damage_s.add(s)
        damage_m.add(m)
        working_arrays.release(simulated, measured)
    both = (simulated, measured)  # mapped ones' pages given back as the filters go
    in_band = band_rms_in_blocks(lambda a, b: measured[a:b], n, fs, give_back=both)
    error_in_band = band_rms_in_blocks(lambda a, b: simulated[a:b] - measured[a:b], n, fs,
                                       give_back=both)  # fmt: skip
    spread = float(np.sqrt(spread_s / n) * np.sqrt(spread_m / n))
    reference = damage_m.total()
    return {
        "rms_error": float(np.sqrt(squared_error / n)),
        "correlation": cross / n / spread if spread > 0 else 0.0,
        "in_band_error_pct": 100 * error_in_band / in_band if in_band > 0 else None,
        "damage_ratio": damage_s.total() / reference if reference > 0 else float("nan"),
    }
