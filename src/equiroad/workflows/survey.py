"""``equiroad survey``: a drive to its road, summarised along the route.

Reconstruct a wheel's excitation, map it onto distance with the drive's speed, and per
segment give the IRI, the ISO 8608 class (overall and per octave band) and the speed;
with GPS latitude and longitude channels, each segment's start and end position.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.series_store import release, trim_heap
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.profile import to_profile
from equiroad.road.segments import DEFAULT_SEGMENT_M, segment_iri, segment_table
from equiroad.road.speed import (
    DEFAULT_SPACING_M,
    LOW_SPEED_M_S,
    RoadProfile,
    distance_travelled,
    speed_at_samples,
    speed_notes,
)
from equiroad.workflows.reconstruction import RecordingReconstruction, reconstruct_recording

__all__ = ["SEGMENT_COLUMNS", "ChannelSurvey", "Survey", "survey", "write_segments"]

#: The columns of the segment CSV (one row a segment), units in their names.
SEGMENT_COLUMNS = ("start_m", "end_m", "iri_m_km", "gd_n0_m3", "iso_class", "speed_m_s",
                   "standstill", "lat_start", "lon_start", "lat_end", "lon_end")  # fmt: skip


@dataclass(frozen=True)
class ChannelSurvey:
    """One wheel's road along the route.

    Attributes
    ----------
    channel : str
        The wheel channel.
    segments : list of dict
        One per segment (:func:`~equiroad.road.segments.segment_table`).
    total_iri : float
        The IRI (m/km) of its whole profile.
    profile : RoadProfile
        Its profile over distance (the enveloped one).
    bad_samples : tuple of str
        What no sensor measured in the channel, one line each with its times and the
        segments it lies in (those segments' ``bad_samples`` is true).
    """

    channel: str
    segments: list[dict]
    total_iri: float
    profile: RoadProfile
    bad_samples: tuple[str, ...] = ()


@dataclass(frozen=True)
class Survey:
    """A surveyed drive: one :class:`ChannelSurvey` per wheel channel.

    Attributes
    ----------
    channels : tuple of ChannelSurvey
        The wheels surveyed, in the recording's order.
    reconstruction : RecordingReconstruction
        The reconstruction they came from (with the speed channel).
    route : (ndarray, ndarray) or None
        Latitude and longitude (degrees) along the route (one point a metre), with GPS.
    """

    channels: tuple[ChannelSurvey, ...]
    reconstruction: RecordingReconstruction
    route: tuple[np.ndarray, np.ndarray] | None = field(default=None)

    @property
    def channel(self) -> str:
        """The first wheel channel."""
        return self.channels[0].channel

    @property
    def segments(self) -> list[dict]:
        """The first wheel's segments."""
        return self.channels[0].segments

    @property
    def profile(self) -> RoadProfile:
        """The first wheel's profile."""
        return self.channels[0].profile

    @property
    def total_iri(self) -> float:
        """The IRI (m/km) of the whole route: one wheel's, or with several the mean of
        the wheels' (the Mean Roughness Index of a left and a right track)."""
        return float(np.mean([c.total_iri for c in self.channels]))

    def summary(self) -> dict[str, Any]:
        """The stable ``--json``: ``segments`` (each with its ``channel``),
        ``total_iri``, the channels' own, and what was surveyed."""
        rows = [{"channel": c.channel} | row for c in self.channels for row in c.segments]
        return {
            "channel": self.channel,
            "segments": rows,
            "total_iri": self.total_iri,
            "channels": [{"channel": c.channel, "total_iri": c.total_iri} for c in self.channels],
            "length_m": float(self.profile.distance[-1]),
            "profile": self.profile.summary(),
            "method": self.reconstruction.method,
            "source": str(self.reconstruction.source),
        }


def _clock(result: RecordingReconstruction, speed: Any, fs: float):
    """``time_at_distance`` and ``distance_at_time``: distance integrates the speed;
    inverted where the car moves (a stop's flat distance would not invert). One series
    of the record's length is held (the distance); the times are sample indices over
    ``fs``, so interpolating them needs no time array."""
    n = result.time.size
    along = distance_travelled(speed, fs)  # the speed at each sample
    # strictly increasing: a stop adds 1e-12 m per sample, nothing a segment sees
    for first in range(0, n, 1 << 20):
        along[first : first + (1 << 20)] += 1e-12 * np.arange(first, min(n, first + (1 << 20)))
        release(along)

    def time_at_distance(d: float) -> float:
        # np.interp(d, along, k / fs), k the sample index
        j = int(np.searchsorted(along, d, "right")) - 1
        if j < 0:
            return 0.0
        if j >= n - 1:
            return (n - 1) / fs
        return float((j + (d - along[j]) / (along[j + 1] - along[j])) / fs)

    def distance_at_time(time_s: float) -> float:
        # np.interp(time_s, k / fs, distance), the distance without the stops' 1e-12
        position = min(max(time_s * fs, 0.0), n - 1.0)
        j = min(int(position), n - 2) if n > 1 else 0
        here = along[j] - 1e-12 * j
        if n == 1:
            return float(here)
        after = along[j + 1] - 1e-12 * (j + 1)
        return float(here + (position - j) * (after - here))

    return time_at_distance, distance_at_time


def survey(
    path: str | Path,
    *,
    speed: float | None = None,
    speed_channel: str | None = None,
    speed_file: str | Path | None = None,
    column: str | Sequence[str] | None = None,
    all_channels: bool = False,
    models: Mapping[str, Any] | None = None,
    method: str | None = None,
    segment_m: float = DEFAULT_SEGMENT_M,
    spacing_m: float = DEFAULT_SPACING_M,
    low_speed_m_s: float = LOW_SPEED_M_S,
    deenvelope_m: float | None = None,
    latitude: str | None = None,
    longitude: str | None = None,
    conditioning: Conditioning | None = None,
    progress: Callable[[int, int], None] | None = None,
    read_options: Mapping[str, Any] | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    **options: Any,
) -> Survey:
    """Survey a drive: its road per segment along the route.

    Parameters
    ----------
    path : str or Path
        The recording.
    speed, speed_channel, speed_file
        One speed: a constant (m/s), a channel of the recording, or a file of time and
        speed (as ``reconstruct --profile-out`` takes them).
    column : str or sequence of str, optional
        The wheel-acceleration channel(s) (``accel_unsprung`` by default).
    all_channels : bool
        Every channel but the speed and GPS ones.
    models : mapping, optional
        ``{"default": model, ...}`` as :func:`~equiroad.workflows.reconstruction.
        reconstruct_recording` takes them.
    method : str, optional
        The estimator (the default for the model when None).
    segment_m : float
        Segment length (m).
    spacing_m : float
        The profile's spacing (m).
    low_speed_m_s : float
        Below this speed a section gives no profile.
    deenvelope_m : float, optional
        Invert a moving-average tyre envelope of this contact length (m) before the IRI
        and the class (the IRI is defined on the surface's profile).
    latitude, longitude : str, optional
        GPS channels (degrees), both or neither.
    conditioning : Conditioning, optional
        As for ``reconstruct`` (mid-drive by default).
    progress : callable, optional
        ``progress(done, total)`` of the reconstruction.
    read_options : mapping, optional
        The reader's options (CSV: ``delimiter``, ``decimal``, ``time_column``).
    units : str, optional
        The accelerations' unit where the file gives none or a wrong one.
    resample_hz : float, optional
        The rate (Hz) channels at their own rates, or irregular time stamps, are put on.
    **options
        The estimator's options.

    Returns
    -------
    Survey
    """
    given = [n for n, v in (("speed", speed), ("speed_channel", speed_channel),
                            ("speed_file", speed_file)) if v is not None]  # fmt: skip
    if len(given) != 1:
        raise InputError("give one speed: --speed, --speed-channel or --speed-file", "speed")
    if (latitude is None) != (longitude is None):
        raise InputError("give both --lat and --lon, or neither", "lat")
    gps = tuple(n for n in (latitude, longitude) if n is not None)
    columns = [column] if isinstance(column, str) else (list(column) if column else None)
    result = reconstruct_recording(
        path, columns, all_channels, units, resample_hz, models=dict(models or {}), method=method,
        progress=progress, conditioning=conditioning, speed_channel=speed_channel,
        auxiliary_channels=gps, read_options=read_options, **options,
    )  # fmt: skip
    if speed_file is not None:
        from equiroad.workflows.profiles import read_speed_file

        t, v = read_speed_file(speed_file)
        track: Any = (t - result.time[0], v)
        name = f"--speed-file {speed_file}"
    elif speed is not None:
        track, name = float(speed), "--speed"
    else:
        track, name = result.speed, f"{path}: channel {speed_channel!r}"
    fs = result.channels[0].reconstruction.fs
    # the speed checked and put on the samples once, for the clock and every wheel
    at_samples = speed_at_samples(track, fs, result.time.size, name)
    notes = speed_notes(track, name)
    time_at_distance, distance_at_time = _clock(result, at_samples, fs)
    # a long record's profiles are on working files as they are made (road.speed): the
    # wheels' profiles are not held in memory side by side (four of three hours at 5 cm:
    # 280 MB)
    profiles = []
    for c in result.channels:
        one = to_profile(c.reconstruction, at_samples, spacing_m, low_speed_m_s, name,
                         deenvelope_m)  # fmt: skip
        profiles.append(dataclasses.replace(one, notes=[*notes, *one.notes]))
        trim_heap()  # the mapping's blocks freed: their heap back before the next wheel's
    profile = profiles[0]
    coordinates = None
    route = None
    if latitude is not None and longitude is not None:
        lat, lon = result.auxiliary[latitude], result.auxiliary[longitude]
        start = float(result.time[0])

        def coordinates(t_s: float) -> tuple[float, float]:
            return (float(np.interp(t_s + start, lat.time, lat.values)),
                    float(np.interp(t_s + start, lon.time, lon.values)))  # fmt: skip

        when = np.array([time_at_distance(d) for d in profile.distance[:: max(1, round(
            1.0 / spacing_m))]]) + start  # fmt: skip
        route = (np.interp(when, lat.time, lat.values), np.interp(when, lon.time, lon.values))
    surveyed = []
    for channel, one in zip(result.channels, profiles, strict=True):
        # the IRI run once: the segments' and the whole profile's from the same pass
        # (the same numbers as a run without segments: the car does not restart)
        iri = segment_iri(one, segment_m) if np.isfinite(segment_m) and segment_m > 0 else None
        rows = segment_table(one, segment_m, time_at_distance, coordinates, iri)
        total = iri.iri if iri is not None else float("nan")  # (a bad length raised above)
        one = _with_segment_problems(one, rows, channel.name)
        said = _bad_segments(channel, rows, distance_at_time, float(result.time[0]))
        surveyed.append(ChannelSurvey(channel.name, rows, float(total), one, said))
        release(one.distance, one.elevation)
        trim_heap()
    return Survey(tuple(surveyed), result, route)


def _bad_segments(channel, rows: list[dict], distance_at_time, start_s: float
                  ) -> tuple[str, ...]:  # fmt: skip
    """The channel's bad-sample lines, each stretch with the segments it lies in, and
    those segments marked (``bad_samples``): their IRI and class are of no measurement."""
    for row in rows:
        row["bad_samples"] = False
    lines = list(channel.bad_samples)
    for kind, first_s, last_s in channel.bad_stretches:
        d0, d1 = distance_at_time(first_s - start_s), distance_at_time(last_s - start_s)
        hit = [row for row in rows if row["start_m"] <= d1 and row["end_m"] >= d0]
        for row in hit:
            row["bad_samples"] = True
        if hit:
            where = ", ".join(f"{r['start_m']:.6g}-{r['end_m']:.6g} m" for r in hit[:3])
            lines.append(f"{channel.name}: {kind} samples at {first_s:.6g}-{last_s:.6g} s "
                         f"({d0:.6g}-{d1:.6g} m) lie in the segment(s) {where}"
                         f"{' and more' if len(hit) > 3 else ''}: their IRI and class are no "
                         f"measurement's")  # fmt: skip
    return tuple(lines)


def _with_segment_problems(profile: RoadProfile, rows: list[dict], name: str) -> RoadProfile:
    """``profile`` with a problem for each segment whose IRI no road has, naming the
    segment and a standstill in or beside it as the likely cause."""
    import dataclasses

    from equiroad.road.profile_checks import NEAR_STOP_M
    from equiroad.workflows.roads import IMPLAUSIBLE_IRI_M_KM

    problems = list(profile.problems)
    for row in rows:
        if row["iri"] > IMPLAUSIBLE_IRI_M_KM:
            near = [s for s in profile.standstills if s.start_m - NEAR_STOP_M <= row["end_m"]
                    and s.end_m + NEAR_STOP_M >= row["start_m"]]  # fmt: skip
            why = (f": {near[0].treatment()} at {near[0].start_m:.6g}-{near[0].end_m:.6g} m, "
                   f"where the car stood or crawled" if near else "")  # fmt: skip
            problems.append(f"{name}: segment {row['start_m']:.6g}-{row['end_m']:.6g} m has "
                            f"an IRI of {row['iri']:.4g} m/km, no road's (above "
                            f"{IMPLAUSIBLE_IRI_M_KM:g}){why}")  # fmt: skip
    return dataclasses.replace(profile, problems=problems)


def write_segments(path: str | Path, result: Survey, overwrite: bool = False,
                   inputs: tuple[str | Path, ...] = ()) -> Path:  # fmt: skip
    """The segment table as CSV, one row a segment (:data:`SEGMENT_COLUMNS`; the GPS
    columns only with GPS; with several wheels a first column ``channel``; an empty cell
    where a value does not exist), or as JSON (``segments``: the rows, null for an empty
    cell) where the file's extension is ``.json``.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    result : Survey
        The survey.
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Files it must not replace.
    """
    import csv

    from equiroad.io.atomic import atomic_write, check_output_path

    out = check_output_path(path, overwrite=overwrite, inputs=inputs)
    several = len(result.channels) > 1
    rows = [{"channel": c.channel} | row for c in result.channels for row in c.segments]
    has_gps = bool(rows) and "lat_start" in rows[0]
    names = [c for c in SEGMENT_COLUMNS if has_gps or not c.startswith(("lat", "lon"))]
    names = ["channel", *names] if several else names
    source = {"iri_m_km": "iri", "gd_n0_m3": "gd_n0"}

    def cell(value: Any) -> str:
        if value is None:
            return ""
        if isinstance(value, bool):
            return "1" if value else "0"
        return value if isinstance(value, str) else f"{value:.10g}"

    if out.suffix.lower() == ".json":  # the same table, a list of rows
        from equiroad.io.json_safe import json_text

        table = [{n: row.get(source.get(n, n)) for n in names} for row in rows]
        with atomic_write(out) as handle:
            handle.write(json_text({"segments": table}, indent=1) + "\n")
        return out
    with atomic_write(out) as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(names)
        for row in rows:
            writer.writerow([cell(row.get(source.get(n, n))) for n in names])
    return out
