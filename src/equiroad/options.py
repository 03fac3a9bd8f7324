"""One definition per option: its default, unit, help, type and range, in one place.

An option is a field of a frozen dataclass, declared with :func:`option`. Its type is
the field's annotation (``float``, ``int``, ``str``, ``bool`` and ``None`` joined by
``|``); its range and its choices are in the field's metadata. :func:`check_value` is
the one check of a value against that definition, and it is what the Python API
(:meth:`equiroad.methods.registry.Estimator.make_options`), batch config files and the
command line all go through, so the three refuse a bad value with the same words.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from equiroad.errors import InputError

__all__ = [
    "check_field",
    "check_instance",
    "check_options",
    "check_value",
    "describe_option",
    "option",
]


def option(
    default: Any,
    unit: str,
    help: str,
    *,
    choices: tuple[str, ...] | None = None,
    minimum: float | None = None,
    above: float | None = None,
    maximum: float | None = None,
    accepts: str | None = None,
) -> Any:
    """A field of an options dataclass with its unit, help, choices and range.

    Parameters
    ----------
    default : object
        The default value (immutable). It is not checked against the range: None
        often means "chosen from the data".
    unit : str
        SI unit of the value ("" for a name or a pure number).
    help : str
        One line for help texts and the guide.
    choices : tuple of str, optional
        The values a text option takes (matched case-insensitively, stored in lower
        case).
    minimum, maximum : float, optional
        Inclusive bounds of a number.
    above : float, optional
        Exclusive lower bound of a number (``above=0``: positive).
    accepts : str, optional
        What the option accepts, in words, where the type and range do not say it
        (text parsed further by its owner).

    Returns
    -------
    dataclasses.Field
    """
    meta: dict[str, Any] = {"unit": unit, "help": help, "choices": choices, "accepts": accepts}
    meta.update(minimum=minimum, above=above, maximum=maximum)
    return dataclasses.field(default=default, metadata=meta)


def _annotation(field: dataclasses.Field) -> str:
    """The field's annotation as text: as written under postponed annotations, else
    the type's name (``float``) or the union's text (``float | None``)."""
    if isinstance(field.type, str):
        return field.type
    if isinstance(field.type, type):
        return field.type.__name__
    return str(field.type).replace("typing.", "").replace("collections.abc.", "")


def _kinds(field: dataclasses.Field) -> set[str]:
    """The type names of the field's annotation."""
    return {part.strip().split("[")[0] for part in _annotation(field).split("|")}


def _element_kind(field: dataclasses.Field) -> str | None:
    """The element type of a ``Sequence[...]`` annotation (``"str"``, ``"float"``)."""
    annotation = _annotation(field)
    start = annotation.find("Sequence[")
    if start < 0:
        return None
    return annotation[start + len("Sequence[") :].split("]")[0].strip()


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _range_words(meta: Mapping[str, Any]) -> str:
    words = []
    if meta.get("above") is not None:
        words.append(f"above {meta['above']:g}")
    if meta.get("minimum") is not None:
        words.append(f"at least {meta['minimum']:g}")
    if meta.get("maximum") is not None:
        words.append(f"at most {meta['maximum']:g}")
    return " and ".join(words)


def _expected(field: dataclasses.Field) -> str:
    """The option's type and range in words, for messages and help."""
    kinds, meta = _kinds(field), field.metadata
    if meta.get("accepts"):
        return str(meta["accepts"])
    parts = []
    if meta.get("choices"):
        *first, last = meta["choices"]
        parts.append(f"{', '.join(first)} or {last}" if first else last)
    elif "str" in kinds:
        parts.append("text")
    if "int" in kinds:
        parts.append("a whole number")
    elif "float" in kinds:
        parts.append("a number")
    if "bool" in kinds:
        parts.append("true or false")
    if "Sequence" in kinds:
        element = _element_kind(field)
        parts.append("a list of text" if element == "str" else "a list of numbers")
    if "Mapping" in kinds:
        parts.append("a table of values per channel")
    words = " or ".join(parts) or "a value"
    span = _range_words(meta)
    return f"{words} {span}".strip() if span else words


