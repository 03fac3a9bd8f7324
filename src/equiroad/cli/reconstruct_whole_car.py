"""``equiroad reconstruct`` on a half or full car: every corner together, the roads
written together (a four-poster's drive)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from equiroad.cli.common import emit_json, refuse_bad_samples, warn
from equiroad.cli.reconstruct_output import axles_of, echo_axles, echo_written, write_profiles_of

__all__ = [
    "run_whole_car",
    "whole_car",
]


def run_whole_car(job: Any, car: Any, conditioning: Any, more: dict) -> None:
    """Reconstruct every corner of ``car`` as the flags of ``job`` ask.

    Parameters
    ----------
    job : types.SimpleNamespace
        The command's parameters (a job file's keys filled in).
    car : HalfCar or FullCar
        The model file's car.
    conditioning : Conditioning
        From the flags.
    more : dict
        A job file's method options that have no flag.
    """
    from equiroad.cli.common import csv_options
    from equiroad.cli.reconstruct_checks import check_job_options, noise_flag
    from equiroad.errors import InputError
    from equiroad.workflows.reconstruction import check_speed

    given = {"--column": job.column, "--resample": job.resample, "--highpass": job.highpass,
             "--paper": job.paper or None, "--lowpass": job.lowpass, "--taper": job.taper,
             "--speed-channel": job.speed_channel, "--stream": job.stream}  # fmt: skip
    unused = [flag for flag, value in given.items() if value not in (None, [], False)]
    if unused:
        raise InputError(f"{unused[0]}: not for a whole car yet (its corners are "
                         f"reconstructed together)")  # fmt: skip
    loop_flags = {"kp": job.kp, "ki": job.ki, "kd": job.kd, "dt": job.dt, "loop": job.loop}
    loop_given = {k: v for k, v in loop_flags.items() if v is not None}
    if job.gains is not None:  # a tune result, a set per wheel or one for all
        from equiroad.io.gains_file import load_corner_gains

        loop_given = load_corner_gains(job.gains, car.corner_names) | loop_given
    noise_given = noise_flag(job.noise)
    method = job.method
    if method is None:  # a method's own settings choose it, as for a quarter car
        method = ("vrpc" if loop_given else
                  "kalman" if noise_given is not None or job.target else "inverse")  # fmt: skip
    if method not in ("inverse", "vrpc", "kalman", "rpc"):
        raise InputError(f"--method {method}: a whole car is reconstructed by inverse, "
                         f"vrpc, kalman or rpc")  # fmt: skip
    if method != "vrpc" and loop_given:
        flag = "--gains" if job.gains is not None else f"--{next(iter(loop_given))}"
        raise InputError(f"{flag}: Virtual RPC's (--method vrpc)")
    if method != "kalman" and noise_given is not None:
        raise InputError("--noise: the whole car's Kalman smoother's (--method kalman)")
    if job.form is not None and method != "inverse":
        raise InputError(f"--form: the inverse's (causal or spectral), not {method}'s")
    check_job_options(job.config, more, method)
    check_speed(job.speed)
    if job.wheelbase_prior and (method != "kalman" or job.speed is None):
        raise InputError("--wheelbase-prior: the whole car's Kalman smoother's "
                         "(--method kalman), at a known --speed")  # fmt: skip
    prior = job.speed if job.wheelbase_prior else None
    kalman_given = {k: v for k, v in (("noise", noise_given), ("speed_m_s", prior))
                    if v is not None and method == "kalman"}  # fmt: skip
    profile = _whole_car_profile_flags(job.profile_out, job.speed, job.speed_file, job.wheelbase,
                                       job.spacing, job.low_speed, job.deenvelope,
                                       job.track_width, job.force,
                                       (job.measured, job.output))  # fmt: skip
    if job.report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(job.report, (job.output, job.measured, job.profile_out))
    reading = csv_options(job.delimiter, job.decimal, job.time_column)
    options = (more | loop_given | kalman_given
               | ({"form": job.form} if job.form is not None else {}))  # fmt: skip
    _whole_car_reconstruction(job.measured, job.output, car, job.file_format, job.units,
                              conditioning, reading, job.force, job.as_json, method, options,
                              tuple(job.target) if job.target else None,
                              tuple(job.validate) if job.validate else None, job.report,
                              job.model, job.speed, profile, job.bad_samples)  # fmt: skip


def whole_car(model: Path | None) -> Any:
    """The half or full car of a model file, or None (a quarter car, or no file)."""
    if model is None:
        return None
    from equiroad.io.model_file import load_vehicle
    from equiroad.models.vehicle import FullCar, HalfCar

    vehicle = load_vehicle(model)
    return vehicle if isinstance(vehicle, (HalfCar, FullCar)) else None


def _whole_car_profile_flags(profile_out, speed, speed_file, wheelbase, spacing, low_speed,
                             deenvelope, track_width, force, inputs) -> dict | None:  # fmt: skip
    """--profile-out for a whole car, checked before the work (None without it): its
    speed is --speed or --speed-file (a speed channel is read for a quarter car only)."""
    from equiroad.errors import InputError
    from equiroad.io.atomic import check_output_path

    if profile_out is None:
        for flag, value in (("--wheelbase", wheelbase), ("--speed-file", speed_file)):
            if value is not None:
                raise InputError(f"{flag}: is --profile-out's; give it too")
        return None
    if (speed is None) == (speed_file is None):
        raise InputError("--profile-out: a whole car's needs one speed: --speed or "
                         "--speed-file (--speed-channel is a quarter car's yet)")  # fmt: skip
    from equiroad.workflows.profiles import PROFILE_SUFFIXES, read_speed_file

    if profile_out.suffix.lower() not in PROFILE_SUFFIXES:
        raise InputError(f"--profile-out {profile_out}: a profile is written as "
                         f"{', '.join(PROFILE_SUFFIXES)}")  # fmt: skip
    check_output_path(profile_out, overwrite=force, inputs=inputs)
    history = None if speed_file is None else read_speed_file(speed_file)
    return {"path": profile_out, "speed": speed, "speed_file": speed_file, "history": history,
            "wheelbase": wheelbase, "spacing": spacing, "low_speed": low_speed,
            "deenvelope": deenvelope, "track_width": track_width}  # fmt: skip


def _whole_car_reconstruction(measured, output, car, file_format, units, conditioning,
                              read_options, force, as_json, method, options, targets,
                              validate, report, model_file, speed,
                              profile=None, bad_samples="warn") -> None:  # fmt: skip
    """Every corner of a whole car, the roads written together (a four-poster's drive)."""
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of
    from equiroad.workflows.reconstruction import check_units
    from equiroad.workflows.vehicle_reconstruction import reconstruct_vehicle_recording

    check_units(units)
    format_of(output)
    check_output_path(output, overwrite=force, inputs=(measured,))
    if validate:
        validate = tuple(name.partition("=")[0].strip() for name in validate)
    from equiroad.io.model_file import load_vehicle_uncertainty

    uncertainty = load_vehicle_uncertainty(model_file)
    result = reconstruct_vehicle_recording(measured, car, file_format, units, conditioning,
                                           read_options, method, targets, validate,
                                           uncertainty, **options)  # fmt: skip
    refuse_bad_samples(result.bad_samples, bad_samples)
    for line in result.bad_samples:
        warn(line)
    profiles = axles = None
    if profile is not None:  # before any file is written: a bad speed leaves nothing
        if profile["history"] is not None:
            t, v = profile["history"]
            track: Any = (t - result.time[0], v)
            name = f"--speed-file {profile['speed_file']}"
        else:
            track, name = profile["speed"], "--speed"
        profiles = result.profiles(track, profile["spacing"], profile["low_speed"], name,
                                   profile["deenvelope"])  # fmt: skip
        if profile["wheelbase"] is not None:
            axles = axles_of(profiles, profile["wheelbase"])
    result.save(output, overwrite=force)
    summary: dict[str, Any] = {"output": str(output)} | result.summary()
    if profiles is not None and profile is not None:
        summary["profile"] = write_profiles_of(profiles, profile["path"], profile["low_speed"],
                                             force, (measured, output),
                                             profile["track_width"])  # fmt: skip
        if axles is not None:
            summary["profile"]["axles"] = axles
    if report is not None:
        from equiroad.workflows.vehicle_reconstruction import write_vehicle_report

        summary["report"] = str(write_vehicle_report(result, report, options, model_file, speed))
    if as_json:
        emit_json(summary)
        return
    from equiroad.methods.verdict import headline

    typer.echo(f"car: {headline(summary['evidence'])}")
    if "report" in summary:
        typer.echo(f"report: {summary['report']}")
    if "message" in summary["parameters"]:  # an iteration's outcome (rpc)
        typer.echo(f"rpc: {summary['parameters']['message']}")
    for entry in summary["channels"]:
        line = f"{entry['channel']}: excitation RMS {entry['rms_excitation_m'] * 1e3:.4g} mm"
        if "band_median_m" in entry:
            band = entry["trusted_band_hz"]
            where = "nowhere" if band is None else f"{band[0]:.3g}-{band[1]:.3g} Hz"
            line += (f", band +-{entry['band_median_m'] * 1e3:.3g} mm (one sigma, median; "
                     f"trusted {where})")  # fmt: skip
        typer.echo(line)
    typer.echo(f"band: {summary['band']}")
    if "profile" in summary:
        echo_axles(summary)
    echo_written(summary)
    for entry in summary["responses"]:
        pct = entry["resimulated_error_pct"]
        typer.echo(f"{entry['response']} ({entry['role']}): re-simulated error "
                   f"{'n/a' if pct is None else f'{pct:.3g} %'} of measured RMS "
                   f"{entry['rms_measured']:.4g} {entry['unit']}")  # fmt: skip
