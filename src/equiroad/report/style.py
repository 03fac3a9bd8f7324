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


def envelope(t: np.ndarray, x: np.ndarray, bins: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    """Peak-preserving decimation for plotting: each bin's minimum and maximum.

    A record of millions of samples drawn as-is is slow and no more readable than its
    envelope; short records are returned unchanged.

    Parameters
    ----------
    t : ndarray
        Sample times (s).
    x : ndarray
        The signal.
    bins : int
        Number of bins.
    """
    t = np.asarray(t)
    x = np.asarray(x)
    if x.size <= 2 * bins:
        return t, x
    per = x.size // bins
    n = per * bins
    xs = x[:n].reshape(bins, per)
    ts = t[:n].reshape(bins, per)
    lo, hi = np.argmin(xs, axis=1), np.argmax(xs, axis=1)
    first = np.minimum(lo, hi)
    second = np.maximum(lo, hi)
    rows = np.arange(bins)
    tt = np.column_stack([ts[rows, first], ts[rows, second]]).ravel()
    xx = np.column_stack([xs[rows, first], xs[rows, second]]).ravel()
    return tt, xx
