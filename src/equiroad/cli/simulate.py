"""``equiroad simulate``: excitation in, responses out."""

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
    ModelOption,
    ResampleOption,
    TimeColumnOption,
    UnitsOption,
    command_app,
    csv_options,
    emit_json,
    output_help,
    single_column,
)

__all__ = [
    "simulate",
]

app = command_app()


@app.command()
def simulate(
    excitation: Annotated[
        Path, typer.Argument(help="Excitation: csv (time, excitation in m) or any recording.")
    ],
    output: Annotated[Path, typer.Option("-o", "--output", help=output_help("Responses file."))],
    model: ModelOption = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    resample: ResampleOption = None,
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="The excitation's channel [excitation] (a quarter car).",
            rich_help_panel=READING,
        ),
    ] = None,
    units: UnitsOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Simulate the vehicle: excitation in, wheel/body responses out.

    An optional column (channel) excitation_rate (m/s) gives h' for the tyre damper;
    without it h' is estimated by central differences. Channel units m or mm (m/s or
    mm/s for the rate) are converted; none is taken as SI. A [half_car] or [full_car]
    model reads a road per corner (excitation_FL, ... or excitation_F, excitation_R).
    """
    from equiroad.io.model_file import load_vehicle_or_default
    from equiroad.workflows.simulation import simulate_file

    reading = csv_options(delimiter, decimal, time_column) | {"resample_hz": resample}
    summary = simulate_file(excitation, output, load_vehicle_or_default(model), file_format,
                            force, reading, single_column(column, "excitation"),
                            units)  # fmt: skip
    if as_json:
        emit_json(summary)
    else:
        typer.echo(f"wrote {output} ({summary['samples']} samples at {summary['fs']:g} Hz)")
