"""``equiroad reconstruct``: measured accelerations in, the excitation out."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from equiroad.cli.common import (
    READING,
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
    csv_options,
    emit_json,
    output_help,
    refuse_bad_samples,
    warn,
)

__all__ = [
    "estimator_options",
    "reconstruct",
]

app = command_app()

#: vrpc's options as flags (``--gains`` sets kp, ki, kd and the loop).
_VRPC_FLAGS = ("kp", "ki", "kd", "loop", "dt")


def _method_help() -> str:
    # the built-ins' summaries without importing them (each with its kernels and scipy
    # took 2 s of every reconstruct's start)
    from equiroad.methods.registry import BUILTIN_SUMMARIES

    names = "; ".join(f"{name}: {summary}" for name, summary in BUILTIN_SUMMARIES.items())
    return (
        f"Estimator ('equiroad methods' lists their options) [inverse for a linear model, "
        f"vrpc for any other]: {names}."
    )


def estimator_options(method: str, given: dict[str, Any], gains: Path | None) -> dict[str, Any]:
    """The options for ``method`` from the flags given (None = not given).

    Raises
    ------
    InputError
        For a flag that does not apply to the method, naming the flag and the method's
        flags.
    """
    from equiroad.cli.errors import FLAGS
    from equiroad.errors import InputError
    from equiroad.methods.registry import estimator

    spec = estimator(method)
    valid = spec.option_names()
    chosen = {k: v for k, v in given.items() if v is not None}
    if gains is not None:
        chosen["gains"] = gains
    for name in chosen:
        if name not in valid and not (name == "gains" and "kp" in valid):
            flags = ", ".join(FLAGS.get(v, v) for v in valid if v in FLAGS) or "none"
            flag = FLAGS.get(name, f"--{name}")
            raise InputError(f"{flag}: does not apply to method {spec.name!r} (its flags: {flags})")
    if "kp" in valid:
        from equiroad.io.gains_file import resolve_gains

        chosen |= resolve_gains(chosen.pop("gains", None), *(chosen.get(k) for k in _VRPC_FLAGS))
    return chosen


@app.command()
def reconstruct(
    measured: Annotated[Path, typer.Argument(help="Recording, any readable format.")],
    output: Annotated[
        Path,
        typer.Option(
            "-o",
            "--output",
            help=output_help("Output file (.rsp/.drv: a rig drive file of the excitation)."),
        ),
    ],
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="Acceleration channel (repeatable) [accel_unsprung], or a pattern (FL_*); with "
            "--target, TARGET=COLUMN names a target's channel.",
            rich_help_panel=READING,
        ),
    ] = None,
    validate: Annotated[
        list[str] | None,
        typer.Option(
            "--validate",
            help="Held-out check: a measured response that is not a target (accel_sprung, "
            "suspension_deflection, tyre_force, accel_unsprung), or NAME=COLUMN; repeatable. "
            "By default every channel named as a response is checked; 'none' checks none.",
        ),
    ] = None,
    damage_slope: Annotated[
        float,
        typer.Option("--damage-slope", help="Basquin slope of --validate's pseudo-damage ratio."),
    ] = 5.0,
    target: Annotated[
        list[str] | None,
        typer.Option(
            "--target",
            help="Measured response to reconstruct from (repeatable, together): "
            "accel_unsprung, accel_sprung, suspension_deflection (m), tyre_force (N) "
            "[accel_unsprung; another chooses kalman].",
        ),
    ] = None,
    all_channels: Annotated[bool, typer.Option("--all", help="Reconstruct every channel.")] = False,
    units: UnitsOption = None,
    resample: ResampleOption = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    model: ModelOption = None,
    kp: KpOption = None,
    ki: KiOption = None,
    kd: KdOption = None,
    gains: GainsOption = None,
    loop: LoopOption = None,
    highpass: Annotated[
        float | None,
        typer.Option(
            "--highpass",
            help="A method's own low-frequency filter, Hz [vrpc off; inverse --form spectral "
            "and rpc 0.3; kalman none]; the low band of every method is --low-band.",
        ),
    ] = None,
    method: Annotated[str | None, typer.Option("--method", help=_method_help())] = None,
    record: RecordOption = None,
    keep_mean: KeepMeanOption = False,
    low_band: LowBandOption = None,
    paper: PaperOption = False,
    lowpass: Annotated[
        float | None,
        typer.Option("--lowpass", help="inverse: low-pass of the estimate for noisy data, Hz."),
    ] = None,
    lowpass_form: Annotated[
        str | None,
        typer.Option("--lowpass-form", help="inverse: zero-phase (default) or causal low-pass."),
    ] = None,
    taper: Annotated[
        float | None,
        typer.Option(
            "--taper",
            help="Fade the written excitation in and out over this many seconds (half "
            "cosine), for a rig drive file; the reported figures are of the estimate.",
        ),
    ] = None,
    allow_implausible: AllowImplausibleOption = False,
    noise: Annotated[
        str | None,
        typer.Option(
            "--noise",
            help="kalman, inverse, rpc: noise RMS in the target's unit or share like 3% "
            "[estimated]; with several targets one for all, or TARGET=VALUE (comma-separated).",
        ),
    ] = None,
    dt: DtOption = None,
    form: Annotated[
        str | None,
        typer.Option("--form", help="inverse: causal (one pass in time, default) or spectral."),
    ] = None,
    report: ReportOption = None,
    speed: SpeedOption = None,
    speed_channel: Annotated[
        str | None,
        typer.Option(
            "--speed-channel",
            help="Vehicle speed channel of the recording (m/s, km/h or mph by its "
            "unit; a CSV column in m/s unless named *_kmh or *_mph).",
        ),
    ] = None,
    speed_file: Annotated[
        Path | None,
        typer.Option("--speed-file", help="A separate file of time and speed (a speed column)."),
    ] = None,
    profile_out: Annotated[
        Path | None,
        typer.Option(
            "--profile-out",
            help="Also write the excitation over distance: .csv (distance, elevation), "
            ".crg (OpenCRG) or .rdf (Adams 2-D road); needs a speed.",
        ),
    ] = None,
    spacing: Annotated[
        float, typer.Option("--spacing", help="--profile-out: its spacing (m).")
    ] = 0.05,
    deenvelope: Annotated[
        float | None,
        typer.Option(
            "--deenvelope",
            help="--profile-out: invert a moving-average tyre envelope of this "
            "contact length (m), within its invertible band.",
        ),
    ] = None,
    wheelbase: Annotated[
        float | None,
        typer.Option(
            "--wheelbase",
            help="--profile-out with FL, FR, RL, RR: check each rear track against "
            "its front one this far ahead (m).",
        ),
    ] = None,
    track_width: Annotated[
        float,
        typer.Option(
            "--track-width",
            help="--profile-out .crg: distance between the left and right tracks (m).",
        ),
    ] = 1.5,
    low_speed: Annotated[
        float,
        typer.Option(
            "--low-speed", help="--profile-out: below this speed (m/s) a section gives no profile."
        ),
    ] = 1.0,
    stream: Annotated[
        bool | None,
        typer.Option(
            "--stream/--in-memory",
            help="Block by block in bounded memory (the same result to rounding), or whole "
            "in memory [default: block by block from 35 min of one channel at 1 kHz, "
            "where the method can].",
            show_default=False,
        ),
    ] = None,
    bad_samples: BadSamplesOption = "warn",
    wheelbase_prior: Annotated[
        bool,
        typer.Option(
            "--wheelbase-prior",
            help="kalman on a whole car: the rear wheels roll over the front wheels' tracks "
            "a wheelbase later, at --speed.",
        ),
    ] = False,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct the excitation from wheel accelerations, or other responses (--target)."""
    from equiroad.cli.progress import progress_bar
    from equiroad.errors import InputError
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of
    from equiroad.io.model_file import load_models_or_default
    from equiroad.methods.reconstruct import default_method
    from equiroad.workflows.reconstruction import (
        check_speed,
        check_taper,
        check_units,
        reconstruct_recording,
        write_reconstruction_report,
    )

    check_bad_samples(bad_samples)
    conditioning = conditioning_from_flags(record, keep_mean, low_band, paper)
    car = _whole_car(model)
    if car is not None:  # a [half_car] or [full_car]: every corner together
        given = {"--column": column, "--resample": resample,
                 "--highpass": highpass, "--paper": paper or None,
                 "--lowpass": lowpass, "--taper": taper,
                 "--speed-channel": speed_channel, "--stream": stream}  # fmt: skip
        unused = [flag for flag, value in given.items() if value not in (None, [], False)]
        if unused:
            raise InputError(f"{unused[0]}: not for a whole car yet (its corners are "
                             f"reconstructed together)")  # fmt: skip
        loop_flags = {"kp": kp, "ki": ki, "kd": kd, "dt": dt, "loop": loop}
        loop_given = {k: v for k, v in loop_flags.items() if v is not None}
        if gains is not None:  # a tune result, a set per wheel or one for all
            from equiroad.io.gains_file import load_corner_gains

            loop_given = load_corner_gains(gains, car.corner_names) | loop_given
        noise_given = _noise_flag(noise)
        if method is None:  # a method's own settings choose it, as for a quarter car
            method = ("vrpc" if loop_given else
                      "kalman" if noise_given is not None or target else "inverse")  # fmt: skip
        if method not in ("inverse", "vrpc", "kalman", "rpc"):
            raise InputError(f"--method {method}: a whole car is reconstructed by inverse, "
                             f"vrpc, kalman or rpc")  # fmt: skip
        if method != "vrpc" and loop_given:
            flag = "--gains" if gains is not None else f"--{next(iter(loop_given))}"
            raise InputError(f"{flag}: Virtual RPC's (--method vrpc)")
        if method != "kalman" and noise_given is not None:
            raise InputError("--noise: the whole car's Kalman smoother's (--method kalman)")
        if form is not None and method != "inverse":
            raise InputError(f"--form: the inverse's (causal or spectral), not {method}'s")
        check_speed(speed)
        if wheelbase_prior and (method != "kalman" or speed is None):
            raise InputError("--wheelbase-prior: the whole car's Kalman smoother's "
                             "(--method kalman), at a known --speed")  # fmt: skip
        prior = speed if wheelbase_prior else None
        kalman_given = {k: v for k, v in (("noise", noise_given), ("speed_m_s", prior))
                        if v is not None and method == "kalman"}  # fmt: skip
        profile = _whole_car_profile_flags(profile_out, speed, speed_file, wheelbase, spacing,
                                           low_speed, deenvelope, track_width, force,
                                           (measured, output))  # fmt: skip
        if report is not None:
            from equiroad.report.pages import check_report_dir

            check_report_dir(report, (output, measured, profile_out))
        reading = csv_options(delimiter, decimal, time_column)
        options = loop_given | kalman_given | ({"form": form} if form is not None else {})
        _whole_car_reconstruction(measured, output, car, file_format, units, conditioning,
                                  reading, force, as_json, method, options,
                                  tuple(target) if target else None,
                                  tuple(validate) if validate else None, report, model,
                                  speed, profile, bad_samples)  # fmt: skip
        return
    if wheelbase_prior:
        raise InputError("--wheelbase-prior: for a whole car (--model with [full_car] or "
                         "[half_car]) and --method kalman")  # fmt: skip
    models = load_models_or_default(model)
    from equiroad.io.model_file import load_model_uncertainty

    uncertainty = load_model_uncertainty(model) if model is not None else None
    targets, target_columns, column = _targets_from_flags(target, column, all_channels)
    validate_channels = _validate_from_flags(validate, damage_slope)
    if paper:
        if method not in (None, "vrpc"):
            raise InputError(f"--paper: is method vrpc, not {method!r}")
        method = "vrpc"
    elif method is None:
        vrpc_flags = (kp, ki, kd, loop, dt, gains)
        # gains (a tune result, --kp ...) are Virtual RPC's: they choose it
        method = "vrpc" if any(v is not None for v in vrpc_flags) else None
        method = method or default_method(models.get("default"), targets or ("accel_unsprung",))
    flags = {"kp": kp, "ki": ki, "kd": kd, "loop": loop, "dt": dt, "highpass_hz": highpass}
    more = {"noise": _noise_flag(noise), "form": form, "lowpass_hz": lowpass,
            "lowpass_form": lowpass_form}  # fmt: skip
    options = estimator_options(method, flags | more, gains)
    check_units(units)
    format_of(output)
    check_output_path(output, overwrite=force, inputs=(measured,))
    check_speed(speed)
    speed_given = [f for f, v in (("--speed", speed), ("--speed-channel", speed_channel),
                                  ("--speed-file", speed_file)) if v is not None]  # fmt: skip
    if len(speed_given) > 1:
        raise InputError(f"{speed_given[1]}: give one speed, not {' and '.join(speed_given)}")
    if wheelbase is not None and profile_out is None:
        raise InputError("--wheelbase: checks the tracks of --profile-out; give it too")
    if speed_file is not None and profile_out is None:
        raise InputError("--speed-file: maps the result onto distance for --profile-out; "
                         "give it too (--speed alone sets the report's spatial PSD)")  # fmt: skip
    speed_history = None
    if profile_out is not None:
        if not speed_given:
            raise InputError("--profile-out: needs a speed (--speed, --speed-channel or "
                             "--speed-file)")  # fmt: skip
        from equiroad.workflows.profiles import PROFILE_SUFFIXES

        if profile_out.suffix.lower() not in PROFILE_SUFFIXES:
            raise InputError(f"--profile-out {profile_out}: a profile is written as "
                             f"{', '.join(PROFILE_SUFFIXES)}")  # fmt: skip
        check_output_path(profile_out, overwrite=force, inputs=(measured, output))
        if speed_file is not None:  # read before the work: a bad file must cost nothing
            from equiroad.workflows.profiles import read_speed_file

            speed_history = read_speed_file(speed_file)
    check_taper(taper)
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report, (output, profile_out, measured))
    with progress_bar() as update:
        result = reconstruct_recording(
            measured, column, all_channels, units, resample, models, file_format, method,
            progress=lambda done, total: update("reconstruct", done, total),
            conditioning=conditioning, targets=targets, target_columns=target_columns,
            validate_channels=validate_channels, damage_slope=damage_slope,
            speed_channel=speed_channel,
            read_options=csv_options(delimiter, decimal, time_column), stream=stream,
            model_uncertainty=uncertainty, **options,
        )  # fmt: skip
    refuse_bad_samples([line for ch in result.channels for line in ch.bad_samples], bad_samples)
    for channel in result.channels:
        for line in channel.notes():
            warn(line)
        parts = channel.reconstruction.details.get("excitation_std_parts")
        if parts is not None:
            warn(f"{channel.name}: band (excitation_std, in the trusted band): the model's "
                 f"uncertainty {parts['model_median_m'] * 1e3:.3g} mm, the noise "
                 f"{parts['noise_median_m'] * 1e3:.3g} mm, the low band "
                 f"{parts['low_band_median_m'] * 1e3:.3g} mm (medians of one sigma)")  # fmt: skip
        elif model is not None and uncertainty is None:
            warn(f"{channel.name}: the model file gives no [uncertainty]: any band is the "
                 f"noise's only (identify writes one)")  # fmt: skip
    failed = _report_failures(result, allow_implausible or force)
    if failed and not (allow_implausible or force):
        raise typer.Exit(1)
    # the profiles before any file is written: a bad speed channel must leave nothing
    profiles = None if profile_out is None else _profiles(
        result, speed, speed_file, speed_history, spacing, low_speed, speed_channel, deenvelope
    )  # fmt: skip
    axles = None if profiles is None or wheelbase is None else _axles(profiles, wheelbase)
    result.save(output, overwrite=force, taper_s=taper)
    summary: dict[str, Any] = {"output": str(output)} | result.summary()
    if profiles is not None and profile_out is not None:
        summary["profile"] = _write_profiles(profiles, profile_out, low_speed, force,
                                             (measured, output), track_width)  # fmt: skip
        if axles is not None:
            summary["profile"]["axles"] = axles
    if report is not None:
        settings = {"units": units, "resample_hz": resample}
        index = write_reconstruction_report(result, report, settings, model, speed)
        summary["report"] = str(index)
    if as_json:
        emit_json(summary)
    else:
        from equiroad.methods.verdict import headline

        for entry in summary["channels"]:
            typer.echo(f"{entry['channel']}: {headline(entry['evidence'])}")
        for entry in summary["channels"]:
            resim = entry["resimulated_accel_error_pct"]
            what = entry.get("target", "accel_unsprung").replace("accel_unsprung", "acceleration")
            quality = (
                ""
                if resim is None
                else (f"numerical consistency: re-simulated {what} error {resim:.3g} % of ")
            )
            typer.echo(
                f"{entry['channel']}: {quality}measured RMS "
                f"{entry['rms_accel_measured_m_s2']:.4g} m/s²"
                f"{_in_loop(entry)}, excitation RMS {entry['rms_excitation_m'] * 1e3:.4g} mm, "
                f"peak to peak {entry['excitation_ptp_m'] * 1e3:.4g} mm"
                f"{', DRIFT' if entry['drift'] else ''}"
            )
        _echo_axles(summary)
        for entry in summary["channels"]:
            used = entry.get("model") or {}
            where = used.get("table", "default")
            table = "the shared one" if where == "default" else f"[quarter_car.{where}]"
            if where.startswith("Table 1"):
                table = where
            typer.echo(f"  model: {used.get('type', '?')}, {table}")
            band = entry.get("trusted_band_hz", False)
            if band is not False:
                trusted = (
                    "nowhere: the noise" if band is None else f"{band[0]:.3g}-{band[1]:.3g} Hz"
                )
                typer.echo(f"  trusted band (measured SNR >= 1): {trusted}")
            for name, v in (entry.get("validation") or {}).items():
                band = v["in_band_error_pct"]
                typer.echo(
                    f"  held out {name}: RMS error {v['rms_error']:.4g}, correlation "
                    f"{v['correlation']:.4f}, in band {'-' if band is None else f'{band:.3g} %'}, "
                    f"damage ratio {v['damage_ratio']:.3g} (slope {damage_slope:g})"
                )
    if not as_json:
        _echo_written(summary)
    if any(_rpc_failed(c.reconstruction) for c in result.channels):
        raise typer.Exit(1)


