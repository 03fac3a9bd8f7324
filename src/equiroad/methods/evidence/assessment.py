"""How good is a reconstruction: the figures an engineer checks before trusting it.

The estimated excitation is fed back into the vehicle model *open loop* (a fresh forward
simulation from rest, independent of the estimator's own internal signals) and the
resulting wheel acceleration is compared with the measured one. Where the true
excitation is known (verification, tuning, comparison), its error figures are added.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.spectra import welch_psd
from equiroad.constants import SETTLE_S
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction

__all__ = [
    "LEAD_IN_S",
    "Assessment",
    "assess",
    "can_resimulate",
    "open_loop_accel",
    "open_loop_responses",
    "resimulate",
]

#: Seconds ignored at the start of the in-band metrics (the loop's start-up transient).


@dataclass(frozen=True)
class Assessment:
    """A reconstruction, its open-loop re-simulation and its error metrics.

    Attributes
    ----------
    reconstruction : Reconstruction
    accel_resimulated : ndarray or None
        Wheel acceleration (m/s^2) of the model driven by the estimated excitation
        from rest; None where the model is a user's protocol object (not kept).
    truth : ndarray or None
        The true excitation (m), where known.
    metrics : list of (name, value, unit)
        Ordered metric table.
    """

    reconstruction: Reconstruction
    accel_resimulated: np.ndarray | None
    truth: np.ndarray | None
    metrics: list[tuple[str, float, str]] = field(default_factory=list)

    def as_dict(self) -> dict[str, float]:
        """The metrics as ``{name (unit): value}``."""
        return {f"{name} ({unit})" if unit else name: value for name, value, unit in self.metrics}


def resimulate(rec: Reconstruction) -> np.ndarray | None:
    """Wheel acceleration (m/s^2), or the first target (``rec.target``), of ``rec.model``
    driven open loop by ``rec.excitation`` (:func:`open_loop_accel`: the model riding the
    estimate's first value and slope).

    The rate h' is taken by central differences of the estimate, as ``simulate`` does
    for any sampled excitation. Returns None when the reconstruction carries no model.

    Parameters
    ----------
    rec : Reconstruction
        A reconstruction; None is returned unless its ``model`` is a quarter car
        (:func:`can_resimulate`).
    """
    if not can_resimulate(rec.model):
        return None
    held = rec.resimulation
    if held is not None and held[0] is rec.excitation:  # computed with the estimate
        return held[1]
    moving = rec.conditioning.get("record") == "mid-drive"  # an estimator alone: from rest
    return open_loop_accel(rec.excitation, rec.fs, rec.model, moving=moving, target=rec.target)


def can_resimulate(model) -> bool:
    """Whether the package can simulate ``model`` itself (a quarter car, linear or not);
    a user's protocol model is not re-simulated (its state would be stepped from Python).

    Parameters
    ----------
    model : object
        A vehicle model or None.
    """
    from equiroad.models.nonlinear import NonlinearQuarterCar
    from equiroad.models.quarter_car import QuarterCar

    return isinstance(model, (QuarterCar, NonlinearQuarterCar))


#: Lead-in (s) before a re-simulated estimate: the model settles onto its first slope.
LEAD_IN_S = 3.0


def open_loop_accel(
    excitation: np.ndarray, fs: float, model, moving: bool = True, target: str = "accel_unsprung"
) -> np.ndarray:
    """Wheel acceleration (m/s^2), or ``target``, of ``model`` driven open loop by
    ``excitation``.

    ``moving`` (a record that starts mid-drive): the car is moving at the record's start;
    the model, from rest, would begin with a step of h(0) (a spike of k_t h(0) / m) and
    the transient of catching up with h'(0), which are the check's, not the estimate's.
    So the estimate is preceded by :data:`LEAD_IN_S` of the straight line through its
    first value with its first slope, the model starts at rest on that line's start, and
    the lead-in is cut off. Otherwise the plain simulation from rest.

    Parameters
    ----------
    excitation : ndarray
        The estimate (m).
    fs : float
        Sample rate (Hz).
    model : QuarterCar or NonlinearQuarterCar
        The model.
    moving : bool
        The record starts mid-drive (see above).
    target : str
        The response to return (``accel_unsprung`` by default; any of
        :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`).
    """
    from equiroad.models.simulate import simulate_accel_unsprung

    if target == "accel_unsprung":
        h, lead = _lead_in(excitation, fs, moving)
        return simulate_accel_unsprung(h, fs, model)[lead:]
    return open_loop_responses(excitation, fs, model, moving, (target,))[0]


def open_loop_responses(
    excitation: np.ndarray, fs: float, model, moving: bool, targets: tuple[str, ...]
) -> list[np.ndarray]:
    """Every response of ``targets`` (SI) of ``model`` driven open loop by ``excitation``,
    with the lead-in of :func:`open_loop_accel` when ``moving``.

    Parameters
    ----------
    excitation : ndarray
        The estimate (m).
    fs : float
        Sample rate (Hz).
    model : QuarterCar or NonlinearQuarterCar
        The model.
    moving : bool
        The record starts mid-drive.
    targets : tuple of str
        Names of :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`.
    """
    from equiroad.models.simulate import simulate

    h, lead = _lead_in(excitation, fs, moving)
    responses = simulate(h, fs, model)
    return [np.asarray(getattr(responses, name))[lead:] for name in targets]


def _lead_in(excitation: np.ndarray, fs: float, moving: bool) -> tuple[np.ndarray, int]:
    """The excitation preceded by its straight-line lead-in (``moving``), and its length."""
    h = np.asarray(excitation, dtype=float)
    if not moving:
        return h, 0
    lead = round(LEAD_IN_S * fs)
    slope = (h[min(2, h.size - 1)] - h[0]) * fs / max(min(2, h.size - 1), 1)
    line = h[0] + slope * (np.arange(-lead, 0) / fs)
    return (np.concatenate([line, h]) - line[0] if lead else h - h[0]), lead


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def _band_rms_inside(x: np.ndarray, fs: float) -> float:
    """RMS of ``x`` within the useful band, from its Welch PSD (after :data:`SETTLE_S`).

    Integrating the PSD over the band avoids the end transients of a zero-phase band
    filter on a record that stops mid-cycle: a 60 Hz error of a 20 s record read 3 % of
    its RMS "in band" through ``sosfiltfilt``, here 0.03 %.
    """
    x = np.asarray(x[min(round(SETTLE_S * fs), x.size // 4) :], dtype=float)
    f, pxx = welch_psd(x - np.mean(x), fs, segment_s=min(4.0, x.size / fs / 4))
    low, high = USEFUL_BAND_HZ
    sel = (f >= low) & (f <= high)
    return float(np.sqrt(np.sum(pxx[sel]) * (f[1] - f[0])))


def assess(rec: Reconstruction, truth: np.ndarray | None = None) -> Assessment:
    """Re-simulate ``rec`` and compute its metric table (SI units, mm for excitations).

    Parameters
    ----------
    rec : Reconstruction
    truth : array_like, optional
        True excitation (m) on the same samples as ``rec.excitation``.
    """
    from equiroad.methods.result import StoredReconstruction

    if isinstance(rec, StoredReconstruction) and truth is None:
        return _stored_assessment(rec)
    fs = rec.fs
    measured = rec.accel_measured
    resim = resimulate(rec)
    rms_measured = _rms(measured)
    metrics: list[tuple[str, float, str]] = [
        ("samples", float(rec.time.size), ""),
        ("sample rate", fs, "Hz"),
        ("duration", float(rec.time[-1] - rec.time[0]), "s"),
        ("measured acceleration RMS", rms_measured, "m/s²"),
        ("in-loop acceleration error RMS", rec.rms_accel_error, "m/s²"),
    ]
    if resim is not None:
        err = measured - resim
        metrics += [
            ("re-simulated acceleration error RMS", _rms(err), "m/s²"),
            ("re-simulated acceleration error RMS / measured RMS", 100 * _rms(err) / rms_measured
             if rms_measured > 0 else float("nan"), "%"),
            ("re-simulated acceleration error max", float(np.max(np.abs(err))), "m/s²"),
        ]  # fmt: skip
    h = rec.excitation
    metrics += [
        ("excitation RMS", 1e3 * rec.rms_excitation, "mm"),
        ("excitation peak-to-peak", 1e3 * float(np.ptp(h)), "mm"),
    ]
    if truth is not None:
        truth = np.asarray(truth, dtype=float)
        if truth.shape != h.shape:
            raise InputError(f"has {truth.size} samples, the estimate {h.size}", "truth")
        e = h - truth
        band_error = _band_rms_inside(e, fs)
        band_truth = _band_rms_inside(truth, fs)
        low, high = USEFUL_BAND_HZ
        metrics += [
            ("excitation error RMS", 1e3 * _rms(e), "mm"),
            ("excitation error max", 1e3 * float(np.max(np.abs(e))), "mm"),
            (f"excitation error RMS {low:g}-{high:g} Hz (PSD)", 1e3 * band_error, "mm"),
            (f"excitation error RMS {low:g}-{high:g} Hz / true in-band RMS",
             100 * band_error / band_truth if band_truth > 0 else float("nan"), "%"),
        ]  # fmt: skip
    return Assessment(rec, resim, truth, metrics)


def _stored_assessment(rec) -> Assessment:
    """:func:`assess` of a streamed reconstruction, from the figures its blocks gave."""
    f = rec.figures
    rms_measured = f["rms_accel_measured_m_s2"]
    error = f["resimulated_error_all_m_s2"]
    metrics: list[tuple[str, float, str]] = [
        ("samples", float(rec.time.size), ""),
        ("sample rate", rec.fs, "Hz"),
        ("duration", rec.duration_s, "s"),
        ("measured acceleration RMS", rms_measured, "m/s²"),
        ("in-loop acceleration error RMS", rec.rms_accel_error, "m/s²"),
        ("re-simulated acceleration error RMS", error, "m/s²"),
        ("re-simulated acceleration error RMS / measured RMS",
         100 * error / rms_measured if rms_measured > 0 else float("nan"), "%"),
        ("re-simulated acceleration error max", f["resimulated_error_max_m_s2"], "m/s²"),
        ("excitation RMS", 1e3 * rec.rms_excitation, "mm"),
        ("excitation peak-to-peak", 1e3 * rec.excitation_ptp, "mm"),
    ]  # fmt: skip
    return Assessment(rec, rec.resimulated, None, metrics)