def check_value(field: dataclasses.Field, value: Any) -> Any:
    """``value`` checked against the definition of ``field``; text choices in lower case.

    Parameters
    ----------
    field : dataclasses.Field
        An option declared with :func:`option`.
    value : object
        The value given (from Python, a config file or a flag).

    Returns
    -------
    object
        The value, a choice normalised to lower case.

    Raises
    ------
    InputError
        For a value of the wrong type, out of range, not finite or not one of the
        choices; ``parameter`` is the option's name.
    """
    kinds, meta = _kinds(field), field.metadata
    if value is None:
        if "None" in kinds:
            return None
        raise InputError(f"must be {_expected(field)}, got None", field.name)
    if isinstance(value, str) and "str" in kinds:
        choices = meta.get("choices")
        if choices:
            key = value.strip().lower()
            if key not in choices:
                raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
            return key
        return value
    if isinstance(value, Mapping) and "Mapping" in kinds:
        return value  # per-channel values: the estimator checks each
    if isinstance(value, (list, tuple)) and "Sequence" in kinds:
        element = _element_kind(field)
        fits = (lambda v: isinstance(v, str)) if element == "str" else _is_number
        if not all(fits(v) for v in value):
            raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
        return value
    if isinstance(value, bool):
        if "bool" in kinds:
            return value
        raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
    if not _is_number(value) or not kinds & {"int", "float"}:
        raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
    if not math.isfinite(value):  # before the whole-number test: int(inf) raises
        raise InputError(f"must be a finite number, got {value!r}", field.name)
    if "float" not in kinds and float(value) != int(value):
        raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
    low, above, high = meta.get("minimum"), meta.get("above"), meta.get("maximum")
    if (
        (low is not None and value < low)
        or (above is not None and value <= above)
        or (high is not None and value > high)
    ):
        raise InputError(f"must be {_expected(field)}, got {value!r}", field.name)
    return int(value) if "float" not in kinds else value


def check_field(options_type: type, name: str, value: Any) -> Any:
    """``value`` checked against the field ``name`` of ``options_type`` (for functions
    that take an option as an argument of their own).

    Parameters
    ----------
    options_type : type
        A dataclass whose fields are declared with :func:`option`.
    name : str
        The field.
    value : object
        The value given.
    """
    fields = {f.name: f for f in dataclasses.fields(options_type)}
    return check_value(fields[name], value)


def check_instance(options: Any) -> None:
    """Check every field of a frozen options dataclass against its definition, in place
    (choices normalised): call it first in ``__post_init__``.

    Parameters
    ----------
    options : dataclass instance
        The options, just made.
    """
    for field in dataclasses.fields(options):
        value = getattr(options, field.name)
        if value is field.default:
            continue  # a default may be None for "chosen from the data"
        object.__setattr__(options, field.name, check_value(field, value))


def check_options(options_type: type, given: Mapping[str, Any]) -> dict[str, Any]:
    """Every given value checked against its field of ``options_type``.

    Parameters
    ----------
    options_type : type
        A dataclass whose fields are declared with :func:`option`.
    given : mapping
        Option name -> value; names that are not fields are left to the caller.

    Returns
    -------
    dict
        The checked (normalised) values.
    """
    fields = {f.name: f for f in dataclasses.fields(options_type)}
    return {
        name: check_value(fields[name], value) if name in fields else value
        for name, value in given.items()
    }


def describe_option(field: dataclasses.Field) -> dict[str, Any]:
    """An option as plain data: name, default, unit, help and what it accepts.

    Parameters
    ----------
    field : dataclasses.Field
        An option declared with :func:`option`.
    """
    meta = field.metadata
    return {
        "name": field.name,
        "default": field.default,
        "unit": meta.get("unit", ""),
        "help": meta.get("help", ""),
        "accepts": _expected(field),
        "choices": list(meta["choices"]) if meta.get("choices") else None,
        "range": _range_words(meta) or None,
    }