def _echo_written(summary: dict) -> None:
    """The files written, a line each, as every command says them."""
    typer.echo(f"wrote {summary['output']}")
    if "profile" in summary:
        typer.echo(f"wrote {summary['profile']['output']} (the road over distance)")


def _echo_axles(summary: dict) -> None:
    """Each rear track's agreement with its front one, a line per side."""
    for side, check in (summary.get("profile", {}).get("axles") or {}).items():
        typer.echo(f"{side} track: {check['rear']} against {check['front']} "
                   f"{check['wheelbase_m']:g} m ahead: correlation {check['correlation']:.4f},"
                   f" RMS difference {check['relative_difference']:.3g} of the front's; "
                   f"best shift {check['best_shift_m']:.3g} m")  # fmt: skip


def _whole_car(model: Path | None) -> Any:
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
            axles = _axles(profiles, profile["wheelbase"])
    result.save(output, overwrite=force)
    summary: dict[str, Any] = {"output": str(output)} | result.summary()
    if profiles is not None and profile is not None:
        summary["profile"] = _write_profiles(profiles, profile["path"], profile["low_speed"],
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
        _echo_axles(summary)
    _echo_written(summary)
    for entry in summary["responses"]:
        pct = entry["resimulated_error_pct"]
        typer.echo(f"{entry['response']} ({entry['role']}): re-simulated error "
                   f"{'n/a' if pct is None else f'{pct:.3g} %'} of measured RMS "
                   f"{entry['rms_measured']:.4g} {entry['unit']}")  # fmt: skip


def _noise_flag(noise: str | None) -> Any:
    """--noise as given, or ``{target: level}`` from ``TARGET=VALUE,TARGET=VALUE``."""
    if noise is None or "=" not in noise:
        return noise
    from equiroad.errors import InputError

    levels = {}
    for part in noise.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(f"--noise: {part!r} is not TARGET=VALUE")
        levels[key.strip()] = value.strip()
    return levels


def _validate_from_flags(validate: list[str] | None, slope: float) -> dict[str, str] | None:
    """``{response: column}`` from --validate NAME or NAME=COLUMN; "auto" without it,
    None for ``--validate none``."""
    from equiroad.errors import InputError
    from equiroad.models.quarter_car import RESPONSE_NAMES

    if not (slope > 0 and slope < 1e3):
        raise InputError(f"--damage-slope: must be a positive number, got {slope!r}")
    if not validate:
        from equiroad.workflows.reconstruction import AUTO_VALIDATE

        return AUTO_VALIDATE  # type: ignore[return-value]
    if [v.strip().lower() for v in validate] == ["none"]:
        return None
    out = {}
    for entry in validate:
        name, _, column = entry.partition("=")
        name = name.strip()
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"--validate: unknown response {name!r}; choose from: {', '.join(RESPONSE_NAMES)}"
            )
        out[name] = column.strip() or name
    return out


