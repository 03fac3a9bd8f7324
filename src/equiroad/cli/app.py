"""``equiroad`` commands: simulate, reconstruct, verify, demo.

Every error a user can cause ends in one line on stderr and exit code 2; a computation
that fails (an unstable loop) exits with 1; tracebacks only with ``--debug``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from equiroad import __version__
from equiroad.errors import EquiroadError, InputError
from equiroad.methods.vrpc import PAPER_DT, PAPER_GAINS

app = typer.Typer(
    name="equiroad",
    help="Equivalent kinematic road excitation from measured wheel acceleration.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


ModelOption = Annotated[
    Path | None, typer.Option("--model", help="Model TOML file with a [quarter_car] table.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout.")]
ForceOption = Annotated[bool, typer.Option("--force", help="Replace an existing output file.")]
KpOption = Annotated[float | None, typer.Option("--kp", help="Proportional gain [25].")]
KiOption = Annotated[float | None, typer.Option("--ki", help="Integral gain, 1/s [0].")]
KdOption = Annotated[float | None, typer.Option("--kd", help="Derivative gain, s [0.194].")]
DtOption = Annotated[float, typer.Option("--dt", help="Largest internal step of the loop (s).")]
GainsOption = Annotated[
    Path | None,
    typer.Option("--gains", help="Gains JSON written by 'equiroad tune -o' (--kp/--ki/--kd win)."),
]
ReportOption = Annotated[
    Path | None,
    typer.Option("--report", help="Folder for an HTML report with figures (index.html)."),
]
SpeedOption = Annotated[
    float | None,
    typer.Option("--speed", help="Vehicle speed (m/s): report PSDs over cycles/m."),
]
LoopOption = Annotated[
    str | None,
    typer.Option("--loop", help="explicit (the paper's, default) or implicit (kd unbounded)."),
]


def _version(value: bool) -> None:
    if value:
        typer.echo(f"equiroad {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
) -> None:
    """Equivalent kinematic road excitation from measured wheel acceleration."""


def _load_model(path: Path | None):
    from equiroad.io.model_file import load_model
    from equiroad.models.quarter_car import QuarterCar

    return QuarterCar.paper() if path is None else load_model(path)


def _resolve_gains(gains_file, kp, ki, kd, loop) -> tuple[float, float, float, str]:
    """Gains from --kp/--ki/--kd, else from --gains FILE, else the paper's."""
    from equiroad.io.gains_file import load_gains
    from equiroad.methods.vrpc import check_loop

    base = dict(PAPER_GAINS) | {"loop": "explicit"}
    if gains_file is not None:
        base |= load_gains(gains_file)
    chosen = {
        "kp": base["kp"] if kp is None else kp,
        "ki": base["ki"] if ki is None else ki,
        "kd": base["kd"] if kd is None else kd,
        "loop": base["loop"] if loop is None else loop,
    }
    return chosen["kp"], chosen["ki"], chosen["kd"], check_loop(chosen["loop"])


def _emit_json(payload: dict) -> None:
    sys.stdout.write(json.dumps(payload) + "\n")


