"""What the command modules share: option types, JSON output, warnings, deprecated
spellings. Cheap to import (typer and the standard library only), so that
``equiroad --help`` and ``--version`` start fast.

The vocabulary (docs/guide/commands.md, "Command-line conventions"):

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

import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperCommand

from equiroad.methods.vrpc.options import VrpcOptions  # light: the flags' help from it

__all__ = [
    "BAD_SAMPLES_CHOICES",
    "CONDITIONING",
    "DISTANCE",
    "METHOD",
    "MODEL",
    "OUTPUTS",
    "READING",
    "VRPC",
    "AllowImplausibleOption",
    "BadSamplesOption",
    "DecimalOption",
    "DelimiterOption",
    "DtOption",
    "ForceOption",
    "FormatOption",
    "GainsOption",
    "JsonOption",
    "KdOption",
    "KeepMeanOption",
    "KiOption",
    "KpOption",
    "LoopOption",
    "LowBandOption",
    "ModelOption",
    "PanelledCommand",
    "PaperOption",
    "RecordOption",
    "ReportOption",
    "ResampleOption",
    "SpeedOption",
    "TimeColumnOption",
    "UnitsOption",
    "check_bad_samples",
    "command_app",
    "conditioning_from_flags",
    "csv_options",
    "deprecated",
    "emit_json",
    "format_help",
    "key_help",
    "option_help",
    "output_help",
    "refuse_bad_samples",
    "shared_option_help",
    "single_column",
    "target_columns",
    "warn",
]


class PanelledCommand(TyperCommand):
    """A command whose ``--help`` lists its options in their groups (an option's
    ``rich_help_panel``), in plain text: the ungrouped ones first, as "Options", then each
    group in the order its first option comes."""

    def format_options(self, ctx: Any, formatter: Any) -> None:  # typer's own click types
        arguments: list[tuple[str, str]] = []
        groups: dict[str, list[tuple[str, str]]] = {"Options": []}
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None:
                continue
            if param.param_type_name == "argument":
                arguments.append(record)
            else:
                panel = getattr(param, "rich_help_panel", None) or "Options"
                groups.setdefault(panel, []).append(record)
        if arguments:
            with formatter.section("Arguments"):
                formatter.write_dl(arguments)
        for title, records in groups.items():
            if records:
                with formatter.section(title):
                    formatter.write_dl(records)


class _CommandApp(typer.Typer):
    """A Typer app whose commands are :class:`PanelledCommand`."""

    def command(self, *args: Any, **kwargs: Any) -> Any:  # type: ignore[override]
        kwargs.setdefault("cls", PanelledCommand)
        return super().command(*args, **kwargs)


def command_app(help: str | None = None, group: bool = False) -> typer.Typer:
    """A Typer app for one command module, styled as the root; its commands' help shows
    the reader's options in their own group (:data:`READING`)."""
    return _CommandApp(
        help=help,
        add_completion=False,
        no_args_is_help=group,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,
    )


#: The help groups of a command's flags (its ``--help`` lists them under these titles).
MODEL = "Model"
METHOD = "Method"
VRPC = "Virtual RPC's options (--method vrpc)"
CONDITIONING = "Conditioning"
DISTANCE = "Speed and distance"
OUTPUTS = "Outputs"

ModelOption = Annotated[
    Path | None,
    typer.Option(
        "--model",
        help="Model TOML file: [quarter_car], [golden_car], [half_car], "
        "[full_car] or [state_space].",
        rich_help_panel=MODEL,
    ),
]
JsonOption = Annotated[
    bool,
    typer.Option("--json", help="Print one JSON object on stdout.", rich_help_panel=OUTPUTS),
]


def option_help(options: type, name: str, who: str) -> str:
    """A method option's flag help from its one definition (:func:`equiroad.options.option`:
    its help, unit and default), as ``"vrpc: derivative gain, s [0.194]."``.

    Parameters
    ----------
    options : type
        The method's options dataclass (light to import: ``methods.vrpc.options``).
    name : str
        The option.
    who : str
        The methods it is an option of, for the help's head.
    """
    return f"{who}: {_definition_text(options, name)}."


def _definition_text(options: type, name: str) -> str:
    """An option's help with its unit and its default (a number or a word) shown."""
    import dataclasses

    field = {f.name: f for f in dataclasses.fields(options)}[name]
    unit = field.metadata.get("unit", "")
    text = field.metadata["help"] + (f", {unit}" if unit not in ("", "1", "unit") else "")
    default = field.default
    shown = f" [{default:g}]" if isinstance(default, float) else (
        f" [{default}]" if isinstance(default, str) else "")  # fmt: skip
    return text + shown


