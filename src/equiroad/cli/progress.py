"""Progress on stderr: a bar on a terminal, and for any long run one early estimate.

The estimate is printed once, in plain text (so it reaches logs too), as soon as 5 % of
the work or 2 s have passed: the time so far extrapolated by the share done. Runs whose
estimate is under :data:`ANNOUNCE_ABOVE_S` say nothing. The callers count work in units
that each cost about the same (samples, cases of one size).
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

__all__ = [
    "ANNOUNCE_ABOVE_S",
    "format_duration",
    "progress_bar",
]

#: Runs estimated to take longer than this (s) say so early on.
ANNOUNCE_ABOVE_S = 5.0
#: The estimate is made after this share of the work, or ...
_ANNOUNCE_SHARE = 0.05
#: ... after this much time (s), whichever comes first.
_ANNOUNCE_AFTER_S = 2.0


def format_duration(seconds: float) -> str:
    """``"40 s"``, ``"3.5 min"`` or ``"1.2 h"``.

    Parameters
    ----------
    seconds : float
        A duration (s).
    """
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def _estimator(stream=None) -> Callable[[str, int, int], None]:
    """``update(name, done, total)`` that prints the run's estimated length once."""
    start = time.perf_counter()
    said = False

    def update(name: str, done: int, total: int) -> None:
        nonlocal said
        if said or total <= 0 or not 0 < done < total:
            return
        elapsed = time.perf_counter() - start
        share = done / total
        if share < _ANNOUNCE_SHARE and elapsed < _ANNOUNCE_AFTER_S:
            return
        said = True
        estimate = elapsed / share
        if estimate >= ANNOUNCE_ABOVE_S:
            print(
                f"{name}: about {format_duration(estimate)} in all, "
                f"{format_duration(estimate - elapsed)} to go (from the first {100 * share:.0f} %)",
                file=stream or sys.stderr, flush=True,
            )  # fmt: skip

    return update


@contextlib.contextmanager
def progress_bar(
    enabled: bool | None = None, title: str | None = None
) -> Iterator[Callable[[str, int, int], None]]:
    """Yield ``update(task_name, done, total)``: a rich bar on a terminal, and the early
    estimate of the run's length (module notes) on stderr in any case.

    Parameters
    ----------
    enabled : bool, optional
        Show the bar (default: when stderr is a terminal).
    title : str, optional
        One bar under this name for every task name (whose ``done`` and ``total`` then
        count the whole run), and the estimate's name.
    """
    show = sys.stderr.isatty() if enabled is None else enabled
    estimated = _estimator()

    def estimate(name: str, done: int, total: int) -> None:
        estimated(title or name, done, total)

    if not show:
        yield estimate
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
            estimate(name, done, total)
            name = title or name
            if name not in tasks:
                tasks[name] = bar.add_task(name, total=total)
            bar.update(tasks[name], completed=done)

        yield update
