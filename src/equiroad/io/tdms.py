"""NI TDMS files through npTDMS (optional extra ``[tdms]``).

Channels are waveforms: ``wf_increment`` gives the sample interval and ``unit_string``
the unit, as LabVIEW writes them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import FileFormat

__all__ = [
    "FORMATS",
    "read_tdms",
    "write_tdms",
]


def _nptdms():
    return optional_import("nptdms", "tdms", "TDMS files")


def read_tdms(path: str | Path) -> Recording:
    """Read every waveform channel of a TDMS file.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    nptdms = _nptdms()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    try:
        tdms = nptdms.TdmsFile.read(str(p))
    except Exception as exc:  # npTDMS raises several kinds for a bad file
        raise InputError(f"{p}: not a readable TDMS file ({exc})") from None
    channels = []
    for group in tdms.groups():
        for ch in group.channels():
            values = np.asarray(ch[:])
            if values.ndim != 1 or not np.issubdtype(values.dtype, np.number) or values.size < 2:
                continue
            increment = ch.properties.get("wf_increment")
            if increment is None or not float(increment) > 0:
                raise InputError(f"{p}: channel {ch.name!r} has no positive wf_increment")
            unit = str(ch.properties.get("unit_string", ""))
            start = float(ch.properties.get("wf_start_offset", 0.0))
            channels.append(
                Channel(ch.name, values.astype(float), 1.0 / float(increment), unit, start)
            )
    if not channels:
        raise InputError(f"{p}: no waveform channels")
    return Recording(channels, {}, p)


def write_tdms(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write the channels as waveforms of one group, ``equiroad``.

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    overwrite : bool
        Replace an existing file.
    """
    nptdms = _nptdms()
    out = check_output_path(path, overwrite=overwrite)
    objects = []
    for ch in recording.channels:
        properties = {
            "wf_increment": 1.0 / ch.fs,
            "unit_string": ch.unit,
            "wf_start_offset": ch.start_s,
        }
        objects.append(nptdms.ChannelObject("equiroad", ch.name, ch.values, properties))
    with atomic_path(out, ".tdms") as tmp, nptdms.TdmsWriter(str(tmp)) as writer:
        writer.write_segment(objects)
    return out


FORMATS = (
    FileFormat("tdms", "NI TDMS waveforms", (".tdms",), read_tdms, write_tdms, extra="tdms"),
)
