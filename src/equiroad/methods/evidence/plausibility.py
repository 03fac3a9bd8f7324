"""Is an estimated excitation one that a road can have? Checked before anything is written.

The rule (:func:`implausibilities`):

- **Size.** Its peak-to-peak, or its largest excursion from zero (what becomes a rig
  drive file's ``UPPER_LIMIT`` / ``LOWER_LIMIT``), exceeds :data:`MAX_ROAD_PTP_M`
  (0.5 m). A road's vertical profile under a wheel, in the band a car responds to, does
  not: ISO 8608 class H (the roughest) at 30 m/s has an RMS of about 0.1 m above 0.2 Hz,
  kerbs and potholes are a few centimetres to 0.3 m. Metres come from an offset or drift
  integrated twice.
- **Drift.** The means of its first and last tenth differ by more than
  :data:`DRIFT_RATIO` times the peak-to-peak of its content above
  :data:`DRIFT_BAND_HZ`: the record's ends sit apart by more than the road is rough, a
  trend no road has (a kerb's step is within its own roughness; a ramp of metres is not).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "DRIFT_BAND_HZ",
    "DRIFT_RATIO",
    "MAX_ROAD_PTP_M",
    "drifts",
    "implausibilities",
]

#: Largest peak-to-peak (m) and excursion of a plausible road excitation.
MAX_ROAD_PTP_M = 0.5
#: The ends of the record may sit apart by at most this times the in-band roughness.
DRIFT_RATIO = 1.0
#: Lower edge (Hz) of the content that measures the roughness for the drift rule.
DRIFT_BAND_HZ = 0.5


def drifts(excitation: np.ndarray, fs: float) -> bool:
    """Whether the excitation drifts (see the module notes).

    Parameters
    ----------
    excitation : ndarray
        The estimate (m).
    fs : float
        Sample rate (Hz).
    """
    h = np.asarray(excitation, dtype=float)
    tenth = max(h.size // 10, 1)
    if h.size < 20:
        return False
    apart = abs(float(np.mean(h[-tenth:]) - np.mean(h[:tenth])))
    from equiroad.methods.conditioning.steps import remove_trend, zero_phase_highpass

    # the band above DRIFT_BAND_HZ (the magnitude of a zero-phase order-4 Butterworth,
    # as sosfiltfilt's; the line through the record off first, as its odd padding takes
    # it off): the conditioning's own filter, without importing scipy.signal for it
    cut = min(DRIFT_BAND_HZ, 0.2 * fs)
    rough = float(np.ptp(zero_phase_highpass(remove_trend(h, fs, 1), fs, cut)))
    return apart > DRIFT_RATIO * rough


def implausibilities(excitation: np.ndarray, fs: float, drift: bool | None = None) -> list[str]:
    """What makes an excitation implausible as a road, one phrase each (empty: none).

    Parameters
    ----------
    excitation : ndarray
        The estimate (m).
    fs : float
        Sample rate (Hz).
    drift : bool, optional
        :func:`drifts` of it, when the caller has it already (it filters the record).
    """
    h = np.asarray(excitation, dtype=float)
    problems = []
    if not np.all(np.isfinite(h)):
        return ["it is not finite"]
    ptp, peak = float(np.ptp(h)), float(np.max(np.abs(h)))
    if ptp > MAX_ROAD_PTP_M:
        problems.append(f"peak to peak {ptp:.4g} m > {MAX_ROAD_PTP_M:g} m")
    elif peak > MAX_ROAD_PTP_M:
        problems.append(f"largest excursion {peak:.4g} m > {MAX_ROAD_PTP_M:g} m")
    if drifts(h, fs) if drift is None else drift:
        problems.append("it drifts (its ends sit apart by more than the road is rough)")
    return problems