@app.command()
def simulate(
    excitation: Annotated[
        Path, typer.Argument(help="Excitation: csv (time, excitation in m) or any recording.")
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Responses: csv, rsp, mat, h5, mf4, tdms.")
    ],
    model: ModelOption = None,
    file_format: Annotated[
        str | None, typer.Option("--format", help="Input format (default: by extension).")
    ] = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Simulate the quarter car: excitation in, wheel/body responses out.

    An optional column (channel) excitation_rate (m/s) gives h' for the tyre damper;
    without it h' is estimated by central differences. Channel units m or mm (m/s or
    mm/s for the rate) are converted; none is taken as SI.
    """
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of
    from equiroad.models.simulate import simulate as run_simulation

    vehicle = _load_model(model)
    out_format = format_of(output)
    check_output_path(output, overwrite=force, inputs=(excitation,))
    t, h, rate, fs = _read_excitation(excitation, file_format)
    result = run_simulation(h, fs, vehicle, excitation_rate=rate)
    columns = result.columns()
    columns["time"] = t
    _write_responses(output, out_format, columns, fs, force, excitation)
    if as_json:
        _emit_json(
            {
                "output": str(output),
                "samples": int(h.size),
                "fs": fs,
                **{
                    f"rms_{k}": float(np.sqrt(np.mean(v**2)))
                    for k, v in columns.items()
                    if k != "time"
                },
            }
        )
    else:
        typer.echo(f"wrote {output} ({h.size} samples at {fs:g} Hz)")


def _read_excitation(path: Path, file_format: str | None):
    """Time (s), excitation (m), its rate (m/s) or None, and the sample rate (Hz)."""
    from equiroad.io.formats import format_of, read_recording
    from equiroad.io.units import LENGTH, VELOCITY, to_si

    if format_of(path, file_format) == "csv":
        from equiroad.io.csv import read_csv

        table = read_csv(path)
        rate = table.columns.get("excitation_rate")
        return table.column("time"), table.column("excitation"), rate, table.sample_rate()
    recording = read_recording(path, file_format)
    channel = recording.channel("excitation")
    source = f"{path}: channel 'excitation'"
    h = to_si(channel.values, channel.unit, LENGTH, "a length", source)
    rate = None
    if "excitation_rate" in recording.names():
        ch = recording.channel("excitation_rate")
        if ch.values.size != h.size or abs(ch.fs - channel.fs) > 1e-9 * channel.fs:
            raise InputError(
                f"{path}: channel 'excitation_rate' is not on the excitation's samples"
            )
        rate = to_si(ch.values, ch.unit, VELOCITY, "a velocity", f"{path}: 'excitation_rate'")
    return channel.time, h, rate, channel.fs


def _write_responses(output, out_format, columns, fs, force, source) -> None:
    """The stable CSV columns, or one channel per response in another format."""
    from equiroad.io.csv import write_csv
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    if out_format == "csv":
        write_csv(output, columns, overwrite=force, inputs=(source,))
        return
    from equiroad.models.quarter_car import RESPONSE_UNITS

    start = float(columns["time"][0])
    channels = [
        Channel(name, values, fs, RESPONSE_UNITS[name], start)
        for name, values in columns.items()
        if name != "time"
    ]
    write_recording(output, Recording(channels), overwrite=force)


@app.command()
def reconstruct(
    measured: Annotated[
        Path, typer.Argument(help="Recording: csv (time + columns), rsp/tim/drv or mat.")
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="Output: csv, mat, or rsp/drv (a drive file).")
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
        str | None, typer.Option("--format", help="Input format (default: by extension).")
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
    method: Annotated[
        str, typer.Option("--method", help="vrpc (the paper's), inverse, rpc or kalman.")
    ] = "vrpc",
    noise: Annotated[
        str | None,
        typer.Option("--noise", help="kalman: noise RMS in m/s2 or share like 3% [estimated]."),
    ] = None,
    dt: DtOption = PAPER_DT,
    report: ReportOption = None,
    speed: SpeedOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct the excitation from measured wheel accelerations (one or more channels)."""
    import time

    from equiroad.batch.job import reconstruct_recording
    from equiroad.cli.progress import progress_bar
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of

    if units is not None:
        from equiroad.io.units import ACCELERATION

        if units not in ACCELERATION:
            raise InputError(f"--units: unknown unit {units!r}; use one of m/s2, g, mm/s2")
    if method == "kalman" and noise is not None:
        from equiroad.methods.kalman import parse_noise

        parse_noise(noise, np.ones(1))  # validate before any work
    models = _load_models(model)
    kp, ki, kd, loop = _resolve_gains(gains, kp, ki, kd, loop)
    out_format = format_of(output)
    check_output_path(output, overwrite=force, inputs=(measured,))
    _check_report_options(report, speed)
    settings = {"method": method, "kp": kp, "ki": ki, "kd": kd, "dt": dt, "loop": loop}
    settings |= {"highpass_hz": highpass, "noise": noise}
    start = time.perf_counter()
    with progress_bar() as update:
        settings["progress"] = lambda done, total: update("reconstruct", done, total)
        t, results = reconstruct_recording(
            measured, column, all_channels, units, resample, models, file_format, **settings
        )
    wall = time.perf_counter() - start
    _write_results(output, out_format, measured, t, results, force)
    channels = []
    for r in results:
        rec = r.reconstruction
        entry = {
            "channel": r.name,
            "rms_accel_error": rec.rms_accel_error,
            "rms_accel_measured": float(np.sqrt(np.mean(rec.accel_measured**2))),
            "rms_excitation": float(np.sqrt(np.mean(rec.excitation**2))),
        }
        if rec.details:
            entry["details"] = rec.details
        if method == "kalman":
            entry["noise_rms"] = rec.parameters["noise_rms"]
        channels.append(entry)
    first = results[0].reconstruction
    summary = {
        "output": str(output),
        "method": first.method,
        "samples": int(t.size),
        "fs": first.fs,
        **{k: v for k, v in channels[0].items() if k != "channel"},
        "kp": kp,
        "ki": ki,
        "kd": kd,
        "loop": loop,
        "highpass_hz": highpass,
        "dt": first.parameters.get("dt"),
        "wall_s": wall,
        "channels": channels,
    }
    if report is not None:
        from equiroad.report.pages import reconstruction_report, run_metadata

        shown = {k: v for k, v in settings.items() if k != "progress"}
        if method != "vrpc":
            shown = {k: v for k, v in shown.items() if k not in ("kp", "ki", "kd", "loop", "dt")}
        shown |= {"units": units, "resample_hz": resample, "speed_m_s": speed}
        meta = run_metadata(
            "reconstruct", shown, {r.name: r.reconstruction.model for r in results},
            (measured,) if model is None else (measured, model),
        )  # fmt: skip
        pairs = [(r.name, r.reconstruction) for r in results]
        summary["report"] = str(reconstruction_report(report, pairs, meta, speed))
    if as_json:
        _emit_json(summary)
        return
    for entry in channels:
        typer.echo(
            f"{entry['channel']}: RMS acceleration error {entry['rms_accel_error']:.4g} m/s² "
            f"(measured RMS {entry['rms_accel_measured']:.4g}), excitation RMS "
            f"{entry['rms_excitation'] * 1e3:.4g} mm"
        )
    typer.echo(f"wrote {output}: {t.size} samples at {first.fs:g} Hz")
    if report is not None:
        typer.echo(f"report: {summary['report']}")


