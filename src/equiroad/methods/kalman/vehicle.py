"""Kalman filter and RTS smoother on the whole car (:mod:`equiroad.models.vehicle`): one
augmented state, the car's and a road model per corner, estimated from any set of
measured responses (wheel and body accelerations, deflections, tyre forces).

State: the car's [q, q'] (the body's coordinates and the wheels', and their rates), then
per corner its road h and the road's rate variable u, with h' = u - alpha h and
u' = -beta u + w, as the quarter car's road model (:mod:`equiroad.methods.kalman.smoother`: the
leak alpha keeps the level observable in the Riccati sense; the shaping corner beta lies
above the band). One level q for the four roads' white inputs w, found by maximum
likelihood of the innovations; the measured channels' noise given or estimated from
their spectral floors, as for the quarter car. The filter starts as the quarter car's
does (time-varying from the motion's own covariance for a mid-drive record) and the
smoother is the same compiled pass (:func:`~equiroad.methods.kalman.smoother.smooth_state_model`).

Priors between the roads:

- ``lateral_correlation`` rho: the left and right roads' white inputs on each axle have
  correlation rho (0 by default: independent). A constant rho makes their coherence the
  same at every frequency, which real tracks do not do
  (:mod:`equiroad.road.car_roads`): it is a prior, and the data overrule it where they
  see both wheels.
- ``speed_m_s`` v: the rear wheel follows the front one on its track a wheelbase L later,
  tau = L / v. The delay is not in the state: a state that holds it at the sample rate
  is a delay line of L v^-1 fs samples of the two front roads' (h, u), four states per
  sample, 540 at 20 m/s and 1 kHz, and the smoother's steady-state pass costs the square
  of the state's size per sample, 600 times the plain state's. Instead the smoothed
  roads are fused: on each track the front road at t and the rear road at t + tau are
  two estimates of one piece of road, whose mean (equal weights: the corners are
  measured alike) becomes both, the rear's read at t + tau by a cubic spline between its
  samples (the fractional delay; at 25 Hz and 1 kHz its error is below 1e-5 of the
  amplitude). Where the record holds only one axle's pass (the rear's first tau, the
  front's last) each keeps its own estimate, and the fusion fades in over
  :data:`FUSION_RAMP_S` beside it: the smoother's own levels differ between the axles,
  and a step there would be broadband. With independent errors the fused error's
  variance is half each one's.

The excitation's level, as for the quarter car (``level``): ``"measured"`` (by default
when the wheels' accelerations are the only targets) is the whole car's causal inverse
(:mod:`equiroad.methods.inverse.vehicle`) of the smoothed wheel accelerations, whose
double integrals are the measured ones where the data rule (the low band); ``"prior"``
(the default with any other target) the smoother's own h. The quarter car's way, the
measured wheel's double integral plus the smoothed tyre deflection h - z, leaves the
body's slow motion to the smoother here, which the wheels' accelerations do not see
(the body follows the wheels' positions): noise-free, 0.21 % of the roads' RMS over a
30 s record, 1.2 % in its last second, where the smoother is the filter; the inverse
of the smoothed accelerations gives 0.05 %, the inverse's own.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.methods.kalman.smoother import (
    LEAK_HZ,
    LEVELS,
    SHAPING_CORNER_HZ,
    STARTS,
    noise_levels,
    smooth_state_model,
)
from equiroad.working_arrays import (
    BLOCK_ROWS,
    SERIES_MAPPED_FROM,
    offloaded,
    release,
    spans,
    table_for,
)

__all__ = [
    "FUSION_RAMP_S",
    "fuse_wheelbase_delay",
    "vehicle_augmented_model",
    "vehicle_kalman",
    "vehicle_measurement_rows",
]

#: How long (s) the fusion fades in where an axle's pass leaves the record (no step
#: where the fused road meets the one estimate).
FUSION_RAMP_S = 1.0
#: The lower bound of a channel's noise variance, relative to its own variance.
_R_FLOOR = 1e-14


def vehicle_augmented_model(
    model: Any, beta: float, alpha: float = 2 * np.pi * LEAK_HZ, lateral_correlation: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """The augmented state's ``(F, noise_shape)`` (module notes): x' = F x + w with w's
    spectral density q times ``noise_shape``.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    beta : float
        The road-rate shaping rate (1/s).
    alpha : float
        The road's leak (1/s).
    lateral_correlation : float
        Correlation of the left and right roads' white inputs on an axle, in [0, 1).
    """
    a, b, _, _ = model.state_space()
    n, nc = a.shape[0], len(model.corner_names)
    size = n + 2 * nc
    f = np.zeros((size, size))
    f[:n, :n] = a
    for j in range(nc):
        h, u = n + 2 * j, n + 2 * j + 1
        f[:n, h] = b[:, j] - alpha * b[:, nc + j]  # the car sees h' = u - alpha h
        f[:n, u] = b[:, nc + j]
        f[h, h], f[h, u], f[u, u] = -alpha, 1.0, -beta
    rho = float(lateral_correlation)
    if not (0.0 <= rho < 1.0):
        raise InputError(f"must be in [0, 1), got {lateral_correlation!r}", "lateral_correlation")
    correlation = np.eye(nc)
    for left, right in _axles(model):
        correlation[left, right] = correlation[right, left] = rho
    rates = n + 2 * np.arange(nc) + 1
    shape = np.zeros((size, size))
    shape[np.ix_(rates, rates)] = correlation
    return f, shape


def _axles(model: Any) -> list[tuple[int, int]]:
    """The (left, right) corner pairs of each axle (none on a half car)."""
    corners = model.corner_names
    return [(corners.index(f"{axle}L"), corners.index(f"{axle}R"))
            for axle in "FR" if f"{axle}L" in corners]  # fmt: skip


def vehicle_measurement_rows(
    model: Any, targets: tuple[str, ...], alpha: float = 2 * np.pi * LEAK_HZ
) -> np.ndarray:
    """Rows (p, size) of the augmented state's measurement, one per target response.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    targets : tuple of str
        Names from :meth:`~equiroad.models.vehicle.FullCar.response_names`.
    alpha : float
        The road's leak (1/s).
    """
    _, _, c, d = model.state_space()
    names = model.response_names()
    nc = len(model.corner_names)
    rows = []
    for name in targets:
        if name not in names:
            raise InputError(f"unknown response {name!r} (the car's: {', '.join(names)})",
                             "targets")  # fmt: skip
        i = names.index(name)
        roads = np.empty(2 * nc)
        roads[0::2] = d[i, :nc] - alpha * d[i, nc:]
        roads[1::2] = d[i, nc:]
        rows.append(np.concatenate([c[i], roads]))
    return np.array(rows)


def fuse_wheelbase_delay(roads: Mapping[str, np.ndarray], fs: float, model: Any,
                         speed_m_s: float) -> dict[str, np.ndarray]:  # fmt: skip
    """Each track's front and rear roads made one road a wheelbase apart (module notes).

    Parameters
    ----------
    roads : mapping
        Corner -> its road (m), all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car (its wheelbase, its corners).
    speed_m_s : float
        The constant speed (m/s).

    Returns
    -------
    dict
        Corner -> its fused road (m).
    """
    from scipy.interpolate import CubicSpline

    if not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise InputError(f"must be a positive speed in m/s, got {speed_m_s!r}", "speed_m_s")
    delay = model.wheelbase / float(speed_m_s)
    out = {k: np.array(v, dtype=float) for k, v in roads.items()}
    n = next(iter(out.values())).size
    t = np.arange(n) / fs
    overlap = t + delay <= t[-1]
    if not overlap.any():
        return out
    tracks = [("FL", "RL"), ("FR", "RR")] if "FL" in out else [("F", "R")]
    ramp = max(2, round(FUSION_RAMP_S * fs))
    behind = t - delay >= 0
    for front, rear in tracks:
        # the two axles' difference on the same piece of road, split between them
        front_gap = out[front][overlap] - CubicSpline(t, out[rear])(t[overlap] + delay)
        rear_gap = CubicSpline(t, out[front])(t[behind] - delay) - out[rear][behind]
        out[front][overlap] -= 0.5 * front_gap * _ramp(front_gap.size, ramp, at_end=True)
        out[rear][behind] += 0.5 * rear_gap * _ramp(rear_gap.size, ramp, at_end=False)
    return out


def _ramp(size: int, ramp: int, at_end: bool) -> np.ndarray:
    """Ones, with a raised-cosine fade to zero over ``ramp`` samples at one end."""
    weight = np.ones(size)
    k = min(ramp, size)
    fade = 0.5 - 0.5 * np.cos(np.pi * np.arange(k) / k)
    if at_end:
        weight[size - k :] = fade[::-1]
    else:
        weight[:k] = fade
    return weight


def vehicle_kalman(
    measured: Mapping[str, Any],
    fs: float,
    model: Any,
    noise: Any = None,
    shaping_corner_hz: float = SHAPING_CORNER_HZ,
    lateral_correlation: float = 0.0,
    speed_m_s: float | None = None,
    level: str | None = None,
    start: str = "moving",
    progress: Any = None,
) -> dict[str, Any]:
    """Every corner's road of a half or full car from any set of its measured responses.

    Parameters
    ----------
    measured : mapping
        Response name (``accel_unsprung_FL``, an accelerometer's name,
        ``suspension_deflection_FL``, ``tyre_force_FL``, ``accel_sprung_FL``...) -> its
        samples (SI units), all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    noise : float or str or sequence or mapping, optional
        Each channel's noise RMS or share ("1%"), as for the quarter car's Kalman
        (:func:`~equiroad.methods.kalman.smoother.noise_levels`); estimated by default.
    shaping_corner_hz : float
        The road-rate model's corner (Hz).
    lateral_correlation : float
        The left/right prior rho (module notes), in [0, 1).
    speed_m_s : float, optional
        A constant speed (m/s): the rear roads are fused with the front's a wheelbase
        later (module notes).
    level : {"measured", "prior"}, optional
        Where the level comes from (module notes); by default measured when the wheels'
        accelerations are the only targets.
    start : {"moving", "rest"}
        The record's start.
    progress : callable, optional
        ``progress(samples_done, samples_total)``.

    Returns
    -------
    dict
        ``excitation_<corner>`` (m), ``excitation_rate_<corner>`` (m/s, the inverse's or
        the road model's), ``simulated`` (response -> the smoother's estimate
        of each measured channel), ``parameters`` (``q``, ``noise_by_target``,
        ``noise_estimated``, ``targets``, ``level``, ``lateral_correlation``,
        ``speed_m_s``).
    """
    names, y = model.response_columns(measured, fs)
    hm = vehicle_measurement_rows(model, names)
    columns = list(y.T)
    wheels = tuple(f"accel_unsprung_{c}" for c in model.corner_names)
    if level is None:
        level = "measured" if set(names) == set(wheels) else "prior"
    if level not in LEVELS:
        raise InputError(f"must be one of {', '.join(LEVELS)}, got {level!r}", "level")
    if start not in STARTS:
        raise InputError(f"must be one of {', '.join(STARTS)}, got {start!r}", "start")
    if level == "measured" and not set(wheels) <= set(names):
        raise InputError("level=measured needs every wheel's acceleration as a target", "level")
    levels, estimated = noise_levels(noise, names, columns, fs)
    r_diag = np.array([max(lv**2, _R_FLOOR * (_variance(c) or 1.0))
                       for lv, c in zip(levels, columns, strict=True)])  # fmt: skip
    beta = 2 * np.pi * shaping_corner_hz
    f, shape = vehicle_augmented_model(model, beta, lateral_correlation=lateral_correlation)
    guide = columns[names.index(wheels[0])] if wheels[0] in names else columns[0]
    y = _row_major(y)
    n_car = f.shape[0] - 2 * len(model.corner_names)
    # the smoothed states through the rows kept: the measured responses, and with the
    # level from the prior each road and its rate state (not the car's 22 states: as
    # many copies of the record; the same numbers to rounding)
    kept = [hm]
    if level != "measured":
        kept.append(np.eye(f.shape[0])[n_car:])  # h, u of each corner, in corner order
    x_smooth, q, _ = smooth_state_model(y, fs, f, shape, hm, r_diag, beta, guide, start,
                                        progress, outputs=np.vstack(kept))  # fmt: skip
    del y, columns, guide
    # each series on a working file as it is made (a long record's)
    p = len(names)
    simulated = {name: offloaded(x_smooth[:, k], SERIES_MAPPED_FROM, copy=True)
                 for k, name in enumerate(names)}  # fmt: skip
    if level == "measured":
        from equiroad.methods.inverse.vehicle import vehicle_inverse

        # the whole car's causal inverse of the smoothed wheel accelerations: their
        # double integrals are the measured ones where the data rule (the low band),
        # and the body follows the wheels as in the inverse (module notes)
        del x_smooth
        smoothed = {c: simulated[w] for c, w in zip(model.corner_names, wheels, strict=True)}
        inverse = vehicle_inverse(smoothed, fs, model, outputs=("excitation", "excitation_rate"))
        roads = {c: inverse[f"excitation_{c}"] for c in model.corner_names}
        rates = {c: inverse[f"excitation_rate_{c}"] for c in model.corner_names}
    else:
        alpha = 2 * np.pi * LEAK_HZ
        roads = {c: offloaded(x_smooth[:, p + 2 * j], SERIES_MAPPED_FROM, copy=True)
                 for j, c in enumerate(model.corner_names)}  # fmt: skip
        # the road model's own rate, h' = u - alpha h
        rates = {}
        for j, c in enumerate(model.corner_names):  # a block at a time onto working files
            rate = table_for(x_smooth.shape[0], 1, SERIES_MAPPED_FROM)[:, 0]
            for a, b in spans(rate.size, BLOCK_ROWS):
                rate[a:b] = x_smooth[a:b, p + 2 * j + 1] - alpha * roads[c][a:b]
                release(rate, x_smooth, roads[c])
            rates[c] = np.asarray(rate)
        del x_smooth, rate
    if speed_m_s is not None:
        fused = fuse_wheelbase_delay(roads, fs, model, speed_m_s)
        rates = {c: rates[c] + np.gradient(fused[c] - roads[c], 1.0 / fs) for c in roads}
        roads = fused
    out: dict[str, Any] = {f"excitation_{c}": h for c, h in roads.items()}
    out |= {f"excitation_rate_{c}": np.ascontiguousarray(r) for c, r in rates.items()}
    out["simulated"] = simulated  # (it was computed twice: four more copies at once)
    out["parameters"] = {
        "q": q,
        "noise_by_target": {nm: float(np.sqrt(v)) for nm, v in zip(names, r_diag, strict=True)},
        "noise_estimated": estimated,
        "targets": list(names),
        "level": level,
        "lateral_correlation": float(lateral_correlation),
        "speed_m_s": speed_m_s,
        "shaping_corner_hz": shaping_corner_hz,
    }
    return out


#: From this many samples a channel's variance is summed a block at a time.
_BLOCKWISE_FROM = 1 << 20


def _row_major(y: np.ndarray) -> np.ndarray:
    """``np.ascontiguousarray(y)`` (rows of the channels at each sample, what the
    filter reads), a block at a time onto a working table where long."""
    if y.flags.c_contiguous:
        return y
    n, p = y.shape
    out = table_for(p, n, SERIES_MAPPED_FROM).T
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = y[a:b]
        release(out, y)
    return out


def _variance(x: np.ndarray) -> float:
    """``np.var(x)``; a long series' a block at a time (to rounding: a pass's copy of
    it less its mean was a record in memory)."""
    if x.size < _BLOCKWISE_FROM:
        return float(np.var(x))
    from equiroad.analysis.running_stats import RunningStats

    stats = RunningStats()
    for a, b in spans(x.size, BLOCK_ROWS):
        stats.add(x[a:b])
        release(x)
    return stats.std**2
