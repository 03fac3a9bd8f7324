"""Reading and writing a :class:`~equiroad.io.recording.Recording` in any registered format.

The format is chosen by the file's extension (and, for reading, its content) or given
by name; the formats themselves, one module each, are in :mod:`equiroad.io.registry`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from equiroad.analysis.checks import MAX_RATE_HZ
from equiroad.errors import InputError, MissingDependency
from equiroad.io.recording import Recording
from equiroad.io.registry import format_for_path

__all__ = ["NON_FINITE", "format_of", "non_finite_count", "read_recording", "refuse_non_finite",
           "write_recording"]  # fmt: skip


def format_of(path: str | Path, format: str | None = None) -> str:
    """The format name for a path (by extension) or the one given.

    Parameters
    ----------
    path : str or Path
        A file name; only its extension is looked at.
    format : str, optional
        An explicit format name (case-insensitive), which wins.

    Returns
    -------
    str
        A registered format name.
    """
    return format_for_path(path, format).name


#: Reader options that apply to every format: a reader that does not take one leaves it
#: to the caller (``resample_hz``: :func:`~equiroad.workflows.reconstruction.common_time_base`).
_FOR_ALL = frozenset({"resample_hz", "non_finite"})
#: What a reader does with non-finite samples: the one policy of every format.
NON_FINITE = ("refuse", "keep")


def read_recording(path: str | Path, format: str | None = None, **options) -> Recording:
    """Read a file into a :class:`Recording`.

    Parameters
    ----------
    path : str or Path
        The file.
    format : str, optional
        Its format name; by default the extension's, or the one its content shows.
    **options
        The reader's options, None for its default (CSV: ``delimiter``, ``decimal``,
        ``time_column``); one the format does not take is an error naming it. Every
        format takes ``non_finite``: ``"refuse"`` (the default: a NaN or inf sample is
        refused in one line naming the channel, how many and the first one's time) or
        ``"keep"`` (``info`` lists them, ``convert`` keeps them).

    Returns
    -------
    Recording
    """
    import inspect

    from equiroad.io.inputs import check_input_file

    check_input_file(path)
    kind = format_for_path(path, format, sniff=True)
    policy = options.pop("non_finite", None) or "refuse"
    given = {k: v for k, v in options.items() if v is not None}
    if given:
        accepted = inspect.signature(kind.read).parameters
        # a rate to resample to is every command's (common_time_base): the reader takes
        # it where its times can be irregular (CSV), the others leave it to that
        given = {k: v for k, v in given.items() if k in accepted or k not in _FOR_ALL}
        unknown = [k for k in given if k not in accepted]
        if unknown:
            raise InputError(f"{path}: applies to CSV files only, this is {kind.name}",
                             unknown[0].replace("_", "-"))  # fmt: skip
    if policy not in NON_FINITE:
        raise InputError(f"must be {' or '.join(NON_FINITE)}, got {policy!r}", "non_finite")
    if "non_finite" in inspect.signature(kind.read).parameters:
        given["non_finite"] = policy
    try:
        recording = kind.read(Path(path), **given)
    except MissingDependency as exc:  # the file its message names
        raise exc.about(path) from None
    for ch in recording.channels:
        if not (np.isfinite(ch.fs) and 0 < ch.fs <= MAX_RATE_HZ):
            raise InputError(f"{path}: channel {ch.name!r}: sample rate {ch.fs!r} Hz is out of "
                             f"range (0 to {MAX_RATE_HZ:g} Hz)")  # fmt: skip
        if policy == "refuse":
            refuse_non_finite(path, ch)
    return recording


def non_finite_count(values: np.ndarray) -> int:
    """How many samples of a channel are NaN or inf, a block at a time (a long file's
    mapped values are not made resident).

    Parameters
    ----------
    values : ndarray
        The channel's samples.
    """
    from equiroad.io.series_store import in_blocks

    values = np.asarray(values)
    if not np.issubdtype(values.dtype, np.floating):
        return 0
    return sum(int(np.count_nonzero(~np.isfinite(block))) for _, block in in_blocks(values))


def refuse_non_finite(path: str | Path, channel: Any) -> None:
    """One line for a channel holding NaN or inf samples: how many, of which kind, and the
    first one's time (every format's policy; ``info`` lists them instead).

    Parameters
    ----------
    path : str or Path
        The file.
    channel : Channel
        A channel read from it.
    """
    values = np.asarray(channel.values)
    if non_finite_count(values) == 0:
        return  # (a long channel looked at a block at a time; the counts below are rare)
    bad = np.flatnonzero(~np.isfinite(values))
    kinds = sorted({"NaN" if np.isnan(v) else ("inf" if v > 0 else "-inf") for v in values[bad]})
    first = channel.start_s + bad[0] / channel.fs
    raise InputError(f"{path}: channel {channel.name!r}: {bad.size} of {values.size} samples "
                     f"are not finite ({', '.join(kinds)}), the first at t = {first:.6g} s; "
                     f"equiroad refuses them in every command (equiroad info lists them): cut "
                     f"or fill them")  # fmt: skip


def write_recording(
    path: str | Path,
    recording: Recording,
    format: str | None = None,
    overwrite: bool = False,
    **options,
) -> Path:
    """Write a :class:`Recording` atomically; ``options`` go to the format's writer.

    Parameters
    ----------
    path : str or Path
        Output file.
    recording : Recording
        The channels.
    format : str, optional
        Format name; by default the extension's.
    overwrite : bool
        Replace an existing file.
    **options
        Writer options (``time_type="DRIVE"`` for RPC III).

    Returns
    -------
    Path
        The file written.
    """
    kind = format_for_path(path, format)
    if kind.write is None:
        raise InputError(f"{path}: format {kind.name!r} cannot be written", parameter="format")
    try:
        return kind.write(path, recording, overwrite=overwrite, **options)
    except MissingDependency as exc:
        raise exc.about(path) from None