def _check_report_options(report: Path | None, speed: float | None) -> None:
    """Validate ``--report`` and ``--speed`` before any work."""
    if speed is not None and not (np.isfinite(speed) and speed > 0):
        raise InputError(f"--speed: must be a positive speed in m/s, got {speed!r}")
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report)


def _load_models(path: Path | None) -> dict:
    from equiroad.io.model_file import load_models
    from equiroad.models.quarter_car import QuarterCar

    return {"default": QuarterCar.paper()} if path is None else load_models(path)


def _write_results(output, out_format, measured, t, results, force) -> None:
    """One result: the stable four columns; several: per-channel columns or channels."""
    from equiroad.io.csv import write_csv
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    fs = results[0].reconstruction.fs
    single = len(results) == 1
    if out_format == "rpc3":  # a rig drive file: the excitations only
        names = ["excitation"] if single else [r.name for r in results]
        drive = [
            Channel(n, r.reconstruction.excitation, fs, "m")
            for n, r in zip(names, results, strict=True)
        ]
        write_recording(output, Recording(drive), overwrite=force, time_type="DRIVE")
        return
    columns = {"time": t}
    for r in results:
        suffix = "" if single else f"_{r.name}"
        for key, value in r.reconstruction.columns().items():
            if key != "time":
                columns[key + suffix] = value
    if out_format == "csv":
        write_csv(output, columns, overwrite=force, inputs=(measured,))
        return
    units = {"excitation": "m"}
    chans = [
        Channel(k, v, fs, units.get(k.split("_")[0], "m/s2"))
        for k, v in columns.items()
        if k != "time"
    ]
    write_recording(output, Recording(chans), overwrite=force)


def _run_verify(
    model: Path | None,
    kp: float,
    ki: float,
    kd: float,
    dt: float,
    fs: float,
    out,
    loop: str = "explicit",
    noise_pct: float = 0.0,
    report: Path | None = None,
):
    from equiroad.cli.progress import progress_bar
    from equiroad.studies.paper_verification import run_verification

    vehicle = _load_model(model)
    if out is not None:
        out = Path(out)
        if out.exists() and not out.is_dir():
            raise InputError(f"{out}: --out must be a folder")
        if not out.parent.is_dir():
            raise InputError(f"{out}: parent folder '{out.parent}' does not exist")
        if report is not None and report.parent == out:
            out.mkdir(exist_ok=True)  # the demo's report lives inside its --out folder
    _check_report_options(report, None)
    with progress_bar() as update:
        result = run_verification(
            vehicle, kp=kp, ki=ki, kd=kd, dt=dt, fs=fs, loop=loop, noise_pct=noise_pct,
            progress=update,
        )  # fmt: skip
    summary = result.summary()
    if out is not None:
        from equiroad.io.atomic import atomic_write

        out.mkdir(exist_ok=True)
        figures = result.save_figures(out)
        with atomic_write(out / "verification.json") as handle:
            json.dump(summary, handle, indent=2)
        summary["figures"] = [str(p) for p in figures]
    if report is not None:
        from equiroad.report.pages import run_metadata, verification_report

        settings = {"kp": kp, "ki": ki, "kd": kd, "loop": loop, "dt": dt, "fs": fs}
        meta = run_metadata(
            "verify",
            settings | {"noise_pct": noise_pct},
            {"model": vehicle},
            () if model is None else (model,),
        )
        summary["report"] = str(verification_report(result, report, meta))
    return summary


