"""Recordings between formats (``equiroad convert``)."""

from __future__ import annotations

from pathlib import Path

from equiroad.errors import InputError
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
    units: dict[str, str] | None = None,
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
    units : dict, optional
        Channel name -> the unit to give it (the values stay as they are: a unit the
        source did not carry, a CSV's ``FL`` that is in g).

    Returns
    -------
    Recording
        What was read (and written).
    """
    format_of(target, format_out)
    check_output_path(target, overwrite=overwrite, inputs=(source,))
    recording = read_recording(source, format_in, **(read_options or {}))
    if units:
        import dataclasses

        unknown = [name for name in units if name not in recording.names()]
        if unknown:
            names = ", ".join(recording.names())
            raise InputError(f"--units {unknown[0]}=...: {source} has no channel "
                             f"{unknown[0]!r} (channels: {names})")  # fmt: skip
        recording = dataclasses.replace(recording, channels=[
            dataclasses.replace(ch, unit=units.get(ch.name, ch.unit)) for ch in recording.channels
        ])  # fmt: skip
    write_recording(target, recording, format_out, overwrite=overwrite)
    return recording
