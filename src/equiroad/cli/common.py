"""What the command modules share: option types, JSON output, warnings, deprecated
spellings. Cheap to import (typer and the standard library only), so that
``equiroad --help`` and ``--version`` start fast.

The vocabulary (README, "Command-line conventions"):

- ``-o/--output FILE`` is always a file; ``--out DIR`` and ``--report DIR`` are folders.
- ``--method NAME`` chooses an estimator by its registry name, everywhere.
- ``--noise`` is the noise of a measured record (RMS in m/s^2, or a share like "3%");
  ``--add-noise PCT`` is noise added to a simulated one.
- Names given as values (methods, loops, formats, units) are case-insensitive.
- JSON keys of dimensional numbers end in their unit (``_m``, ``_s``, ``_hz``,
  ``_m_s2``, ``_pct``); older keys without one stay as deprecated aliases.
- Old spellings of options still work and print a deprecation warning on stderr.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

__all__ = [
    "DtOption",
    "ForceOption",
    "GainsOption",
    "JsonOption",
    "KdOption",
    "KiOption",
    "KpOption",
    "LoopOption",
    "ModelOption",
    "ReportOption",
    "SpeedOption",
    "command_app",
    "deprecated",
    "emit_json",
    "format_help",
    "output_help",
    "warn",
]


def command_app(help: str | None = None, group: bool = False) -> typer.Typer:
    """A Typer app for one command module, styled as the root."""
    return typer.Typer(
        help=help,
        add_completion=False,
        no_args_is_help=group,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,
    )


ModelOption = Annotated[
    Path | None, typer.Option("--model", help="Model TOML file with a [quarter_car] table.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout.")]
ForceOption = Annotated[bool, typer.Option("--force", help="Replace an existing output file.")]
KpOption = Annotated[float | None, typer.Option("--kp", help="vrpc: proportional gain [25].")]
KiOption = Annotated[float | None, typer.Option("--ki", help="vrpc: integral gain, 1/s [0].")]
KdOption = Annotated[float | None, typer.Option("--kd", help="vrpc: derivative gain, s [0.194].")]
DtOption = Annotated[
    float | None, typer.Option("--dt", help="vrpc: largest internal step of the loop, s [1e-5].")
]
GainsOption = Annotated[
    Path | None,
    typer.Option("--gains", help="Gains JSON written by 'equiroad tune -o' (--kp/--ki/--kd win)."),
]
ReportOption = Annotated[
    Path | None,
    typer.Option("--report", help="Folder for an HTML report with figures (index.html)."),
]
SpeedOption = Annotated[
    float | None,
    typer.Option("--speed", help="Vehicle speed (m/s): report PSDs over cycles/m."),
]
LoopOption = Annotated[
    str | None,
    typer.Option(
        "--loop", help="vrpc: explicit (the paper's, default) or implicit (kd unbounded)."
    ),
]


def emit_json(payload: dict[str, Any]) -> None:
    """One JSON object on stdout, and nothing else."""
    sys.stdout.write(json.dumps(payload) + "\n")


def warn(message: str) -> None:
    """A warning on stderr, one line, prefixed as every equiroad message is."""
    sys.stderr.write(f"equiroad: warning: {' '.join(str(message).split())}\n")


def deprecated(old: str, new: str) -> None:
    """Warn that the spelling ``old`` is deprecated in favour of ``new``."""
    warn(f"{old} is deprecated; use {new} (the old spelling will be removed)")


def format_help(text: str, writable: bool = False) -> str:
    """``text`` followed by the registered format names (readable, or writable)."""
    from equiroad.io.registry import format_names, writable_format_names

    names = writable_format_names() if writable else format_names()
    return f"{text} One of: {', '.join(names)} ('equiroad formats' lists them)."


def output_help(text: str) -> str:
    """``text`` followed by the extensions that choose a writable format."""
    from equiroad.io.registry import formats

    exts = [e for f in formats() if f.write is not None for e in f.extensions]
    return f"{text} Its extension gives the format: {', '.join(dict.fromkeys(exts))}."
