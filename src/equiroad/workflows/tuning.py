"""Tuning with its files: ``equiroad tune`` (grid or analytic, heat maps, gains file,
report)."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

from equiroad.constants import PAPER_DT_S
from equiroad.errors import InputError
from equiroad.io.atomic import (
    all_or_nothing,
    check_output_dir,
    check_output_path,
    make_output_dir,
)
from equiroad.io.gains_file import write_gains
from equiroad.methods.vrpc.common import check_loop

__all__ = ["tune_to"]


def tune_to(
    model: Any = None,
    kp_range: str = "1:91:10",
    ki_range: str = "0:100:10",
    kd_range: str = "0:0.2:10",
    dt: float = PAPER_DT_S,
    analytic: bool = False,
    loop: str = "explicit",
    excitation: str | Path | None = None,
    measured: str | Path | None = None,
    duration_s: float = 30.0,
    seed: int = 0,
    out: str | Path = "equiroad-tune",
    gains_file: str | Path | None = None,
    overwrite: bool = False,
    report: str | Path | None = None,
    model_file: str | Path | None = None,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    column: str | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    read_options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Tune kp, ki, kd on a training case; write errors, heat maps, gains and a report.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    kp_range, ki_range, kd_range : str
        ``"low:high:count"`` each.
    dt : float
        Largest internal step (s).
    analytic : bool
        Tune from the closed-loop response (linear model) instead of the grid.
    loop : {"explicit", "implicit"}
    excitation, measured : str or Path, optional
        A training pair of files (true excitation, measured acceleration); the default
        training road otherwise.
    duration_s : float
        Length (s) of the default training road.
    seed : int
        Seed of the default training road.
    out : str or Path
        Folder for ``errors.npz``, ``errors.csv`` and the heat maps (created).
    gains_file : str or Path, optional
        Gains JSON to write with the best gains (for ``--gains``).
    overwrite : bool
        Replace an existing gains file.
    report : str or Path, optional
        Folder for the HTML report.
    model_file : str or Path, optional
        The file the model came from (listed in the report).
    executor : Executor, optional
        Where the grid runs (a local process pool by default).
    progress : callable, optional
        ``progress(done, total)`` over the grid.
    column, units, resample_hz, read_options : optional
        How the training pair is read, as every command reads a recording: the
        acceleration's channel [``accel_unsprung``], ``--units``, ``--resample`` and the
        reader's options (:func:`~equiroad.workflows.identification.read_calibration`).

    Returns
    -------
    dict
        The tuning summary (``best``, ``grid_shape``, ``unstable_count``, ``wall_s``,
        ...), with ``files``, ``output`` and ``report`` where written.
    """
    import math

    from equiroad.models.quarter_car import QuarterCar
    from equiroad.report.figures import tuning_heatmaps
    from equiroad.tuning import (
        analytic_tune,
        default_training_case,
        grid_tune,
    )
    from equiroad.tuning.ranges import parse_ranges

    vehicle = QuarterCar.paper() if model is None else model
    loop = check_loop(loop)
    ranges = parse_ranges(kp_range, ki_range, kd_range)
    if (excitation is None) != (measured is None):
        raise InputError("--excitation and --measured go together (a training pair)")
    if gains_file is not None:
        sources = tuple(p for p in (excitation, measured, model_file) if p is not None)
        check_output_path(gains_file, overwrite=overwrite, inputs=sources)
    out = check_output_dir(out, "--out", overwrite=overwrite)
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report, (gains_file, excitation, measured))
    if excitation is not None:
        assert measured is not None  # checked above: a pair
        case = _training_pair(excitation, measured, column, units, resample_hz, read_options)
    else:
        if not (math.isfinite(duration_s) and duration_s >= 2.0):
            raise InputError(f"at least 2 s are needed, got {duration_s!r}", "duration_s")
        case = default_training_case(vehicle, duration_s=duration_s, seed=seed)
    if analytic:
        result = analytic_tune(case, vehicle, *ranges, dt=dt, loop=loop)
        grid, summary = result.grid, result.summary()
    else:
        grid = grid_tune(
            case, vehicle, *ranges, dt=dt, loop=loop, executor=executor, progress=progress
        )
        summary = grid.summary()
    with all_or_nothing(out):  # a full disk at the figure: no errors.csv left alone
        make_output_dir(out)
        files = grid.save(out) + tuning_heatmaps(grid, out)
    summary["files"] = [str(p) for p in files]
    best = summary["best"]
    if gains_file is not None and best["kp"] is not None:
        write_gains(
            gains_file, best | {"loop": loop, "dt": grid.dt, "method": summary["method"]},
            overwrite,
        )  # fmt: skip
        summary["output"] = str(gains_file)
    if report is not None:
        inputs = [p for p in (excitation, measured, model_file) if p is not None]
        summary["report"] = str(
            _tuning_report(report, grid, summary, case, vehicle, loop, dt, inputs)
        )
    return summary


def _tuning_report(report, grid, summary, case, vehicle, loop, dt, inputs) -> Path:
    """The training case run with the best gains, heat maps and metadata."""
    from equiroad.methods.conditioning.steps import Conditioning
    from equiroad.methods.reconstruct import reconstruct
    from equiroad.report.pages import run_metadata, tuning_report

    best = summary["best"]
    rec = None
    if best["kp"] is not None:
        # as the grid judged it: Virtual RPC on the training record as it is, from rest
        rec = reconstruct(
            case.accel, case.fs, vehicle, "vrpc", conditioning=Conditioning.as_measured(),
            kp=best["kp"], ki=best["ki"], kd=best["kd"], dt=dt, loop=loop,
        )  # fmt: skip
    settings = {"loop": loop, "dt": dt, "training": case.source}
    settings |= {f"best {k}": best[k] for k in ("kp", "ki", "kd")}
    meta = run_metadata("tune", settings, {"model": vehicle}, inputs)
    return tuning_report(grid, summary, rec, case.excitation, report, meta)


def _training_pair(excitation, measured, column, units, resample_hz, read_options):
    """A user's training pair, read as ``identify`` reads a calibration record."""
    from equiroad.analysis.checks import check_signal
    from equiroad.tuning.training import TrainingCase
    from equiroad.workflows.identification import read_calibration

    name = "accel_unsprung"
    responses, fs, road = read_calibration(measured, excitation, [name],
                                           {name: column} if column else None, units,
                                           resample_hz, read_options)  # fmt: skip
    check_signal(responses[name], fs, f"{measured}: channel {column or name!r}")
    return TrainingCase(road, responses[name], fs, f"{excitation} + {measured}")
