"""The held-out check of a streamed reconstruction, a block at a time.

:func:`~equiroad.methods.evidence.validation.validate` re-simulates the whole estimate
in memory. Here the estimate is read from its working files a block at a time, the
model driven by it open loop in blocks
(:class:`~equiroad.methods.streaming.OpenLoop`, the same lead-in, its state carried),
each response written to a working file, and the figures summed a block at a time
(:func:`~equiroad.methods.evidence.validation.compare_series`, the in-memory check's
own): an hour's check holds blocks, not the record.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad import working_arrays
from equiroad.analysis.fatigue import DEFAULT_DAMAGE_SLOPE

__all__ = ["in_working_array", "validate_in_blocks"]


def validate_in_blocks(
    rec: Any,
    held_out: Mapping[str, np.ndarray],
    damage_slope: float = DEFAULT_DAMAGE_SLOPE,
    series: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> dict[str, dict[str, float]]:
    """:func:`~equiroad.methods.evidence.validation.validate` of a reconstruction whose
    series live in working files, a block at a time.

    Parameters
    ----------
    rec : StoredReconstruction
        The estimate (a linear quarter car's).
    held_out : mapping
        Response name -> its measured history in SI on the estimate's samples (a
        working array, say).
    damage_slope : float
        Basquin slope of the pseudo-damage ratio.
    series : dict, optional
        Filled with name -> ``(measured, re-simulated)``, both with their means
        removed, as working arrays (for the report's figure).

    Returns
    -------
    dict
        As :func:`~equiroad.methods.evidence.validation.validate` gives.
    """
    from equiroad.methods.evidence.validation import check_held_out, compare_series, judged_from

    moving = check_held_out(rec, held_out, damage_slope)
    size, fs = int(rec.excitation.size), float(rec.fs)
    out: dict[str, dict[str, float]] = {}
    for name, values in held_out.items():
        simulated = _centred(_resimulated(rec, name, moving))
        measured = _centred(in_working_array(lambda a, b, v=values: v[a:b], size, (values,)))
        start = judged_from(moving, fs, size)
        out[name] = compare_series(simulated[start:], measured[start:], fs, damage_slope)
        out[name]["judged_from_s"] = float(start / fs)
        if series is not None:
            series[name] = (measured, simulated)
    return out


def in_working_array(read, size: int, give_back=()) -> np.ndarray:
    """The series ``read(start, stop)`` gives, copied a block at a time into a working
    array (:func:`~equiroad.working_arrays.table_for`: mapped when long).

    Parameters
    ----------
    read : callable
        ``read(start, stop)``: samples ``[start, stop)``.
    size : int
        Its length.
    give_back : sequence of ndarray
        Mapped arrays ``read`` reads, their pages given back after each block.
    """
    out = working_arrays.table_for(size, 1)[:, 0]
    for a, b in working_arrays.spans(size, working_arrays.BLOCK_ROWS):
        out[a:b] = read(a, b)
        working_arrays.release(out, *give_back)
    return out


def _resimulated(rec: Any, response: str, moving: bool) -> np.ndarray:
    """``response`` of the estimate's model driven open loop by it, in blocks."""
    from equiroad.methods.streaming import OpenLoop

    size = int(rec.excitation.size)
    loop = OpenLoop(rec.model, float(rec.fs), moving, response=response)
    out = working_arrays.table_for(size, 1)[:, 0]
    done = 0
    # blocks of 65 536: the loop's pushes hold a few copies of their block
    for a, b in working_arrays.spans(size, max(min(working_arrays.BLOCK_ROWS, 1 << 16), 3)):
        y = loop.push(np.asarray(rec.excitation[a:b], dtype=float))
        out[done : done + y.size] = y
        done += y.size
        working_arrays.release(rec.excitation, out)
    y = loop.finish()
    out[done : done + y.size] = y
    return out


def _centred(x: np.ndarray) -> np.ndarray:
    """``x`` less its mean, in place (a block at a time)."""
    blocks = list(working_arrays.spans(int(x.size), working_arrays.BLOCK_ROWS))
    mean = 0.0
    for a, b in blocks:
        mean += float(np.sum(x[a:b])) / x.size
        working_arrays.release(x)
    for a, b in blocks:
        x[a:b] -= mean
        working_arrays.release(x)
    return x
