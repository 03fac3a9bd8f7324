"""A job file: its ``[reconstruct]`` table and the model it names (a batch's config,
``reconstruct --config``'s job, :class:`~equiroad.workflows.job.ReconstructionJob`'s).

Every key has one definition (:func:`equiroad.options.option`), checked before any job
runs, with the words the Python API and the command line use: the recording's keys in
:class:`BatchSettings`, the conditioning's in
:class:`~equiroad.methods.conditioning.steps.Conditioning`, and the chosen method's in its
options (:mod:`equiroad.methods.registry`). A bad value would otherwise fail in every
job, or not at all (``columns = "accel_unsprung"`` was split into letters).
"""

from __future__ import annotations

import dataclasses
import hashlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from equiroad.errors import ConfigError, InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.options import check_options, option

__all__ = [
    "RECORDING_KEYS",
    "BatchSettings",
    "check_settings",
    "load_config",
]


@dataclass(frozen=True)
class BatchSettings:
    """The ``[reconstruct]`` keys of a batch config besides the conditioning's
    (``record``, ``keep_mean``, ``low_band_hz``) and the method's own options.

    Parameters
    ----------
    method : str, optional
        The estimator; chosen from its options and the model when absent.
    columns : list of str, optional
        The channels to reconstruct.
    all : bool
        Every wheel-acceleration channel.
    units : str, optional
        The channels' unit, where the file gives none.
    resample_hz : float, optional
        One rate (Hz) for channels on different rates, or jittered or irregular time
        stamps.
    time_column, delimiter, decimal : str, optional
        The CSV reader's options, as ``--time-column``, ``--delimiter``, ``--decimal``.
    input_format : str, optional
        The files' format, as ``--format``.
    bad_samples : str
        ``warn`` (the default) or ``refuse``: a file with a stretch no sensor measured
        is then an error row, as ``--bad-samples refuse``.
    output_format : str
        Any writable format.
    model : str, optional
        A model file, relative to the config's folder.
    targets : list of str, optional
        Measured responses to reconstruct from together, as ``--target``: ``name`` or
        ``name=column`` (``accel_unsprung=FL``); by default each channel is a wheel
        acceleration of its own.
    validate : str or list of str, optional
        Responses to check against measured channels: ``name`` or ``name=column``;
        ``"none"`` for none (by default every channel named as a response).
    damage_slope : float
        Basquin slope of the validation's pseudo-damage ratio.
    speed_channel : str, optional
        A channel of vehicle speed, kept beside the result and never reconstructed, as
        ``--speed-channel``.
    speed_m_s : float, optional
        The vehicle's speed (m/s): the report's spectra over cycles/m, as ``--speed``.
    taper_s : float, optional
        Fade the written excitation in and out over this many seconds (a rig drive
        that starts and ends at rest), as ``--taper``.
    """

    method: str | None = option(
        None, "", "the estimator; from its options and the model", accepts="a method name (text)"
    )
    columns: Sequence[str] | None = option(
        None, "", "the channels to reconstruct", accepts="a list of channel names"
    )
    all: bool = option(False, "", "every wheel-acceleration channel")
    units: str | None = option(
        None, "", "the channels' unit, where the file has none", accepts="a unit (text)"
    )
    resample_hz: float | None = option(
        None, "Hz", "one rate for channels on different rates, or irregular time stamps",
        above=0.0,
    )  # fmt: skip
    time_column: str | None = option(
        None, "", "CSV: the time column (the one named time by default)",
        accepts="a column name (text)",
    )  # fmt: skip
    delimiter: str | None = option(
        None, "", "CSV: the delimiter, , ; or tab (sniffed by default)", accepts="a delimiter"
    )
    decimal: str | None = option(
        None, "", "CSV: the decimal mark, . or , (sniffed by default)", accepts="a decimal mark"
    )
    input_format: str | None = option(
        None, "", "the files' format (by extension and content by default), as --format",
        accepts="a format name (text)",
    )  # fmt: skip
    bad_samples: str = option(
        "warn", "", "a stretch no sensor measured: warn, or refuse the file",
        choices=("warn", "refuse"),
    )  # fmt: skip
    output_format: str = option(
        "csv", "", "any writable format (equiroad formats)", accepts="a format name (text)"
    )
    model: str | None = option(
        None, "", "a model file, relative to the config's folder", accepts="a file name (text)"
    )
    targets: str | Sequence[str] | None = option(
        None,
        "",
        "responses to reconstruct from together: name or name=column",
        accepts="a list of response names",
    )
    validate: str | Sequence[str] | None = option(
        None,
        "",
        "responses to check against measured channels: name or name=column; none for none",
        accepts="a list of channel names",
    )
    damage_slope: float = option(
        5.0, "1", "Basquin slope of the validation's pseudo-damage ratio", above=0.0,
        maximum=1e3,
    )  # fmt: skip
    speed_channel: str | None = option(
        None, "", "a channel of vehicle speed, kept and never reconstructed",
        accepts="a channel name (text)",
    )  # fmt: skip
    speed_m_s: float | None = option(
        None, "m/s", "the vehicle's speed: the report's spectra over cycles/m", above=0.0,
        maximum=200.0,
    )  # fmt: skip
    taper_s: float | None = option(
        None, "s", "fade the written excitation in and out over this long", above=0.0
    )


