"""A survey described in a job file: its ``[survey]`` table (``equiroad survey --config``).

The keys are the batch config's words where the two describe the same thing (the
recording's reader, the channels, the model, the method, the conditioning:
:class:`~equiroad.workflows.job_file.BatchSettings`,
:class:`~equiroad.methods.conditioning.steps.Conditioning`) and the survey's own
(:class:`SurveySettings`), each with one definition (:func:`equiroad.options.option`)
checked before the work. An unknown key is refused naming the valid ones; a file named
in the table (the model, the speed file) is found relative to the job file's folder.

    [survey]
    columns = ["FL"]
    speed_channel = "speed"
    segment_m = 20.0
    record = "mid-drive"
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from equiroad.errors import ConfigError, InputError
from equiroad.options import check_options, option

__all__ = ["SURVEY_FLAGS", "SURVEY_KEYS", "SurveySettings", "flags_from_job", "load_survey_job"]


@dataclass(frozen=True)
class SurveySettings:
    """The ``[survey]`` keys that are the survey's own.

    Parameters
    ----------
    speed_channel : str, optional
        The recording's speed channel (m/s, km/h or mph by its unit).
    speed_m_s : float, optional
        A constant speed (m/s).
    speed_file : str, optional
        A file of time and speed, relative to the job file's folder.
    segment_m : float
        Segment length (m).
    spacing_m : float
        Profile spacing (m).
    low_speed_m_s : float
        Below this speed (m/s) a section gives no profile.
    deenvelope_m : float, optional
        Invert a moving-average tyre envelope of this contact length (m) first.
    latitude, longitude : str, optional
        GPS channels (degrees).
    """

    speed_channel: str | None = option(
        None, "", "the speed channel (m/s, km/h or mph by its unit)",
        accepts="a channel name (text)",
    )  # fmt: skip
    speed_m_s: float | None = option(None, "m/s", "a constant speed", above=0.0)
    speed_file: str | None = option(
        None, "", "a file of time and speed, relative to the job file's folder",
        accepts="a file name (text)",
    )  # fmt: skip
    segment_m: float = option(100.0, "m", "segment length", above=0.0)
    spacing_m: float = option(0.05, "m", "profile spacing", above=0.0)
    low_speed_m_s: float = option(1.0, "m/s", "below this speed no profile", minimum=0.0)
    deenvelope_m: float | None = option(
        None, "m", "invert a moving-average tyre envelope of this contact length", above=0.0
    )
    latitude: str | None = option(
        None, "", "the GPS latitude channel (degrees)", accepts="a channel name (text)"
    )
    longitude: str | None = option(
        None, "", "the GPS longitude channel (degrees)", accepts="a channel name (text)"
    )


#: The batch config's keys a survey takes (what it reads and how it reconstructs).
_SHARED = ("columns", "all", "units", "resample_hz", "time_column", "delimiter", "decimal",
           "input_format", "bad_samples", "model", "method")  # fmt: skip


def _keys() -> tuple[str, ...]:
    from equiroad.methods.conditioning.steps import Conditioning

    return (*(f.name for f in dataclasses.fields(SurveySettings)), *_SHARED,
            *(f.name for f in dataclasses.fields(Conditioning)))  # fmt: skip


#: Every key of a ``[survey]`` table.
SURVEY_KEYS: tuple[str, ...] = _keys()


def load_survey_job(path: str | Path) -> dict[str, Any]:
    """The ``[survey]`` table of a job file, every key checked against its definition.

    Parameters
    ----------
    path : str or Path
        The job file (TOML).

    Returns
    -------
    dict
        The keys written, checked and normalised; ``model`` and ``speed_file`` as
        absolute paths.

    Raises
    ------
    ConfigError
        For a missing table, an unknown key (naming the valid ones), a bad value or a
        file that is not there, each naming the job file.
    """
    from equiroad.io.documents import read_toml
    from equiroad.methods.conditioning.steps import Conditioning
    from equiroad.workflows.job_file import BatchSettings

    p = Path(path)
    doc = read_toml(p, "job file")
    table = doc.get("survey")
    if not isinstance(table, dict):
        found = ", ".join(f"[{k}]" for k in doc) or "no table"
        raise ConfigError(f"{p}: a survey's job is a [survey] table (found {found})")
    unknown = [k for k in table if k not in SURVEY_KEYS]
    if unknown:
        raise ConfigError(f"{p}: [survey]: unknown key {unknown[0]!r} (allowed: "
                          f"{', '.join(SURVEY_KEYS)})")  # fmt: skip
    settings = dict(table)
    for definitions in (SurveySettings, BatchSettings, Conditioning):
        names = {f.name for f in dataclasses.fields(definitions)}
        given = {k: v for k, v in settings.items() if k in names}
        try:
            checked = check_options(definitions, given)
            definitions(**checked)
        except InputError as exc:
            raise ConfigError(f"{p}: [survey]: {exc}") from None
        settings.update(checked)
    for key in ("model", "speed_file"):
        if key in settings:
            found_at = (p.parent / str(settings[key])).resolve()
            if not found_at.is_file():
                raise ConfigError(f"{p}: [survey]: {key} {settings[key]!r} not found (looked "
                                  f"for {found_at})")  # fmt: skip
            settings[key] = str(found_at)
    return settings


#: A ``[survey]`` key -> the ``survey`` command's parameter that takes it.
SURVEY_FLAGS = {
    "speed_channel": "speed_channel", "speed_m_s": "speed", "speed_file": "speed_file",
    "segment_m": "segment", "spacing_m": "spacing", "low_speed_m_s": "low_speed",
    "deenvelope_m": "deenvelope", "latitude": "lat", "longitude": "lon", "columns": "column",
    "all": "all_channels", "units": "units", "resample_hz": "resample",
    "time_column": "time_column", "delimiter": "delimiter", "decimal": "decimal",
    "input_format": "file_format", "bad_samples": "bad_samples", "model": "model",
    "method": "method", "record": "record", "keep_mean": "keep_mean", "low_band_hz": "low_band",
}  # fmt: skip


def flags_from_job(ctx: Any, path: Path, flags: dict[str, Any]) -> dict[str, Any]:
    """``flags`` with the job file's ``[survey]`` keys where the flag was not given on the
    command line.

    Parameters
    ----------
    ctx : click.Context
        The command's context (which flags the command line gave).
    path : Path
        The job file (TOML).
    flags : dict
        The command's parameters.
    """
    from equiroad.cli.reconstruct_checks import flag_value, parameter_source

    out = dict(flags)
    for key, value in load_survey_job(path).items():
        param = SURVEY_FLAGS[key]
        if parameter_source(ctx, param) != "COMMANDLINE":
            out[param] = flag_value(key, value)
    return out
