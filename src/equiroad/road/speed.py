"""Speed and distance: from a drive's time excitation to a road profile over distance.

A speed is a constant (m/s) or a channel sampled at its own rate (GPS, CAN). A channel
is checked before it is used, each fault named by its time:

- a gap (an interval more than :data:`MAX_GAP_FACTOR` times the median interval, and
  more than 0.5 s) is an error: what the car did there is unknown;
- a speed below -:data:`REVERSE_TOLERANCE_M_S` is reversing, an error: a road profile
  has one direction; values between are GPS noise at a standstill and are read as 0
  (the positive ones are kept: a dead zone would shorten every braking's last metres);
- a step faster than :data:`MAX_ACCELERATION_M_S2` (3 g) is a jump, an error: no car
  brakes or accelerates that hard, a unit change or a dropout does.

A channel held in stair steps at the logger's rate (a 10 Hz GPS speed written at
2 kHz, each value repeated until the next) is read at its real rate first
(:func:`held_samples`): its samples are where its value changes, and within a plateau
longer than its usual one (a car standing at exactly 0) one every usual plateau. The
checks judge those samples, not the logger's.

It is then interpolated linearly onto the measurement's samples (linear interpolation
cannot overshoot the channel's own values) and integrated (trapezoids) into distance.

Where the speed is below ``low_speed_m_s`` (:data:`LOW_SPEED_M_S` by default) the car
stands or crawls: the excitation there is the tyre standing on one spot, not a profile.
Such a section contributes no profile; it is reported with its times and distances,
the profile's grid points inside it are interpolated straight across, and the profile
resumes at the distance the integral of speed gives.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from equiroad import working_arrays
from equiroad.errors import InputError
from equiroad.working_arrays import first_where, release, spans, table_for

__all__ = [
    "DEFAULT_SPACING_M",
    "LOW_SPEED_M_S",
    "MAX_ACCELERATION_M_S2",
    "MAX_GAP_FACTOR",
    "REVERSE_TOLERANCE_M_S",
    "RoadProfile",
    "Standstill",
    "distance_travelled",
    "held_samples",
    "speed_at_samples",
    "speed_notes",
    "to_profile",
]

#: Below this speed (m/s) a section contributes no profile.
LOW_SPEED_M_S = 1.0
#: The profile's default spacing (m).
DEFAULT_SPACING_M = 0.05
#: An interval of a speed channel this many times its median interval is a gap.
MAX_GAP_FACTOR = 5.0
#: Speeds down to minus this (m/s) are a standstill's noise, read as 0; below, reversing.
REVERSE_TOLERANCE_M_S = 0.3
#: A change of speed faster than this (m/s^2, 3 g) is a jump in the channel.
MAX_ACCELERATION_M_S2 = 30.0
#: Fine grid per output spacing, on which the excitation is averaged before the
#: anti-alias filter.
_OVERSAMPLE = 4
#: Points of the fine grid made at a time.
_BLOCK = 1 << 18
#: Samples of the record (or of a speed channel) looked at a time.
_SAMPLES = 1 << 20


#: From this many values (8 MB) a series here is a working file: a mapping holds
#: several of the record's length and one of its fine grid's at once.
MAPPED_FROM_VALUES = 1 << 20


def _series(size: int) -> np.ndarray:
    """An empty float series: in memory, or a long one on a working file (resident
    only while a pass uses it: each pass here gives its pages back as it goes)."""
    return table_for(size, 1, min(MAPPED_FROM_VALUES, working_arrays.MAPPED_FROM_VALUES))[:, 0]


def _spans(size: int, block: int | None = None):
    """``(start, stop)`` of ``size`` items a block at a time (:data:`_SAMPLES` by
    default)."""
    return spans(size, _SAMPLES if block is None else block)


def _first(size: int, wrong, *give_back: np.ndarray) -> int | None:
    """The first index in ``[0, size)`` where ``wrong(start, stop)`` (a mask of that
    block) is true; None where it is nowhere (the pages of the mapped ``give_back``
    arrays given back after each block)."""
    return first_where(size, wrong, _SAMPLES, give_back)


def _grid_index(fine: float, size: int, value: float, side: str) -> int:
    """``np.searchsorted(fine * np.arange(size), value, side)``, without the grid."""
    k = min(max(int(np.ceil(value / fine)), 0), size)
    below = (lambda j: fine * j < value) if side == "left" else (lambda j: fine * j <= value)
    while k > 0 and not below(k - 1):
        k -= 1
    while k < size and below(k):
        k += 1
    return k


def _fill(x: np.ndarray, start: int, stop: int, value: float) -> None:
    """``x[start:stop] = value`` a block at a time, a mapped series' pages given back."""
    for a in range(start, stop, _BLOCK):
        x[a : min(stop, a + _BLOCK)] = value
        release(x)


