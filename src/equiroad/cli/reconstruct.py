"""``equiroad reconstruct``: measured accelerations in, the excitation out.

The command reads its flags (or a ``--config`` job file's ``[reconstruct]`` table, the
same keys as a batch config's, a flag given winning over its key) into one set of
parameters, and runs them on a whole car (:mod:`equiroad.cli.reconstruct_whole_car`) or
on quarter cars (:mod:`equiroad.cli.reconstruct_quarter`)."""

from __future__ import annotations

import types
from pathlib import Path
from typing import Annotated, Any

import typer

from equiroad.cli.common import (
    METHOD,
    AllowImplausibleOption,
    BadSamplesOption,
    DecimalOption,
    DelimiterOption,
    DtOption,
    ForceOption,
    FormatOption,
    GainsOption,
    JsonOption,
    KdOption,
    KeepMeanOption,
    KiOption,
    KpOption,
    LoopOption,
    LowBandOption,
    ModelOption,
    PaperOption,
    RecordOption,
    ReportOption,
    ResampleOption,
    SpeedOption,
    TimeColumnOption,
    UnitsOption,
    check_bad_samples,
    command_app,
    conditioning_from_flags,
)
from equiroad.cli.reconstruct_checks import estimator_options
from equiroad.cli.reconstruct_flags import (
    AllChannels,
    Column,
    Config,
    DamageSlope,
    Deenvelope,
    Form,
    Highpass,
    Lowpass,
    LowpassForm,
    LowSpeed,
    Noise,
    Output,
    ProfileOut,
    Spacing,
    SpeedChannel,
    SpeedFile,
    Stream,
    Taper,
    Target,
    TrackWidth,
    Validate,
    Wheelbase,
    WheelbasePrior,
)
from equiroad.cli.reconstruct_whole_car import whole_car as _whole_car

__all__ = [
    "estimator_options",
    "reconstruct",
]

app = command_app()


def _method_help() -> str:
    # the built-ins' summaries without importing them (each with its kernels and scipy
    # took 2 s of every reconstruct's start)
    from equiroad.methods.registry import BUILTIN_SUMMARIES

    names = "; ".join(f"{name}: {summary}" for name, summary in BUILTIN_SUMMARIES.items())
    return (
        f"Estimator ('equiroad methods' lists their options) [inverse for a linear model, "
        f"vrpc for any other]: {names}."
    )


MethodFlag = Annotated[str | None, typer.Option("--method", help=_method_help(),
                                                rich_help_panel=METHOD)]  # fmt: skip


@app.command()
def reconstruct(
    ctx: typer.Context,
    measured: Annotated[Path, typer.Argument(help="Recording, any readable format.")],
    *,
    column: Column = None,
    all_channels: AllChannels = False,
    units: UnitsOption = None,
    resample: ResampleOption = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    bad_samples: BadSamplesOption = "warn",
    target: Target = None,
    validate: Validate = None,
    damage_slope: DamageSlope = 5.0,
    model: ModelOption = None,
    config: Config = None,
    method: MethodFlag = None,
    paper: PaperOption = False,
    highpass: Highpass = None,
    kp: KpOption = None,
    ki: KiOption = None,
    kd: KdOption = None,
    gains: GainsOption = None,
    loop: LoopOption = None,
    dt: DtOption = None,
    form: Form = None,
    lowpass: Lowpass = None,
    lowpass_form: LowpassForm = None,
    noise: Noise = None,
    wheelbase_prior: WheelbasePrior = False,
    record: RecordOption = None,
    keep_mean: KeepMeanOption = False,
    low_band: LowBandOption = None,
    stream: Stream = None,
    speed: SpeedOption = None,
    speed_channel: SpeedChannel = None,
    speed_file: SpeedFile = None,
    profile_out: ProfileOut = None,
    spacing: Spacing = 0.05,
    deenvelope: Deenvelope = None,
    wheelbase: Wheelbase = None,
    track_width: TrackWidth = 1.5,
    low_speed: LowSpeed = 1.0,
    output: Output,
    taper: Taper = None,
    report: ReportOption = None,
    allow_implausible: AllowImplausibleOption = False,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct the excitation from wheel accelerations, or other responses (--target)."""
    flags: dict[str, Any] = {k: v for k, v in locals().items() if k != "ctx"}
    more: dict[str, Any] = {}
    if config is not None:  # a job file's keys where no flag was given
        from equiroad.cli.reconstruct_checks import from_job_file

        flags, more = from_job_file(ctx, config, flags)
    job = types.SimpleNamespace(**flags)
    check_bad_samples(job.bad_samples)
    conditioning = conditioning_from_flags(job.record, job.keep_mean, job.low_band, job.paper)
    car = _whole_car(job.model)
    if car is not None:  # a [half_car] or [full_car]: every corner together
        from equiroad.cli.reconstruct_whole_car import run_whole_car

        run_whole_car(job, car, conditioning, more)
        return
    from equiroad.cli.reconstruct_quarter import run_quarter_car

    run_quarter_car(job, conditioning, more)
