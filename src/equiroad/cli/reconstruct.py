"""``equiroad reconstruct``: measured accelerations in, the excitation out."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from equiroad.cli.common import (
    DtOption,
    ForceOption,
    GainsOption,
    JsonOption,
    KdOption,
    KiOption,
    KpOption,
    LoopOption,
    ModelOption,
    ReportOption,
    SpeedOption,
    command_app,
    emit_json,
    format_help,
    output_help,
)

__all__ = [
    "estimator_options",
    "reconstruct",
]

app = command_app()

#: vrpc's options as flags (``--gains`` sets kp, ki, kd and the loop).
_VRPC_FLAGS = ("kp", "ki", "kd", "loop", "dt")


def _method_help() -> str:
    from equiroad.methods.registry import estimators

    names = "; ".join(f"{e.name}: {e.summary}" for e in estimators())
    return f"Estimator ('equiroad methods' lists their options): {names}."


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

        chosen |= resolve_gains(
            chosen.pop("gains", None), *(chosen.get(k) for k in _VRPC_FLAGS[:4])
        )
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
        typer.Option("--column", help="Acceleration channel (repeatable) [accel_unsprung]."),
    ] = None,
    all_channels: Annotated[bool, typer.Option("--all", help="Reconstruct every channel.")] = False,
    units: Annotated[
        str | None,
        typer.Option("--units", help="Override the channels' units: m/s2, g, mm/s2."),
    ] = None,
    resample: Annotated[
        float | None,
        typer.Option("--resample", help="Put channels on different rates onto this rate (Hz)."),
    ] = None,
    file_format: Annotated[
        str | None,
        typer.Option(
            "--format", help=format_help("Input format (default: by extension and content).")
        ),
    ] = None,
    model: ModelOption = None,
    kp: KpOption = None,
    ki: KiOption = None,
    kd: KdOption = None,
    gains: GainsOption = None,
    loop: LoopOption = None,
    highpass: Annotated[
        float | None,
        typer.Option(
            "--highpass", help="Drift removal / regularisation cut-off, Hz [vrpc off, else 0.3]."
        ),
    ] = None,
    method: Annotated[str, typer.Option("--method", help=_method_help())] = "vrpc",
    noise: Annotated[
        str | None,
        typer.Option("--noise", help="kalman: noise RMS in m/s2 or share like 3% [estimated]."),
    ] = None,
    dt: DtOption = None,
    form: Annotated[
        str | None,
        typer.Option(
            "--form", help="inverse: spectral (frequency domain, default) or causal (one pass)."
        ),
    ] = None,
    report: ReportOption = None,
    speed: SpeedOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct the excitation from measured wheel accelerations (one or more channels)."""
    from equiroad.cli.progress import progress_bar
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of
    from equiroad.io.model_file import load_models_or_default
    from equiroad.workflows.reconstruction import (
        check_speed,
        check_units,
        reconstruct_recording,
        write_reconstruction_report,
    )

    flags = {"kp": kp, "ki": ki, "kd": kd, "loop": loop, "dt": dt, "highpass_hz": highpass}
    options = estimator_options(method, flags | {"noise": noise, "form": form}, gains)
    check_units(units)
    models = load_models_or_default(model)
    format_of(output)
    check_output_path(output, overwrite=force, inputs=(measured,))
    check_speed(speed)
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report)
    with progress_bar() as update:
        result = reconstruct_recording(
            measured, column, all_channels, units, resample, models, file_format, method,
            progress=lambda done, total: update("reconstruct", done, total), **options,
        )  # fmt: skip
    result.save(output, overwrite=force)
    summary = {"output": str(output)} | result.summary()
    if report is not None:
        settings = {"units": units, "resample_hz": resample}
        index = write_reconstruction_report(result, report, settings, model, speed)
        summary["report"] = str(index)
    if as_json:
        emit_json(summary)
        return
    for entry in summary["channels"]:
        resim = entry["resimulated_accel_error_pct"]
        quality = "" if resim is None else f"re-simulated acceleration error {resim:.3g} % of "
        typer.echo(
            f"{entry['channel']}: {quality}measured RMS {entry['rms_accel_measured_m_s2']:.4g} "
            f"m/s² (in-loop error {entry['rms_accel_error_m_s2']:.4g} m/s²), excitation RMS "
            f"{entry['rms_excitation_m'] * 1e3:.4g} mm, peak to peak "
            f"{entry['excitation_ptp_m'] * 1e3:.4g} mm"
        )
    typer.echo(f"wrote {output}: {summary['samples']} samples at {summary['fs_hz']:g} Hz")
    if report is not None:
        typer.echo(f"report: {summary['report']}")
