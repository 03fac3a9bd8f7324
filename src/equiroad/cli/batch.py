"""``equiroad batch``: many recordings, resumable, on local processes or Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    ForceOption,
    JsonOption,
    ReportOption,
    SpeedOption,
    command_app,
    deprecated,
    emit_json,
)

__all__ = [
    "batch",
]

app = command_app()


@app.command()
def batch(
    inputs: Annotated[list[Path], typer.Argument(help="Recordings to reconstruct.")],
    out: Annotated[
        Path | None, typer.Option("--out", help="Output folder (created). Required.")
    ] = None,
    old_out: Annotated[
        Path | None, typer.Option("-o", hidden=True, help="Deprecated: --out.")
    ] = None,
    config: Annotated[
        Path | None,
        typer.Option("--config", help="TOML: model tables and a [reconstruct] table."),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address (equiroad[dask]).")
    ] = None,
    report: ReportOption = None,
    speed: SpeedOption = None,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct many recordings: progress, summary table, resumable, bad files skipped."""
    from equiroad.batch.run import batch_to
    from equiroad.cli.progress import progress_bar
    from equiroad.errors import InputError
    from equiroad.executors import open_executor
    from equiroad.report.pages import invocation

    if old_out is not None:
        if out is not None:
            raise InputError("give the output folder once: --out (-o is its old spelling)")
        deprecated("batch -o DIR", "--out DIR")
        out = old_out
    if out is None:
        raise InputError("Missing option '--out' (the output folder)")
    command_line = invocation()
    with open_executor(scheduler) as pool, progress_bar() as update:
        done = batch_to(
            inputs, out, config, executor=pool,
            progress=lambda k, total: update("batch", k, total),
            report_dir=report, speed_m_s=speed, command_line=command_line, overwrite=force,
        )  # fmt: skip
    results, rows, failed, index = done["files"], done["rows"], done["failed"], done["report"]
    if as_json:
        payload = {"files": results, "failed": failed, "summary": str(done["summary"])}
        emit_json(payload | ({"report": str(index)} if index else {}))
    else:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"batch: {len(results)} files, {failed} failed")
        for name in ("file", "channel", "duration s", "RMS accel. error", "excitation RMS"):
            table.add_column(name)
        table.add_column("status")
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
