"""``equiroad tune``: the PID gains of Virtual RPC, by grid or analytically."""

from __future__ import annotations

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


@app.command()
def tune(
    excitation: Annotated[
        Path | None,
        typer.Option("--excitation", help="Training pair: the true excitation (m), any format."),
    ] = None,
    measured: Annotated[
        Path | None,
        typer.Option(
            "--measured",
            help="Training pair: the measured wheel acceleration, any "
            "format, on the excitation's samples.",
        ),
    ] = None,
    model: ModelOption = None,
    kp_range: Annotated[
        str | None,
        typer.Option("--kp-range", help="low:high:count [1:91:10; --analytic 0:5000:11]"),
    ] = None,
    ki_range: Annotated[
        str | None,
        typer.Option("--ki-range", help="low:high:count [0:100:10; --analytic 0:1000:3]"),
    ] = None,
    kd_range: Annotated[
        str | None,
        typer.Option("--kd-range", help="low:high:count [0:0.2:10; --analytic 0:50:11]"),
    ] = None,
    dt: DtOption = None,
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
    column: Annotated[
        list[str] | None,
        typer.Option(
            "--column",
            help="The training pair's acceleration channel [accel_unsprung].",
            rich_help_panel=READING,
        ),
    ] = None,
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
    import contextlib

    from equiroad.cli.progress import progress_bar
    from equiroad.constants import PAPER_DT_S
    from equiroad.errors import InputError
    from equiroad.executors import open_executor
    from equiroad.io.model_file import load_model_or_default
    from equiroad.workflows.tuning import tune_to

    if analytic and scheduler is not None:
        raise InputError("--scheduler has no effect with --analytic (nothing to distribute)")
    from equiroad.cli.reconstruct import _whole_car

    reading = {"--column": column, "--units": units, "--resample": resample,
               "--format": file_format, "--delimiter": delimiter, "--decimal": decimal,
               "--time-column": time_column}  # fmt: skip
    given = next((flag for flag, value in reading.items() if value is not None), None)
    if given is not None and excitation is None:
        raise InputError(f"{given}: reads a training pair (--excitation and --measured)")
    car = _whole_car(model)
    if car is not None:
        _tune_whole_car(car, analytic, (kp_range, ki_range, kd_range), dt, loop,
                        {"--excitation": excitation, "--measured": measured,
                         "--report": report, "--scheduler": scheduler}, seed, as_json,
                        output, force)  # fmt: skip
        return
    vehicle = load_model_or_default(model)
    # the paper's box for the grid; a box that suits analytic tuning for --analytic (the
    # paper's box gives 9.8 % at 25 Hz there, this one 0.19 %: docs/guide/tuning.md)
    box = ANALYTIC_BOX if analytic else GRID_BOX
    kp_range, ki_range, kd_range = (
        given if given is not None else default
        for given, default in zip((kp_range, ki_range, kd_range), box, strict=True)
    )
    settings: dict[str, Any] = dict(
        kp_range=kp_range, ki_range=ki_range, kd_range=kd_range,
        dt=PAPER_DT_S if dt is None else dt, analytic=analytic, loop=loop,
        excitation=excitation, measured=measured, duration_s=duration, seed=seed, out=out,
        gains_file=output, overwrite=force, report=report, model_file=model,
        column=single_column(column, "acceleration"), units=units, resample_hz=resample,
        read_options=csv_options(delimiter, decimal, time_column, file_format),
    )  # fmt: skip
    from equiroad.tuning.ranges import parse_ranges

    parse_ranges(kp_range, ki_range, kd_range)  # before a scheduler is contacted
    pool = (
        contextlib.nullcontext(None)
        if analytic
        else open_executor(scheduler, timeout_s=scheduler_timeout)
    )
    with pool as executor, progress_bar() as update:
        summary = tune_to(
            vehicle, executor=executor,
            progress=lambda done, total: update("gain grid", done, total), **settings,
        )  # fmt: skip
    if as_json:
        emit_json(summary)
        return
    if report is not None:
        typer.echo(f"report: {summary['report']}")
    best = summary["best"]
    if best["kp"] is None:
        typer.echo("every gain set of the grid diverged")
    else:
        typer.echo(
            f"{summary['method']} tuning ({summary.get('loop', loop)} loop, "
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
        f"unstable, {summary['wall_s']:.2f} s; files in {out}"
    )
    if "margins" in summary:
        m = summary["margins"]
        typer.echo(
            f"simulated error {summary['simulated_error_m'] * 1e3:.4g} mm; spectral radius "
            f"{m['spectral_radius']:.7f}, gain margin {m['gain_margin']:.3g}, "
            f"phase margin {m['phase_margin_deg']:.3g} deg"
        )


def _tune_whole_car(car, analytic, ranges, dt, loop, unused, seed, as_json, output,
                    force) -> None:  # fmt: skip
    """Each wheel's loop of a half or full car, tuned analytically on the coupled model."""
    from equiroad.constants import PAPER_DT_S
    from equiroad.errors import InputError
    from equiroad.tuning.ranges import parse_range
    from equiroad.tuning.vehicle_tuning import PAPER_BOX, tune_vehicle_loops

    if not analytic:
        raise InputError("a whole car is tuned analytically (--analytic); its grid is not "
                         "built")  # fmt: skip
    given = [flag for flag, value in unused.items() if value is not None]
    if given:
        raise InputError(f"{given[0]}: not for a whole car yet (it is tuned on its road "
                         f"model)")  # fmt: skip
    if output is not None:
        from equiroad.io.atomic import check_output_path

        check_output_path(output, overwrite=force)
    box = tuple((parse_range(text, name).low, parse_range(text, name).high)
                if text is not None else default
                for text, name, default in zip(ranges, ("kp", "ki", "kd"), PAPER_BOX,
                                               strict=True))  # fmt: skip
    result = tune_vehicle_loops(car, dt=PAPER_DT_S if dt is None else dt, loop=loop, seed=seed,
                                box=box)  # fmt: skip
    summary = {"method": "analytic, coupled", "model": type(car).__name__,
               "common": result.common, "per_wheel": result.per_wheel,
               "paper_error_pct": result.paper_error_pct,
               "simulated_error_pct": result.simulated_error_pct,
               "spectral_radius": result.spectral_radius, "on_border": result.on_border,
               "box": [list(b) for b in box], "wall_s": result.wall_s}  # fmt: skip
    summary |= result.settings
    if output is not None:  # a gains file reconstruct --gains reads, a set per wheel
        from equiroad.io.gains_file import write_gains

        write_gains(output, summary, overwrite=force)
        summary["gains_file"] = str(output)
    if as_json:
        emit_json(summary)
        return
    for corner, row in result.per_wheel.items():
        typer.echo(f"{corner}: kp={row['kp']:.6g} ki={row['ki']:.6g} kd={row['kd']:.6g}, "
                   f"predicted in-band error {row['error_pct']:.3g} % (simulated "
                   f"{result.simulated_error_pct[corner]:.3g} %; the paper's gains "
                   f"{result.paper_error_pct[corner]:.3g} %)")  # fmt: skip
    typer.echo(f"spectral radius {result.spectral_radius:.7f}; {result.wall_s:.2f} s")
    for gain in result.on_border:
        typer.echo(f"best {gain} is on the edge of its range for some wheel: the optimum may "
                   f"lie outside; widen --{gain}-range")  # fmt: skip
