"""``equiroad study``: studies beyond the paper (``noise``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import JsonOption, ModelOption, command_app, deprecated, emit_json

__all__ = [
    "study",
    "study_noise",
]

app = command_app(help="Studies beyond the paper.", group=True)


@app.callback()
def study() -> None:
    """Studies beyond the paper."""


@app.command("noise")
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
    method: Annotated[
        list[str] | None,
        typer.Option("--method", help="Estimator to run (repeatable) [all of the study's]."),
    ] = None,
    old_estimators: Annotated[
        str | None, typer.Option("--estimators", hidden=True, help="Deprecated: --method.")
    ] = None,
    model: ModelOption = None,
) -> None:
    """ISO 8608 roads A-D at 10/20/30 m/s with noise, offset and drift (paper Section 5)."""
    from equiroad.cli.progress import progress_bar
    from equiroad.errors import InputError
    from equiroad.io.model_file import load_model_or_default
    from equiroad.studies.noise_study import ESTIMATORS, estimators_of
    from equiroad.workflows.studies import noise_study_to

    chosen = None
    if old_estimators is not None:
        deprecated("study noise --estimators LABELS", "--method NAME (repeatable)")
        names = [m.strip() for m in old_estimators.split(",") if m.strip()]
        unknown = [m for m in names if m not in ESTIMATORS]
        if unknown or not names:
            raise InputError(
                f"--estimators: unknown {unknown[0] if unknown else 'empty list'!r}; "
                f"choose from: {', '.join(ESTIMATORS)}"
            )
        chosen = {m: ESTIMATORS[m] for m in names}
    if method:
        chosen = (chosen or {}) | estimators_of([m.strip().lower() for m in method])
    vehicle = load_model_or_default(model)
    with progress_bar(title="study noise") as update:
        summary = noise_study_to(
            vehicle, duration, tuple(highpass or ()), seed, chosen, out, progress=update
        )
    if as_json:
        emit_json(summary)
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Noise study: mean over classes A-D, at 10/20/30 m/s (constant) and "
                        "on a 5 -> 30 -> 0 m/s drive with a stop")  # fmt: skip
    headers = ("speed", "noise", "offset, drift", "estimator", "high-pass", "in-band error",
               "corr.", "max |error|", "profile error")  # fmt: skip
    for name in headers:
        table.add_column(name)
    for r in summary["summary"]:
        profile = r.get("mean_profile_error_pct")
        table.add_row(
            r.get("speed_profile", "constant"),
            f"{r['noise_pct']:g} %",
            "yes" if r["offset_drift"] else "no",
            r["estimator"],
            "off" if r["highpass_hz"] is None else f"{r['highpass_hz']:g} Hz",
            f"{r['mean_error_pct']:.2f} %",
            f"{r['mean_correlation']:.5f}",
            f"{r['max_abs_error_m']:.3g} m",
            "-" if profile is None else f"{profile:.2f} %",
        )
    Console().print(table)
