"""Analytic tuning of the whole car's Virtual RPC, a PID loop per wheel on the coupled
model (:mod:`equiroad.methods.vrpc.vehicle`), from its closed-loop response.

The coupled loop is linear, and over one sample it is one map
(:func:`~equiroad.methods.vrpc.vehicle.coupled_sample_map`), so its response from the
four true roads to the four estimates is a matrix T(f): for a road e^(jwt) at corner j
the wheels' measured accelerations are the car's response A(f) e_j, each loop's inputs
follow (the acceleration, its slope to the next sample (z - 1) fs a, and the exact
first guesses a / (jw)^2 and a / (jw)), and the map's steady state at z = e^(jw / fs)
gives T. The roads' cross-spectral matrix S_h(f) comes from the road model of
:mod:`equiroad.road.car_roads` (ISO 8608 tracks, their coherence, the rear a wheelbase
behind the front at the speed), and each wheel's error spectrum is the diagonal of
(I - T) S_h (I - T)^H, weighted by the zero-phase band filter |B|^4 of
:func:`~equiroad.analysis.metrics.band_rms` and integrated: the in-band RMS error each
gain set would give, without a simulation. This is the quarter car's analytic tuning
(:mod:`equiroad.tuning.analytic`) for a matrix loop.

The search: first one gain set for every wheel, then one per wheel (12 numbers on a full
car) from it, both by L-BFGS-B in the paper's box (Table 2: kp 1-91, ki 0-100, kd
0-0.2 s); a set whose loop's spectral radius is 1 or more
(:func:`~equiroad.methods.vrpc.vehicle.loop_radius`) is refused. The result is checked
by one simulation on roads of the same model. The road model has no measurement noise,
so larger gains track better until the loop nears instability: the optimum often lies
on the box's edge, which the result says (``on_border``), as the grid's does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize, signal

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.metrics import BAND_FILTER_ORDER, band_rms
from equiroad.errors import InputError
from equiroad.methods.vrpc.common import PAPER_GAINS
from equiroad.methods.vrpc.vehicle import coupled_sample_map, spectral_radius, vehicle_vrpc
from equiroad.road.car_roads import track_coherence, vehicle_roads
from equiroad.road.iso8608 import displacement_psd, gd_of_class

__all__ = [
    "PAPER_BOX",
    "VehicleTuning",
    "coupled_loop_response",
    "road_cross_spectrum",
    "tune_vehicle_loops",
    "vehicle_loop_errors",
]

#: The box searched by default (the paper's ranges of Table 2).
PAPER_BOX = ((1.0, 91.0), (0.0, 100.0), (0.0, 0.2))
_BOX = PAPER_BOX
#: Frequencies (Hz) the response is evaluated at: the band, log-spaced.
_POINTS = 160


def coupled_loop_response(model: Any, gains: Any, fs: float, dt: float, loop: str,
                          frequency_hz: np.ndarray) -> np.ndarray:  # fmt: skip
    """The coupled loop's response T(f) from the true roads to the estimated ones
    (module notes).

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    gains : (kp, ki, kd)
        Each one number or one per wheel.
    fs : float
        Sample rate (Hz).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    frequency_hz : ndarray
        Frequencies (Hz), above 0.

    Returns
    -------
    ndarray, shape (frequencies, corners, corners)
        T[f, i, j]: corner i's estimate per metre of corner j's road.
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    sample_map = coupled_sample_map(model, gains, fs, dt, loop)
    return _map_response(sample_map, _wheel_response(model, f), f, fs)


def _wheel_response(model: Any, f: np.ndarray) -> np.ndarray:
    """The wheels' accelerations per metre of each corner's road, (f, wheels, roads)."""
    response = model.frequency_response(f)
    return np.stack([response[f"accel_unsprung_{c}"] for c in model.corner_names], axis=1)


