"""How often the wheel-alone model check (:func:`equiroad.methods.verdict.resonance_check`)
calls a right model suspect, and how often it catches a wrong one.

Roads: ISO 8608 classes A-E with Gaussian (random-amplitude, not only random-phase)
harmonics, waviness 1.8, 2 and 2.5, driven at 10, 20 and 30 m/s for 60 s at 1 kHz; the
measured wheel acceleration of the true car with 0.5, 2 and 5 % white noise; the record
taken as mid-drive (the default). Cars: the paper's (Table 1), a mid-size passenger car
and a light truck. A right model is the true car itself; a wrong one scales one of its
six parameters by 0.5 or 2, or is another of the three cars. Every case runs the default
``equiroad.reconstruct`` (the causal inverse) and its check.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from equiroad.methods.reconstruct import reconstruct
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import SPATIAL_BAND, gd_of_class

__all__ = ["CARS", "PARAMETERS", "CheckCase", "gaussian_road", "model_check_study", "rates"]

#: The three true cars of the study.
CARS: dict[str, QuarterCar] = {
    "paper": QuarterCar.paper(),
    "passenger": QuarterCar(42.0, 395.5, 240e3, 150.0, 28e3, 2800.0),
    "light truck": QuarterCar(100.0, 1000.0, 600e3, 500.0, 100e3, 8000.0),
}
#: The parameters a wrong model scales.
PARAMETERS = ("unsprung_mass", "sprung_mass", "tyre_stiffness", "tyre_damping",
              "suspension_stiffness", "suspension_damping")  # fmt: skip


@dataclass(frozen=True)
class CheckCase:
    """One case of the study and what the check said.

    Attributes
    ----------
    car : str
    model : str
        ``right``, ``PARAMETER x0.5`` / ``x2``, or another car's name.
    iso_class : str
    speed_m_s : float
    noise_pct : float
    waviness : float
    beta, t : float or None
        The check's figures (None where it did not run).
    suspect : bool or None
        The check failed (None where it did not run).
    """

    car: str
    model: str
    iso_class: str
    speed_m_s: float
    noise_pct: float
    waviness: float
    beta: float | None
    t: float | None
    suspect: bool | None


def gaussian_road(
    speed_m_s: float, duration_s: float, fs: float, gd_n0: float, waviness: float, seed: int
) -> np.ndarray:
    """An ISO 8608 road in time with Gaussian harmonics (random amplitude and phase).

    Parameters
    ----------
    speed_m_s, duration_s, fs : float
        Speed (m/s), duration (s), sample rate (Hz).
    gd_n0 : float
        G_d(n0) (m^3) at n0 = 0.1 cycles/m.
    waviness : float
        The PSD's slope w.
    seed : int
        Random seed.

    Returns
    -------
    ndarray
        The excitation (m), zero-mean.
    """
    n = round(duration_s * fs)
    freq = np.fft.rfftfreq(n, 1 / fs)
    spatial = freq / speed_m_s
    psd_time = np.zeros_like(freq)
    inside = (spatial >= SPATIAL_BAND[0]) & (spatial <= SPATIAL_BAND[1])
    psd_time[inside] = gd_n0 * (spatial[inside] / 0.1) ** (-waviness) / speed_m_s
    rng = np.random.default_rng(seed)
    coeff = (rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size)) / np.sqrt(2)
    spectrum = coeff * np.sqrt(psd_time * fs * n / 2)
    spectrum[0] = 0.0
    return np.fft.irfft(spectrum, n)


def _models(car: QuarterCar, name: str) -> list[tuple[str, QuarterCar]]:
    out = [("right", car)]
    for parameter, factor in itertools.product(PARAMETERS, (0.5, 2.0)):
        out.append(
            (
                f"{parameter} x{factor:g}",
                replace(car, **{parameter: getattr(car, parameter) * factor}),
            )
        )
    out += [(other, model) for other, model in CARS.items() if other != name]
    return out


def model_check_study(
    classes: str = "ABCDE",
    speeds_m_s: tuple[float, ...] = (10.0, 20.0, 30.0),
    noise_pcts: tuple[float, ...] = (0.5, 2.0, 5.0),
    wavinesses: tuple[float, ...] = (1.8, 2.0, 2.5),
    cars: tuple[str, ...] = tuple(CARS),
    wrong: bool = True,
    duration_s: float = 60.0,
    fs: float = 1000.0,
    progress: Callable[[int, int], None] | None = None,
) -> list[CheckCase]:
    """Run the study (module notes); wrong models on every case when ``wrong``.

    Parameters
    ----------
    classes : str
        ISO classes.
    speeds_m_s, noise_pcts, wavinesses : tuple of float
        Speeds (m/s), noise levels (% of the wheel acceleration's RMS), waviness.
    cars : tuple of str
        Keys of :data:`CARS`.
    wrong : bool
        Also run every wrong model.
    duration_s, fs : float
        The records' length (s) and rate (Hz).
    progress : callable, optional
        ``progress(done, total)``.

    Returns
    -------
    list of CheckCase
    """
    grid = list(itertools.product(cars, classes, speeds_m_s, noise_pcts, wavinesses))
    out: list[CheckCase] = []
    for k, (car_name, iso, speed, noise, w) in enumerate(grid):
        car = CARS[car_name]
        seed = k + 1
        h = gaussian_road(speed, duration_s, fs, gd_of_class(iso), w, seed)
        rate = np.gradient(h, 1 / fs)
        accel = simulate(h, fs, car, excitation_rate=rate).accel_unsprung
        rng = np.random.default_rng(1000 + seed)
        measured = accel + noise / 100 * float(np.std(accel)) * rng.standard_normal(accel.size)
        for label, model in _models(car, car_name) if wrong else [("right", car)]:
            figures = reconstruct(measured, fs, model=model).details["model_check"]
            ran = "beta" in figures
            out.append(CheckCase(car_name, label, iso, speed, noise, w,
                                 figures.get("beta"), figures.get("t"),
                                 (not figures["passed"]) if ran else None))  # fmt: skip
        if progress is not None:
            progress(k + 1, len(grid))
    return out


def rates(cases: list[CheckCase]) -> dict[str, dict[str, float]]:
    """Per model label: cases, how many the check ran on, and the share called suspect.

    Parameters
    ----------
    cases : list of CheckCase

    Returns
    -------
    dict
        Label (``right``, ``PARAMETER xF``, a car) -> ``cases``, ``ran``,
        ``suspect_pct``.
    """
    out: dict[str, dict[str, float]] = {}
    for label in dict.fromkeys(c.model for c in cases):
        mine = [c for c in cases if c.model == label]
        ran = [c for c in mine if c.suspect is not None]
        suspect = sum(1 for c in ran if c.suspect)
        out[label] = {"cases": len(mine), "ran": len(ran),
                      "suspect_pct": 100 * suspect / len(ran) if ran else float("nan")}  # fmt: skip
    return out


def _main() -> None:  # pragma: no cover - the guide's figures: python -m ...model_check
    """Print the study's rates: right models over every case, wrong ones on classes B-D
    at 0.5 and 2 % noise."""
    right = rates(model_check_study(wrong=False))["right"]
    print(f"right models: {right['ran']:.0f} of {right['cases']:.0f} checked, "
          f"{right['suspect_pct']:.1f} % suspect")  # fmt: skip
    for label, row in rates(model_check_study(classes="BCD", noise_pcts=(0.5, 2.0))).items():
        print(f"{label:28s} suspect in {row['suspect_pct']:5.1f} % of {row['ran']:.0f}")


if __name__ == "__main__":  # pragma: no cover
    _main()
