"""``equiroad compare``: every estimator beside the Wiener bound."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    READING,
    DecimalOption,
    DelimiterOption,
    FormatOption,
    JsonOption,
    ModelOption,
    ReportOption,
    ResampleOption,
    TimeColumnOption,
    UnitsOption,
    command_app,
    csv_options,
    emit_json,
    target_columns,
)

__all__ = [
    "compare",
]

app = command_app()


@app.command()
def compare(
    as_json: JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", help="Folder for compare.json.")] = None,
    model: ModelOption = None,
    report: ReportOption = None,
    frf: Annotated[
        Path | None,
        typer.Option(
            "--frf",
            help="A calibration record: its measured frequency responses "
            "beside the passive fit, a model from data and --model (with "
            "--excitation).",
        ),
    ] = None,
    excitation: Annotated[
        Path | None, typer.Option("--excitation", help="--frf's known excitation (m).")
    ] = None,
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="--frf: TARGET=COLUMN, a response's channel (repeatable).",
            rich_help_panel=READING,
        ),
    ] = None,
    units: UnitsOption = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    resample: ResampleOption = None,
) -> None:
    """Every estimator on the paper's suite and on noisy ISO roads, beside the Wiener
    bound; or, with --frf, models against a measured frequency response."""
    reading = {"--column": column, "--units": units, "--format": file_format,
               "--delimiter": delimiter, "--decimal": decimal, "--time-column": time_column,
               "--resample": resample}  # fmt: skip
    if frf is not None or excitation is not None:
        _compare_frfs(frf, excitation, model, report, as_json, reading)
        return
    given = [flag for flag, value in reading.items() if value is not None]
    if given:
        from equiroad.errors import InputError

        raise InputError(f"{given[0]}: is --frf's (the calibration record's reader)")
    from equiroad.cli.progress import progress_bar
    from equiroad.io.model_file import load_model_or_default
    from equiroad.workflows.studies import compare_to

    vehicle = load_model_or_default(model)
    with progress_bar(title="compare") as update:
        result = compare_to(vehicle, out, report, model, progress=update)
    if as_json:
        emit_json(result)
        return
    _print_tables(result)
    if "report" in result:
        typer.echo(f"report: {result['report']}")


def _print_tables(result: dict) -> None:
    """The estimators' table, each target against its bound, and the whole car's."""
    from rich.console import Console
    from rich.table import Table

    rows = result["estimators"]
    table = Table(title=f"Estimators compared (Wiener bound {result['wiener_bound_mm']:.4g} mm)")
    table.add_column("case")
    for r in rows:
        table.add_column(r["method"], justify="right")
    for case in rows[0]["cases"]:
        table.add_row(case, *(f"{r['cases'][case]:.4g}" for r in rows))
    for case in rows[0]["wall_s"]:
        table.add_row(f"wall s: {case}", *(f"{r['wall_s'][case]:.3g}" for r in rows))
    Console(width=140).print(table)
    if result.get("targets"):
        by_target = Table(title="Each target against its own Wiener bound (class C, 20 m/s, "
                          "120 s at 1 kHz, 1 % noise each, in its useful band)")  # fmt: skip
        for name in ("targets", "useful band (Hz)", "bound (mm)", "kalman (mm)", "/ bound",
                     "inverse (mm)", "/ bound"):  # fmt: skip
            by_target.add_column(name, justify="left" if name == "targets" else "right")
        for r in result["targets"]:
            low, high = r["useful_band_hz"]
            by_target.add_row(
                " + ".join(r["targets"]), f"{low:.3g}-{high:.3g}", f"{r['wiener_bound_mm']:.4g}",
                f"{r['kalman_mm']:.4g}", f"{r['kalman_over_bound']:.3g}",
                f"{r['inverse_mm']:.4g}", f"{r['inverse_over_bound']:.3g}",
            )  # fmt: skip
        Console(width=140).print(by_target)
    if result.get("whole_car"):
        from equiroad.studies.whole_car import whole_car_tables

        for title, header, body in whole_car_tables(result["whole_car"]):
            car_table = Table(title=title)
            for k, name in enumerate(header):
                car_table.add_column(name, justify="left" if k == 0 else "right")
            for row in body:
                car_table.add_row(*row)
            Console(width=140).print(car_table)


def _compare_frfs(frf, excitation, model, report, as_json, reading) -> None:
    """``compare --frf``: the table of each model's error against the measured response."""
    from equiroad.errors import InputError
    from equiroad.workflows.frf_comparison import compare_frfs_to

    if frf is None or excitation is None:
        raise InputError("--frf and --excitation: give both (the record and its known "
                         "excitation)")  # fmt: skip
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report, (frf, excitation, model))
    options = csv_options(reading["--delimiter"], reading["--decimal"], reading["--time-column"],
                          reading["--format"])  # fmt: skip
    result = compare_frfs_to(frf, excitation, model, report, reading["--units"],
                             reading["--resample"], options,
                             columns=target_columns(reading["--column"]))  # fmt: skip
    if as_json:
        emit_json(result)
        return
    for label, why in result["not_fitted"].items():
        typer.echo(f"{label}: not fitted: {why}", err=True)
    for name, got in result["responses"].items():
        low, high = got["band_hz"]
        typer.echo(f"{name} ({low:.3g}-{high:.3g} Hz, coherent):")
        for label, v in got["models"].items():
            mark = "  <- best" if result["best"].get(name) == label else ""
            typer.echo(f"  {label}: {v['relative_error_pct']:.3g} % relative error, largest "
                       f"{v['max_error_db']:.3g} dB{mark}")  # fmt: skip
    if "report" in result:
        typer.echo(f"report: {result['report']}")
