"""``equiroad road``, ``classify`` and ``iri``: ISO 8608 roads and the IRI."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    DecimalOption,
    DelimiterOption,
    ForceOption,
    JsonOption,
    command_app,
    csv_options,
    emit_json,
    output_help,
    warn,
)

__all__ = [
    "classify",
    "drive",
    "iri",
    "road",
]

app = command_app()


@app.command()
def road(
    output: Annotated[
        Path,
        typer.Option(
            "-o",
            "--output",
            help=output_help("A profile is .csv, .crg or .rdf; an excitation any format."),
        ),
    ],
    iso_class: Annotated[
        str | None, typer.Option("--iso-class", help="ISO 8608 class A-H.")
    ] = None,
    gd: Annotated[
        float | None, typer.Option("--gd", help="Explicit Gd(n0) in m^3 (n0 = 0.1 cycles/m).")
    ] = None,
    waviness: Annotated[float, typer.Option("--waviness", help="PSD exponent w.")] = 2.0,
    speed: Annotated[
        float | None, typer.Option("--speed", help="Speed (m/s): time output.")
    ] = None,
    duration: Annotated[float | None, typer.Option("--duration", help="Duration (s).")] = None,
    fs: Annotated[float | None, typer.Option("--fs", help="Sample rate (Hz).")] = None,
    length: Annotated[float | None, typer.Option("--length", help="Profile length (m).")] = None,
    spacing: Annotated[float | None, typer.Option("--spacing", help="Profile spacing (m).")] = None,
    band: Annotated[
        str, typer.Option("--band", help="Spatial band low:high in cycles/m.")
    ] = "0.011:2.83",
    envelope: Annotated[
        float | None, typer.Option("--envelope", help="Tyre contact length (m): moving average.")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Random seed.")] = 1,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Synthesise an ISO 8608 road: a profile (--length/--spacing) or an excitation
    (--speed/--duration/--fs)."""
    from equiroad.workflows.roads import parse_band, synthesise_road

    summary = synthesise_road(
        output, iso_class, gd, waviness, speed, duration, fs, length, spacing,
        parse_band(band), envelope, seed, force,
    )  # fmt: skip
    if as_json:
        emit_json(summary)
    else:
        typer.echo(
            f"wrote {output}: class {summary['class']} (Gd(n0) = {summary['gd_n0']:.4g} m^3), "
            f"{summary['samples']} samples, RMS {summary['rms_m'] * 1e3:.3g} mm"
        )


@app.command()
def classify(
    path: Annotated[Path, typer.Argument(help="Profile (distance, elevation) or excitation.")],
    speed: Annotated[
        float | None, typer.Option("--speed", help="Speed (m/s) of an excitation file.")
    ] = None,
    figure: Annotated[
        Path | None, typer.Option("--figure", help="PNG of the PSD with the class borders.")
    ] = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """ISO 8608 class of a road: Gd(n0) overall (w = 2 and w free) and per octave band."""
    from equiroad.workflows.roads import classify_file

    summary = classify_file(path, speed, figure, force, _text(delimiter, decimal))
    if as_json:
        emit_json(summary)
        return
    typer.echo(
        f"{path}: class {summary['class']} (Gd(n0) = {summary['gd_n0']:.4g} m^3 with w = 2; "
        f"free fit Gd(n0) = {summary['gd_n0_free_waviness']:.4g} m^3, "
        f"w = {summary['waviness']:.3g})"
    )
    for b in summary["bands"]:
        typer.echo(
            f"  {b['n_low']:.3g}-{b['n_high']:.3g} cycles/m: Gd(n0) = {b['gd_n0']:.4g} m^3, "
            f"class {b['class']}"
        )


@app.command()
def iri(
    path: Annotated[Path, typer.Argument(help="Profile: distance (m), elevation (m or mm).")],
    segment: Annotated[
        float | None, typer.Option("--segment", help="Segment length (m) for per-segment IRI.")
    ] = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    as_json: JsonOption = False,
) -> None:
    """International Roughness Index (Sayers 1986 / ASTM E1926), m/km."""
    from equiroad.workflows.roads import iri_file

    summary, warnings = iri_file(path, segment, _text(delimiter, decimal))
    for message in warnings:
        warn(message)
    if as_json:
        emit_json(summary)
        return
    typer.echo(f"{path}: IRI {summary['iri']:.4g} m/km")
    for s in summary["segments"]:
        typer.echo(f"  {s['start_m']:.6g}-{s['end_m']:.6g} m: {s['iri']:.4g} m/km")


@app.command()
def drive(
    path: Annotated[
        Path, typer.Argument(help="Profile: distance, elevation (CSV); or .crg or .rdf.")
    ],
    output: Annotated[
        Path,
        typer.Option(
            "-o", "--output", help=output_help("Excitation: time, excitation, excitation_rate.")
        ),
    ],
    lateral: Annotated[
        float | None, typer.Option("--lateral", help=".crg: the track's lateral position (m).")
    ] = None,
    track: Annotated[
        str | None, typer.Option("--track", help=".rdf: the left (default) or right track.")
    ] = None,
    speed: Annotated[float | None, typer.Option("--speed", help="Constant speed (m/s).")] = None,
    speed_file: Annotated[
        Path | None,
        typer.Option("--speed-file", help="A speed history: time and a speed column."),
    ] = None,
    fs: Annotated[float, typer.Option("--fs", help="Sample rate (Hz).")] = 1000.0,
    envelope: Annotated[
        float | None, typer.Option("--envelope", help="Tyre contact length (m).")
    ] = None,
    envelope_form: Annotated[
        str,
        typer.Option("--envelope-form", help="moving-average (default) or lowpass (its twin)."),
    ] = "moving-average",
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Drive a profile at a speed or a speed history: the time excitation with its rate."""
    from equiroad.workflows.roads import drive_file

    summary = drive_file(path, output, speed, speed_file, fs, envelope, envelope_form, force,
                         lateral, track, _text(delimiter, decimal))  # fmt: skip
    if as_json:
        emit_json(summary)
    else:
        typer.echo(
            f"wrote {output}: {summary['duration_s']:.6g} s at {fs:g} Hz over "
            f"{summary['distance_m']:.6g} m of {path}"
        )


def _text(delimiter: str | None, decimal: str | None) -> dict:
    """A text profile's reader options, as every command spells them."""
    options = csv_options(delimiter, decimal, None)
    del options["time_column"]  # a profile's columns are found by their names
    return options
