"""Road files: synthesis (``equiroad road``), ISO 8608 class (``classify``) and IRI (``iri``)."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.atomic import check_output_path
from equiroad.io.csv import write_csv
from equiroad.io.formats import format_of, write_recording
from equiroad.io.profile import Series, read_series
from equiroad.io.recording import Channel, Recording

__all__ = ["IMPLAUSIBLE_IRI_M_KM", "classify_file", "drive_file", "iri_file", "parse_band",
           "read_road", "synthesise_road"]  # fmt: skip


#: Above this IRI (m/km) a profile is no road's: the IRI scale of Sayers et al. (1986)
#: reaches about 20 m/km for rough unpaved roads; 50 leaves room and still catches
#: millimetres read as metres (a factor of 1000).
IMPLAUSIBLE_IRI_M_KM = 50.0


def parse_band(text: str) -> tuple[float, float]:
    """``"low:high"`` in cycles/m as two numbers.

    Parameters
    ----------
    text : str
        The text.
    """
    try:
        low, high = (float(v) for v in str(text).split(":"))
    except ValueError:
        raise InputError(f"--band: expected low:high in cycles/m, got {text!r}") from None
    return low, high


def synthesise_road(
    output: str | Path,
    iso_class: str | None = None,
    gd_n0: float | None = None,
    waviness: float = 2.0,
    speed_m_s: float | None = None,
    duration_s: float | None = None,
    fs: float | None = None,
    length_m: float | None = None,
    spacing_m: float | None = None,
    band: tuple[float, float] = (0.011, 2.83),
    envelope_m: float | None = None,
    seed: int = 1,
    overwrite: bool = False,
) -> dict[str, Any]:
    """Synthesise an ISO 8608 road into a file: a profile or a time excitation.

    Parameters
    ----------
    output : str or Path
        A profile (distance, elevation) is written as .csv, .crg (OpenCRG) or .rdf
        (Adams road); an excitation in any format.
    iso_class : str, optional
        ISO 8608 class A-H; give this or ``gd_n0``.
    gd_n0 : float, optional
        G_d(n0) in m^3 at n0 = 0.1 cycles/m.
    waviness : float
        PSD exponent w.
    speed_m_s, duration_s, fs : float, optional
        Together: a time excitation at that speed (m/s), length (s) and rate (Hz).
    length_m, spacing_m : float, optional
        Together: a profile of that length (m) and spacing (m).
    band : (float, float)
        Spatial band (cycles/m).
    envelope_m : float, optional
        Tyre contact length (m): moving average.
    seed : int
    overwrite : bool

    Returns
    -------
    dict
        ``output``, ``gd_n0`` (m^3), ``class``, ``samples``, ``rms_m``.
    """
    from equiroad.road.envelope import envelope_moving_average
    from equiroad.road.iso8608 import gd_of_class, iso_class_of, road_excitation, road_profile

    if (iso_class is None) == (gd_n0 is None):
        raise InputError("give exactly one of --iso-class and --gd")
    gd = gd_of_class(iso_class) if iso_class is not None else float(gd_n0)  # type: ignore[arg-type]
    temporal = [speed_m_s, duration_s, fs]
    spatial = [length_m, spacing_m]
    from equiroad.workflows.profiles import PROFILE_SUFFIXES

    profile = length_m is not None and spacing_m is not None and temporal == [None] * 3
    if profile and Path(output).suffix.lower() not in PROFILE_SUFFIXES:
        raise InputError(f"{output}: a profile (distance, elevation) is written as "
                         f".csv, .crg (OpenCRG) or .rdf (Adams road)")  # fmt: skip
    out_format = None if profile else format_of(output)
    columns: dict[str, np.ndarray]
    if (
        speed_m_s is not None
        and duration_s is not None
        and fs is not None
        and spatial == [None] * 2
    ):
        check_output_path(output, overwrite=overwrite)
        t, h = road_excitation(speed_m_s, duration_s, fs, gd, waviness, band, seed, envelope_m)
        columns = {"time": t, "excitation": h}
    elif profile:
        assert length_m is not None and spacing_m is not None  # what ``profile`` says
        check_output_path(output, overwrite=overwrite)
        x, z = road_profile(length_m, spacing_m, gd, waviness, band, seed)
        if envelope_m:
            z = envelope_moving_average(z, spacing_m, envelope_m)
        columns = {"distance": x, "elevation": z}
    else:
        raise InputError(
            "give --speed, --duration and --fs (an excitation) or --length and --spacing "
            "(a profile)"
        )
    if profile:
        from equiroad.road.speed import RoadProfile
        from equiroad.workflows.profiles import write_profiles

        road = RoadProfile(columns["distance"], columns["elevation"], float(spacing_m or 0.0))
        comment = f"ISO 8608 road, Gd(n0) = {gd:.4g} m^3, synthesised by equiroad"
        write_profiles(output, {"road": road}, overwrite=overwrite, comment=comment)
    elif out_format == "csv":
        write_csv(output, columns, overwrite=overwrite)
    else:
        channel = Channel("excitation", columns["excitation"], float(fs or 0.0), "m")
        write_recording(output, Recording([channel]), overwrite=overwrite)
    values = list(columns.values())[1]
    return {
        "output": str(output),
        "gd_n0": gd,
        "class": iso_class_of(gd),
        "samples": int(values.size),
        "rms_m": float(np.std(values)),
    }


def classify_file(
    path: str | Path, speed_m_s: float | None = None, figure: str | Path | None = None,
    overwrite: bool = False, read_options: dict[str, Any] | None = None,
) -> dict[str, Any]:  # fmt: skip
    """The ISO 8608 class of a profile file, or of an excitation file driven at a speed.

    Parameters
    ----------
    path : str or Path
        Profile (distance, elevation) or excitation (time, excitation).
    speed_m_s : float, optional
        Speed (m/s) of an excitation file (needed for one).
    figure : str or Path, optional
        PNG of the PSD with the class borders; an existing file is replaced only with
        ``overwrite``, the input never.
    overwrite : bool
        Replace an existing figure.
    read_options : dict, optional
        A text file's ``delimiter`` and ``decimal`` (:func:`~equiroad.io.profile.read_series`).

    Returns
    -------
    dict
        :meth:`Classification.summary`, with ``figure`` when written.
    """
    from equiroad.road.iri import uniform_profile
    from equiroad.road.iso8608 import classify_profile

    if figure is not None:
        check_output_path(figure, overwrite=overwrite, inputs=(path,))
    series = _read_profile_or_excitation(path, read_options)
    if series.kind == "excitation":
        if speed_m_s is None:
            raise InputError(f"{path}: an excitation (time, excitation) needs --speed")
        if not (np.isfinite(speed_m_s) and speed_m_s > 0):
            raise InputError(f"must be positive, got {speed_m_s!r}", "speed_m_s")
        x, y = series.x * speed_m_s, series.y
    else:
        x, y = series.x, series.y
    x, y, _ = uniform_profile(x, y, str(path))
    result = classify_profile(x, y)
    summary = result.summary()
    if figure is not None:
        from equiroad.report.figures import classification_figure

        classification_figure(result, figure)
        summary["figure"] = str(figure)
    return summary


def iri_file(
    path: str | Path, segment_m: float | None = None, read_options: dict[str, Any] | None = None
) -> tuple[dict[str, Any], list[str]]:
    """The IRI (m/km) of a profile file, overall and per segment, and the warnings raised.

    Parameters
    ----------
    path : str or Path
        Profile file (distance, elevation).
    segment_m : float, optional
        Segment length (m) for the per-segment IRI.
    read_options : dict, optional
        A text file's ``delimiter`` and ``decimal`` (:func:`~equiroad.io.profile.read_series`).

    Returns
    -------
    summary : dict
        :meth:`IriResult.summary`.
    warnings : list of str
        What the computation warned about (a profile resampled, say).
    """
    from equiroad.road.iri import international_roughness_index

    series = _read_profile_or_excitation(path, read_options)
    if series.kind != "profile":
        raise InputError(f"{path}: the IRI needs a profile (distance, elevation)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = international_roughness_index(series.x, series.y, segment_m, str(path))
    notes = [str(w.message) for w in caught]
    if result.iri > IMPLAUSIBLE_IRI_M_KM:
        from equiroad.road.profile_checks import profile_problems

        # the real cause: a spike or a step (a standing start mapped onto distance) is
        # named where it is; only a profile that is steep everywhere reads as mm
        spikes = profile_problems(series.x, series.y, reconstructed=False)
        step = np.abs(np.diff(np.asarray(series.y, dtype=float))) / np.diff(series.x)
        everywhere = float(np.median(step)) > 0.1  # steep all along: a unit, not a spike
        why = (f"{spikes[0]}" if spikes and not everywhere else "is the elevation in mm? "
               "Name the column elevation_mm or 'elevation [mm]'")  # fmt: skip
        notes.append(
            f"{path}: IRI {result.iri:.4g} m/km is no road's (even unpaved ones stay below "
            f"{IMPLAUSIBLE_IRI_M_KM:g}): {why}"
        )
    return result.summary(), notes


def drive_file(
    path: str | Path,
    output: str | Path,
    speed_m_s: float | None,
    speed_file: str | Path | None,
    fs: float,
    envelope_m: float | None = None,
    envelope: str = "moving-average",
    overwrite: bool = False,
    lateral_m: float | None = None,
    track: str | None = None,
    read_options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """``equiroad drive``: a profile file driven at a speed or a speed history, written as
    ``time``, ``excitation``, ``excitation_rate`` (a CSV) or an excitation channel.

    Parameters
    ----------
    path : str or Path
        The profile: distance and elevation (CSV or two columns of text), an OpenCRG
        surface (``.crg``: the track at ``lateral_m``) or an Adams 2-D road (``.rdf``:
        its ``track``, left or right).
    output : str or Path
        The excitation file.
    speed_m_s : float, optional
        A constant speed (m/s).
    speed_file : str or Path, optional
        A speed history (time, speed), instead.
    fs : float
        Sample rate (Hz).
    envelope_m : float, optional
        Tyre contact length (m).
    envelope : str
        ``"moving-average"`` or ``"lowpass"``.
    overwrite : bool
        Replace an existing output.
    lateral_m : float, optional
        ``.crg``: the track's lateral position v (m, + left; 0 by default).
    track : str, optional
        ``.rdf``: ``"left"`` (default) or ``"right"``.
    read_options : dict, optional
        A text profile's ``delimiter`` and ``decimal``
        (:func:`~equiroad.io.profile.read_series`).
    """
    from equiroad.road.drive import drive_profile

    if (speed_m_s is None) == (speed_file is None):
        raise InputError("give one speed: --speed or --speed-file")
    out_format = format_of(output)
    check_output_path(output, overwrite=overwrite, inputs=(path,))
    distance, elevation = read_road(path, lateral_m, track, read_options)
    if speed_file is not None:
        from equiroad.workflows.profiles import read_speed_file

        speed: Any = read_speed_file(speed_file)
    else:
        speed = speed_m_s
    driven = drive_profile(distance, elevation, fs, speed, envelope_m, envelope)
    if driven.time.size < 2:
        raise InputError(f"{path}: the drive covers less than two samples")
    if out_format == "csv":
        write_csv(output, driven.columns(), overwrite=overwrite)
    else:
        channel = Channel("excitation", driven.excitation, float(fs), "m")
        write_recording(output, Recording([channel]), overwrite=overwrite)
    return {
        "output": str(output),
        "samples": int(driven.time.size),
        "duration_s": float(driven.time[-1]),
        "distance_m": float(driven.distance[-1]),
        "envelope_m": envelope_m,
        "envelope": envelope if envelope_m else None,
    }


def _read_profile_or_excitation(path: str | Path, read_options: dict | None = None) -> Series:
    """A profile or excitation text file, or a road file's (centre or left) track."""
    if Path(path).suffix.lower() in (".crg", ".rdf"):
        distance, elevation = read_road(path, read_options=read_options)
        return Series("profile", distance, elevation, Path(path))
    return read_series(path, **_text_options(path, read_options))