def _sosfiltfilt_in_place(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``scipy.signal.sosfiltfilt(sos, x)`` (its odd padding of 3 taps' worth) into
    ``x``, a block at a time: the same recurrences, their state carried from block to
    block (sosfilt is sequential), without its padded copy and two whole-length passes
    (a survey's fine grid of an hour at 20 m/s is 46 MB a copy)."""
    taps = 2 * sos.shape[0] + 1 - min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0)))
    edge = 3 * taps
    if x.size <= edge:
        x[:] = signal.sosfiltfilt(sos, x)
        return x
    zi = signal.sosfilt_zi(sos)
    left = 2 * x[0] - x[edge:0:-1]
    right = 2 * x[-1] - x[-2 : -(edge + 2) : -1]
    _, state = signal.sosfilt(sos, left, zi=zi * left[0])
    for start in range(0, x.size, _BLOCK):
        x[start : start + _BLOCK], state = signal.sosfilt(sos, x[start : start + _BLOCK],
                                                          zi=state)  # fmt: skip
        release(x)
    tail, _ = signal.sosfilt(sos, right, zi=state)
    _, state = signal.sosfilt(sos, tail[::-1], zi=zi * tail[-1])
    for end in range(x.size, 0, -_BLOCK):
        start = max(0, end - _BLOCK)
        back, state = signal.sosfilt(sos, x[start:end][::-1], zi=state)
        x[start:end] = back[::-1]
        release(x)
    return x


@dataclass(frozen=True)
class Standstill:
    """A section below the low-speed threshold: it contributes no profile.

    Attributes
    ----------
    start_s, end_s : float
        Its times (s).
    start_m, end_m : float
        The distances (m) at its ends.
    kind : str
        ``start`` (the record starts standing), ``end`` (it ends standing) or ``stop``.
    """

    start_s: float
    end_s: float
    start_m: float
    end_m: float
    kind: str = "stop"

    def treatment(self) -> str:
        """What the profile does there, in words."""
        if self.kind == "start":
            return "a standing start: the profile is held flat up to where the car moves"
        if self.kind == "end":
            return "a standing end: the profile is held flat from where the car stops"
        return "a stop: the profile is interpolated straight across"


@dataclass(frozen=True)
class RoadProfile:
    """An excitation mapped onto distance.

    Attributes
    ----------
    distance : ndarray
        Distance (m), uniform at ``spacing_m``, from 0.
    elevation : ndarray
        The excitation (m) at each distance: the *enveloped* profile (what the tyre
        felt, filtered by its contact patch), not the surface itself.
    spacing_m : float
        The grid's spacing (m).
    standstills : list of Standstill
        Sections below the low-speed threshold (interpolated straight across).
    anti_aliased : bool
        Whether the spacing was coarser than the drive's spacing speed / fs somewhere,
        so the profile was low-passed at 0.8 of its Nyquist wavenumber first.
    deenveloped_m : float or None
        The contact length (m) whose moving average was inverted
        (:func:`~equiroad.road.envelope.deenvelope_moving_average`), if any.
    notes : list of str
        Documented repairs of the speed (a standstill's slightly negative GPS speeds
        read as 0), for the user.
    problems : list of str
        Why the profile is no road's (:func:`~equiroad.road.profile_checks.
        profile_problems`: a slope, a range), each naming where and the likely cause.
    low_band_per_m : float or None
        The low band's cut-off over distance (cycles/m) where it was applied after the
        mapping (:func:`equiroad.to_profile`), else None.
    """

    distance: np.ndarray
    elevation: np.ndarray
    spacing_m: float
    standstills: list[Standstill] = field(default_factory=list)
    anti_aliased: bool = False
    deenveloped_m: float | None = None
    notes: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    low_band_per_m: float | None = None

    def columns(self) -> dict[str, np.ndarray]:
        """The ``--profile-out`` columns: ``distance`` and ``elevation`` (m)."""
        return {"distance": self.distance, "elevation": self.elevation}

    def summary(self) -> dict:
        """Plain data for ``--json``."""
        return {
            "length_m": float(self.distance[-1]) if self.distance.size else 0.0,
            "spacing_m": self.spacing_m,
            "points": int(self.distance.size),
            "anti_aliased": self.anti_aliased,
            "standstills": [vars(s) for s in self.standstills],
            "deenveloped_m": self.deenveloped_m,
            "notes": list(self.notes),
            "problems": list(self.problems),
            "low_band_per_m": self.low_band_per_m,
            "what": (
                "the enveloped profile: the excitation the tyre felt, over distance"
                if self.deenveloped_m is None
                else f"the profile with a {self.deenveloped_m:g} m moving average inverted, "
                f"band-limited to waves longer than {self.deenveloped_m / 0.8:.3g} m"
            ),
        }