def _print_table(summary: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    paper = summary["paper"]
    table = Table(title="Paper Section 4 verification: ours vs the paper")
    for name in ("case", "ours", "oracle |1-T|", "paper"):
        table.add_column(name, justify="right" if name != "case" else "left")

    def fmt(value, unit=""):
        return "not stated" if value is None else f"{value:.2f}{unit}"

    for ours, theirs in zip(summary["sines"], paper["sines"], strict=True):
        table.add_row(
            f"sine {ours['frequency_hz']:g} Hz: max error",
            fmt(ours["max_error_pct"], " %"),
            fmt(ours["oracle_error_pct"], " %"),
            fmt(theirs["max_error_pct"], " %"),
        )
    c, pc = summary["chirp"], paper["chirp"]
    table.add_row(
        "chirp: max |magnitude error|",
        f"{c['max_magnitude_error_pct']:.2f} % at {c['at_frequency_hz']:.2f} Hz",
        "",
        f"{pc['max_magnitude_error_pct']:.2f} % at {pc['at_frequency_hz']:.2f} Hz",
    )
    table.add_row(
        "chirp: phase at 30 Hz",
        f"{c['phase_deg_at_30hz']:.2f} deg",
        "",
        f"|phase| ≈ {pc['phase_deg_at_30hz']:.0f} deg",
    )
    Console().print(table)
    typer.echo(
        f"gains kp={summary['kp']:g} ki={summary['ki']:g} kd={summary['kd']:g} "
        f"({summary['loop']} loop), internal step {summary['dt']:g} s, measurement at "
        f"{summary['fs']:g} Hz"
        + (f", noise {summary['noise_pct']:g} %" if summary["noise_pct"] else "")
    )
    if "figures" in summary:
        typer.echo("figures: " + ", ".join(summary["figures"]))
    if "report" in summary:
        typer.echo(f"report: {summary['report']}")


@app.command()
def verify(
    as_json: JsonOption = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Folder for figures and verification.json.")
    ] = None,
    model: ModelOption = None,
    kp: KpOption = None,
    ki: KiOption = None,
    kd: KdOption = None,
    gains: GainsOption = None,
    loop: LoopOption = None,
    noise: Annotated[
        float,
        typer.Option("--noise", help="White noise on the measurement, % of its RMS [0]."),
    ] = 0.0,
    dt: DtOption = PAPER_DT,
    fs: Annotated[
        float, typer.Option("--fs", help="Sample rate of the simulated measurement (Hz).")
    ] = 10_000.0,
    report: ReportOption = None,
) -> None:
    """Run the paper's Section 4 verification (sines 1/5/12/25 Hz, chirp 0.1-30 Hz)."""
    kp, ki, kd, loop = _resolve_gains(gains, kp, ki, kd, loop)
    if not (np.isfinite(noise) and noise >= 0):
        raise InputError(f"--noise: must be a non-negative percentage, got {noise!r}")
    summary = _run_verify(model, kp, ki, kd, dt, fs, out, loop, noise, report)
    if as_json:
        _emit_json(summary)
    else:
        _print_table(summary)


@app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="Folder for the demo's results.")] = Path(
        "equiroad-demo"
    ),
) -> None:
    """The main job on the embedded default: verify into ./equiroad-demo/, print the table."""
    summary = _run_verify(
        None, PAPER_GAINS["kp"], PAPER_GAINS["ki"], PAPER_GAINS["kd"], PAPER_DT, 10_000.0, out,
        report=out / "report",
    )  # fmt: skip
    _print_table(summary)


