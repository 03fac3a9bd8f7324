"""``equiroad identify``: the car's parameters per unit sprung mass, from measurements."""

from __future__ import annotations

import types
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
    ReportOption,
    ResampleOption,
    TimeColumnOption,
    UnitsOption,
    command_app,
    csv_options,
    emit_json,
    target_columns,
)

__all__ = ["identify"]

app = command_app()


Measured = Annotated[Path, typer.Argument(help="Recording with the measured responses.")]
Output = Annotated[Path, typer.Option("-o", "--output", help="Model file to write (TOML, .toml).")]
Excitation = Annotated[
    Path | None,
    typer.Option("--excitation", help="The known excitation (time, excitation in m)."),
]
Target = Annotated[
    list[str] | None,
    typer.Option("--target", help="Response to use (repeatable) [every one the file has]."),
]
Column = Annotated[
    list[str] | None,
    typer.Option("--column", help="TARGET=COLUMN: a response's channel (repeatable).",
                 rich_help_panel=READING),
]  # fmt: skip
Prior = Annotated[
    Path | None,
    typer.Option("--prior", help="Model file for what the data cannot give [Golden Car]."),
]
SprungMass = Annotated[
    float | None, typer.Option("--sprung-mass", help="Sprung mass M (kg) for an SI model.")
]
Form = Annotated[
    str,
    typer.Option("--form", help="passive (the quarter car), black-box (a model from data: needs "
                 "--excitation) or auto: the quarter car, else a model from data [auto]."),
]  # fmt: skip
Band = Annotated[
    tuple[float, float] | None,
    typer.Option("--band", help="LO HI: the band (Hz) fitted and judged [each response's "
                 "coherent band, gamma^2 >= 0.5]."),
]  # fmt: skip
Holdout = Annotated[
    float | None,
    typer.Option("--holdout", help="Share of the record at its end held out of the fit and "
                 "predicted by the model (0 fits it all) [0.2, less for a short record]."),
]  # fmt: skip