def speed_at_samples(
    speed: float | tuple[np.ndarray, np.ndarray], fs: float, n: int, name: str = "speed"
) -> np.ndarray:
    """The speed (m/s) at each of ``n`` samples at ``fs`` from t = 0.

    Parameters
    ----------
    speed : float or (time_s, speed_m_s)
        A constant speed, or a channel at its own rate.
    fs : float
        The measurement's sample rate (Hz).
    n : int
        Its number of samples.
    name : str
        The channel's name, for errors.

    Raises
    ------
    InputError
        For a constant that is not positive and finite, or a channel with a gap, a jump,
        reversing, or a time span that does not cover the measurement (each naming the
        time).
    """
    out = _series(n)
    if not isinstance(speed, tuple):
        value = float(speed)
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"must be a positive speed in m/s, got {speed!r}", name)
        for a, b in _spans(n):
            out[a:b] = value
            release(out)
        return out
    t, v = (np.asarray(a, dtype=float) for a in speed)
    if t.ndim != 1 or t.shape != v.shape or t.size < 2:
        raise InputError("needs at least two samples of time and speed", name)
    # each check a block at a time (a speed channel at the logger's rate is as long as
    # the record), in this order, so that the first fault of the first kind is named
    k = _first(t.size, lambda a, b: ~(np.isfinite(t[a:b]) & np.isfinite(v[a:b])), t, v)
    if k is not None:
        raise InputError(f"is not a number at t = {t[k]:.6g} s", name)
    t, v = held_samples(t, v)
    k = _first(t.size - 1, lambda a, b: np.diff(t[a : b + 1]) <= 0, t)
    if k is not None:
        raise InputError(f"time does not increase at t = {t[k + 1]:.6g} s", name)
    from equiroad.analysis.time_steps import median_step

    usual = median_step(t)  # np.median(np.diff(t)), selected without the steps' series
    k = _first(t.size - 1, lambda a, b: (lambda step: (step > MAX_GAP_FACTOR * usual)
                                         & (step > 0.5))(np.diff(t[a : b + 1])), t)  # fmt: skip
    if k is not None:
        raise InputError(f"has a gap of {t[k + 1] - t[k]:.3g} s from t = {t[k]:.6g} s", name)
    k = _first(v.size, lambda a, b: v[a:b] < -REVERSE_TOLERANCE_M_S, v)
    if k is not None:
        raise InputError(
            f"is negative ({v[k]:.3g} m/s) at t = {t[k]:.6g} s: reversing; a profile "
            f"has one direction (cut the record there)", name,
        )  # fmt: skip
    k = _first(t.size - 1, lambda a, b: np.abs(np.diff(v[a : b + 1])) / np.diff(t[a : b + 1])
               > MAX_ACCELERATION_M_S2, t, v)  # fmt: skip
    if k is not None:
        raise InputError(
            f"jumps from {v[k]:.4g} to {v[k + 1]:.4g} m/s at t = {t[k + 1]:.6g} s (faster "
            f"than {MAX_ACCELERATION_M_S2:g} m/s²: a dropout or a unit change?)", name,
        )  # fmt: skip
    end = (n - 1) / fs
    if t[0] > usual or t[-1] < end - usual:
        raise InputError(f"covers {t[0]:.6g}-{t[-1]:.6g} s, the measurement 0-{end:.6g} s", name)
    for a, b in _spans(n):
        out[a:b] = np.maximum(np.interp(np.arange(a, b) / fs, t, v), 0.0)
        release(out, t, v)  # a channel's mapped pages too (an hours-long one's)
    return out