def _map_response(sample_map, accel: np.ndarray, f: np.ndarray, fs: float) -> np.ndarray:
    """T(f) of a loop's sample map driven by the wheels' accelerations ``accel``."""
    m, n_map, c, d = sample_map
    nc = accel.shape[1]
    eye = np.eye(m.shape[0])
    out = np.empty((f.size, nc, nc), complex)
    for k, freq in enumerate(f):
        jw = 2j * np.pi * freq
        z = np.exp(jw / fs)
        a = accel[k]  # (wheels, roads)
        u = np.concatenate([a, (z - 1.0) * fs * a, a / jw**2, a / jw])
        state = np.linalg.solve(z * eye - m, n_map @ u)
        out[k] = (c @ state + d @ u)[:nc]
    return out


def road_cross_spectrum(model: Any, frequency_hz: np.ndarray, speed_m_s: float,
                        gd_n0: float) -> np.ndarray:  # fmt: skip
    """The corners' roads' one-sided cross-spectral matrix (m^2/Hz) of the road model of
    :mod:`equiroad.road.car_roads`.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car (its corners, track and wheelbase).
    frequency_hz : ndarray
        Frequencies (Hz).
    speed_m_s : float
        Speed (m/s).
    gd_n0 : float
        Each track's G_d(n0) (m^3).

    Returns
    -------
    ndarray, shape (frequencies, corners, corners)
        S[f, i, j] = E[H_i H_j^*].
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    n = f / speed_m_s
    level = displacement_psd(n, gd_n0) / speed_m_s
    delay = np.exp(2j * np.pi * f * model.wheelbase / speed_m_s)  # E[H_F H_R^*]
    corners = model.corner_names
    track = getattr(model, "track_front", 0.0)
    gamma = track_coherence(n, track) if track else np.ones_like(n)
    out = np.empty((f.size, len(corners), len(corners)), complex)
    for i, a in enumerate(corners):
        for j, b in enumerate(corners):
            same_side = a[1:] == b[1:]
            value = level * (1.0 if same_side else gamma)
            if a[0] == "F" and b[0] == "R":
                value = value * delay
            elif a[0] == "R" and b[0] == "F":
                value = value * delay.conj()
            out[:, i, j] = value
    return out


def _band_weight(f: np.ndarray, fs: float) -> np.ndarray:
    """|B|^4 of band_rms's zero-phase band filter at ``f``."""
    sos = signal.butter(BAND_FILTER_ORDER, USEFUL_BAND_HZ, btype="bandpass", fs=fs, output="sos")
    return np.abs(signal.sosfreqz(sos, worN=f, fs=fs)[1]) ** 4


class _Spectra:
    """What every gain set's error is computed from: frequencies, weights, S_h."""

    def __init__(self, model, fs, speed_m_s, gd_n0):
        low, high = USEFUL_BAND_HZ
        self.f = np.geomspace(0.5 * low, min(1.5 * high, 0.45 * fs), _POINTS)
        self.df = np.gradient(self.f)
        self.weight = _band_weight(self.f, fs) * self.df
        self.s_h = road_cross_spectrum(model, self.f, speed_m_s, gd_n0)
        self.accel = _wheel_response(model, self.f)  # the car's, whatever the gains
        self.fs = fs
        diag = np.einsum("fii->fi", self.s_h).real
        self.road_rms = np.sqrt(np.sum(diag * self.weight[:, None], axis=0))


def vehicle_loop_errors(model: Any, gains: Any, fs: float, dt: float = 1e-5,
                        loop: str = "explicit", speed_m_s: float = 20.0,
                        gd_n0: float | None = None, spectra: Any = None) -> np.ndarray:  # fmt: skip
    """Each wheel's in-band RMS road error, in parts of its road's in-band RMS, that the
    coupled loop with these gains gives on the road model (module notes).

    Parameters
    ----------
    model, gains, fs, dt, loop
        The car and its loop, as :func:`coupled_loop_response` takes them.
    speed_m_s : float
        Speed (m/s).
    gd_n0 : float, optional
        The road's G_d(n0) (m^3); class C by default (the error is relative: it does
        not depend on the level).
    spectra : object, optional
        Reused between calls (internal).
    """
    spec = spectra or _Spectra(model, fs, speed_m_s, gd_n0 or gd_of_class("C"))
    return _map_errors(coupled_sample_map(model, gains, fs, dt, loop), spec)


