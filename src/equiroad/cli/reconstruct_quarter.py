"""``equiroad reconstruct`` on quarter cars: each wheel's channel (or a set of targets)
reconstructed, checked, written, and said."""

from __future__ import annotations

from typing import Any

import typer

from equiroad.cli.common import emit_json, warn
from equiroad.cli.reconstruct_output import (
    axles_of,
    echo_summary,
    echo_written,
    profiles_of,
    report_failures,
    rpc_failed,
    write_profiles_of,
)

__all__ = ["run_quarter_car"]


def run_quarter_car(job: Any, conditioning: Any, more: dict) -> None:
    """Reconstruct the channels of ``job`` on quarter cars, as its flags ask.

    Parameters
    ----------
    job : types.SimpleNamespace
        The command's parameters (a job file's keys filled in).
    conditioning : Conditioning
        From the flags.
    more : dict
        A job file's method options that have no flag.
    """
    from equiroad.cli.progress import progress_bar
    from equiroad.errors import InputError
    from equiroad.io.model_file import load_model_uncertainty, load_models_or_default

    if job.wheelbase_prior:
        raise InputError("--wheelbase-prior: for a whole car (--model with [full_car] or "
                         "[half_car]) and --method kalman")  # fmt: skip
    models = load_models_or_default(job.model)
    uncertainty = load_model_uncertainty(job.model) if job.model is not None else None
    method, options, targets, target_columns, column = _method_and_options(job, models, more)
    speed_history = _check_outputs(job)
    chosen = None if not targets else {t: (target_columns or {}).get(t, t) for t in targets}
    reconstruction = _as_job(job, method, options, column, conditioning, chosen)
    with progress_bar() as update:
        result = reconstruction.run(
            job.measured, lambda done, total: update("reconstruct", done, total),
            refusal="--bad-samples refuse", models=models, model_uncertainty=uncertainty,
        )  # fmt: skip
    _warn_channels(job, result, uncertainty)
    allowed = job.allow_implausible or job.force
    if report_failures(result, allowed) and not allowed:
        raise typer.Exit(1)
    _write(job, result, speed_history)
    if any(rpc_failed(c.reconstruction) for c in result.channels):
        raise typer.Exit(1)


def _as_job(job: Any, method: str, options: dict, column: Any, conditioning: Any,
            targets: dict | None) -> Any:  # fmt: skip
    """The flags as one :class:`~equiroad.workflows.job.ReconstructionJob`: what a job
    file's ``[reconstruct]`` table and ``batch`` describe, run by the same code."""
    from equiroad.workflows.job import ReconstructionJob
    from equiroad.workflows.job_file import BatchSettings
    from equiroad.workflows.reconstruction import AUTO_VALIDATE

    recording = BatchSettings(
        method=method, columns=column, all=job.all_channels, units=job.units,
        resample_hz=job.resample, time_column=job.time_column, delimiter=job.delimiter,
        decimal=job.decimal, input_format=job.file_format, bad_samples=job.bad_samples,
        model=None if job.model is None else str(job.model), damage_slope=job.damage_slope,
        speed_channel=job.speed_channel, speed_m_s=job.speed, taper_s=job.taper,
        stream=job.stream,
    )  # fmt: skip
    held = job.validate_channels  # "auto": by the channels' names; None: none
    held_out = None if isinstance(held, str) and held == AUTO_VALIDATE else (held or {})
    return ReconstructionJob(recording, conditioning, options, held_out, targets)


def _method_and_options(job: Any, models: dict, more: dict) -> tuple:
    """The method (chosen by the flags where not named), its options, the targets and
    the columns."""
    from equiroad.cli.reconstruct_checks import (
        check_job_options,
        estimator_options,
        noise_flag,
        targets_from_flags,
        validate_from_flags,
    )
    from equiroad.errors import InputError
    from equiroad.methods.reconstruct import default_method

    targets, target_columns, column = targets_from_flags(job.target, job.column,
                                                         job.all_channels)  # fmt: skip
    job.validate_channels = validate_from_flags(job.validate, job.damage_slope)
    method = job.method
    if job.paper:
        if method not in (None, "vrpc"):
            raise InputError(f"--paper: is method vrpc, not {method!r}")
        method = "vrpc"
    elif method is None:
        vrpc_flags = (job.kp, job.ki, job.kd, job.loop, job.dt, job.gains)
        # gains (a tune result, --kp ...) are Virtual RPC's: they choose it
        method = "vrpc" if any(v is not None for v in vrpc_flags) else None
        method = method or default_method(models.get("default"), targets or ("accel_unsprung",))
    check_job_options(job.config, more, method)
    flags = {"kp": job.kp, "ki": job.ki, "kd": job.kd, "loop": job.loop, "dt": job.dt,
             "highpass_hz": job.highpass, "noise": noise_flag(job.noise), "form": job.form,
             "lowpass_hz": job.lowpass, "lowpass_form": job.lowpass_form}  # fmt: skip
    options = estimator_options(method, more | flags, job.gains)
    return method, options, targets, target_columns, column


