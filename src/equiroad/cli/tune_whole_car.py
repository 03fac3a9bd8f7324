"""``equiroad tune`` on a half or full car: each wheel's loop tuned analytically on the
coupled model."""

from __future__ import annotations

import typer

from equiroad.cli.common import emit_json

__all__ = ["tune_whole_car"]


def tune_whole_car(car, analytic, ranges, dt, loop, unused, seed, as_json, output,
                   force) -> None:  # fmt: skip
    """Each wheel's loop of a half or full car, tuned analytically on the coupled model.

    Parameters
    ----------
    car : HalfCar or FullCar
        The model file's car.
    analytic : bool
        ``--analytic`` (required: a whole car's grid is not built).
    ranges : tuple of str or None
        ``--kp-range``, ``--ki-range``, ``--kd-range``.
    dt : float or None
        The loop's largest internal step (s).
    loop : str
        ``explicit`` or ``implicit``.
    unused : dict
        Flags that are not a whole car's yet -> their values.
    seed : int
        The training road's seed.
    as_json : bool
        One JSON object on stdout.
    output : Path or None
        The gains file to write.
    force : bool
        Replace it.
    """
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
