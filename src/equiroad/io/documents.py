"""Structured text documents (JSON, TOML) read the one way: every fault one line.

A user's gains file, model file or batch config may be anything: not UTF-8, not the
syntax, nested 100 000 deep (the parsers recurse: a RecursionError), an integer of 5000
digits (Python refuses to convert it: a ValueError, or one a float cannot hold), or a
number no float holds. Each is a :class:`~equiroad.errors.ConfigError` naming the file
and what it is.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

from equiroad.errors import ConfigError

__all__ = ["MAX_DOCUMENT_BYTES", "check_numbers", "read_json", "read_toml"]

#: The largest document read (bytes): a config or model file is a few kB.
MAX_DOCUMENT_BYTES = 64 * 1024**2


def _text(p: Path, what: str) -> str:
    if not p.is_file():
        raise ConfigError(f"{p}: no such {what}")
    try:
        if p.stat().st_size > MAX_DOCUMENT_BYTES:
            raise ConfigError(f"{p}: {p.stat().st_size / 1024**2:.0f} MB is no {what}")
        return p.read_bytes().decode("utf-8")
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None


def read_json(path: str | Path, what: str = "JSON file") -> Any:
    """A JSON document, its numbers checked (:func:`check_numbers`).

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What it is, for the messages ("gains file").
    """
    return _parsed(Path(path), what, json.loads, json.JSONDecodeError, f"not a JSON {what}")


def read_toml(path: str | Path, what: str = "TOML file") -> dict[str, Any]:
    """A TOML document, its numbers checked (:func:`check_numbers`).

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What it is, for the messages ("model file").
    """
    return _parsed(Path(path), what, tomllib.loads, tomllib.TOMLDecodeError, "invalid TOML")


def _parsed(p: Path, what: str, loads, syntax_error, said: str) -> Any:
    """``loads`` of the file's text; every way it fails one line starting ``said``."""
    text = _text(p, what)
    try:
        doc = loads(text)
    except syntax_error as exc:
        raise ConfigError(f"{p}: {said} ({exc})") from None
    except RecursionError:
        raise ConfigError(f"{p}: {said} (values nested too deep)") from None
    except ValueError as exc:  # an integer of thousands of digits
        raise ConfigError(f"{p}: {said} ({_short(exc)})") from None
    check_numbers(p, doc)
    return doc


def check_numbers(p: Path, value: Any, key: str = "", depth: int = 0) -> None:
    """Every number one a float can hold (a 400-digit integer cannot), and the nesting
    within 64 levels, else one line naming the key.

    Parameters
    ----------
    p : Path
        The file, for the message.
    value : object
        The document or a part of it.
    key : str
        Where ``value`` sits.
    depth : int
        Its nesting.
    """
    if depth > 64:
        raise ConfigError(f"{p}: key {key!r}: values nested too deep")
    if isinstance(value, dict):
        for k, v in value.items():
            check_numbers(p, v, f"{key}.{k}" if key else str(k), depth + 1)
    elif isinstance(value, list):
        for v in value:
            check_numbers(p, v, key, depth + 1)
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        raise ConfigError(f"{p}: key {key!r}: {str(value)[:12]}... is too large a number")


def _short(exc: Exception) -> str:
    return str(exc).split(";")[0][:120]
