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
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from equiroad.errors import ConfigError, InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.options import check_options
from equiroad.workflows.job_settings import BatchSettings

# BatchSettings is imported from workflows.job_settings, where it is documented
__all__ = [
    "RECORDING_KEYS",
    "check_settings",
    "load_config",
]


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
