"""``equiroad info``, ``convert`` and ``formats``: recordings in any registered format."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    READING,
    DecimalOption,
    DelimiterOption,
    ForceOption,
    FormatOption,
    JsonOption,
    ResampleOption,
    TimeColumnOption,
    UnitsOption,
    command_app,
    csv_options,
    emit_json,
    format_help,
    warn,
)

__all__ = [
    "convert",
    "formats",
    "info",
]

app = command_app()


@app.command()
def info(
    path: Annotated[Path, typer.Argument(help="A recording, any readable format.")],
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    resample: ResampleOption = None,
    units: UnitsOption = None,
    as_json: JsonOption = False,
) -> None:
    """List a recording's channels, units, sample rates and durations (an OpenCRG road
    surface's extent and heights)."""
    from equiroad.io.formats import read_recording

    options = csv_options(delimiter, decimal, time_column)
    if path.suffix.lower() == ".crg" and file_format is None:  # a road surface, not a record
        from equiroad.io.opencrg import describe_crg

        road = describe_crg(path)
        if as_json:
            emit_json(road)
            return
        typer.echo(f"OpenCRG road surface: {road['length_m']:.6g} m long, {road['width_m']:.4g} "
                   f"m wide (v {road['v_min_m']:g} to {road['v_max_m']:g} m), "
                   f"{road['points'][0]} x {road['points'][1]} points at "
                   f"{road['spacing_m'][0]:.4g} x {road['spacing_m'][1]:.4g} m")  # fmt: skip
        typer.echo(f"heights: {road['min_m']:.6g} to {road['max_m']:.6g} m, mean "
                   f"{road['mean_m']:.6g} m, std {road['std_m'] * 1e3:.4g} mm; "
                   f"{100 * road['nan_share']:.3g} % undefined (NaN)")  # fmt: skip
        return
    recording = read_recording(path, file_format, non_finite="keep", resample_hz=resample,
                               **options)  # fmt: skip
    if units is not None:  # shown as the commands would read them
        import dataclasses

        from equiroad.workflows.reconstruction import unit_for

        recording.channels = [dataclasses.replace(ch, unit=unit_for(units, ch.name, ch.unit))
                              for ch in recording.channels]  # fmt: skip
    summary = recording.summary()
    for ch in summary["channels"]:
        if ch["non_finite"]:
            warn(f"{path}: channel {ch['name']!r}: {ch['non_finite']} of {ch['samples']} "
                 f"samples are not finite (NaN or inf): its statistics are of the others; "
                 f"every command but info and convert refuses it")  # fmt: skip
    if as_json:
        emit_json(summary)
        return
    typer.echo(
        f"{'channel':<24} {'unit':<8} {'rate':>13} {'samples':>18} {'duration':>12} "
        f"{'mean':>11} {'RMS':>11} {'min':>11} {'max':>11}"
    )
    for ch in summary["channels"]:
        stats = " ".join(
            f"{ch[k]:>11.4g}" if ch[k] is not None else f"{'-':>11}"
            for k in ("mean", "rms", "min", "max")
        )
        typer.echo(
            f"{ch['name']:<24} {ch['unit'] or '-':<8} {ch['fs']:>10g} Hz "
            f"{ch['samples']:>10} samples {ch['duration_s']:>10.4g} s {stats}"
        )
    if summary["metadata"]:
        typer.echo("file header:")
        for key, value in summary["metadata"].items():
            typer.echo(f"  {key:<32} {value}")


@app.command()
def convert(
    source: Annotated[Path, typer.Argument(help="Input recording.")],
    target: Annotated[Path, typer.Argument(help="Output recording.")],
    format_in: Annotated[
        str | None,
        typer.Option(
            "--format-in", "--format", help=format_help("Input format."), rich_help_panel=READING
        ),
    ] = None,
    format_out: Annotated[
        str | None, typer.Option("--format-out", help=format_help("Output format.", True))
    ] = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    resample: ResampleOption = None,
    units: Annotated[
        list[str] | None,
        typer.Option(
            "--units",
            help="NAME=UNIT: give a channel its unit (repeatable; the "
            "values are kept as they are).",
            rich_help_panel=READING,
        ),
    ] = None,
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="A channel to write (repeatable, in this order) [all].",
            rich_help_panel=READING,
        ),
    ] = None,
    rename: Annotated[
        list[str] | None,
        typer.Option(
            "--rename",
            help="OLD=NEW: write a channel under another name (repeatable).",
            rich_help_panel=READING,
        ),
    ] = None,
    force: ForceOption = False,
) -> None:
    """Convert a recording between file formats."""
    from equiroad.errors import InputError
    from equiroad.workflows.files import convert_recording

    options = csv_options(delimiter, decimal, time_column) | {"resample_hz": resample}
    given = {}
    for entry in units or []:
        for part in entry.split(","):
            name, sep, unit = part.partition("=")
            if not sep or not name.strip():
                raise InputError(f"--units {part}: give NAME=UNIT")
            given[name.strip()] = unit.strip()
    renamed = {}
    for entry in rename or []:
        old, sep, new = entry.partition("=")
        if not sep or not old.strip() or not new.strip():
            raise InputError(f"--rename {entry}: give OLD=NEW")
        renamed[old.strip()] = new.strip()
    recording = convert_recording(source, target, format_in, format_out, force, options, given,
                                  list(column) if column else None, renamed)  # fmt: skip
    from equiroad.io.formats import non_finite_count

    for ch in recording.channels:
        count = non_finite_count(ch.values)
        if count:
            warn(f"{source}: channel {ch.name!r}: {count} non-finite samples kept as they "
                 f"are (every command but info and convert refuses them)")  # fmt: skip
    typer.echo(f"wrote {target}: {len(recording.channels)} channels")


@app.command()
def formats(as_json: JsonOption = False) -> None:
    """List the file formats (the format registry)."""
    from equiroad.io.registry import describe_formats

    rows = describe_formats()
    if as_json:
        emit_json({"formats": rows})
        return
    for row in rows:
        mode = "read, write" if row["write"] else "read"
        extra = f"  [needs equiroad[{row['extra']}]]" if row["extra"] else ""
        exts = ", ".join(row["extensions"]) or "-"
        typer.echo(f"{row['name']:<7} {exts:<24} {mode:<12} {row['description']}{extra}")