def _targets_from_flags(target, column, all_channels):
    """``(targets, {target: column}, columns)`` from --target and --column flags."""
    from equiroad.errors import InputError
    from equiroad.models.quarter_car import RESPONSE_NAMES

    if not target:
        # ALIAS=CHANNEL renames a wheel's channel; a response's name there is a target
        mapped = [c for c in column or [] if c.partition("=")[0].strip() in RESPONSE_NAMES
                  and c.partition("=")[0].strip() != "accel_unsprung"]  # fmt: skip
        if mapped:
            raise InputError(f"--column {mapped[0]}: TARGET=COLUMN needs --target TARGET")
        return None, None, column
    for name in target:
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"--target: unknown {name!r}; choose from: {', '.join(RESPONSE_NAMES)}"
            )
    if all_channels:
        raise InputError("--all: reconstructs each wheel on its own; not with --target")
    mapping = {}
    for entry in column or []:
        key, sep, value = entry.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise InputError(f"--column {entry}: with --target give TARGET=COLUMN")
        mapping[key.strip()] = value.strip()
    return tuple(target), mapping, None


def _in_loop(entry: dict[str, Any]) -> str:
    if entry["method"] != "vrpc":
        return ""
    return f" (in-loop error {entry['rms_accel_error_m_s2']:.4g} m/s²)"


