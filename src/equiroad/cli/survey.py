"""``equiroad survey``: a drive to its road per segment: IRI, ISO 8608 class, speed."""

from __future__ import annotations

import types
from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    READING,
    BadSamplesOption,
    DecimalOption,
    DelimiterOption,
    ForceOption,
    FormatOption,
    JsonOption,
    KeepMeanOption,
    LowBandOption,
    ModelOption,
    RecordOption,
    ReportOption,
    ResampleOption,
    TimeColumnOption,
    UnitsOption,
    check_bad_samples,
    command_app,
    conditioning_from_flags,
    csv_options,
    emit_json,
    refuse_bad_samples,
    warn,
)

__all__ = ["survey"]

app = command_app()

JobFile = Annotated[
    Path | None,
    typer.Option("--config", help="A job file (TOML): its [survey] table, the keys of a batch "
                                  "config's [reconstruct] that a survey takes and the survey's "
                                  "own; a flag given wins over its key."),
]  # fmt: skip


@app.command()
def survey(
    ctx: typer.Context,
    measured: Annotated[Path, typer.Argument(help="Recording of the drive, any readable format.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Segment table: .csv (or .json).")],
    speed_channel: Annotated[
        str | None,
        typer.Option("--speed-channel", help="Speed channel (m/s, km/h or mph by its unit)."),
    ] = None,
    speed: Annotated[float | None, typer.Option("--speed", help="Constant speed (m/s).")] = None,
    speed_file: Annotated[
        Path | None, typer.Option("--speed-file", help="A file of time and speed.")
    ] = None,
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="Wheel acceleration channel (repeatable) [accel_unsprung].",
            rich_help_panel=READING,
        ),
    ] = None,
    all_channels: Annotated[
        bool, typer.Option("--all", help="Every channel but the speed and GPS ones.")
    ] = False,
    model: ModelOption = None,
    method: Annotated[str | None, typer.Option("--method", help="Estimator [the default].")] = None,
    segment: Annotated[float, typer.Option("--segment", help="Segment length (m).")] = 100.0,
    spacing: Annotated[float, typer.Option("--spacing", help="Profile spacing (m).")] = 0.05,
    low_speed: Annotated[
        float, typer.Option("--low-speed", help="Below this speed (m/s) no profile.")
    ] = 1.0,
    deenvelope: Annotated[
        float | None,
        typer.Option(
            "--deenvelope", help="Invert a moving-average tyre envelope of this length (m) first."
        ),
    ] = None,
    lat: Annotated[str | None, typer.Option("--lat", help="GPS latitude channel (°).")] = None,
    lon: Annotated[str | None, typer.Option("--lon", help="GPS longitude channel (°).")] = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    units: UnitsOption = None,
    resample: ResampleOption = None,
    bad_samples: BadSamplesOption = "warn",
    record: RecordOption = None,
    keep_mean: KeepMeanOption = False,
    low_band: LowBandOption = None,
    report: ReportOption = None,
    config: JobFile = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Survey a drive: IRI, ISO 8608 class and speed per segment along the route."""
    given = {k: v for k, v in locals().items() if k != "ctx"}
    if config is not None:
        from equiroad.cli.survey_job import flags_from_job

        given = flags_from_job(ctx, config, given)
    job = types.SimpleNamespace(**given)
    result, models = _surveyed(job)
    _warn(job, result)
    from equiroad.workflows.survey import write_segments

    write_segments(job.output, result, overwrite=job.force, inputs=(job.measured,))
    summary = {"output": str(job.output)} | result.summary()
    if job.report is not None:
        from equiroad.report.pages import run_metadata, survey_report

        shown = {"segment_m": job.segment, "spacing_m": job.spacing,
                 "speed_channel": job.speed_channel, "method": job.method}  # fmt: skip
        meta = run_metadata("survey", shown, models, [job.measured])
        summary["report"] = str(survey_report(result, job.report, meta))
    if job.as_json:
        emit_json(summary)
        return
    _echo(job, result, summary)


def _surveyed(job) -> tuple:
    """The flags checked before the work, then the survey run: ``(result, models)``."""
    from equiroad.cli.progress import progress_bar
    from equiroad.errors import InputError
    from equiroad.io.atomic import check_output_path
    from equiroad.io.model_file import load_models_or_default
    from equiroad.workflows.reconstruction import check_units
    from equiroad.workflows.survey import survey as run_survey

    check_units(job.units)
    check_bad_samples(job.bad_samples)
    conditioning = conditioning_from_flags(job.record, job.keep_mean, job.low_band, False)
    models = load_models_or_default(job.model)
    output = job.output
    if output.suffix.lower() not in (".csv", ".json"):
        raise InputError(f"-o {output}: the segment table is written as .csv or .json, not "
                         f"{output.suffix or 'a file without an extension'}")  # fmt: skip
    check_output_path(output, overwrite=job.force, inputs=(job.measured,))
    if job.report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(job.report, (output, job.measured))
    with progress_bar() as update:
        result = run_survey(
            job.measured, speed=job.speed, speed_channel=job.speed_channel,
            speed_file=job.speed_file, column=job.column, all_channels=job.all_channels,
            models=models, method=job.method, segment_m=job.segment, spacing_m=job.spacing,
            low_speed_m_s=job.low_speed, deenvelope_m=job.deenvelope, latitude=job.lat,
            longitude=job.lon, conditioning=conditioning,
            progress=lambda done, total: update("reconstruct", done, total),
            read_options=csv_options(job.delimiter, job.decimal, job.time_column),
            units=job.units, resample_hz=job.resample, file_format=job.file_format,
        )  # fmt: skip
    return result, models


def _warn(job, result) -> None:
    """The profile's notes and standstills, the bad samples (refused or warned of) and
    the profiles that are no road's."""
    for note in result.profile.notes:
        warn(note)
    for stop in result.profile.standstills:
        warn(f"below {job.low_speed:g} m/s from {stop.start_s:.4g} to {stop.end_s:.4g} s "
             f"({stop.start_m:.6g}-{stop.end_m:.6g} m): no profile there, "
             f"{stop.treatment()}")  # fmt: skip
    flagged = [line for surveyed in result.channels for line in surveyed.bad_samples]
    refuse_bad_samples(flagged, job.bad_samples)
    for line in flagged:
        warn(line)
    for surveyed in result.channels:
        for problem in surveyed.profile.problems:
            warn(f"the profile is no road's: {problem}")


def _echo(job, result, summary: dict) -> None:
    """The route's length and IRI, then a line per segment."""
    typer.echo(f"{job.measured}: {summary['length_m']:.6g} m, IRI {result.total_iri:.3g} m/km "
               f"({result.channel}, {result.reconstruction.method}); wrote "
               f"{job.output}")  # fmt: skip
    several = len(result.channels) > 1
    for row in (r | {"channel": c.channel} for c in result.channels for r in c.segments):
        speed_text = "-" if row["speed_m_s"] is None else f"{row['speed_m_s']:.3g} m/s"
        prefix = f"{row['channel']}: " if several else ""
        typer.echo(f"  {prefix}{row['start_m']:8.6g}-{row['end_m']:<8.6g} m  IRI {row['iri']:6.3g} "
                   f"m/km  class {row['iso_class'] or '-'}  {speed_text}"
                   f"{'  (stop)' if row['standstill'] else ''}")  # fmt: skip
    if "report" in summary:
        typer.echo(f"report: {summary['report']}")