@app.command()
def tune(
    excitation: Annotated[
        Path | None, typer.Option("--excitation", help="Training pair: true excitation CSV.")
    ] = None,
    measured: Annotated[
        Path | None, typer.Option("--measured", help="Training pair: measured acceleration CSV.")
    ] = None,
    model: ModelOption = None,
    kp_range: Annotated[str, typer.Option("--kp-range", help="low:high:count")] = "1:91:10",
    ki_range: Annotated[str, typer.Option("--ki-range", help="low:high:count")] = "0:100:10",
    kd_range: Annotated[str, typer.Option("--kd-range", help="low:high:count")] = "0:0.2:10",
    dt: DtOption = PAPER_DT,
    analytic: Annotated[
        bool, typer.Option("--analytic", help="Tune from the closed-loop response (linear model).")
    ] = False,
    loop: Annotated[str, typer.Option("--loop", help="explicit or implicit.")] = "explicit",
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address (equiroad[dask]).")
    ] = None,
    scheduler_timeout: Annotated[
        float, typer.Option("--scheduler-timeout", help="Seconds to wait for the scheduler.")
    ] = 10.0,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Gains JSON to write (for --gains).")
    ] = None,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for errors.npz, errors.csv and heat maps.")
    ] = Path("equiroad-tune"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the default training road.")] = 0,
    duration: Annotated[
        float, typer.Option("--duration", help="Length of the default training road (s).")
    ] = 30.0,
    report: ReportOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Tune kp, ki, kd: the paper's grid (fast, parallel) or analytically."""
    from equiroad.cli.progress import progress_bar
    from equiroad.io.gains_file import write_gains
    from equiroad.methods.vrpc import check_loop
    from equiroad.tuning import (
        analytic_tune,
        default_training_case,
        grid_tune,
        training_case_from_files,
    )
    from equiroad.tuning.ranges import parse_ranges

    vehicle = _load_model(model)
    check_loop(loop)
    ranges = parse_ranges(kp_range, ki_range, kd_range)
    if (excitation is None) != (measured is None):
        raise InputError("--excitation and --measured go together (a training pair)")
    if output is not None:
        from equiroad.io.atomic import check_output_path

        check_output_path(output, overwrite=force)
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: --out must be a folder")
    if not out.parent.is_dir():
        raise InputError(f"{out}: parent folder '{out.parent}' does not exist")
    _check_report_options(report, None)
    if excitation is not None:
        case = training_case_from_files(excitation, measured)
    else:
        if not (np.isfinite(duration) and duration >= 2.0):
            raise InputError(f"--duration: at least 2 s are needed, got {duration!r}")
        case = default_training_case(vehicle, duration_s=duration, seed=seed)
    if analytic:
        if scheduler is not None:
            raise InputError("--scheduler has no effect with --analytic (nothing to distribute)")
        result = analytic_tune(case, vehicle, *ranges, dt=dt, loop=loop)
        grid, summary = result.grid, result.summary()
    else:
        from equiroad.executors import open_executor

        with (
            open_executor(scheduler, timeout_s=scheduler_timeout) as pool,
            progress_bar() as update,
        ):
            grid = grid_tune(
                case, vehicle, *ranges, dt=dt, loop=loop, executor=pool,
                progress=lambda done, total: update("gain grid", done, total),
            )  # fmt: skip
        summary = grid.summary()
    from equiroad.report.figures import tuning_heatmaps

    out.mkdir(exist_ok=True)
    files = grid.save(out) + tuning_heatmaps(grid, out)
    summary["files"] = [str(p) for p in files]
    best = summary["best"]
    if output is not None and best["kp"] is not None:
        write_gains(
            output, best | {"loop": loop, "dt": grid.dt, "method": summary["method"]}, force
        )
        summary["output"] = str(output)
    if report is not None:
        inputs = [p for p in (excitation, measured, model) if p is not None]
        summary["report"] = str(
            _tuning_report(report, grid, summary, case, vehicle, loop, dt, inputs)
        )
    if as_json:
        _emit_json(summary)
        return
    if report is not None:
        typer.echo(f"report: {summary['report']}")
    if best["kp"] is None:
        typer.echo("every gain set of the grid diverged")
    else:
        typer.echo(
            f"{summary['method']} tuning ({loop} loop, {case.source}): best kp={best['kp']:.6g} "
            f"ki={best['ki']:.6g} kd={best['kd']:.6g}, error {best['error'] * 1e3:.4g} mm "
            f"({best['error_pct']:.3g} % of the band RMS)"
        )
    typer.echo(
        f"grid {'x'.join(map(str, summary['grid_shape']))}, {summary['unstable_count']} "
        f"unstable, {summary['wall_s']:.2f} s; files in {out}"
    )
    if "margins" in summary:
        m = summary["margins"]
        typer.echo(
            f"simulated error {summary['simulated_error'] * 1e3:.4g} mm; spectral radius "
            f"{m['spectral_radius']:.7f}, gain margin {m['gain_margin']:.3g}, "
            f"phase margin {m['phase_margin_deg']:.3g} deg"
        )


def _tuning_report(report, grid, summary, case, vehicle, loop, dt, inputs) -> Path:
    """The training case run with the best gains, heat maps and metadata."""
    from equiroad.methods.reconstruct import reconstruct
    from equiroad.report.pages import run_metadata, tuning_report

    best = summary["best"]
    rec = None
    if best["kp"] is not None:
        rec = reconstruct(
            case.accel, case.fs, vehicle, kp=best["kp"], ki=best["ki"], kd=best["kd"],
            dt=dt, loop=loop,
        )  # fmt: skip
    settings = {"loop": loop, "dt": dt, "training": case.source}
    settings |= {f"best {k}": best[k] for k in ("kp", "ki", "kd")}
    meta = run_metadata("tune", settings, {"model": vehicle}, inputs)
    return tuning_report(grid, summary, rec, case.excitation, report, meta)


@app.command()
def road(
    output: Annotated[
        Path, typer.Option("-o", "--output", help="csv; an excitation also rsp, mat, h5, ...")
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
    from equiroad.io.atomic import check_output_path
    from equiroad.io.csv import write_csv
    from equiroad.io.formats import format_of
    from equiroad.road.envelope import envelope_moving_average
    from equiroad.road.iso8608 import gd_of_class, iso_class_of, road_excitation, road_profile

    if (iso_class is None) == (gd is None):
        raise InputError("give exactly one of --iso-class and --gd")
    gd_n0 = gd_of_class(iso_class) if iso_class is not None else gd
    try:
        low, high = (float(v) for v in band.split(":"))
    except ValueError:
        raise InputError(f"--band: expected low:high in cycles/m, got {band!r}") from None
    temporal = [speed, duration, fs]
    spatial = [length, spacing]
    out_format = format_of(output)
    if all(v is not None for v in temporal) and all(v is None for v in spatial):
        check_output_path(output, overwrite=force)
        t, h = road_excitation(speed, duration, fs, gd_n0, waviness, (low, high), seed, envelope)
        columns = {"time": t, "excitation": h}
    elif all(v is not None for v in spatial) and all(v is None for v in temporal):
        if out_format != "csv":
            raise InputError(f"{output}: a profile (distance, elevation) is written as csv")
        check_output_path(output, overwrite=force)
        x, z = road_profile(length, spacing, gd_n0, waviness, (low, high), seed)
        if envelope:
            z = envelope_moving_average(z, spacing, envelope)
        columns = {"distance": x, "elevation": z}
    else:
        raise InputError(
            "give --speed, --duration and --fs (an excitation) or --length and --spacing "
            "(a profile)"
        )
    if out_format == "csv":
        write_csv(output, columns, overwrite=force)
    else:
        from equiroad.io.formats import write_recording
        from equiroad.io.recording import Channel, Recording

        channel = Channel("excitation", columns["excitation"], fs, "m")
        write_recording(output, Recording([channel]), overwrite=force)
    values = list(columns.values())[1]
    summary = {
        "output": str(output),
        "gd_n0": gd_n0,
        "class": iso_class_of(gd_n0),
        "samples": int(values.size),
        "rms_m": float(np.std(values)),
    }
    if as_json:
        _emit_json(summary)
    else:
        typer.echo(
            f"wrote {output}: class {summary['class']} (Gd(n0) = {gd_n0:.4g} m^3), "
            f"{values.size} samples, RMS {summary['rms_m'] * 1e3:.3g} mm"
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
    as_json: JsonOption = False,
) -> None:
    """ISO 8608 class of a road: Gd(n0) overall (w = 2 and w free) and per octave band."""
    from equiroad.io.profile import read_series
    from equiroad.road.iri import uniform_profile
    from equiroad.road.iso8608 import classify_profile

    series = read_series(path)
    if series.kind == "excitation":
        if speed is None:
            raise InputError(f"{path}: an excitation (time, excitation) needs --speed")
        if not (np.isfinite(speed) and speed > 0):
            raise InputError(f"--speed: must be positive, got {speed!r}")
        x, y = series.x * speed, series.y
    else:
        x, y = series.x, series.y
    x, y, _ = uniform_profile(x, y, str(path))
    result = classify_profile(x, y)
    summary = result.summary()
    if figure is not None:
        from equiroad.io.atomic import check_output_path
        from equiroad.report.figures import classification_figure

        check_output_path(figure, overwrite=True)
        classification_figure(result, figure)
        summary["figure"] = str(figure)
    if as_json:
        _emit_json(summary)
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
    as_json: JsonOption = False,
) -> None:
    """International Roughness Index (Sayers 1986 / ASTM E1926), m/km."""
    import warnings

    from equiroad.io.profile import read_series
    from equiroad.road.iri import international_roughness_index

    series = read_series(path)
    if series.kind != "profile":
        raise InputError(f"{path}: the IRI needs a profile (distance, elevation)")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = international_roughness_index(series.x, series.y, segment, str(path))
    for w in caught:
        sys.stderr.write(f"equiroad: warning: {w.message}\n")
    summary = result.summary()
    if as_json:
        _emit_json(summary)
        return
    typer.echo(f"{path}: IRI {summary['iri']:.4g} m/km")
    for s in summary["segments"]:
        typer.echo(f"  {s['start_m']:.6g}-{s['end_m']:.6g} m: {s['iri']:.4g} m/km")


study_app = typer.Typer(help="Studies beyond the paper.", no_args_is_help=True)
app.add_typer(study_app, name="study")


@study_app.command("noise")
def study_noise(
    as_json: JsonOption = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Folder for noise_cases.csv and the summary.")
    ] = None,
    highpass: Annotated[
        list[float] | None,
        typer.Option("--highpass", help="Drift-removal cut-offs to compare (Hz); repeatable."),
    ] = None,
    duration: Annotated[float, typer.Option("--duration", help="Record length (s).")] = 30.0,
    seed: Annotated[int, typer.Option("--seed", help="Seed of roads and noise.")] = 0,
    methods: Annotated[
        str | None,
        typer.Option("--estimators", help="Comma-separated subset of the study's estimators."),
    ] = None,
    model: ModelOption = None,
) -> None:
    """ISO 8608 roads A-D at 10/20/30 m/s with noise, offset and drift (paper Section 5)."""
    from equiroad.cli.progress import progress_bar
    from equiroad.studies.noise_study import (
        DRIFT_M_S3,
        ESTIMATORS,
        OFFSET_M_S2,
        run_noise_study,
        summarise,
    )

    vehicle = _load_model(model)
    chosen = ESTIMATORS
    if methods is not None:
        names = [m.strip() for m in methods.split(",") if m.strip()]
        unknown = [m for m in names if m not in ESTIMATORS]
        if unknown or not names:
            raise InputError(
                f"--estimators: unknown {unknown[0] if unknown else 'empty list'!r}; "
                f"choose from: {', '.join(ESTIMATORS)}"
            )
        chosen = {m: ESTIMATORS[m] for m in names}
    cutoffs = (None, 0.1, 0.3) if not highpass else (None, *highpass)
    for value in cutoffs[1:]:
        if not (np.isfinite(value) and 0 < value < 25):
            raise InputError(f"--highpass: cut-off must be between 0 and 25 Hz, got {value!r}")
    if not (np.isfinite(duration) and duration >= 5):
        raise InputError(f"--duration: at least 5 s are needed, got {duration!r}")
    if out is not None and ((out.exists() and not out.is_dir()) or not out.parent.is_dir()):
        raise InputError(f"{out}: --out must be a folder in an existing folder")
    with progress_bar() as update:
        cases = run_noise_study(
            vehicle, duration_s=duration, highpass_hz=cutoffs, seed=seed, estimators=chosen,
            progress=update,
        )  # fmt: skip
    rows = summarise(cases)
    summary = {
        "offset_m_s2": OFFSET_M_S2,
        "drift_m_s3": DRIFT_M_S3,
        "duration_s": duration,
        "summary": rows,
        "cases": [c.__dict__ for c in cases],
    }
    if out is not None:
        from equiroad.io.atomic import atomic_write

        out.mkdir(exist_ok=True)
        with atomic_write(out / "noise_cases.csv") as handle:
            names = list(cases[0].__dict__)
            handle.write(",".join(names) + "\n")
            for c in cases:
                handle.write(",".join("" if v is None else str(v) for v in c.__dict__.values()))
                handle.write("\n")
        with atomic_write(out / "noise_summary.json") as handle:
            json.dump(rows, handle, indent=2)
    if as_json:
        _emit_json(summary)
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Noise study: mean over classes A-D and speeds 10/20/30 m/s")
    names = ("noise", "offset, drift", "estimator", "high-pass", "in-band error", "corr.")
    for name in (*names, "max |error|"):
        table.add_column(name)
    for r in rows:
        table.add_row(
            f"{r['noise_pct']:g} %",
            "yes" if r["offset_drift"] else "no",
            r["estimator"],
            "off" if r["highpass_hz"] is None else f"{r['highpass_hz']:g} Hz",
            f"{r['mean_error_pct']:.2f} %",
            f"{r['mean_correlation']:.5f}",
            f"{r['max_abs_error_m']:.3g} m",
        )
    Console().print(table)


@app.command()
def compare(
    as_json: JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", help="Folder for compare.json.")] = None,
    model: ModelOption = None,
    report: ReportOption = None,
) -> None:
    """Every estimator on the paper's suite and on noisy ISO roads, beside the Wiener bound."""
    from equiroad.cli.progress import progress_bar
    from equiroad.studies.compare import run_comparison

    vehicle = _load_model(model)
    if out is not None and ((out.exists() and not out.is_dir()) or not out.parent.is_dir()):
        raise InputError(f"{out}: --out must be a folder in an existing folder")
    _check_report_options(report, None)
    examples = {} if report is not None else None
    with progress_bar() as update:
        result = run_comparison(vehicle, progress=update, examples=examples)
    if report is not None:
        from equiroad.report.pages import comparison_report, run_metadata

        meta = run_metadata(
            "compare", {"estimators": ", ".join(r["method"] for r in result["estimators"])},
            {"model": vehicle}, () if model is None else (model,),
        )  # fmt: skip
        index = comparison_report(result, examples, report, meta)
    if out is not None:
        from equiroad.io.atomic import atomic_write

        out.mkdir(exist_ok=True)
        with atomic_write(out / "compare.json") as handle:
            json.dump(result, handle, indent=2)
    if as_json:
        _emit_json(result | ({"report": str(index)} if report is not None else {}))
        return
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
    if report is not None:
        typer.echo(f"report: {index}")


@app.command()
def info(
    path: Annotated[Path, typer.Argument(help="A recording (csv, rsp/tim/drv, mat).")],
    file_format: Annotated[
        str | None, typer.Option("--format", help="csv, rpc3 or mat (default: by extension).")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """List a recording's channels, units, sample rates and durations."""
    from equiroad.io.formats import describe, read_recording

    summary = describe(read_recording(path, file_format))
    if as_json:
        _emit_json(summary)
        return
    for ch in summary["channels"]:
        typer.echo(
            f"{ch['name']:<24} {ch['unit'] or '-':<8} {ch['fs']:>10g} Hz "
            f"{ch['samples']:>10} samples {ch['duration_s']:>10.4g} s"
        )


@app.command()
def convert(
    source: Annotated[Path, typer.Argument(help="Input recording.")],
    target: Annotated[Path, typer.Argument(help="Output recording.")],
    format_in: Annotated[str | None, typer.Option("--format-in", help="Input format.")] = None,
    format_out: Annotated[str | None, typer.Option("--format-out", help="Output format.")] = None,
    force: ForceOption = False,
) -> None:
    """Convert a recording between csv, RPC III and MAT."""
    from equiroad.io.atomic import check_output_path
    from equiroad.io.formats import format_of, read_recording, write_recording

    format_of(target, format_out)
    check_output_path(target, overwrite=force, inputs=(source,))
    recording = read_recording(source, format_in)
    write_recording(target, recording, format_out, overwrite=force)
    typer.echo(f"wrote {target}: {len(recording.channels)} channels")


@app.command()
def batch(
    inputs: Annotated[list[Path], typer.Argument(help="Recordings to reconstruct.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder (created).")],
    config: Annotated[
        Path | None,
        typer.Option("--config", help="TOML: model tables and a [reconstruct] table."),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address (equiroad[dask]).")
    ] = None,
    report: ReportOption = None,
    speed: SpeedOption = None,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct many recordings: progress, summary table, resumable, bad files skipped."""
    from equiroad.batch.run import run_batch
    from equiroad.cli.progress import progress_bar
    from equiroad.executors import open_executor

    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: -o must be a folder")
    if not out.parent.is_dir():
        raise InputError(f"{out}: parent folder '{out.parent}' does not exist")
    _check_report_options(report, speed)
    out.mkdir(exist_ok=True)
    if report is not None:
        report.mkdir(exist_ok=True)
    from equiroad.report.pages import invocation

    command_line = invocation()
    with open_executor(scheduler) as pool, progress_bar() as update:
        results = run_batch(
            inputs, out, config, executor=pool,
            progress=lambda done, total: update("batch", done, total),
            report_dir=report, speed_m_s=speed, command_line=command_line,
        )  # fmt: skip
    rows = []
    for r in results:
        if r["channels"]:
            for ch in r["channels"]:
                rows.append({"file": r["file"], **ch, "status": r["status"]})
        else:
            rows.append({"file": r["file"], "channel": "", "status": r["status"]})
    from equiroad.io.atomic import atomic_write

    with atomic_write(out / "summary.csv") as handle:
        names = ["file", "channel", "duration_s", "rms_accel_error", "rms_excitation", "status"]
        handle.write(",".join(names) + "\n")
        for row in rows:
            handle.write(
                ",".join(
                    f'"{row.get(k, "")}"' if k in ("file", "status") else str(row.get(k, ""))
                    for k in names
                )
                + "\n"
            )
    failed = sum(1 for r in results if r["status"].startswith("error"))
    index = None
    if report is not None:
        index = _batch_report(report, rows, results, config, command_line)
    if as_json:
        payload = {"files": results, "failed": failed, "summary": str(out / "summary.csv")}
        _emit_json(payload | ({"report": str(index)} if index else {}))
    else:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"batch: {len(results)} files, {failed} failed")
        for name in (
            "file",
            "channel",
            "duration s",
            "RMS accel. error",
            "excitation RMS",
            "status",
        ):
            table.add_column(name)
        for row in rows:
            table.add_row(
                Path(row["file"]).name,
                row.get("channel", ""),
                f"{row['duration_s']:.4g}" if "duration_s" in row else "",
                f"{row['rms_accel_error']:.4g}" if "rms_accel_error" in row else "",
                f"{row['rms_excitation'] * 1e3:.4g} mm" if "rms_excitation" in row else "",
                row["status"],
            )
        Console(width=140).print(table)
        if index is not None:
            typer.echo(f"report: {index}")
    if failed == len(results):
        raise typer.Exit(1)


def _batch_report(report: Path, rows, results, config, command_line) -> Path:
    """The batch summary page, linking each recording's own report."""
    from equiroad.report.pages import batch_summary_report, run_metadata

    links = {}
    for r in results:
        page = Path(r["report"]) if r.get("report") else None
        if page is not None and page.is_file():
            links[r["file"]] = page.relative_to(report).as_posix()
    inputs = [] if config is None else [config]
    meta = run_metadata(
        "batch", {"recordings": len(results)}, None, inputs, command_line=command_line
    )
    return batch_summary_report(rows, links, report, meta)


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app and map errors to one line on stderr and an exit code."""
    args = sys.argv[1:] if argv is None else argv
    debug = "--debug" in args
    try:
        result = app(args=args, prog_name="equiroad", standalone_mode=False)
        return result if isinstance(result, int) else 0
    except typer.Exit as exc:
        return exc.exit_code
    except typer.Abort:
        sys.stderr.write("equiroad: aborted\n")
        return 130
    except KeyboardInterrupt:
        sys.stderr.write("equiroad: interrupted\n")
        return 130
    except EquiroadError as exc:
        if debug:
            raise
        sys.stderr.write(f"equiroad: error: {_one_line(str(exc))}\n")
        return exc.exit_code
    except Exception as exc:
        # usage errors of the command-line parser (typer's click) carry their exit code
        if debug or not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):
            raise
        sys.stderr.write(f"equiroad: error: {_one_line(exc.format_message())}\n")
        return int(exc.exit_code)


def _one_line(message: str) -> str:
    return " ".join(message.split())


def run() -> None:  # pragma: no cover - console-script shim
    """Console-script entry point."""
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    run()