def _rpc_failed(rec: Any) -> bool:
    return rec.method == "rpc" and not rec.details.get("converged", True)


def _report_failures(result: Any, allowed: bool) -> bool:
    """Warn on stderr about implausible channels and RPC that did not converge.

    Returns whether any channel is implausible (the caller refuses to write it).
    """
    implausible = False
    for channel in result.channels:
        rec = channel.reconstruction
        if _rpc_failed(rec):
            warn(f"{channel.name}: rpc {rec.details['message']}")
            for row in rec.details["history"]:
                sys.stderr.write(
                    f"  iteration {row['iteration']:3d}: RMS error {row['rms_error_pct']:.4g} %, "
                    f"correlation {row['correlation']:.4f}\n"
                )
        problems = channel.implausibilities()
        if problems:
            implausible = True
            action = (
                "written anyway (--allow-implausible)"
                if allowed
                else ("not written (exit 1); --allow-implausible writes it")
            )
            warn(
                f"{channel.name}: no road has this excitation: {'; '.join(problems)}; {action}. "
                f"An offset or drift in the measurement, or a record that does not start "
                f"mid-drive (--record), are the usual causes"
            )
    return implausible


def _profiles(
    result, speed, speed_file, speed_history, spacing, low_speed, speed_channel, deenvelope
) -> dict:
    """--profile-out: every channel's excitation over distance, on one grid."""
    from equiroad.methods.profile import to_profile

    if speed_history is not None:
        t, v = speed_history
        track: Any = (t - result.time[0], v)
        name = f"--speed-file {speed_file}"
    elif speed is not None:
        track, name = speed, "--speed"
    else:
        track, name = result.speed, f"{result.source}: channel {speed_channel!r}"
    return {c.name: to_profile(c.reconstruction, track, spacing, low_speed, name, deenvelope)
            for c in result.channels}  # fmt: skip


