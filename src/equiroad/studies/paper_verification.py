"""The paper's Section 4 verification, run with our implementation.

3 mm sines at 1, 5, 12 and 25 Hz and a 3 mm linear chirp 0.1 -> 30 Hz over 30 s are
the true excitations. The model gives the "measured" wheel acceleration; Virtual RPC
reconstructs the excitation from it and the estimate is compared with the truth:

- sines: the maximum error in the steady state (the last ``steady_window_s`` seconds)
  in % of the amplitude; the closed-loop oracle predicts it as 100 |1 - T(jw)|;
- chirp: the H1 transfer estimate from true to estimated excitation (Welch, 4 s Hann
  segments) with its coherence; the relative magnitude error 100 (|H1| - 1) and the
  phase versus frequency, their largest absolute value over 0.5-30 Hz and the phase at
  30 Hz, beside the oracle T(jw).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
from scipy.signal import butter, sosfiltfilt

from equiroad.analysis.excitations import linear_chirp, sine
from equiroad.analysis.spectra import transfer_h1
from equiroad.errors import InputError
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc.loop import PAPER_DT, PAPER_GAINS, virtual_rpc
from equiroad.methods.vrpc.response import closed_loop_response
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate

__all__ = [
    "AMPLITUDE_M",
    "CHIRP_BAND_HZ",
    "CHIRP_DURATION_S",
    "CHIRP_EVALUATION_HZ",
    "NOISE_HIGHPASS_HZ",
    "PAPER_REPORTED",
    "SINE_FREQUENCIES_HZ",
    "ChirpCase",
    "SineCase",
    "VerificationResult",
    "recommended_on_the_suite",
    "run_verification",
]

SINE_FREQUENCIES_HZ = (1.0, 5.0, 12.0, 25.0)
AMPLITUDE_M = 0.003
CHIRP_BAND_HZ = (0.1, 30.0)
CHIRP_DURATION_S = 30.0
#: High-pass (Hz) applied to the sine errors when noise is added (see run_verification).
NOISE_HIGHPASS_HZ = 0.3
#: Band over which the chirp's largest magnitude error is searched (Hz).
CHIRP_EVALUATION_HZ = (0.5, 30.0)

#: What the paper reports (Section 4 and 5); None where it gives no number.
PAPER_REPORTED: dict[str, Any] = {
    "sines": [
        {"frequency_hz": 1.0, "max_error_pct": 0.7},
        {"frequency_hz": 5.0, "max_error_pct": None},
        {"frequency_hz": 12.0, "max_error_pct": 5.7},
        {"frequency_hz": 25.0, "max_error_pct": 7.7},
    ],
    "chirp": {
        "max_magnitude_error_pct": 6.1,
        "at_frequency_hz": 21.5,
        # "reaching almost 6 degrees for 30 Hz", stated as an absolute value
        "phase_deg_at_30hz": 6.0,
    },
}


@dataclass(frozen=True)
class SineCase:
    """One constant-frequency case: truth, estimate and the error figures.

    Attributes
    ----------
    frequency_hz : float
        Frequency (Hz).
    max_error_pct : float
        Largest steady error, % of the amplitude.
    oracle_error_pct : float
        100 |1 - T| at that frequency.
    time : ndarray
        Sample times (s).
    true_excitation : ndarray
        The sine (m).
    reconstruction : Reconstruction
        Its reconstruction.
    steady_start_s : float
        Start (s) of the steady-state window.
    """

    frequency_hz: float
    max_error_pct: float
    oracle_error_pct: float
    time: np.ndarray = field(repr=False)
    true_excitation: np.ndarray = field(repr=False)
    reconstruction: Reconstruction = field(repr=False)
    steady_start_s: float = 0.0


@dataclass(frozen=True)
class ChirpCase:
    """The chirp case: H1 estimate from true to estimated excitation.

    Attributes
    ----------
    frequency_hz : ndarray
        Frequencies (Hz) of the estimate.
    h1 : ndarray
        H1 estimate, true to estimated excitation.
    coherence : ndarray
        Its magnitude-squared coherence.
    oracle : ndarray
        The closed-loop response T(jw) there.
    max_magnitude_error_pct : float
        Largest |H1| - 1 (%).
    at_frequency_hz : float
        Where it is (Hz).
    phase_deg_at_30hz : float
        Phase of H1 at 30 Hz (deg).
    time : ndarray
        Sample times (s).
    true_excitation : ndarray
        The chirp (m).
    reconstruction : Reconstruction
        Its reconstruction.
    """

    frequency_hz: np.ndarray = field(repr=False)
    h1: np.ndarray = field(repr=False)
    coherence: np.ndarray = field(repr=False)
    oracle: np.ndarray = field(repr=False)
    max_magnitude_error_pct: float
    at_frequency_hz: float
    phase_deg_at_30hz: float
    time: np.ndarray = field(repr=False)
    true_excitation: np.ndarray = field(repr=False)
    reconstruction: Reconstruction = field(repr=False)


@dataclass(frozen=True)
class VerificationResult:
    """The whole Section 4 suite.

    Attributes
    ----------
    sines : list of SineCase
        The four sines' errors, ours and the oracle's.
    chirp : ChirpCase
        The chirp's transfer estimate and its figures.
    gains : dict
        ``kp``, ``ki``, ``kd``.
    dt : float
        Internal step (s).
    fs : float
        Sample rate (Hz) of the simulated measurements.
    model : QuarterCar or NonlinearQuarterCar
        The vehicle model.
    loop : str
        Loop variant.
    noise_pct : float
        Added noise, % of each measurement's RMS.
    """

    sines: list[SineCase]
    chirp: ChirpCase
    gains: dict[str, float]
    dt: float
    fs: float
    model: QuarterCar
    loop: str = "explicit"
    noise_pct: float = 0.0

    def summary(self) -> dict:
        """The figures as plain data: ``sines``, ``chirp``, ``paper`` and the settings."""
        return {
            "sines": [
                {
                    "frequency_hz": c.frequency_hz,
                    "max_error_pct": round(c.max_error_pct, 4),
                    "oracle_error_pct": round(c.oracle_error_pct, 4),
                }
                for c in self.sines
            ],
            "chirp": {
                "max_magnitude_error_pct": round(self.chirp.max_magnitude_error_pct, 4),
                "at_frequency_hz": round(self.chirp.at_frequency_hz, 3),
                "phase_deg_at_30hz": round(self.chirp.phase_deg_at_30hz, 3),
            },
            "paper": PAPER_REPORTED,
            "kp": self.gains["kp"],
            "ki": self.gains["ki"],
            "kd": self.gains["kd"],
            "dt": self.dt,
            "fs": self.fs,
            "loop": self.loop,
            "noise_pct": self.noise_pct,
            "model": (
                self.model if isinstance(self.model, QuarterCar) else self.model.base
            ).to_dict(),
            "nonlinear": not isinstance(self.model, QuarterCar),
        }


#: The highest sample rate of the verification's records (Hz): the paper's 10 kHz, 100x.
MAX_VERIFY_FS_HZ = 1e6


def run_verification(
    model: QuarterCar | None = None,
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    fs: float = 10_000.0,
    sine_duration_s: float = 10.0,
    steady_window_s: float = 2.0,
    loop: str = "explicit",
    noise_pct: float = 0.0,
    seed: int = 0,
    progress: Callable[[str, int, int], None] | None = None,
) -> VerificationResult:
    """Run the paper's verification suite.

    Parameters
    ----------
    model : QuarterCar, optional
        Vehicle model for both the "measurement" and the reconstruction (Table 1).
    kp, ki, kd, dt : float
        Virtual RPC gains and internal step (s).
    fs : float
        Sample rate (Hz) of the simulated measurement.
    sine_duration_s, steady_window_s : float
        Length of each sine record and of the steady-state window at its end (s).
    loop : {"explicit", "implicit"}
        Virtual RPC loop variant.
    noise_pct : float
        White Gaussian noise added to each measured acceleration, RMS in % of that
        acceleration's RMS (seeded by ``seed``). With noise, the sine errors are taken
        after a zero-phase high-pass at 0.3 Hz (order 2) of the error: the random walk
        of the twice-integrated noise is not something any gain can remove.
    seed : int
        Seed of the added noise.
    progress : callable, optional
        ``progress(case_name, samples_done, samples_total)``.

    Returns
    -------
    VerificationResult
    """
    from equiroad.analysis.checks import check_sample_rate

    check_sample_rate(fs, "fs")
    if not fs <= MAX_VERIFY_FS_HZ:
        raise InputError(f"must be at most {MAX_VERIFY_FS_HZ:g} Hz (the paper's is 10 kHz), "
                         f"got {fs!r}", "fs")  # fmt: skip
    model = QuarterCar.paper() if model is None else model
    # the oracle is the linear loop's; for a nonlinear model, that of its linear base
    linear = model if isinstance(model, QuarterCar) else model.base
    gains = {"kp": kp, "ki": ki, "kd": kd}
    rng = np.random.default_rng(seed)

    def run(name: str, h: np.ndarray, hd: np.ndarray) -> Reconstruction:
        measured = simulate(h, fs, model, excitation_rate=hd).accel_unsprung
        if noise_pct:
            rms = np.sqrt(np.mean(measured**2))
            measured = measured + rng.standard_normal(measured.size) * rms * noise_pct / 100
        report = None if progress is None else (lambda done, total: progress(name, done, total))
        return virtual_rpc(measured, fs, model, gains["kp"], gains["ki"], gains["kd"], dt=dt,
                           loop=loop, progress=report)  # fmt: skip

    def steady_error(estimate: np.ndarray, truth: np.ndarray) -> np.ndarray:
        error = estimate - truth
        if noise_pct:
            sos = butter(2, NOISE_HIGHPASS_HZ, btype="highpass", fs=fs, output="sos")
            error = sosfiltfilt(sos, error)
        return error

    sines = []
    for f in SINE_FREQUENCIES_HZ:
        t, h, hd = sine(AMPLITUDE_M, f, sine_duration_s, fs)
        rec = run(f"sine {f:g} Hz", h, hd)
        start = t[-1] - steady_window_s
        steady = t >= start
        err = np.max(np.abs(steady_error(rec.excitation, h)[steady])) / AMPLITUDE_M * 100
        oracle = abs(1 - complex(closed_loop_response(linear, np.asarray(f), kp, ki, kd))) * 100
        sines.append(SineCase(f, float(err), float(oracle), t, h, rec, float(start)))

    t, h, hd = linear_chirp(AMPLITUDE_M, *CHIRP_BAND_HZ, CHIRP_DURATION_S, fs)
    rec = run("chirp", h, hd)
    freq, h1, coh = transfer_h1(h, rec.excitation, fs, segment_s=4.0)
    band = (freq >= CHIRP_EVALUATION_HZ[0]) & (freq <= CHIRP_EVALUATION_HZ[1])
    f_band, h1, coh = freq[band], h1[band], coh[band]
    mag_err = (np.abs(h1) - 1) * 100
    worst = int(np.argmax(np.abs(mag_err)))
    phase = np.degrees(np.angle(h1))
    chirp = ChirpCase(
        frequency_hz=f_band,
        h1=h1,
        coherence=coh,
        oracle=closed_loop_response(linear, f_band, kp, ki, kd),
        max_magnitude_error_pct=float(mag_err[worst]),
        at_frequency_hz=float(f_band[worst]),
        phase_deg_at_30hz=float(np.interp(30.0, f_band, phase)),
        time=t,
        true_excitation=h,
        reconstruction=rec,
    )
    return VerificationResult(
        sines, chirp, gains, float(rec.parameters["dt"]), fs, model, loop, noise_pct
    )


def recommended_on_the_suite(
    model: QuarterCar | None = None,
    fs: float = 10_000.0,
    sine_duration_s: float = 10.0,
    steady_window_s: float = 2.0,
) -> dict:
    """What equiroad recommends (the default method) on the paper's own suite.

    The same sines and chirp as :func:`run_verification`, from rest, measured as a sensor
    samples the continuous car (:mod:`equiroad.studies.sampling`) and reconstructed with
    :func:`equiroad.reconstruct`'s default method, told the record starts at rest
    (``record="from-rest"``: nothing detrended). The sine errors are given over the
    paper's window (the last ``steady_window_s``) and over the whole record after its
    first second.

    Parameters
    ----------
    model : QuarterCar, optional
        Table 1 by default.
    fs : float
        Sample rate (Hz) of the simulated measurement.
    sine_duration_s, steady_window_s : float
        As for :func:`run_verification`.

    Returns
    -------
    dict
        ``method``, ``sines`` (``frequency_hz``, ``max_error_pct``,
        ``max_error_after_1s_pct``) and ``chirp`` (``max_magnitude_error_pct``,
        ``at_frequency_hz``, ``phase_deg_at_30hz``).
    """
    from equiroad.methods.conditioning.steps import Conditioning
    from equiroad.methods.reconstruct import default_method, reconstruct
    from equiroad.studies.sampling import sampled_measurement

    model = QuarterCar.paper() if model is None else model
    method = default_method(model)
    from_rest = Conditioning(record="from-rest")
    sines = []
    for f in SINE_FREQUENCIES_HZ:
        t, h, measured = sampled_measurement(
            partial(sine, AMPLITUDE_M, f, sine_duration_s), fs, model
        )
        error = np.abs(reconstruct(measured, fs, model, method, conditioning=from_rest)
                       .excitation - h) / AMPLITUDE_M * 100  # fmt: skip
        sines.append({
            "frequency_hz": f,
            "max_error_pct": float(np.max(error[t >= t[-1] - steady_window_s])),
            "max_error_after_1s_pct": float(np.max(error[t >= 1.0])),
        })  # fmt: skip
    chirp = partial(linear_chirp, AMPLITUDE_M, *CHIRP_BAND_HZ, CHIRP_DURATION_S)
    t, h, measured = sampled_measurement(chirp, fs, model)
    estimate = reconstruct(measured, fs, model, method, conditioning=from_rest).excitation
    freq, h1, _ = transfer_h1(h, estimate, fs, segment_s=4.0)
    band = (freq >= CHIRP_EVALUATION_HZ[0]) & (freq <= CHIRP_EVALUATION_HZ[1])
    mag_err = (np.abs(h1[band]) - 1) * 100
    worst = int(np.argmax(np.abs(mag_err)))
    return {
        "method": method,
        "sines": sines,
        "chirp": {
            "max_magnitude_error_pct": float(mag_err[worst]),
            "at_frequency_hz": float(freq[band][worst]),
            "phase_deg_at_30hz": float(np.interp(30.0, freq[band], np.degrees(np.angle(h1[band])))),
        },
    }