#: Keys of the ``[reconstruct]`` table besides the chosen method's own options.
RECORDING_KEYS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(BatchSettings) + dataclasses.fields(Conditioning)
)
#: Options that are Virtual RPC's alone: without a ``method`` they choose it.
_VRPC_KEYS = ("kp", "ki", "kd", "dt", "loop")


def load_config(path: str | Path | None) -> tuple[dict, str]:
    """Settings of a batch config file and a digest of its text (and of its model file).

    ``settings["model"]``, when given, is resolved to an absolute path; a config with
    model tables of its own has ``settings["model"]`` set to the config itself.

    Parameters
    ----------
    path : str or Path or None
        The config file (TOML); None gives the defaults and the digest of nothing.
    """
    if path is None:
        return {}, hashlib.sha256(b"").hexdigest()
    from equiroad.io.documents import read_toml

    p = Path(path)
    doc = read_toml(p, "config file")
    text = p.read_bytes()
    table = doc.get("reconstruct", {})
    if not isinstance(table, dict):
        raise ConfigError(f"{p}: reconstruct must be a table ([reconstruct]), got {table!r}")
    where = f"{p}: [reconstruct]"
    settings = _checked_keys(dict(table), where)
    digest = hashlib.sha256(text)
    if "model" in settings:
        if "quarter_car" in doc:
            raise ConfigError(f"{where}: 'model' and [quarter_car] tables: give one")
        model = (p.parent / settings["model"]).resolve()
        if not model.is_file():
            raise ConfigError(f"{where}: model file {settings['model']!r} not found")
        digest.update(model.read_bytes())
        settings["model"] = str(model)
    elif "quarter_car" in doc:
        settings["model"] = str(p.resolve())
    return _checked_method(settings, where), digest.hexdigest()


def check_settings(settings: Mapping[str, Any], where: str = "job") -> dict[str, Any]:
    """The keys of a ``[reconstruct]`` table given as keywords, checked as
    :func:`load_config` checks a file's (a model file relative to the working folder).

    Parameters
    ----------
    settings : mapping
        Key -> value, as a ``[reconstruct]`` table has them.
    where : str
        What the settings are, for the errors.

    Returns
    -------
    dict
        The settings checked and normalised (``validate`` as ``{response: column}``;
        ``method`` chosen where absent; ``model`` an absolute path).

    Raises
    ------
    ConfigError
        For an unknown key (naming the valid ones) or a bad value.
    """
    out = _checked_keys(dict(settings), where)
    if "model" in out:
        model = Path(str(out["model"])).resolve()
        if not model.is_file():
            raise ConfigError(f"{where}: model file {out['model']!r} not found")
        out["model"] = str(model)
    return _checked_method(out, where)


