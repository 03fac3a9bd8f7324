"""``equiroad methods``: the estimators, their options with units, models and targets."""

from __future__ import annotations

import typer

from equiroad.cli.common import JsonOption, command_app, emit_json

__all__ = [
    "methods",
]

app = command_app()


@app.command()
def methods(as_json: JsonOption = False) -> None:
    """List the estimators and their options (the estimator registry)."""
    from equiroad.cli.errors import FLAGS
    from equiroad.methods.registry import describe_estimators

    rows = describe_estimators()
    if as_json:
        emit_json({"methods": rows})
        return
    for row in rows:
        typer.echo(f"{row['name']}: {row['summary']}")
        typer.echo(f"  models: {row['models']}; targets: {', '.join(row['targets'])}")
        for opt in row["options"]:
            flag = FLAGS.get(opt["name"], "(Python only)")
            unit = f" [{opt['unit']}]" if opt["unit"] else ""
            typer.echo(
                f"  {opt['name']:<18} {flag:<14} default {opt['default']!r}{unit}: {opt['help']}"
                f" ({opt['accepts']})"
            )
