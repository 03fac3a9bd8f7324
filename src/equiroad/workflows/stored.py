"""A reconstruction computed in memory, moved into working files.

What cannot stream (:func:`~equiroad.workflows.streamed.stream_refusal`: a protocol
model, rpc's noise weights of several targets); for a long
record of several wheels they run one wheel after another, and each wheel's result is
moved into a :class:`~equiroad.io.series_store.SeriesStore` before the next one starts,
so memory holds one wheel's work at a time (four wheels of an hour held together were
1.6 GB). The result is a :class:`~equiroad.methods.result.StoredReconstruction` whose
figures are the in-memory result's, computed by the same functions before it was moved,
so that the summary, the files written and the report are the in-memory run's.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from equiroad.io.series_store import SeriesStore
from equiroad.methods.result import Reconstruction, StoredReconstruction

__all__ = ["store_reconstruction"]

#: The series of a Reconstruction that are the record's length.
_SERIES = ("excitation", "accel_simulated", "accel_measured", "preliminary_excitation")


def store_reconstruction(
    rec: Reconstruction, store: SeriesStore, key: str, time: np.ndarray
) -> StoredReconstruction:
    """``rec`` with its series in ``store`` (mapped back) and its figures computed.

    Parameters
    ----------
    rec : Reconstruction
        An in-memory result (one wheel).
    store : SeriesStore
        Where its series go, under ``key`` and the series' names.
    key : str
        The wheel's prefix in the store (unique per wheel).
    time : ndarray
        The record's sample times (s), mapped once for every wheel.

    Returns
    -------
    StoredReconstruction
    """
    from equiroad.methods.evidence.assessment import resimulate
    from equiroad.methods.evidence.plausibility import drifts, implausibilities
    from equiroad.workflows.reconstruction import resimulation_judged_from

    resimulated = resimulate(rec)
    figures: dict = {
        "fs_hz": rec.fs,
        "duration_s": rec.duration_s,
        "rms_accel_error_m_s2": rec.rms_accel_error,
        "rms_accel_measured_m_s2": rec.rms_accel_measured,
        "rms_excitation_m": rec.rms_excitation,
        "excitation_ptp_m": rec.excitation_ptp,
        "excitation_range_m": [float(np.min(rec.excitation)), float(np.max(rec.excitation))],
    }
    if resimulated is not None:
        error = rec.accel_measured - resimulated
        start = resimulation_judged_from(rec)
        figures |= {
            "resimulated_error_m_s2": float(np.sqrt(np.mean(error[start:] ** 2))),
            "resimulated_error_all_m_s2": float(np.sqrt(np.mean(error**2))),
            "resimulated_error_max_m_s2": float(np.max(np.abs(error))),
        }
        del error
        store.append(f"{key}resimulated", resimulated)
        del resimulated
    drift = drifts(rec.excitation, rec.fs)
    figures |= {"drift": drift,
                "implausible": implausibilities(rec.excitation, rec.fs, drift=drift)}  # fmt: skip
    moved = {}
    for name in _SERIES:
        store.append(f"{key}{name}", getattr(rec, name))
        moved[name] = store.map(f"{key}{name}")
    details = dict(rec.details)
    n = rec.excitation.size
    for name, value in rec.details.items():
        if isinstance(value, np.ndarray) and value.shape == (n,):
            store.append(f"{key}details.{name}", value)
            details[name] = store.map(f"{key}details.{name}")
    fields = {f.name: getattr(rec, f.name) for f in dataclasses.fields(rec)}
    fields |= moved | {"time": time, "details": details, "figures": figures, "resimulation": None,
                       "resimulated": store.map(f"{key}resimulated")
                       if store.size(f"{key}resimulated") else None}  # fmt: skip
    return StoredReconstruction(**fields)
