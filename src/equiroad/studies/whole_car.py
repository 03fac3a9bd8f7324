"""The whole car against four independent quarter cars: a table of ``compare``.

The car (:data:`COMPARE_CAR`) is a mid-size SUV used by no test: 1800 kg, anti-roll bars
front and rear, different front and rear corners, three body accelerometers (over the
front left wheel, over the rear right, and under the driver's seat).

**Noisy drive** (:data:`WHOLE_CAR_CASE`): ISO 8608 class C at 20 m/s, a left and a right
track with the coherence of :mod:`equiroad.road.car_roads`, the rear wheels on the
front's tracks a wheelbase later; simulated from rest and cut after ``lead_s`` (the
record starts mid-drive); measured at 1 kHz, the four wheels' and the three body
points' accelerations each with white noise of 1 % of its RMS. Every estimator runs
with the default conditioning (mid-drive) and is told the noise (as the quarter cars'
Kalman is). The quarter cars are each corner's with its static axle load (M b / L / 2
front, M a / L / 2 rear), each run on its own wheel's channel: what ``--all`` does.
Judged: the in-band (0.5-25 Hz) RMS error of each road in % of the true road's in-band
RMS, over the whole record (and, beside it, without the first and last
:data:`MIDDLE_S` seconds, where the rig's iteration tapers its drive); and the body
accelerations re-simulated on the full car
from each result's roads (:func:`~equiroad.methods.vehicle_reconstruct.resimulate_roads`)
against the true, noise-free ones, in band, after the first
:data:`~equiroad.methods.evidence.validation.MID_DRIVE_SETTLE_S` seconds (the re-simulation's
own start from rest).

**Noise-free** (:data:`NOISE_FREE_CASE`): the same roads faded in from rest, 30 s,
reconstructed as a record from rest from the wheels' accelerations; every coupled
estimator's RMS error over the whole record in % of each road's RMS (RPC with its
default update, the causal inverse's, and with the rig's, whose tapered ends count).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.evidence.validation import MID_DRIVE_SETTLE_S
from equiroad.methods.reconstruct import reconstruct
from equiroad.methods.vehicle_reconstruct import reconstruct_vehicle, resimulate_roads
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle import Accelerometer, Corner, FullCar
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.road.car_roads import vehicle_roads
from equiroad.road.iso8608 import gd_of_class

__all__ = [
    "COMPARE_CAR",
    "COUPLED",
    "INDEPENDENT",
    "MIDDLE_S",
    "NOISE_FREE_CASE",
    "WHOLE_CAR_BAND_HZ",
    "WHOLE_CAR_CASE",
    "corner_quarter_cars",
    "whole_car_comparison",
    "whole_car_tables",
]

_FRONT = Corner(unsprung_mass=45.0, tyre_stiffness=260_000.0, tyre_damping=150.0,
                suspension_stiffness=35_000.0, suspension_damping=3400.0)  # fmt: skip
_REAR = Corner(unsprung_mass=50.0, tyre_stiffness=270_000.0, tyre_damping=150.0,
               suspension_stiffness=32_000.0, suspension_damping=3000.0)  # fmt: skip
#: The compared car: a mid-size SUV (module notes).
COMPARE_CAR = FullCar(
    sprung_mass=1800.0, pitch_inertia=3100.0, roll_inertia=700.0, wheelbase=2.85,
    cg_to_front_axle=1.35, track_front=1.60, track_rear=1.60, antiroll_front=15_000.0,
    antiroll_rear=6000.0, corners={"FL": _FRONT, "FR": _FRONT, "RL": _REAR, "RR": _REAR},
    accelerometers=(Accelerometer("body_FL", 1.2, 0.65), Accelerometer("body_RR", -1.3, -0.65),
                    Accelerometer("seat", -0.2, 0.35)),
)  # fmt: skip
#: The noisy drive (module notes).
WHOLE_CAR_CASE: dict[str, Any] = {"iso_class": "C", "speed_m_s": 20.0, "duration_s": 120.0,
                                  "lead_s": 20.0, "fs": 1000.0, "noise_pct": 1.0,
                                  "seed": 11}  # fmt: skip
#: The noise-free record from rest.
NOISE_FREE_CASE: dict[str, Any] = {"duration_s": 30.0, "fade_s": 1.0}
#: The middle's figure leaves this much (s) out at each end: where a rig's iteration
#: tapers its drive.
MIDDLE_S = 5.0
#: Where the roads and the body are judged (Hz).
WHOLE_CAR_BAND_HZ = (0.5, 25.0)
#: The coupled estimators of the noisy drive: label -> (method, targets, options).
COUPLED: dict[str, tuple[str, str, dict[str, Any]]] = {
    "inverse": ("inverse", "wheels", {}),
    "inverse (spectral), wheels + body": ("inverse", "all", {"form": "spectral"}),
    "vrpc": ("vrpc", "wheels", {}),
    "kalman, wheels": ("kalman", "wheels", {}),
    "kalman, wheels + body": ("kalman", "all", {}),
    "kalman, wheels + body + speed": ("kalman", "all", {"speed_m_s": True}),
    "rpc (frf), wheels + body": ("rpc", "all", {"update": "frf"}),
}
#: The independent quarter cars' estimators.
INDEPENDENT = ("inverse", "vrpc", "kalman")


def corner_quarter_cars(car: FullCar) -> dict[str, QuarterCar]:
    """Each corner as a quarter car carrying its static share of the body.

    Parameters
    ----------
    car : FullCar
        The car.
    """
    length, a = car.wheelbase, car.cg_to_front_axle
    out = {}
    for corner, parts in car.corners.items():
        arm = (length - a) if corner.startswith("F") else a
        out[corner] = QuarterCar(sprung_mass=car.sprung_mass * arm / length / 2, **vars(parts))
    return out


def _drive(case: dict[str, Any], car: FullCar, duration_s: float):
    """The true roads and responses of the noisy drive after its lead (mid-drive)."""
    fs = case["fs"]
    roads = vehicle_roads(case["speed_m_s"], duration_s + case["lead_s"], fs,
                          gd_of_class(case["iso_class"]), car.track_front, car.wheelbase,
                          seed=case["seed"])  # fmt: skip
    responses = simulate_vehicle(roads, fs, car)
    k0 = round(case["lead_s"] * fs)
    return ({c: r[k0:] for c, r in roads.items()},
            {name: r[k0:] for name, r in responses.items()})  # fmt: skip


def _figures(car, roads, truth, responses, fs) -> dict[str, Any]:
    """The in-band road errors and the re-simulated body errors (module notes)."""
    band = WHOLE_CAR_BAND_HZ
    settle = MID_DRIVE_SETTLE_S

    def share(error: np.ndarray, true: np.ndarray, settle_s: float = 0.0) -> float:
        return 100 * float(band_rms(error, fs, band, settle_s) / band_rms(true, fs, band, settle_s))

    road_pct = {c: share(roads[c] - truth[c], truth[c]) for c in car.corner_names}
    inner = slice(round(MIDDLE_S * fs), -round(MIDDLE_S * fs))
    middle = [share((roads[c] - truth[c])[inner], truth[c][inner]) for c in car.corner_names]
    body = resimulate_roads(roads, fs, car, mid_drive=True,
                            responses=[p.name for p in car.accelerometers])  # fmt: skip
    body_pct = {p.name: share(body[p.name] - responses[p.name], responses[p.name], settle)
                for p in car.accelerometers}  # fmt: skip
    return {
        "road_error_pct": road_pct,
        "mean_road_error_pct": float(np.mean(list(road_pct.values()))),
        "mean_road_error_middle_pct": float(np.mean(middle)),
        "body_error_pct": body_pct,
        "mean_body_error_pct": float(np.mean(list(body_pct.values()))),
    }


def whole_car_comparison(
    car: FullCar = COMPARE_CAR,
    duration_s: float | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict[str, Any]:
    """The whole car's estimators beside four independent quarter cars (module notes).

    Parameters
    ----------
    car : FullCar
        The car (:data:`COMPARE_CAR` by default).
    duration_s : float, optional
        The noisy record's length (s); :data:`WHOLE_CAR_CASE`'s by default.
    progress : callable, optional
        ``progress(task, done, total)``.

    Returns
    -------
    dict
        ``case``; ``coupled`` and ``independent``: per estimator ``label``,
        ``road_error_pct`` (per corner), ``mean_road_error_pct``,
        ``mean_road_error_middle_pct``, ``body_error_pct`` (per
        accelerometer), ``mean_body_error_pct``, ``wall_s``; ``ratios``: the coupled
        Kalman's (wheels and body) mean road and body errors over the independent
        quarter cars' Kalman's; ``noise_free``: per coupled estimator its
        ``road_error_pct`` over the whole record and the largest.
    """
    case = dict(WHOLE_CAR_CASE)
    if duration_s is not None:
        case["duration_s"] = float(duration_s)
    fs = case["fs"]
    truth, responses = _drive(case, car, case["duration_s"])
    rng = np.random.default_rng(case["seed"] + 1)
    wheels = [f"accel_unsprung_{c}" for c in car.corner_names]
    names = wheels + [a.name for a in car.accelerometers]
    sigma, measured = {}, {}
    for name in names:
        sigma[name] = case["noise_pct"] / 100 * float(np.std(responses[name]))
        measured[name] = responses[name] + sigma[name] * rng.standard_normal(responses[name].size)
    mid_drive = Conditioning()
    total = len(COUPLED) + len(INDEPENDENT) + 6
    done = 0

    def tick(label: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(f"whole car: {label}", done, total)

    coupled: list[dict[str, Any]] = []
    for label, (method, which, extra) in COUPLED.items():
        targets = tuple(wheels if which == "wheels" else names)
        options = dict(extra)
        if options.get("speed_m_s") is True:
            options["speed_m_s"] = case["speed_m_s"]
        if method == "kalman":
            options["noise"] = {n: sigma[n] for n in targets}
        start = time.perf_counter()
        result = reconstruct_vehicle(measured, fs, car, method, targets,
                                     conditioning=mid_drive, **options)  # fmt: skip
        wall = time.perf_counter() - start
        coupled.append({"label": label, "method": method, "targets": list(targets)}
                       | _figures(car, result.excitations, truth, responses, fs)
                       | {"wall_s": wall})  # fmt: skip
        tick(label)
    quarters = corner_quarter_cars(car)
    independent: list[dict[str, Any]] = []
    for method in INDEPENDENT:
        roads = {}
        start = time.perf_counter()
        for corner, quarter in quarters.items():
            wheel = f"accel_unsprung_{corner}"
            more = {"noise": sigma[wheel]} if method == "kalman" else {}
            rec = reconstruct(measured[wheel], fs, quarter, method, conditioning=mid_drive,
                              **more)  # fmt: skip
            roads[corner] = rec.excitation
        wall = time.perf_counter() - start
        figures = _figures(car, roads, truth, responses, fs)
        independent.append({"label": f"4 quarter cars, {method}", "method": method}
                           | figures | {"wall_s": wall})  # fmt: skip
        tick(method)
    kalman: dict[str, Any] = next(r for r in coupled if r["label"] == "kalman, wheels + body")
    alone: dict[str, Any] = next(r for r in independent if r["method"] == "kalman")
    ratios = {f"kalman_{what}_error_over_independent": float(kalman[f"mean_{what}_error_pct"]
                                                             / alone[f"mean_{what}_error_pct"])
              for what in ("road", "body")}  # fmt: skip
    noise_free = _noise_free(car, case, tick)
    return {"case": case, "car": "COMPARE_CAR", "coupled": coupled, "independent": independent,
            "ratios": ratios, "noise_free": noise_free}  # fmt: skip


def _noise_free(car: FullCar, case: dict[str, Any], tick) -> list[dict[str, Any]]:
    """Every coupled offline estimator on the noise-free record from rest."""
    fs = case["fs"]
    seconds = NOISE_FREE_CASE["duration_s"]
    raw = vehicle_roads(case["speed_m_s"], seconds, fs, gd_of_class(case["iso_class"]),
                        car.track_front, car.wheelbase, seed=case["seed"])  # fmt: skip
    t = np.arange(raw["FL"].size) / fs
    roads = {c: fade_ends(t, h, NOISE_FREE_CASE["fade_s"]) for c, h in raw.items()}
    responses = simulate_vehicle(roads, fs, car)
    wheels = tuple(f"accel_unsprung_{c}" for c in car.corner_names)
    from_rest = Conditioning(record="from-rest")
    rows = []
    runs: tuple[tuple[str, str, dict[str, Any]], ...] = (
        ("inverse", "inverse", {}), ("inverse (spectral)", "inverse", {"form": "spectral"}),
        ("kalman", "kalman", {}), ("rpc", "rpc", {}),
        ("rpc (frf)", "rpc", {"update": "frf"}), ("vrpc", "vrpc", {}),
    )  # fmt: skip
    for label, method, options in runs:
        result = reconstruct_vehicle(responses, fs, car, method, wheels, conditioning=from_rest,
                                     **options)  # fmt: skip
        errors = {}
        for c in car.corner_names:
            error = np.sqrt(np.mean((result.excitations[c] - roads[c]) ** 2))
            errors[c] = 100 * float(error / np.sqrt(np.mean(roads[c] ** 2)))
        rows.append({"label": label, "road_error_pct": errors,
                     "max_road_error_pct": max(errors.values())})  # fmt: skip
        tick(f"noise-free {label}")
    return rows


def whole_car_tables(result: dict[str, Any]) -> list[tuple[str, list[str], list[list[str]]]]:
    """The comparison as tables of text: ``(title, header, rows)`` each, for the terminal
    and the report.

    Parameters
    ----------
    result : dict
        :func:`whole_car_comparison`'s result.
    """
    case = result["case"]
    title = (f"Whole car ({result['car']}): ISO 8608 class {case['iso_class']}, coherent "
             f"tracks, {case['speed_m_s']:g} m/s, {case['duration_s']:g} s mid-drive at "
             f"{case['fs']:g} Hz, 4 wheels + 3 body points, {case['noise_pct']:g} % noise; "
             f"in-band (0.5-25 Hz) errors, % of the true RMS")  # fmt: skip
    header = ["estimator", "roads, whole record", f"roads, past {MIDDLE_S:g} s of each end",
              "body re-simulated", "wall s"]  # fmt: skip
    keys = ("mean_road_error_pct", "mean_road_error_middle_pct", "mean_body_error_pct", "wall_s")
    rows = [[r["label"], *(f"{r[k]:.3g}" for k in keys)]
            for r in result["coupled"] + result["independent"]]  # fmt: skip
    ratios = result["ratios"]
    rows.append(["coupled kalman (wheels + body) / 4 quarter cars' kalman",
                 f"{ratios['kalman_road_error_over_independent']:.3g}", "",
                 f"{ratios['kalman_body_error_over_independent']:.3g}", ""])  # fmt: skip
    noise_free = [[r["label"], *(f"{r['road_error_pct'][c]:.3g}" for c in r["road_error_pct"]),
                   f"{r['max_road_error_pct']:.3g}"] for r in result["noise_free"]]  # fmt: skip
    corners = list(result["noise_free"][0]["road_error_pct"])
    return [(title, header, rows),
            (f"Whole car, noise-free from rest ({NOISE_FREE_CASE['duration_s']:g} s): RMS "
             f"error over the whole record, % of each road's RMS",
             ["estimator", *corners, "largest"], noise_free)]  # fmt: skip
