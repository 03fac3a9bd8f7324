"""Shared plotting set-up: a headless backend, one readable style, atomic PNG writes."""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from equiroad.io.atomic import atomic_write

__all__ = [
    "DPI",
    "RC",
    "envelope",
    "figure_style",
    "pyplot",
    "save_png",
]

#: Pixels per inch of every PNG: a 9 in wide figure is 900 px, sharp at 100 % zoom.
DPI = 100

#: Matplotlib settings for figures read on a screen at 100 % zoom.
RC = {
    "font.size": 10.5,
    "axes.titlesize": 11,
    "axes.labelsize": 10.5,
    "legend.fontsize": 9.5,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "lines.linewidth": 1.0,
    "figure.dpi": DPI,
}


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@contextlib.contextmanager
def figure_style():
    """Apply :data:`RC` for the figures made inside the block."""
    plt = pyplot()
    with plt.rc_context(RC):
        yield plt


def save_png(fig, path: str | Path, close: bool = True) -> Path:
    """Write ``fig`` as a PNG atomically; close it unless told otherwise.

    Parameters
    ----------
    fig : object
        A matplotlib figure.
    path : str or Path
        Output PNG file.
    close : bool
        Close the figure after writing.
    """
    out = Path(path)
    with atomic_write(out, "wb") as handle:
        fig.savefig(handle, format="png", dpi=DPI)
    if close:
        pyplot().close(fig)
    return out


def envelope(t: np.ndarray, x, bins: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    """Peak-preserving decimation for plotting: each bin's minimum and maximum.

    A record of millions of samples drawn as-is is slow and no more readable than its
    envelope; short records are returned unchanged. The bins are read a block at a
    time (a mapped series's pages given back as it goes), so a long record's envelope
    needs no copy of it.

    Parameters
    ----------
    t : ndarray
        Sample times (s).
    x : ndarray or Series
        The signal (:class:`~equiroad.report.long_series.Series`: an expression of
        arrays, evaluated a block at a time).
    bins : int
        Number of bins.
    """
    from equiroad.report.long_series import BLOCK_SAMPLES, Series, give_back, part, size

    n_all = size(x)
    if n_all <= 2 * bins:
        return (t, part(x, 0, n_all)) if isinstance(x, Series) else (t, x)
    per = n_all // bins
    rows_at_once = max(1, BLOCK_SAMPLES // per)
    tt = np.empty(2 * bins, dtype=np.asarray(t[:1]).dtype)
    xx = None
    for first_row in range(0, bins, rows_at_once):
        last_row = min(bins, first_row + rows_at_once)
        xs = part(x, first_row * per, last_row * per).reshape(last_row - first_row, per)
        lo, hi = np.argmin(xs, axis=1), np.argmax(xs, axis=1)
        rows = np.arange(last_row - first_row)
        first, second = np.minimum(lo, hi), np.maximum(lo, hi)
        if xx is None:
            xx = np.empty(2 * bins, dtype=xs.dtype)
        offsets = (first_row + rows) * per
        tt[2 * first_row : 2 * last_row : 2] = np.asarray(t)[offsets + first]
        tt[2 * first_row + 1 : 2 * last_row : 2] = np.asarray(t)[offsets + second]
        xx[2 * first_row : 2 * last_row : 2] = xs[rows, first]
        xx[2 * first_row + 1 : 2 * last_row : 2] = xs[rows, second]
        give_back(x, t)
    assert xx is not None  # bins >= 1 row read
    return tt, xx
