"""A road profile summarised per segment along the route: IRI, ISO 8608 class, speed.

The IRI is the Sayers quarter car run over the whole profile once (it does not restart
at each segment: a profiler's IRI per segment is the average of its rectified slope over
the segment, as :func:`~equiroad.road.iri.international_roughness_index` gives it). The
ISO 8608 class of a segment is :func:`~equiroad.road.iso8608.classify_profile` of that
segment alone (its fit band starts where a segment of that length resolves: 0.16
cycles/m for 100 m). The speed of a segment is its length over the time the wheel spent
on it, stops included.
"""

from __future__ import annotations

import warnings

import numpy as np

from equiroad.errors import InputError
from equiroad.road.iri import IriResult, international_roughness_index
from equiroad.road.iso8608 import classify_profiles
from equiroad.road.speed import RoadProfile
from equiroad.working_arrays import release

__all__ = ["DEFAULT_SEGMENT_M", "segment_iri", "segment_table"]

#: The default segment length (m), as road agencies report the IRI.
DEFAULT_SEGMENT_M = 100.0


def segment_iri(profile: RoadProfile, segment_m: float = DEFAULT_SEGMENT_M) -> IriResult:
    """The IRI of ``profile`` with its ``segment_m`` segments (its ``iri`` the whole
    profile's), as :func:`segment_table` takes it.

    Parameters
    ----------
    profile : RoadProfile
        The profile.
    segment_m : float
        Segment length (m).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the profile is uniform: nothing to resample
        return international_roughness_index(profile.distance, profile.elevation, segment_m,
                                             "profile")  # fmt: skip


def segment_table(
    profile: RoadProfile,
    segment_m: float = DEFAULT_SEGMENT_M,
    time_at_distance=None,
    coordinates=None,
    iri: IriResult | None = None,
) -> list[dict]:
    """One row per segment of ``profile``.

    Parameters
    ----------
    profile : RoadProfile
        The profile (:func:`~equiroad.road.speed.to_profile`).
    segment_m : float
        Segment length (m); the last segment may be shorter.
    time_at_distance : callable, optional
        ``time_at_distance(distance_m) -> time_s``: when the wheel was there, for the
        speed per segment.
    coordinates : callable, optional
        ``coordinates(time_s) -> (latitude, longitude)`` in degrees, for the segments'
        start and end positions.
    iri : IriResult, optional
        The profile's IRI with ``segment_m`` segments, where the caller has it (its
        ``iri`` is the whole profile's): not computed again.

    Returns
    -------
    list of dict
        ``start_m``, ``end_m``, ``iri`` (m/km), ``iso_class``, ``gd_n0`` (m^3),
        ``bands`` (per octave: ``n_low``, ``n_high``, ``gd_n0``, ``class``),
        ``speed_m_s`` (None without ``time_at_distance``), ``standstill`` (a stop lies
        in it: its profile there is interpolated), and with ``coordinates``
        ``lat_start``, ``lon_start``, ``lat_end``, ``lon_end``.
    """
    if not (np.isfinite(segment_m) and segment_m > 0):
        raise InputError(f"must be a positive length in m, got {segment_m!r}", "segment")
    x, z = profile.distance, profile.elevation
    if iri is None:
        iri = segment_iri(profile, segment_m)
    # each segment's samples by bisection (x increases): a mask over the whole profile
    # per segment grew the table quadratically with the record
    spans = [(int(np.searchsorted(x, seg["start_m"] - 1e-9, side="left")),
              int(np.searchsorted(x, seg["end_m"] + 1e-9, side="right")))
             for seg in iri.segments]  # fmt: skip
    release(x)  # the bisections touch every page of a long profile's distance
    fits = classify_profiles(x, z, spans)  # the segments of one length fitted together
    release(x, z)  # a long profile's mapped pages, read by the fits, given back
    rows = []
    for seg, fit in zip(iri.segments, fits, strict=True):
        start, end = seg["start_m"], seg["end_m"]
        row: dict = {"start_m": start, "end_m": end, "iri": seg["iri"]}
        if fit is not None:
            # the fit's own band rows (made for this table, not shared)
            row |= {"iso_class": fit.iso_class, "gd_n0": fit.gd_n0, "bands": fit.bands}
        else:  # a last segment too short to resolve the ISO band
            row |= {"iso_class": None, "gd_n0": None, "bands": []}
        row["speed_m_s"] = None
        if time_at_distance is not None:
            spent = float(time_at_distance(end) - time_at_distance(start))
            row["speed_m_s"] = (end - start) / spent if spent > 0 else None
        row["standstill"] = any(s.end_m >= start and s.start_m <= end for s in profile.standstills)
        if coordinates is not None and time_at_distance is not None:
            lat0, lon0 = coordinates(time_at_distance(start))
            lat1, lon1 = coordinates(time_at_distance(end))
            row |= {"lat_start": float(lat0), "lon_start": float(lon0),
                    "lat_end": float(lat1), "lon_end": float(lon1)}  # fmt: skip
        rows.append(row)
    return rows
