"""Recordings between formats (``equiroad convert``)."""

from __future__ import annotations

from pathlib import Path

from equiroad.io.atomic import check_output_path
from equiroad.io.formats import format_of, read_recording, write_recording
from equiroad.io.recording import Recording

__all__ = ["convert_recording"]


def convert_recording(
    source: str | Path,
    target: str | Path,
    format_in: str | None = None,
    format_out: str | None = None,
    overwrite: bool = False,
    read_options: dict | None = None,
) -> Recording:
    """Read a recording in one format and write it in another, atomically.

    Parameters
    ----------
    source, target : str or Path
        Input and output files; the output is checked before the input is read.
    format_in, format_out : str, optional
        Format names when the extensions do not tell them.
    overwrite : bool
        Replace an existing output.
    read_options : dict, optional
        The reader's options (CSV: ``delimiter``, ``decimal``, ``time_column``).

    Returns
    -------
    Recording
        What was read (and written).
    """
    format_of(target, format_out)
    check_output_path(target, overwrite=overwrite, inputs=(source,))
    recording = read_recording(source, format_in, **(read_options or {}))
    write_recording(target, recording, format_out, overwrite=overwrite)
    return recording