def _checked_keys(settings: dict, where: str) -> dict:
    """The recording's and the conditioning's keys checked, the formats and the held-out
    channels read."""
    _check(where, BatchSettings, settings)
    _check(where, Conditioning, settings)
    from equiroad.io.registry import format_names, writable_format_names

    given = settings.get("input_format")
    if given is not None and str(given).lower() not in format_names():
        raise ConfigError(f"{where}: input_format {given!r}: use {', '.join(format_names())}")
    fmt = settings.get("output_format", "csv")
    if fmt not in writable_format_names():
        raise ConfigError(f"{where}: output_format {fmt!r}: use "
                          f"{', '.join(writable_format_names())}")  # fmt: skip
    settings["validate"] = _validate_setting(where, settings.get("validate"))
    if settings["validate"] is None:
        settings.pop("validate")
    if settings.get("speed_m_s") is not None and settings.get("speed_channel") is not None:
        raise ConfigError(f"{where}: speed_channel: give one speed, not speed_m_s and "
                          f"speed_channel")  # fmt: skip
    if settings.get("targets") is not None:
        settings["targets"] = _responses(where, "targets", settings["targets"])
        if settings.get("all"):
            raise ConfigError(f"{where}: all: reconstructs each wheel on its own; not with "
                              f"targets")  # fmt: skip
        if settings.get("columns"):
            raise ConfigError(f"{where}: columns: with targets, name each target's channel "
                              f"as name=column")  # fmt: skip
    else:
        settings.pop("targets", None)
    return settings


def _checked_method(settings: dict, where: str) -> dict:
    """The method chosen where absent (vrpc's keys choose it; else the model's default),
    the keys it does not take refused (naming the valid ones), its options checked."""
    vehicle = None
    if "model" in settings:
        from equiroad.io.model_file import load_models

        vehicle = load_models(settings["model"])["default"]  # validated now, not per job
    from equiroad.methods.reconstruct import default_method
    from equiroad.methods.registry import estimator, estimator_names

    if "method" not in settings:  # vrpc's settings choose it; else the model's default
        vrpc = any(k in settings for k in _VRPC_KEYS)
        targets = tuple(settings.get("targets") or ()) or ("accel_unsprung",)
        settings["method"] = "vrpc" if vrpc else default_method(vehicle, targets)
    method = settings["method"]
    if method not in estimator_names():
        raise ConfigError(f"{where}: method {method!r}: use one of {', '.join(estimator_names())}")
    allowed = RECORDING_KEYS + estimator(method).option_names()
    unknown = [k for k in settings if k not in allowed]
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r} for method {method!r} "
                          f"(allowed: {', '.join(allowed)})")  # fmt: skip
    _check(where, estimator(method).options, settings)
    return settings


def _check(where: str, definitions: type, settings: dict) -> None:
    """The keys of ``definitions`` in ``settings``, each checked against its definition,
    then together (a dataclass's own rules: kalman's ``highpass_hz`` needs
    ``level = "prior"``)."""
    names = {f.name for f in dataclasses.fields(definitions)}
    try:
        given = check_options(definitions, {k: v for k, v in settings.items() if k in names})
        definitions(**given)
        settings.update(given)
    except InputError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _validate_setting(where: str, value: Any) -> dict[str, str] | None:
    """``validate = ["accel_sprung", "tyre_force=FL_force"]`` as ``{response: column}``;
    ``"none"`` as ``{}``; absent as None (every channel named as a response)."""
    if value is None:
        return None
    if isinstance(value, str) and value.strip().lower() == "none":
        return {}  # no held-out check (by default every channel named as a response)
    return _responses(where, "validate", value)


def _responses(where: str, key: str, value: Any) -> dict[str, str]:
    """``["accel_sprung", "tyre_force=FL_force"]`` (or one such text) as
    ``{response: column}``, each response known."""
    from equiroad.models.quarter_car import RESPONSE_NAMES

    out = {}
    for entry in [value] if isinstance(value, str) else value:
        name, _, column = entry.partition("=")
        if name.strip() not in RESPONSE_NAMES:
            raise ConfigError(
                f"{where}: {key}: unknown response {name.strip()!r} "
                f"(choose from {', '.join(RESPONSE_NAMES)})"
            )
        out[name.strip()] = column.strip() or name.strip()
    return out