def _map_errors(sample_map, spec: _Spectra) -> np.ndarray:
    """:func:`vehicle_loop_errors` of a loop's sample map."""
    t = _map_response(sample_map, spec.accel, spec.f, spec.fs)
    gap = np.eye(t.shape[1])[None] - t
    s_e = np.einsum("fij,fjk,flk->fil", gap, spec.s_h, gap.conj())
    power = np.einsum("fii->fi", s_e).real
    return np.sqrt(np.sum(power * spec.weight[:, None], axis=0)) / spec.road_rms


@dataclass(frozen=True)
class VehicleTuning:
    """The tuned loops of a whole car.

    Attributes
    ----------
    common : dict
        The best gains for every wheel alike: ``kp``, ``ki``, ``kd``, ``error_pct`` (each
        wheel's predicted in-band error, %).
    per_wheel : dict
        Corner -> its gains and predicted ``error_pct``.
    paper_error_pct : dict
        Corner -> the predicted error at the paper's gains (25, 0, 0.194).
    simulated_error_pct : dict
        Corner -> the in-band error (%) of one simulation with the per-wheel gains.
    spectral_radius : float
        Of the tuned loop's map over a sample (below 1: stable).
    on_border : list of str
        The gains (``kp``, ``ki``, ``kd``) the per-wheel optimum puts on the box's edge
        for some wheel: the best lies at or beyond it.
    wall_s : float
    settings : dict
    """

    common: dict[str, Any]
    per_wheel: dict[str, dict[str, float]]
    paper_error_pct: dict[str, float]
    simulated_error_pct: dict[str, float]
    spectral_radius: float
    on_border: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    settings: dict[str, Any] = field(default_factory=dict)

    def gains(self) -> tuple[list[float], list[float], list[float]]:
        """The per-wheel gains as ``(kp, ki, kd)`` lists in corner order, for
        :func:`~equiroad.methods.vrpc.vehicle.vehicle_vrpc`."""
        rows = list(self.per_wheel.values())
        return ([r["kp"] for r in rows], [r["ki"] for r in rows], [r["kd"] for r in rows])


