"""``equiroad tune``: the PID gains of Virtual RPC, by grid or analytically."""

from __future__ import annotations

import types
from pathlib import Path
from typing import Annotated, Any

import typer

from equiroad.cli.common import (
    READING,
    DecimalOption,
    DelimiterOption,
    DtOption,
    ForceOption,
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
    single_column,
)

__all__ = [
    "tune",
]

app = command_app()

#: The paper's grid: kp, ki, kd ranges (low:high:count).
GRID_BOX = ("1:91:10", "0:100:10", "0:0.2:10")
#: The default box of ``--analytic``: wide, as a gain set costs milliseconds there.
ANALYTIC_BOX = ("0:5000:11", "0:1000:3", "0:50:11")


Excitation = Annotated[
    Path | None,
    typer.Option("--excitation", help="Training pair: the true excitation (m), any format."),
]
Measured = Annotated[
    Path | None,
    typer.Option("--measured", help="Training pair: the measured wheel acceleration, any "
                 "format, on the excitation's samples."),
]  # fmt: skip
KpRange = Annotated[
    str | None, typer.Option("--kp-range", help="low:high:count [1:91:10; --analytic 0:5000:11]")
]
KiRange = Annotated[
    str | None, typer.Option("--ki-range", help="low:high:count [0:100:10; --analytic 0:1000:3]")
]
KdRange = Annotated[
    str | None, typer.Option("--kd-range", help="low:high:count [0:0.2:10; --analytic 0:50:11]")
]
Analytic = Annotated[
    bool, typer.Option("--analytic", help="Tune from the closed-loop response (linear model).")
]
Loop = Annotated[str, typer.Option("--loop", help="explicit or implicit.")]
Scheduler = Annotated[
    str | None, typer.Option("--scheduler", help="Dask scheduler address (equiroad[dask]).")
]
SchedulerTimeout = Annotated[
    float, typer.Option("--scheduler-timeout", help="Seconds to wait for the scheduler.")
]
Output = Annotated[
    Path | None, typer.Option("-o", "--output", help="Gains JSON to write (for --gains).")
]
Out = Annotated[
    Path, typer.Option("--out", help="Folder for errors.npz, errors.csv and heat maps.")
]
Seed = Annotated[int, typer.Option("--seed", help="Seed of the default training road.")]
Duration = Annotated[
    float, typer.Option("--duration", help="Length of the default training road (s).")
]
Column = Annotated[
    list[str] | None,
    typer.Option("--column", help="The training pair's acceleration channel [accel_unsprung].",
                 rich_help_panel=READING),
]  # fmt: skip