def key_help(name: str) -> str:
    """A job key's flag help from its one definition (:class:`~equiroad.workflows.
    job_settings.BatchSettings`: its help, unit and default), as ``"CSV: the delimiter,
    , ; or tab; sniffed by default."``.

    Parameters
    ----------
    name : str
        The key.
    """
    from equiroad.workflows.job_settings import BatchSettings  # light: no numpy

    text = _definition_text(BatchSettings, name)
    return f"{text[0].upper()}{text[1:]}."


def shared_option_help(name: str, methods: tuple[tuple[str, type], ...], head: str = "",
                       tail: str = "") -> str:  # fmt: skip
    """The help of a flag several methods take, from each one's definition
    (:func:`option_help`), methods whose definitions read alike named together:
    ``"kalman: noise RMS ... [estimated]. inverse, rpc: other targets: ... ."``.

    Parameters
    ----------
    name : str
        The option.
    methods : tuple of (str, type)
        Each method's name and its options dataclass (light to import).
    head, tail : str
        What the flag says before and after the methods' own words (its syntax).
    """
    texts: dict[str, list[str]] = {}
    for method, options in methods:
        text = option_help(options, name, "")[2:]  # without the head's ": "
        texts.setdefault(text, []).append(method)
    parts = [f"{', '.join(who)}: {text}" for text, who in texts.items()]
    return " ".join(p for p in (head, *parts, tail) if p)


ForceOption = Annotated[
    bool,
    typer.Option("--force", help="Replace an existing output file.", rich_help_panel=OUTPUTS),
]
KpOption = Annotated[
    float | None,
    typer.Option("--kp", help=option_help(VrpcOptions, "kp", "vrpc"), rich_help_panel=VRPC),
]
KiOption = Annotated[
    float | None,
    typer.Option("--ki", help=option_help(VrpcOptions, "ki", "vrpc"), rich_help_panel=VRPC),
]
KdOption = Annotated[
    float | None,
    typer.Option("--kd", help=option_help(VrpcOptions, "kd", "vrpc"), rich_help_panel=VRPC),
]
DtOption = Annotated[
    float | None,
    typer.Option("--dt", help=option_help(VrpcOptions, "dt", "vrpc"), rich_help_panel=VRPC),
]
GainsOption = Annotated[
    Path | None,
    typer.Option("--gains", help="Gains JSON written by 'equiroad tune -o' (--kp/--ki/--kd win).",
                 rich_help_panel=VRPC),
]  # fmt: skip
ReportOption = Annotated[
    Path | None,
    typer.Option("--report", help="Folder for an HTML report with figures (index.html).",
                 rich_help_panel=OUTPUTS),
]  # fmt: skip
#: The reader's options: one definition for every command, shown in one help group.
READING = "Reading the file"
DelimiterOption = Annotated[
    str | None,
    typer.Option("--delimiter", help=key_help("delimiter"), rich_help_panel=READING),
]
DecimalOption = Annotated[
    str | None,
    typer.Option("--decimal", help=key_help("decimal"), rich_help_panel=READING),
]
TimeColumnOption = Annotated[
    str | None,
    typer.Option("--time-column", help=key_help("time_column"), rich_help_panel=READING),
]
UnitsOption = Annotated[
    str | None,
    typer.Option("--units", help=key_help("units"), rich_help_panel=READING),
]
FormatOption = Annotated[
    str | None,
    typer.Option("--format", help=key_help("input_format"), rich_help_panel=READING),
]


ResampleOption = Annotated[
    float | None,
    typer.Option("--resample", help=key_help("resample_hz"), rich_help_panel=READING),
]


def csv_options(
    delimiter: str | None, decimal: str | None, time_column: str | None,
    file_format: str | None = None,
) -> dict:  # fmt: skip
    """The reader's options from the flags (``tab`` is a tab); ``format`` only where
    given (a workflow that takes the format apart passes it itself)."""
    from equiroad.io.csv_dialect import named_delimiter

    options = {"delimiter": named_delimiter(delimiter), "decimal": decimal,
               "time_column": time_column}  # fmt: skip
    return options | ({"format": file_format} if file_format is not None else {})


BadSamplesOption = Annotated[
    str,
    typer.Option("--bad-samples", help=key_help("bad_samples"), rich_help_panel=READING),
]


#: What ``--bad-samples`` takes.
BAD_SAMPLES_CHOICES = ("warn", "refuse")


def check_bad_samples(choice: str) -> str:
    """``--bad-samples`` checked before any work."""
    from equiroad.errors import InputError

    if choice not in BAD_SAMPLES_CHOICES:
        raise InputError(f"--bad-samples: warn or refuse, got {choice!r}")
    return choice