def _check_outputs(job: Any) -> Any:
    """Every output's and speed's flags checked before the work (a bad one must cost
    nothing); the speed file's history read, or None."""
    from equiroad.errors import InputError
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of
    from equiroad.workflows.reconstruction import check_speed, check_taper, check_units

    check_units(job.units)
    format_of(job.output)
    check_output_path(job.output, overwrite=job.force, inputs=(job.measured,))
    check_speed(job.speed)
    speed_given = [f for f, v in (("--speed", job.speed), ("--speed-channel", job.speed_channel),
                                  ("--speed-file", job.speed_file)) if v is not None]  # fmt: skip
    if len(speed_given) > 1:
        raise InputError(f"{speed_given[1]}: give one speed, not {' and '.join(speed_given)}")
    if job.wheelbase is not None and job.profile_out is None:
        raise InputError("--wheelbase: checks the tracks of --profile-out; give it too")
    if job.speed_file is not None and job.profile_out is None:
        raise InputError("--speed-file: maps the result onto distance for --profile-out; "
                         "give it too (--speed alone sets the report's spatial PSD)")  # fmt: skip
    speed_history = None
    if job.profile_out is not None:
        if not speed_given:
            raise InputError("--profile-out: needs a speed (--speed, --speed-channel or "
                             "--speed-file)")  # fmt: skip
        from equiroad.workflows.profiles import PROFILE_SUFFIXES

        if job.profile_out.suffix.lower() not in PROFILE_SUFFIXES:
            raise InputError(f"--profile-out {job.profile_out}: a profile is written as "
                             f"{', '.join(PROFILE_SUFFIXES)}")  # fmt: skip
        check_output_path(job.profile_out, overwrite=job.force, inputs=(job.measured, job.output))
        if job.speed_file is not None:
            from equiroad.workflows.profiles import read_speed_file

            speed_history = read_speed_file(job.speed_file)
    check_taper(job.taper)
    if job.report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(job.report, (job.output, job.profile_out, job.measured))
    return speed_history


def _warn_channels(job: Any, result: Any, uncertainty: Any) -> None:
    """Each channel's notes (its bad samples among them: a refusal is the job's) and its
    band's parts."""
    for channel in result.channels:
        for line in channel.notes():
            warn(line)
        parts = channel.reconstruction.details.get("excitation_std_parts")
        if parts is not None:
            warn(f"{channel.name}: band (excitation_std, in the trusted band): the model's "
                 f"uncertainty {parts['model_median_m'] * 1e3:.3g} mm, the noise "
                 f"{parts['noise_median_m'] * 1e3:.3g} mm, the low band "
                 f"{parts['low_band_median_m'] * 1e3:.3g} mm (medians of one sigma)")  # fmt: skip
        elif job.model is not None and uncertainty is None:
            warn(f"{channel.name}: the model file gives no [uncertainty]: any band is the "
                 f"noise's only (identify writes one)")  # fmt: skip


def _write(job: Any, result: Any, speed_history: Any) -> None:
    """The excitation, the profiles over distance and the report written, then said."""
    from equiroad.workflows.reconstruction import write_reconstruction_report

    # the profiles before any file is written: a bad speed channel must leave nothing
    profiles = None if job.profile_out is None else profiles_of(
        result, job.speed, job.speed_file, speed_history, job.spacing, job.low_speed,
        job.speed_channel, job.deenvelope,
    )  # fmt: skip
    axles = None if profiles is None or job.wheelbase is None else axles_of(profiles, job.wheelbase)
    result.save(job.output, overwrite=job.force, taper_s=job.taper)
    summary: dict[str, Any] = {"output": str(job.output)} | result.summary()
    if profiles is not None:
        summary["profile"] = write_profiles_of(profiles, job.profile_out, job.low_speed,
                                               job.force, (job.measured, job.output),
                                               job.track_width)  # fmt: skip
        if axles is not None:
            summary["profile"]["axles"] = axles
    if job.report is not None:
        settings = {"units": job.units, "resample_hz": job.resample}
        index = write_reconstruction_report(result, job.report, settings, job.model, job.speed)
        summary["report"] = str(index)
    if job.as_json:
        emit_json(summary)
        return
    echo_summary(summary, job.damage_slope)
    echo_written(summary)
