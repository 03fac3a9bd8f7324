"""Progress bars on stderr, shown only when stderr is a terminal."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any

__all__ = [
    "progress_bar",
]


@contextlib.contextmanager
def progress_bar(enabled: bool | None = None) -> Iterator[Callable[[str, int, int], None]]:
    """Yield ``update(task_name, done, total)``; a rich bar on a terminal, else silent.

    Parameters
    ----------
    enabled : bool, optional
        Show the bar (default: when stderr is a terminal).
    """
    show = sys.stderr.isatty() if enabled is None else enabled
    if not show:
        yield lambda name, done, total: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    tasks: dict[str, Any] = {}
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>5.1f}%"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as bar:

        def update(name: str, done: int, total: int) -> None:
            if name not in tasks:
                tasks[name] = bar.add_task(name, total=total)
            bar.update(tasks[name], completed=done)

        yield update