#: A channel whose value changes at fewer than this share of its samples, on plateaus of
#: at least 3 samples, is held in stair steps (a slow channel written at a fast rate).
HELD_CHANGE_SHARE = 0.2


def held_samples(time_s: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A channel's real samples where it is held in stair steps at the logger's rate; the
    channel as it is otherwise (module notes).

    Parameters
    ----------
    time_s, values : ndarray
        The channel as logged.

    Returns
    -------
    time_s, values : ndarray
        Its samples: the first of each plateau, and within a plateau longer than 1.5
        times the median one a sample every median plateau.
    """
    t, v = np.asarray(time_s, dtype=float), np.asarray(values, dtype=float)
    if v.size < 8:
        return t, v
    # the plateaus' starts a block at a time: a channel that changes at more than the
    # share of its samples is itself at once, without its steps' series
    limit = HELD_CHANGE_SHARE * v.size
    parts, count = [np.zeros(1, dtype=np.intp)], 1
    for a, b in _spans(v.size - 1):
        found = np.flatnonzero(np.diff(v[a : b + 1]) != 0) + (a + 1)
        release(v)  # an hours-long channel's mapped pages
        count += found.size
        if count > limit:
            return t, v
        parts.append(found)
    starts = np.concatenate(parts)
    if starts.size < 3:
        return t, v
    lengths = np.diff(np.concatenate([starts, [v.size]]))
    usual = int(np.median(lengths))
    if usual < 3:
        return t, v
    keep = []
    for start, length in zip(starts, lengths, strict=True):
        count = max(1, round(float(length) / usual)) if length > 1.5 * usual else 1
        keep.extend(start + usual * np.arange(count))
    index = np.asarray(keep, dtype=int)
    if index[-1] != v.size - 1:  # the record's end: the last value held to it
        index = np.append(index, v.size - 1)
    return t[index], v[index]


def speed_notes(speed: float | tuple[np.ndarray, np.ndarray] | np.ndarray,
                name: str = "speed") -> list[str]:  # fmt: skip
    """The documented repairs of a speed channel (:attr:`RoadProfile.notes`): its
    samples between -:data:`REVERSE_TOLERANCE_M_S` and 0 read as 0.

    Parameters
    ----------
    speed : float, (time_s, speed_m_s) or ndarray
        As :func:`to_profile` takes it (only a channel has notes).
    name : str
        Where the speed comes from.
    """
    if not isinstance(speed, tuple):
        return []
    t_raw, v_raw = (np.asarray(a, dtype=float) for a in speed)
    small = 0
    for a, b in _spans(v_raw.size):
        small += int(np.count_nonzero(v_raw[a:b] < 0))
        release(v_raw)  # an hours-long channel's mapped pages
    if not small:
        return []
    first = _first(v_raw.size, lambda a, b: v_raw[a:b] < 0, v_raw)
    return [f"{name}: {small} samples between -{REVERSE_TOLERANCE_M_S:g} and 0 m/s read as 0 "
            f"(a standstill's GPS noise), the first at t = {t_raw[first]:.6g} s"]  # fmt: skip


def distance_travelled(speed_m_s: np.ndarray, fs: float) -> np.ndarray:
    """Distance (m) at each sample: the trapezoidal integral of speed from 0.

    Parameters
    ----------
    speed_m_s : ndarray
        Speed at each sample (m/s).
    fs : float
        Sample rate (Hz).
    """
    from equiroad.road.grid_kernels import distance_between

    v = np.ascontiguousarray(speed_m_s, dtype=float)
    out = _series(v.size)
    for a, b in _spans(v.size):  # numpy's cumsum's numbers, without its temporaries
        distance_between(v, float(fs), out, a, b)
        release(out, v)
    return out


def _standstills(v: np.ndarray, low_speed_m_s: float, fs: float,
                 distance: np.ndarray) -> list[Standstill]:  # fmt: skip
    """The runs of samples that are not moving (speed below ``low_speed_m_s``), found a
    block at a time."""
    n = v.size
    runs, opened, before = [], -1, False
    for a, b in _spans(n):
        still = ~(v[a:b] >= low_speed_m_s)
        flips = np.flatnonzero(still[1:] != still[:-1]) + 1
        for j in ([0] if bool(still[0]) != before else []) + flips.tolist():
            if still[j]:
                opened = a + j
            else:
                runs.append((opened, a + j))
        before = bool(still[-1])
        release(v)
    if before:
        runs.append((opened, n))
    return [Standstill(a / fs, (b - 1) / fs, float(distance[a]), float(distance[b - 1]),
                       "start" if a == 0 else "end" if b == n else "stop")
            for a, b in runs]  # fmt: skip


def to_profile(
    excitation: np.ndarray,
    fs: float,
    speed: float | tuple[np.ndarray, np.ndarray] | np.ndarray,
    spacing_m: float = DEFAULT_SPACING_M,
    low_speed_m_s: float = LOW_SPEED_M_S,
    speed_name: str = "speed",
) -> RoadProfile:
    """Map a time excitation onto distance at a uniform spacing.

    The samples where the car moves (speed at least ``low_speed_m_s``) are placed at
    their distance; on a grid :data:`_OVERSAMPLE` times finer than ``spacing_m`` the
    samples of each cell are averaged (value and position: a box filter where samples
    are denser than the grid) and the grid interpolated between the averages by a cubic
    spline.
    Where the spacing is coarser than the drive's own (speed / fs), the fine profile is
    low-passed (Butterworth, order 8, zero phase) at 0.8 of the output's Nyquist
    wavenumber, 1 / (2 spacing), before every :data:`_OVERSAMPLE`-th point is kept.

    Parameters
    ----------
    excitation : ndarray
        The excitation (m) at ``fs`` from t = 0.
    fs : float
        Sample rate (Hz).
    speed : float, (time_s, speed_m_s) or ndarray
        A constant (m/s), a channel at its own rate (:func:`speed_at_samples`), or the
        speed at each sample.
    spacing_m : float
        The profile's spacing (m).
    low_speed_m_s : float
        Below this a section contributes no profile.
    speed_name : str
        Where the speed comes from (a file and channel), for errors.

    Returns
    -------
    RoadProfile
    """
    h = np.asarray(excitation, dtype=float)
    if not (np.isfinite(spacing_m) and spacing_m > 0):
        raise InputError(f"must be a positive length in m, got {spacing_m!r}", "spacing")
    # every record- or grid-length series here is a working file when it is long, and
    # every pass goes a block at a time giving its pages back: a survey of hours holds
    # blocks, not its record, its distance and its fine grid
    if isinstance(speed, np.ndarray) and speed.ndim == 1 and speed.size == h.size:
        if speed.dtype == np.float64 and speed.flags.c_contiguous and _first(
                speed.size, lambda a, b: ~(speed[a:b] >= 0.0)) is None:  # fmt: skip
            v = speed  # already what it would be made: not copied
        else:
            v = _series(h.size)
            for a, b in _spans(h.size):
                v[a:b] = np.maximum(speed[a:b].astype(float), 0.0)
                release(v, speed)
    else:
        v = speed_at_samples(speed, fs, h.size, speed_name)  # type: ignore[arg-type]
    distance = distance_travelled(v, fs)
    moving = 0
    for a, b in _spans(v.size):
        moving += int(np.count_nonzero(v[a:b] >= low_speed_m_s))
        release(v)
    if moving < 2:
        raise InputError(f"is below {low_speed_m_s:g} m/s all along: no profile to map", speed_name)
    stops = _standstills(v, low_speed_m_s, fs, distance)
    notes = speed_notes(speed, speed_name)
    fine = spacing_m / _OVERSAMPLE
    # the fine grid, fine * k for k < size, is never held whole (its points are made a
    # block at a time): no point past the last sample's distance (nothing extrapolated)
    size = int(np.floor(distance[-1] / fine + 1e-9)) + 1
    # each cell's samples averaged, in value *and* in position: a box filter where the
    # samples are denser than the grid, the samples themselves where they are sparser,
    # and no error from a sample sitting off its cell's centre (compiled passes: the
    # distances increase, so a cell's samples are consecutive; a cell open at a block's
    # edge carried over it)
    from equiroad.road.grid_kernels import (
        cell_means_into,
        close_cell,
        evaluate_on_grid,
        not_a_knot_slopes,
    )

    cells_where, cells_value = _series(h.size), _series(h.size)  # at most a cell a sample
    state = np.array([-1.0, 0.0, 0.0, 0.0])
    found = 0
    for a, b in _spans(h.size):
        found = cell_means_into(distance[a:b], h[a:b], v[a:b] >= low_speed_m_s, fine,
                                float(size), state, cells_where, cells_value, found)  # fmt: skip
        release(distance, h, v, cells_where, cells_value)
    found = close_cell(state, cells_where, cells_value, found)
    where, value = cells_where[:found], cells_value[:found]
    # cubic, not linear, between them: a linear interpolant's images (at 2 x 50 - 15
    # cycles/m for 15 cycles/m sampled at 50 per m) fold into the band when the fine grid
    # samples it: 2.3 % of the amplitude; the cubic's are 5e-4
    # (scipy's CubicSpline, its slopes solved and evaluated in compiled passes: scipy's
    # own held about 20 copies of a wheel at once, road.grid_kernels)
    profile = _series(size)
    if where.size > 3:
        upper, slopes = _series(found), _series(found)
        give_back = functools.partial(release, where, value, upper, slopes)
        not_a_knot_slopes(where, value, upper, slopes, _SAMPLES, give_back)
        del upper
        for a, b in _spans(size, _BLOCK):
            evaluate_on_grid(where, value, slopes, fine, a, profile[a:b])
            release(where, value, slopes, profile)
        del slopes
    else:
        for a, b in _spans(size, _BLOCK):
            profile[a:b] = np.interp(fine * np.arange(a, b), where, value)
    # nothing extrapolated: before the first moving sample and after the last the profile
    # is held at their values (a standing start or end, and a GPS speed's creep while the
    # car stands, put them metres from the grid's ends; a cubic's extrapolation there
    # reached 16 m). A flat run-up is what a rig or a driving simulator takes best.
    first_value, last_value = float(value[0]), float(value[-1])
    _fill(profile, 0, _grid_index(fine, size, float(where[0]), "left"), first_value)
    _fill(profile, _grid_index(fine, size, float(where[-1]), "right"), size, last_value)
    del where, value, cells_where, cells_value
    # whether the car, moving, ever covers less than the spacing per sample (a block at
    # a time: v[moving] / fs held two copies of a wheel)
    anti_aliased = any(bool(np.any((v[a:b] / fs < spacing_m) & (v[a:b] >= low_speed_m_s)))
                       for a, b in _spans(v.size))  # fmt: skip
    release(v)
    del v, distance
    if anti_aliased and size > 64:
        sos = signal.butter(8, 0.8 / _OVERSAMPLE, output="sos")
        _sosfiltfilt_in_place(sos, profile)
    for stop in stops:
        # straight across a standstill: it felt one spot, not a profile
        first = _grid_index(fine, size, stop.start_m, "right")  # the first point past it
        a = _grid_index(fine, size, stop.start_m, "left")
        b = _grid_index(fine, size, stop.end_m, "left")
        if b > first:
            left, right = max(a - 1, 0), min(b, size - 1)
            inside = fine * np.arange(first, b)
            profile[first:b] = np.interp(inside, [fine * left, fine * right],
                                         [profile[left], profile[right]])  # fmt: skip
    release(profile)
    from equiroad.road.profile_checks import profile_problems

    # every _OVERSAMPLE-th point: fine * np.arange(0, size, _OVERSAMPLE) and its values
    points = len(range(0, size, _OVERSAMPLE))
    x, z = _series(points), _series(points)
    for a, b in _spans(points, _BLOCK):
        x[a:b] = fine * np.arange(a * _OVERSAMPLE, b * _OVERSAMPLE, _OVERSAMPLE)
        z[a:b] = profile[a * _OVERSAMPLE : b * _OVERSAMPLE : _OVERSAMPLE]
        release(x, z, profile)
    del profile
    problems = profile_problems(x, z, stops=[(st.start_m, st.end_m) for st in stops])
    return RoadProfile(x, z, float(spacing_m), stops, anti_aliased, notes=notes,
                       problems=problems)  # fmt: skip
