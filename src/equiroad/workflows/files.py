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
    columns: list[str] | None = None,
    rename: dict[str, str] | None = None,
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
    columns : list of str, optional
        The channels to write, in this order (all by default).
    rename : dict, optional
        Channel name -> its name in the output (a name the target format cannot hold,
        ``GNSS/speed`` for HDF5, say); non-finite samples are kept as the source holds
        them (a faithful conversion), where every other command refuses them.

    Returns
    -------
    Recording
        What was read (and written).
    """
    format_of(target, format_out)
    check_output_path(target, overwrite=overwrite, inputs=(source,))
    recording = read_recording(source, format_in, non_finite="keep", **(read_options or {}))
    import dataclasses

    for given, flag in ((columns or [], "--column"), (rename or {}, "--rename")):
        unknown = [name for name in given if name not in recording.names()
                   and name not in recording.aliases]  # fmt: skip
        if unknown:
            raise InputError(f"{flag} {unknown[0]}: {source} has no channel {unknown[0]!r} "
                             f"(channels: {', '.join(recording.names())})")  # fmt: skip
    if columns:  # a display name chooses its channel, under the channel's own name
        recording = dataclasses.replace(recording, channels=[recording.channel(n) for n in columns])
    if rename:
        rename = {recording.channel(old).name: new for old, new in rename.items()}
        recording = dataclasses.replace(recording, channels=[
            dataclasses.replace(ch, name=rename.get(ch.name, ch.name)) for ch in recording.channels
        ])  # fmt: skip
    if units:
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