def _text_options(path: str | Path, read_options: dict | None) -> dict[str, Any]:
    """The options a profile's text file takes: its delimiter and decimal mark; any other
    reader option is refused, naming it."""
    given = {k: v for k, v in (read_options or {}).items() if v is not None}
    other = [k for k in given if k not in ("delimiter", "decimal")]
    if other:
        raise InputError(f"{path}: a profile file takes --delimiter and --decimal, not "
                         f"--{other[0].replace('_', '-')}", other[0])  # fmt: skip
    return given


def read_road(
    path: str | Path, lateral_m: float | None = None, track: str | None = None,
    read_options: dict[str, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """A profile from any road file: ``(distance_m, elevation_m)``.

    Parameters
    ----------
    path : str or Path
        A profile CSV or text file, an OpenCRG ``.crg`` or an Adams ``.rdf``.
    lateral_m : float, optional
        ``.crg``: the track's lateral position (m); 0 by default.
    track : str, optional
        ``.rdf``: ``"left"`` (default) or ``"right"``.
    read_options : dict, optional
        A text profile's ``delimiter`` and ``decimal``; refused for a road file.
    """
    suffix = Path(path).suffix.lower()
    options = _text_options(path, read_options)
    if options and suffix in (".crg", ".rdf"):
        raise InputError(f"{path}: --{next(iter(options))} is for a text profile, not a road "
                         "file", next(iter(options)))  # fmt: skip
    if suffix in (".crg", ".rdf"):
        from equiroad.io.inputs import check_input_file

        check_input_file(path)  # a missing file is said before a missing package
    if lateral_m is not None and suffix != ".crg":
        raise InputError(f"{path}: --lateral is for an OpenCRG surface (.crg)", "lateral")
    if track is not None and suffix != ".rdf":
        raise InputError(f"{path}: --track is for an Adams road (.rdf)", "track")
    if suffix == ".crg":
        from equiroad.io.opencrg import read_crg_profile

        return read_crg_profile(path, 0.0 if lateral_m is None else float(lateral_m))
    if suffix == ".rdf":
        from equiroad.io.rdf import read_rdf

        side = "left" if track is None else str(track).strip().lower()
        if side not in ("left", "right"):
            raise InputError(f"must be left or right, got {track!r}", "track")
        x, left, right = read_rdf(path)
        return x - x[0], left if side == "left" else right
    series = read_series(path, **options)
    if series.kind != "profile":
        raise InputError(f"{path}: is an excitation over time; a profile is distance and "
                         "elevation")  # fmt: skip
    return series.x, series.y