@app.command()
def identify(
    measured: Measured,
    output: Output,
    excitation: Excitation = None,
    target: Target = None,
    column: Column = None,
    prior: Prior = None,
    sprung_mass: SprungMass = None,
    units: UnitsOption = None,
    resample: ResampleOption = None,
    form: Form = "auto",
    band: Band = None,
    holdout: Holdout = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    report: ReportOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Identify the quarter car (k1, k2, c, u, ct per unit sprung mass) from measurements."""
    job = types.SimpleNamespace(**locals())
    car, columns = _checked(job)
    result, summary = _identified(job, car, columns)
    if summary.get("form") == "black-box":
        _said_black_box(result, summary, output, report, as_json)
        return
    if report is not None:
        from equiroad.report.pages import identification_report, run_metadata

        inputs = [p for p in (measured, excitation, prior) if p is not None]
        meta = run_metadata("identify", {"targets": target, "sprung_mass_kg": sprung_mass},
                            {"identified": result.model}, inputs)  # fmt: skip
        summary["report"] = str(identification_report(result, report, meta))
    _warn_fit(result)
    if as_json:
        emit_json(summary)
        return
    _echo_fit(job, result, summary, car)


def _checked(job) -> tuple:
    """The outputs and the prior checked before the work: ``(whole car or None, columns)``."""
    from equiroad.cli.reconstruct_whole_car import whole_car
    from equiroad.errors import InputError
    from equiroad.io.atomic import check_output_path

    output = job.output
    check_output_path(output, overwrite=job.force, inputs=tuple(
        p for p in (job.measured, job.excitation, job.prior) if p is not None))  # fmt: skip
    if output.suffix.lower() != ".toml":
        raise InputError(f"-o {output}: a model file is TOML (.toml), not "
                         f"{output.suffix or 'a file without an extension'}")  # fmt: skip
    if job.report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(job.report, (output, job.measured))
    columns = target_columns(job.column)
    car = whole_car(job.prior)
    if car is not None and job.form == "black-box":
        raise InputError("--form black-box: a model from data is fitted to a corner's "
                         "responses; a whole car's prior is passive")  # fmt: skip
    if car is not None and columns:
        raise InputError("--column: a whole car's channels are named as simulate writes them")
    return car, columns


def _identified(job, car, columns) -> tuple:
    """The fit and its summary (exit 1, one line, where it fails)."""
    from equiroad.methods.identification.passive import IdentificationFailed
    from equiroad.workflows.identification import identify_to

    reading = csv_options(job.delimiter, job.decimal, job.time_column, job.file_format)
    try:
        if car is not None:
            from equiroad.workflows.identification import identify_vehicle_to

            return identify_vehicle_to(job.measured, job.output, job.excitation, car, job.prior,
                                       job.target, job.sprung_mass, job.units, job.resample,
                                       reading)  # fmt: skip
        from equiroad.cli.progress import progress_bar

        with progress_bar(title="identify") as update:
            return identify_to(
                job.measured, job.output, job.excitation, job.target, columns, job.prior,
                job.sprung_mass, job.units, job.resample, reading, job.holdout, job.band,
                lambda done, total: update("identify", done, total), job.form,
            )  # fmt: skip
    except IdentificationFailed as exc:
        typer.echo(f"equiroad: identify failed: {exc}", err=True)
        raise typer.Exit(1) from None


def _warn_fit(result) -> None:
    """A quarter car's conditioning, its held-out check's problems and a poor residual."""
    if not getattr(result, "conditioning", None):
        return
    from equiroad.cli.common import warn

    warn(f"identify: {result.conditioning_text()}")
    for problem in result.validation_problems():
        warn(f"identify: the model fitted to the record's start does not predict its "
             f"held-out end: {problem}; the model is written, check it")  # fmt: skip
    if result.residual_verdict == "poor":
        warn(f"identify: the residual is {100 * result.residual:.3g} % of the responses' "
             f"RMS (poor): the model is written; check a channel's unit or sign, or "
             f"whether the car is a passive quarter car")  # fmt: skip


def _echo_fit(job, result, summary: dict, car) -> None:
    """The parameters, the residual, the bands and the held-out check, a line each."""
    typer.echo(f"wrote {job.output} (from {', '.join(result.responses)})")
    keys = result.fitted if car is not None else ("k1", "k2", "c", "u", "ct", "sprung_mass")
    for key in keys:
        if key not in result.parameters:
            continue
        how = "fitted" if key in result.fitted else "assumed"
        error = f" ± {result.std_errors[key]:.3g}" if key in result.fitted else ""
        typer.echo(f"  {key:24s} {result.parameters[key]:.6g}{error} ({how})")
    verdict = getattr(result, "residual_verdict", None)
    said = f", {verdict}" if verdict else ""
    typer.echo(f"  residual {100 * result.residual:.3g} % of the responses' RMS{said}")
    bands = getattr(result, "bands", None) or {}
    if bands:
        how = "given" if job.band is not None else "coherent, gamma^2 >= 0.5"
        listed = ", ".join(f"{k} {lo:.3g}-{hi:.3g} Hz" for k, (lo, hi) in bands.items())
        typer.echo(f"  band ({how}): {listed}")
    validation = getattr(result, "validation", None) or {}
    for name, got in (validation.get("responses") or {}).items():
        error, corr = got["in_band_error_pct"], got["correlation"]
        typer.echo(f"  held out (last {validation['duration_s']:.4g} s): {name} in-band error "
                   f"{error:.3g} %, correlation {corr:.4f}")  # fmt: skip
    if "report" in summary:
        typer.echo(f"report: {summary['report']}")


def _said_black_box(fit, summary: dict, output: Path, report, as_json: bool) -> None:
    """What a model from data says: why, its order, its held-out error by order."""
    from equiroad.cli.common import warn
    from equiroad.methods.identification.passive import conditioning_text

    if summary.get("passive_failure"):
        warn(f"identify: a passive quarter car does not fit ({summary['passive_failure']}): "
             f"a model from data is written instead ([state_space], --form passive keeps "
             f"the quarter car)")  # fmt: skip
    warn(f"identify: {conditioning_text(summary['conditioning'])}")
    if report is not None:
        from equiroad.report.pages import black_box_report

        summary["report"] = str(black_box_report(fit, report))
    if as_json:
        emit_json(summary)
        return
    model = fit.model
    typer.echo(f"wrote {output} (a model from data, order {fit.order}, from "
               f"{', '.join(model.responses)}; valid in {model.band_hz[0]:g}-"
               f"{model.band_hz[1]:g} Hz)")  # fmt: skip
    for order, errors in fit.held_out.items():
        mark = " <- chosen" if order == fit.order else ""
        listed = ", ".join(f"{k} {v:.3g} %" for k, v in errors.items())
        typer.echo(f"  order {order}: held-out in-band error {listed}{mark}")
    if "report" in summary:
        typer.echo(f"report: {summary['report']}")
