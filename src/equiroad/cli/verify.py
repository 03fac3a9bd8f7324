"""``equiroad verify`` and ``equiroad demo``: the paper's Section 4, ours beside theirs."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    DtOption,
    GainsOption,
    JsonOption,
    KdOption,
    KiOption,
    KpOption,
    LoopOption,
    ModelOption,
    ReportOption,
    command_app,
    deprecated,
    emit_json,
)

__all__ = [
    "demo",
    "parse_percentage",
    "print_table",
    "verify",
]

app = command_app()


def parse_percentage(text: str, flag: str) -> float:
    """``"5"`` or ``"5%"`` as 5.0; a clear error naming ``flag`` otherwise."""
    from equiroad.errors import InputError

    try:
        value = float(str(text).strip().removesuffix("%"))
    except ValueError:
        raise InputError(f"{flag}: expected a percentage like 5 or 5%, got {text!r}") from None
    return value


def print_table(summary: dict) -> None:
    """The paper-vs-ours table of a verification summary."""
    from rich.console import Console
    from rich.table import Table

    paper = summary["paper"]
    best = summary.get("recommended")
    table = Table(title="Paper Section 4 verification: ours vs the paper")
    columns = ["case", "ours", "oracle |1-T|", "paper"]
    if best is not None:
        columns.append(f"recommended ({best['method']})")
    for name in columns:
        table.add_column(name, justify="right" if name != "case" else "left")

    def fmt(value, unit=""):
        return "not stated" if value is None else f"{value:.2f}{unit}"

    def extra(text: str) -> list[str]:
        return [] if best is None else [text]

    for k, (ours, theirs) in enumerate(zip(summary["sines"], paper["sines"], strict=True)):
        table.add_row(
            f"sine {ours['frequency_hz']:g} Hz: max error",
            fmt(ours["max_error_pct"], " %"),
            fmt(ours["oracle_error_pct"], " %"),
            fmt(theirs["max_error_pct"], " %"),
            *extra(f"{best['sines'][k]['max_error_pct']:.2g} %" if best else ""),
        )
    c, pc = summary["chirp"], paper["chirp"]
    bc = best["chirp"] if best else {}
    table.add_row(
        "chirp: max |magnitude error|",
        f"{c['max_magnitude_error_pct']:.2f} % at {c['at_frequency_hz']:.2f} Hz",
        "",
        f"{pc['max_magnitude_error_pct']:.2f} % at {pc['at_frequency_hz']:.2f} Hz",
        *extra(f"{bc['max_magnitude_error_pct']:.2g} % at {bc['at_frequency_hz']:.2f} Hz"
               if best else ""),
    )  # fmt: skip
    table.add_row(
        "chirp: phase at 30 Hz",
        f"{c['phase_deg_at_30hz']:.2f} deg",
        "",
        f"|phase| ≈ {pc['phase_deg_at_30hz']:.0f} deg",
        *extra(f"{bc['phase_deg_at_30hz']:.2g} deg" if best else ""),
    )
    Console().print(table)
    typer.echo(
        f"gains kp={summary['kp']:g} ki={summary['ki']:g} kd={summary['kd']:g} "
        f"({summary['loop']} loop), internal step {summary['dt']:g} s, measurement at "
        f"{summary['fs']:g} Hz"
        + (f", noise {summary['noise_pct']:g} %" if summary["noise_pct"] else "")
    )
    if best is not None:
        typer.echo(
            f"recommended: equiroad's default, the causal model inverse ({best['method']}), on "
            "the same records from rest, measured as a sensor samples the continuous car; "
            "--method vrpc or --paper gives the paper's loop"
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
    add_noise: Annotated[
        str | None,
        typer.Option("--add-noise", help="White noise added to the measurement, % of its RMS [0]."),
    ] = None,
    old_noise: Annotated[
        float | None, typer.Option("--noise", hidden=True, help="Deprecated: --add-noise.")
    ] = None,
    dt: DtOption = None,
    fs: Annotated[
        float, typer.Option("--fs", help="Sample rate of the simulated measurement (Hz).")
    ] = 10_000.0,
    report: ReportOption = None,
) -> None:
    """Run the paper's Section 4 verification (sines 1/5/12/25 Hz, chirp 0.1-30 Hz)."""
    from equiroad.cli.progress import progress_bar
    from equiroad.constants import PAPER_DT_S
    from equiroad.io.gains_file import resolve_gains
    from equiroad.io.model_file import load_model_or_default
    from equiroad.methods.vrpc.common import check_loop
    from equiroad.workflows.verification import verify_to

    chosen = resolve_gains(gains, kp, ki, kd, loop, dt)
    noise_pct = 0.0
    if old_noise is not None:
        deprecated("verify --noise PCT", "--add-noise PCT")
        noise_pct = old_noise
    if add_noise is not None:
        noise_pct = parse_percentage(add_noise, "--add-noise")
    vehicle = load_model_or_default(model)
    with progress_bar() as update:
        summary = verify_to(
            vehicle, chosen["kp"], chosen["ki"], chosen["kd"],
            chosen.get("dt", PAPER_DT_S), fs, check_loop(chosen["loop"]), noise_pct, out,
            report, model, progress=update,
        )  # fmt: skip
    if as_json:
        emit_json(summary)
    else:
        print_table(summary)


@app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="Folder for the demo's results.")] = Path(
        "equiroad-demo"
    ),
) -> None:
    """The main job on the embedded default: verify into ./equiroad-demo/, print the table."""
    from equiroad.cli.progress import progress_bar
    from equiroad.workflows.verification import verify_to

    with progress_bar() as update:
        summary = verify_to(out=out, report=out / "report", progress=update, recommended=True)
    print_table(summary)