def tune_vehicle_loops(
    model: Any,
    fs: float = 1000.0,
    dt: float = 1e-5,
    loop: str = "explicit",
    speed_m_s: float = 20.0,
    check_s: float = 60.0,
    seed: int = 0,
    box: tuple[tuple[float, float], ...] = _BOX,
) -> VehicleTuning:
    """Tune each wheel's PID loop on the coupled car (module notes).

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    fs : float
        Sample rate of the measurements it will run on (Hz).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    speed_m_s : float
        Speed (m/s) of the road model the error is judged on.
    check_s : float
        Length (s) of the checking simulation.
    seed : int
        Its road's random seed.
    box : ((low, high), (low, high), (low, high))
        The kp, ki and kd searched (the paper's box by default).

    Returns
    -------
    VehicleTuning
    """
    if not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise InputError(f"must be a positive speed in m/s, got {speed_m_s!r}", "speed_m_s")
    start = time.perf_counter()
    corners = model.corner_names
    nc = len(corners)
    spec = _Spectra(model, fs, speed_m_s, gd_of_class("C"))
    if len(box) != 3 or any(not (0 <= lo <= hi) for lo, hi in box):
        raise InputError(f"expected three (low, high) ranges of gains >= 0, got {box!r}", "box")
    lows = np.array([float(b[0]) for b in box])
    spans = np.array([float(b[1] - b[0]) for b in box])

    def gains_of(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        g = lows[:, None] + u.reshape(3, -1) * spans[:, None]
        return g[0], g[1], g[2]

    def cost(u: np.ndarray) -> float:
        sample_map = coupled_sample_map(model, gains_of(u), fs, dt, loop)
        if spectral_radius(sample_map[0]) >= 1.0:
            return 1e3
        return float(np.mean(_map_errors(sample_map, spec)))

    paper = np.array([PAPER_GAINS["kp"], PAPER_GAINS["ki"], PAPER_GAINS["kd"]])
    with np.errstate(divide="ignore", invalid="ignore"):
        u_paper = np.nan_to_num(np.clip((paper - lows) / spans, 0.0, 1.0))
    # the paper's gains, then a coarse look along kp and kd, start the common search
    starts = [u_paper] + [np.array([p, 0.0, d]) for p in (0.1, 0.3, 0.6) for d in (0.3, 0.6, 0.9)]
    u0 = min(starts, key=cost)
    common = optimize.minimize(cost, u0, method="L-BFGS-B", bounds=[(0.0, 1.0)] * 3)
    u_common = common.x if common.fun <= cost(u0) else u0
    wide = np.repeat(u_common, nc)
    each = optimize.minimize(cost, wide, method="L-BFGS-B", bounds=[(0.0, 1.0)] * (3 * nc))
    u_each = each.x if each.fun <= cost(wide) else wide
    common_gains = gains_of(u_common)
    wheel_gains = gains_of(u_each)
    common_errors = vehicle_loop_errors(model, common_gains, fs, dt, loop, spectra=spec)
    wheel_errors = vehicle_loop_errors(model, wheel_gains, fs, dt, loop, spectra=spec)
    paper_errors = vehicle_loop_errors(model, tuple(paper), fs, dt, loop, spectra=spec)
    radius = spectral_radius(coupled_sample_map(model, wheel_gains, fs, dt, loop)[0])
    simulated = _check(model, wheel_gains, fs, dt, loop, speed_m_s, check_s, seed)
    per_wheel = {c: {"kp": float(wheel_gains[0][i]), "ki": float(wheel_gains[1][i]),
                     "kd": float(wheel_gains[2][i]), "error_pct": 100 * float(wheel_errors[i])}
                 for i, c in enumerate(corners)}  # fmt: skip
    common_row = {"kp": float(common_gains[0][0]), "ki": float(common_gains[1][0]),
                  "kd": float(common_gains[2][0]),
                  "error_pct": {c: 100 * float(e) for c, e in zip(corners, common_errors,
                                                                  strict=True)}}  # fmt: skip
    border = [name for k, name in enumerate(("kp", "ki", "kd"))
              if spans[k] > 0 and np.any(u_each.reshape(3, -1)[k] >= 1.0 - 1e-6)]  # fmt: skip
    return VehicleTuning(common_row, per_wheel,
                         {c: 100 * float(e) for c, e in zip(corners, paper_errors, strict=True)},
                         simulated, radius, border, time.perf_counter() - start,
                         {"fs": fs, "dt": dt, "loop": loop, "speed_m_s": speed_m_s})  # fmt: skip


def _check(model, gains, fs, dt, loop, speed_m_s, seconds, seed) -> dict[str, float]:
    """The tuned loop run once on roads of the model, mid-drive cut off after 10 s."""
    from equiroad.models.vehicle_simulate import simulate_vehicle

    lead = 10.0
    track = getattr(model, "track_front", 1.5)
    roads = vehicle_roads(speed_m_s, seconds + lead, fs, gd_of_class("C"), track,
                          model.wheelbase, seed=seed)  # fmt: skip
    if model.corner_names != ("FL", "FR", "RL", "RR"):  # a half car: one side's track
        roads = {"F": roads["FL"], "R": roads["RL"]}
    t = np.arange(roads[model.corner_names[0]].size) / fs
    ramp = np.clip(t / lead, 0.0, 1.0) ** 2  # the car eased onto the road from rest
    roads = {c: h * ramp for c, h in roads.items()}
    responses = simulate_vehicle(roads, fs, model)
    accels = {c: responses[f"accel_unsprung_{c}"] for c in model.corner_names}
    kp, ki, kd = gains
    out = vehicle_vrpc(accels, fs, model, kp=kp, ki=ki, kd=kd, dt=dt, loop=loop)
    k0 = round(lead * fs)
    errors = {}
    for c in model.corner_names:
        error = band_rms((out[f"excitation_{c}"] - roads[c])[k0:], fs, USEFUL_BAND_HZ)
        errors[c] = 100 * float(error / band_rms(roads[c][k0:], fs, USEFUL_BAND_HZ))
    return errors
