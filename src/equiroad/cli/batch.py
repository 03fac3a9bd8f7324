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

#: The text table's columns: summary.csv's, by the same names, in the same units.
TABLE_COLUMNS = ("file", "channel", "duration_s", "rms_accel_error_m_s2", "rms_excitation_m",
                 "status")  # fmt: skip


def _cell(row: dict, name: str) -> str:
    value = row.get(name, "")
    if name == "file":
        # a name that is not UTF-8 shown with a replacement character (the terminal's
        # encoding refuses the escapes Python keeps it in); summary.csv has its bytes
        shown = Path(str(value)).name
        return shown.encode("utf-8", "surrogateescape").decode("utf-8", "replace")
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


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
    keep_going: Annotated[
        bool,
        typer.Option(
            "--keep-going/--fail-fast",
            help="Every file is tried whatever fails (default), or none is started after "
            "the first failure. Either way the exit code is 1 when any file failed.",
        ),
    ] = True,
    force: ForceOption = False,
    as_json: JsonOption = False,
) -> None:
    """Reconstruct many recordings: progress, summary table, resumable, safe to kill.

    Exit code 0 when every file is ok (or has a warning), 1 when any failed; on Ctrl-C
    or SIGTERM, 130 or 143 after what finished is kept and summary.csv written. One
    batch at a time writes a folder (a lock file names it).
    """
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
            keep_going=keep_going,
        )  # fmt: skip
    results, rows, failed, index = done["files"], done["rows"], done["failed"], done["report"]
    if as_json:
        payload = {"files": results, "failed": failed, "summary": str(done["summary"])}
        emit_json(payload | ({"report": str(index)} if index else {}))
    else:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"batch: {len(results)} files, {failed} failed")
        for name in TABLE_COLUMNS:
            table.add_column(name)
        for row in rows:
            table.add_row(*(_cell(row, name) for name in TABLE_COLUMNS))
        Console(width=140).print(table)
        if index is not None:
            typer.echo(f"report: {index}")
    if failed:
        raise typer.Exit(1)
