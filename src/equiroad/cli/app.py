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

#: Acceleration units accepted by --units, as factors to m/s^2.
ACCEL_UNITS = {"m/s2": 1.0, "m/s^2": 1.0, "g": 9.80665, "mm/s2": 1e-3, "mm/s^2": 1e-3}

ModelOption = Annotated[
    Path | None, typer.Option("--model", help="Model TOML file with a [quarter_car] table.")
]
JsonOption = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout.")]
ForceOption = Annotated[bool, typer.Option("--force", help="Replace an existing output file.")]
KpOption = Annotated[float, typer.Option("--kp", help="Proportional gain.")]
KiOption = Annotated[float, typer.Option("--ki", help="Integral gain (1/s).")]
KdOption = Annotated[float, typer.Option("--kd", help="Derivative gain (s).")]
DtOption = Annotated[float, typer.Option("--dt", help="Largest internal step of the loop (s).")]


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


def _emit_json(payload: dict) -> None:
    sys.stdout.write(json.dumps(payload) + "\n")


@app.command()
def simulate(
    excitation: Annotated[Path, typer.Argument(help="CSV with columns time, excitation (m).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Responses CSV to write.")],
    model: ModelOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Simulate the quarter car: excitation in, wheel/body responses out.

    An optional column excitation_rate (m/s) gives h' for the tyre damper; without it
    h' is estimated by central differences.
    """
    from equiroad.io.csv import check_output_path, read_csv, write_csv
    from equiroad.models.simulate import simulate as run_simulation

    vehicle = _load_model(model)
    check_output_path(output, overwrite=force, inputs=(excitation,))
    table = read_csv(excitation)
    fs = table.sample_rate()
    h = table.column("excitation")
    rate = table.columns.get("excitation_rate")
    result = run_simulation(h, fs, vehicle, excitation_rate=rate)
    columns = result.columns()
    columns["time"] = table.column("time")
    write_csv(output, columns, overwrite=force, inputs=(excitation,))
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


@app.command()
def reconstruct(
    measured: Annotated[Path, typer.Argument(help="CSV with time and the wheel acceleration.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Excitation CSV to write.")],
    column: Annotated[
        str, typer.Option("--column", help="Acceleration column name.")
    ] = "accel_unsprung",
    units: Annotated[
        str, typer.Option("--units", help="Units of the acceleration column: m/s2, g, mm/s2.")
    ] = "m/s2",
    model: ModelOption = None,
    kp: KpOption = PAPER_GAINS["kp"],
    ki: KiOption = PAPER_GAINS["ki"],
    kd: KdOption = PAPER_GAINS["kd"],
    dt: DtOption = PAPER_DT,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct the excitation from a measured wheel acceleration (Virtual RPC)."""
    import time

    from equiroad.cli.progress import progress_bar
    from equiroad.io.csv import check_output_path, read_csv, write_csv
    from equiroad.methods.reconstruct import reconstruct as run_reconstruction

    if units not in ACCEL_UNITS:
        raise InputError(f"--units: unknown unit {units!r}; use one of m/s2, g, mm/s2")
    vehicle = _load_model(model)
    check_output_path(output, overwrite=force, inputs=(measured,))
    table = read_csv(measured)
    fs = table.sample_rate()
    accel = table.column(column) * ACCEL_UNITS[units]
    start = time.perf_counter()
    with progress_bar() as update:
        rec = run_reconstruction(
            accel, fs, vehicle, kp=kp, ki=ki, kd=kd, dt=dt,
            progress=lambda done, total: update("Virtual RPC", done, total),
        )  # fmt: skip
    wall = time.perf_counter() - start
    columns = rec.columns()
    columns["time"] = table.column("time")
    write_csv(output, columns, overwrite=force, inputs=(measured,))
    summary = {
        "output": str(output),
        "method": rec.method,
        "samples": int(accel.size),
        "fs": fs,
        "rms_accel_error": rec.rms_accel_error,
        "rms_accel_measured": float(np.sqrt(np.mean(accel**2))),
        "rms_excitation": float(np.sqrt(np.mean(rec.excitation**2))),
        "kp": kp,
        "ki": ki,
        "kd": kd,
        "dt": rec.parameters["dt"],
        "wall_s": wall,
    }
    if as_json:
        _emit_json(summary)
    else:
        typer.echo(
            f"wrote {output}: {accel.size} samples at {fs:g} Hz, RMS acceleration error "
            f"{rec.rms_accel_error:.4g} m/s² (measured RMS {summary['rms_accel_measured']:.4g})"
        )


def _run_verify(model: Path | None, kp: float, ki: float, kd: float, dt: float, fs: float, out):
    from equiroad.cli.progress import progress_bar
    from equiroad.studies.paper_verification import run_verification

    vehicle = _load_model(model)
    if out is not None:
        out = Path(out)
        if out.exists() and not out.is_dir():
            raise InputError(f"{out}: --out must be a folder")
        if not out.parent.is_dir():
            raise InputError(f"{out}: parent folder '{out.parent}' does not exist")
    with progress_bar() as update:
        result = run_verification(vehicle, kp=kp, ki=ki, kd=kd, dt=dt, fs=fs, progress=update)
    summary = result.summary()
    if out is not None:
        from equiroad.io.atomic import atomic_write

        out.mkdir(exist_ok=True)
        figures = result.save_figures(out)
        with atomic_write(out / "verification.json") as handle:
            json.dump(summary, handle, indent=2)
        summary["figures"] = [str(p) for p in figures]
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
        f"gains kp={summary['kp']:g} ki={summary['ki']:g} kd={summary['kd']:g}, "
        f"internal step {summary['dt']:g} s, measurement at {summary['fs']:g} Hz"
    )
    if "figures" in summary:
        typer.echo("figures: " + ", ".join(summary["figures"]))


@app.command()
def verify(
    as_json: JsonOption = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Folder for figures and verification.json.")
    ] = None,
    model: ModelOption = None,
    kp: KpOption = PAPER_GAINS["kp"],
    ki: KiOption = PAPER_GAINS["ki"],
    kd: KdOption = PAPER_GAINS["kd"],
    dt: DtOption = PAPER_DT,
    fs: Annotated[
        float, typer.Option("--fs", help="Sample rate of the simulated measurement (Hz).")
    ] = 10_000.0,
) -> None:
    """Run the paper's Section 4 verification (sines 1/5/12/25 Hz, chirp 0.1-30 Hz)."""
    summary = _run_verify(model, kp, ki, kd, dt, fs, out)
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
        None, PAPER_GAINS["kp"], PAPER_GAINS["ki"], PAPER_GAINS["kd"], PAPER_DT, 10_000.0, out
    )
    _print_table(summary)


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