@app.command()
def tune(
    excitation: Excitation = None,
    measured: Measured = None,
    model: ModelOption = None,
    kp_range: KpRange = None,
    ki_range: KiRange = None,
    kd_range: KdRange = None,
    dt: DtOption = None,
    analytic: Analytic = False,
    loop: Loop = "explicit",
    scheduler: Scheduler = None,
    scheduler_timeout: SchedulerTimeout = 10.0,
    output: Output = None,
    out: Out = Path("equiroad-tune"),
    seed: Seed = 0,
    duration: Duration = 30.0,
    report: ReportOption = None,
    column: Column = None,
    units: UnitsOption = None,
    resample: ResampleOption = None,
    file_format: FormatOption = None,
    delimiter: DelimiterOption = None,
    decimal: DecimalOption = None,
    time_column: TimeColumnOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Tune kp, ki, kd: the paper's grid (fast, parallel) or analytically."""
    job = types.SimpleNamespace(**locals())
    from equiroad.cli.reconstruct_whole_car import whole_car

    _check_reading(job)
    car = whole_car(model)
    if car is not None:
        from equiroad.cli.tune_whole_car import tune_whole_car

        tune_whole_car(car, analytic, (kp_range, ki_range, kd_range), dt, loop,
                        {"--excitation": excitation, "--measured": measured,
                         "--report": report, "--scheduler": scheduler}, seed, as_json,
                        output, force)  # fmt: skip
        return
    summary = _tuned(job)
    if as_json:
        emit_json(summary)
        return
    _echo_tuned(job, summary)


def _check_reading(job) -> None:
    """The flags that read a training pair only with one, and no scheduler for the
    analytic tuning."""
    from equiroad.errors import InputError

    if job.analytic and job.scheduler is not None:
        raise InputError("--scheduler has no effect with --analytic (nothing to distribute)")
    reading = {"--column": job.column, "--units": job.units, "--resample": job.resample,
               "--format": job.file_format, "--delimiter": job.delimiter,
               "--decimal": job.decimal, "--time-column": job.time_column}  # fmt: skip
    given = next((flag for flag, value in reading.items() if value is not None), None)
    if given is not None and job.excitation is None:
        raise InputError(f"{given}: reads a training pair (--excitation and --measured)")


def _tuned(job) -> dict:
    """A quarter car's gains tuned, on the grid (in a pool) or analytically."""
    import contextlib

    from equiroad.cli.progress import progress_bar
    from equiroad.constants import PAPER_DT_S
    from equiroad.executors import open_executor
    from equiroad.io.model_file import load_model_or_default
    from equiroad.tuning.ranges import parse_ranges
    from equiroad.workflows.tuning import tune_to

    vehicle = load_model_or_default(job.model)
    # the paper's box for the grid; a box that suits analytic tuning for --analytic (the
    # paper's box gives 9.8 % at 25 Hz there, this one 0.19 %: docs/guide/tuning.md)
    box = ANALYTIC_BOX if job.analytic else GRID_BOX
    kp_range, ki_range, kd_range = (
        given if given is not None else default
        for given, default in zip((job.kp_range, job.ki_range, job.kd_range), box, strict=True)
    )
    settings: dict[str, Any] = dict(
        kp_range=kp_range, ki_range=ki_range, kd_range=kd_range,
        dt=PAPER_DT_S if job.dt is None else job.dt, analytic=job.analytic, loop=job.loop,
        excitation=job.excitation, measured=job.measured, duration_s=job.duration,
        seed=job.seed, out=job.out, gains_file=job.output, overwrite=job.force,
        report=job.report, model_file=job.model,
        column=single_column(job.column, "acceleration"), units=job.units,
        resample_hz=job.resample,
        read_options=csv_options(job.delimiter, job.decimal, job.time_column, job.file_format),
    )  # fmt: skip
    parse_ranges(kp_range, ki_range, kd_range)  # before a scheduler is contacted
    pool = (
        contextlib.nullcontext(None)
        if job.analytic
        else open_executor(job.scheduler, timeout_s=job.scheduler_timeout)
    )
    with pool as executor, progress_bar() as update:
        return tune_to(
            vehicle, executor=executor,
            progress=lambda done, total: update("gain grid", done, total), **settings,
        )  # fmt: skip


def _echo_tuned(job, summary: dict) -> None:
    """The best gains, a gain on its range's border, the grid and the margins."""
    if job.report is not None:
        typer.echo(f"report: {summary['report']}")
    best = summary["best"]
    if best["kp"] is None:
        typer.echo("every gain set of the grid diverged")
    else:
        typer.echo(
            f"{summary['method']} tuning ({summary.get('loop', job.loop)} loop, "
            f"{summary.get('training', 'training case')}): best kp={best['kp']:.6g} "
            f"ki={best['ki']:.6g} kd={best['kd']:.6g}, error {best['error_m'] * 1e3:.4g} mm "
            f"({best['error_pct']:.3g} % of the band RMS)"
        )
    for b in summary.get("on_border", []):
        typer.echo(
            f"best {b['gain']} is on the {b['end']} end of its range ({b['value']:g}): the "
            f"optimum may lie outside; widen --{b['gain']}-range"
        )
    typer.echo(
        f"grid {'x'.join(map(str, summary['grid_shape']))}, {summary['unstable_count']} "
        f"unstable, {summary['wall_s']:.2f} s; files in {job.out}"
    )
    if "margins" in summary:
        m = summary["margins"]
        typer.echo(
            f"simulated error {summary['simulated_error_m'] * 1e3:.4g} mm; spectral radius "
            f"{m['spectral_radius']:.7f}, gain margin {m['gain_margin']:.3g}, "
            f"phase margin {m['phase_margin_deg']:.3g} deg"
        )
