"""``equiroad reconstruct``'s flags read into what the workflows take: the method's
options, the targets, the held-out checks, and a ``--config`` job file's keys."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = [
    "check_job_options",
    "estimator_options",
    "flag_value",
    "from_job_file",
    "noise_flag",
    "parameter_source",
    "targets_from_flags",
    "validate_from_flags",
]

#: vrpc's options as flags (``--gains`` sets kp, ki, kd and the loop).
_VRPC_FLAGS = ("kp", "ki", "kd", "loop", "dt")


def estimator_options(method: str, given: dict[str, Any], gains: Path | None) -> dict[str, Any]:
    """The options for ``method`` from the flags given (None = not given).

    Raises
    ------
    InputError
        For a flag that does not apply to the method, naming the flag and the method's
        flags.
    """
    from equiroad.cli.errors import FLAGS
    from equiroad.errors import InputError
    from equiroad.methods.registry import estimator

    spec = estimator(method)
    valid = spec.option_names()
    chosen = {k: v for k, v in given.items() if v is not None}
    if gains is not None:
        chosen["gains"] = gains
    for name in chosen:
        if name not in valid and not (name == "gains" and "kp" in valid):
            flags = ", ".join(FLAGS.get(v, v) for v in valid if v in FLAGS) or "none"
            flag = FLAGS.get(name, f"--{name}")
            raise InputError(f"{flag}: does not apply to method {spec.name!r} (its flags: {flags})")
    if "kp" in valid:
        from equiroad.io.gains_file import resolve_gains

        chosen |= resolve_gains(chosen.pop("gains", None), *(chosen.get(k) for k in _VRPC_FLAGS))
    return chosen


def noise_flag(noise: Any) -> Any:
    """--noise as given (or a job file's number or table), or ``{target: level}`` from
    ``TARGET=VALUE,TARGET=VALUE``."""
    if not isinstance(noise, str) or "=" not in noise:
        return noise
    from equiroad.errors import InputError

    levels = {}
    for part in noise.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(f"--noise: {part!r} is not TARGET=VALUE")
        levels[key.strip()] = value.strip()
    return levels


def validate_from_flags(validate: list[str] | None, slope: float) -> dict[str, str] | None:
    """``{response: column}`` from --validate NAME or NAME=COLUMN; "auto" without it,
    None for ``--validate none``."""
    from equiroad.errors import InputError
    from equiroad.models.quarter_car import RESPONSE_NAMES

    if not (slope > 0 and slope < 1e3):
        raise InputError(f"--damage-slope: must be a positive number, got {slope!r}")
    if not validate:
        from equiroad.workflows.reconstruction import AUTO_VALIDATE

        return AUTO_VALIDATE  # type: ignore[return-value]
    if [v.strip().lower() for v in validate] == ["none"]:
        return None
    out = {}
    for entry in validate:
        name, _, column = entry.partition("=")
        name = name.strip()
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"--validate: unknown response {name!r}; choose from: {', '.join(RESPONSE_NAMES)}"
            )
        out[name] = column.strip() or name
    return out


def targets_from_flags(target, column, all_channels):
    """``(targets, {target: column}, columns)`` from --target and --column flags."""
    from equiroad.errors import InputError
    from equiroad.models.quarter_car import RESPONSE_NAMES

    if not target:
        # ALIAS=CHANNEL renames a wheel's channel; a response's name there is a target
        mapped = [c for c in column or [] if c.partition("=")[0].strip() in RESPONSE_NAMES
                  and c.partition("=")[0].strip() != "accel_unsprung"]  # fmt: skip
        if mapped:
            raise InputError(f"--column {mapped[0]}: TARGET=COLUMN needs --target TARGET")
        return None, None, column
    for name in target:
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"--target: unknown {name!r}; choose from: {', '.join(RESPONSE_NAMES)}"
            )
    if all_channels:
        raise InputError("--all: reconstructs each wheel on its own; not with --target")
    mapping = {}
    for entry in column or []:
        key, sep, value = entry.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(f"--column {entry}: with --target give TARGET=COLUMN")
        mapping[key.strip()] = value.strip()
    return tuple(target), mapping, None


def from_job_file(ctx: Any, path: Path, flags: dict[str, Any]) -> tuple[dict[str, Any], dict]:
    """``flags`` with a job file's ``[reconstruct]`` keys (a batch config's, checked as
    :func:`equiroad.workflows.job_file.load_config` checks them) where the flag was not given
    on the command line, and the method's options that have no flag.

    Parameters
    ----------
    ctx : click.Context
        The command's context (which flags the command line gave).
    path : Path
        The job file (TOML).
    flags : dict
        The command's parameters.

    Returns
    -------
    flags, more : dict
        The parameters, and the job file's options of its method without a flag.
    """
    from equiroad.cli.reconstruct_flags import CONFIG_FLAGS
    from equiroad.errors import InputError
    from equiroad.io.documents import read_toml
    from equiroad.workflows.job_file import load_config

    settings, _ = load_config(path)
    written = set(read_toml(path, "config file").get("reconstruct", {}))
    out, more = dict(flags), {}
    for key, value in settings.items():
        if key not in written and key != "model":  # the loader's own choice (the method)
            continue
        if key == "output_format":
            from equiroad.io.formats import format_of

            if format_of(out["output"]) != str(value).lower():
                raise InputError(f"{path}: [reconstruct]: output_format {value!r}: -o "
                                 f"{out['output']} is written as its extension says")  # fmt: skip
            continue
        if key == "targets":  # --target NAME and --column NAME=COLUMN, as on the command line
            if parameter_source(ctx, "target") != "COMMANDLINE":
                out["target"] = list(value)
                if parameter_source(ctx, "column") != "COMMANDLINE":
                    out["column"] = [f"{name}={column}" for name, column in value.items()]
            continue
        param = CONFIG_FLAGS.get(key)
        if param is None:
            more[key] = value
        elif parameter_source(ctx, param) != "COMMANDLINE":
            out[param] = flag_value(key, value)
    return out, more


def parameter_source(ctx: Any, param: str) -> str | None:
    """Where a parameter's value came from, by name (typer's vendored click has its own
    ParameterSource): ``"COMMANDLINE"``, ``"DEFAULT"``, ...

    Parameters
    ----------
    ctx : click.Context
        The command's context.
    param : str
        The parameter's name.
    """
    return getattr(ctx.get_parameter_source(param), "name", None)


def flag_value(key: str, value: Any) -> Any:
    """A job file's value as its flag gives it (a path, a list, ``--validate``'s form).

    Parameters
    ----------
    key : str
        The job file's key.
    value : object
        Its value.
    """
    if key == "model":
        return Path(value)
    if key == "validate":  # the loader's {response: column}; {} for none
        return [f"{name}={column}" for name, column in value.items()] or ["none"]
    if key == "columns":
        return list(value)
    return value


def check_job_options(path: Path | None, more: dict, method: str) -> None:
    """A job file's flagless options all the chosen method's (a flag chose another)."""
    if not more:
        return
    from equiroad.errors import InputError
    from equiroad.methods.registry import estimator

    valid = estimator(method).option_names()
    for key in more:
        if key not in valid:
            raise InputError(f"{path}: [reconstruct]: {key}: not an option of method "
                             f"{method!r} (its options: {', '.join(valid)})")  # fmt: skip