def refuse_bad_samples(lines: list[str] | tuple[str, ...], choice: str) -> None:
    """With ``--bad-samples refuse``, one line for what no sensor measured (the first
    finding and how many more), before anything is written.

    Parameters
    ----------
    lines : sequence of str
        The findings, one line each.
    choice : str
        ``--bad-samples``.
    """
    from equiroad.errors import InputError

    if lines and choice == "refuse":
        others = f" (and {len(lines) - 1} more)" if len(lines) > 1 else ""
        raise InputError(f"{lines[0]}{others}: refused (--bad-samples refuse); nothing "
                         f"written")  # fmt: skip


def single_column(column: list[str] | None, what: str) -> str | None:
    """``--column`` where a command takes one channel (``what``, for the error).

    Parameters
    ----------
    column : list of str or None
        ``--column`` as given.
    what : str
        The channel it names ("excitation", "acceleration").
    """
    if column and len(column) > 1:
        from equiroad.errors import InputError

        raise InputError(f"give one {what} channel, got {', '.join(column)}", "column")
    return column[0] if column else None


def target_columns(entries: list[str] | None) -> dict[str, str]:
    """``--column TARGET=COLUMN`` entries as ``{target: column}``; a bare name is an
    error naming it."""
    from equiroad.errors import InputError

    columns = {}
    for entry in entries or []:
        key, sep, value = entry.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(f"--column {entry}: give TARGET=COLUMN")
        columns[key.strip()] = value.strip()
    return columns


SpeedOption = Annotated[
    float | None,
    typer.Option("--speed", help="Vehicle speed (m/s): report PSDs over cycles/m.",
                 rich_help_panel=DISTANCE),
]  # fmt: skip
LoopOption = Annotated[
    str | None,
    typer.Option("--loop", help=option_help(VrpcOptions, "loop", "vrpc"), rich_help_panel=VRPC),
]


RecordOption = Annotated[
    str | None,
    typer.Option(
        "--record",
        help="What the record's ends are: mid-drive (default: the wheel's state at the start "
        "unknown; mean, trend and the low band removed), from-rest (a rig run or a "
        "simulation), event (starts and ends at rest: a bump or kerb from a smooth road).",
        rich_help_panel=CONDITIONING,
    ),
]
KeepMeanOption = Annotated[
    bool,
    typer.Option("--keep-mean", help="Keep the measurement's mean (by default removed; 1 g is "
                 "reported as gravity).", rich_help_panel=CONDITIONING),
]  # fmt: skip
LowBandOption = Annotated[
    str | None,
    typer.Option(
        "--low-band",
        help="Cut-off of the excitation's low band, Hz, or off [0.2 mid-drive, else off]; "
        "the same for every method.",
        rich_help_panel=CONDITIONING,
    ),
]
PaperOption = Annotated[
    bool,
    typer.Option(
        "--paper",
        help="The paper's method as published: vrpc with Table 2's gains on the record as it "
        "is (no mean, trend or low band removed).",
        rich_help_panel=METHOD,
    ),
]
AllowImplausibleOption = Annotated[
    bool,
    typer.Option(
        "--allow-implausible",
        help="Write an excitation that no road can have (peak to peak or excursion over "
        "0.5 m, or drift) with a warning, instead of refusing it (exit 1).",
        rich_help_panel=OUTPUTS,
    ),
]


def conditioning_from_flags(record: str | None, keep_mean: bool, low_band: str | None, paper: bool):
    """The :class:`~equiroad.methods.conditioning.steps.Conditioning` the flags ask for.

    ``--paper`` takes the record as it is; with it, ``--record``, ``--keep-mean`` and
    ``--low-band`` are refused (they would not be the paper's method).
    """
    from equiroad.errors import InputError
    from equiroad.methods.conditioning.steps import Conditioning

    if paper:
        given = [f for f, v in (("--record", record), ("--low-band", low_band)) if v is not None]
        if keep_mean:
            given.append("--keep-mean")
        if given:
            raise InputError(f"{given[0]}: does not go with --paper (the record as it is)")
        return Conditioning.as_measured()
    return Conditioning(
        record=record or "mid-drive", keep_mean=keep_mean, low_band_hz=low_band or "auto"
    )


def emit_json(payload: dict[str, Any]) -> None:
    """One JSON object on stdout, and nothing else: standard JSON (a non-finite number
    is ``null``, never ``Infinity``)."""
    from equiroad.io.json_safe import json_text

    sys.stdout.write(json_text(payload) + "\n")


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