def _write_profiles(profiles: dict, path, low_speed, force, inputs, track_width) -> dict:
    """Write --profile-out; its summary for --json (standstills also as warnings)."""
    from equiroad.workflows.profiles import write_profiles

    written = write_profiles(
        path, profiles, overwrite=force, inputs=inputs, track_width_m=track_width
    )
    first = next(iter(profiles.values()))
    for note in first.notes:
        warn(f"--profile-out: {note}")
    for stop in first.standstills:
        warn(f"--profile-out: below {low_speed:g} m/s from {stop.start_s:.4g} to "
             f"{stop.end_s:.4g} s ({stop.start_m:.6g}-{stop.end_m:.6g} m): no profile there, "
             f"{stop.treatment()}")  # fmt: skip
    for name, profile in profiles.items():
        for problem in profile.problems:
            warn(f"--profile-out: {name}: the profile is no road's: {problem}")
    return {"output": str(written)} | first.summary()


def _axles(profiles: dict, wheelbase: float) -> dict:
    """Each rear track against its front one (:func:`equiroad.road.tracks.axle_agreement`)."""
    from equiroad.errors import InputError
    from equiroad.road.tracks import axle_agreement

    upper = {name.upper(): name for name in profiles}
    pairs = {"left": ("FL", "RL"), "right": ("FR", "RR")}
    found = {side: (upper[f], upper[r]) for side, (f, r) in pairs.items()
             if f in upper and r in upper}  # fmt: skip
    if not found:
        raise InputError(f"--wheelbase: needs channels FL and RL or FR and RR; the channels "
                         f"are {', '.join(profiles)}")  # fmt: skip
    out = {}
    for side, (front, rear) in found.items():
        check = axle_agreement(profiles[front], profiles[rear], wheelbase)
        out[side] = {"front": front, "rear": rear} | check
    return out
