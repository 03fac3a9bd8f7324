"""NI TDMS files through npTDMS (optional extra ``[tdms]``).

Channels are waveforms: ``wf_increment`` gives the sample interval, ``wf_start_offset`` the
first sample's time and ``unit_string`` the unit, as LabVIEW writes them.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError, InputWarning
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.library_log import library_log
from equiroad.io.recording import Channel, Recording, grouped_names
from equiroad.io.registry import FileFormat
from equiroad.io.series_store import read_into_table, slices_of

__all__ = [
    "FORMATS",
    "read_tdms",
    "write_tdms",
]


def _nptdms():
    return optional_import("nptdms", "tdms", "TDMS files")


def read_tdms(path: str | Path) -> Recording:
    """Read every waveform channel of a TDMS file.

    Several groups are read; a channel name that repeats across them is given as
    ``GROUP/NAME``. ``wf_increment`` (s) and ``wf_start_offset`` (s) must be finite
    numbers, the increment positive. A file shorter than its segments announce is read
    as far as it holds data, with a warning saying so (npTDMS's own warning stays out).
    The file's properties are the recording's metadata.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    nptdms = _nptdms()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    # a long file is opened, not read: each channel is then read a block at a time
    streaming = p.stat().st_size >= _STREAM_FROM_BYTES
    with contextlib.ExitStack() as opened:
        try:
            with warnings.catch_warnings(record=True) as caught, library_log("nptdms") as logged:
                warnings.simplefilter("always")
                if streaming:
                    tdms = opened.enter_context(nptdms.TdmsFile.open(str(p)))
                else:
                    tdms = nptdms.TdmsFile.read(str(p))
        except Exception as exc:  # npTDMS raises several kinds for a bad file
            raise InputError(f"{p}: not a readable TDMS file "
                             f"({' '.join(str(exc).split())})") from None  # fmt: skip
        # npTDMS says a file is cut short through logging, to stderr: said once, our way
        told = [" ".join(str(w.message).split()) for w in caught] + logged
        if told:
            said = f"{p}: shorter than its segments announce, read as far as it holds data"
            warnings.warn(InputWarning(f"{said} ({told[0]})"), stacklevel=2)
        return _recording(p, tdms, streaming)


def _recording(p: Path, tdms, streaming: bool) -> Recording:
    """The waveform channels of an opened (``streaming``) or read TDMS file."""
    found = [(group, ch) for group in tdms.groups() for ch in group.channels()]
    labels = grouped_names([(group.name, ch.name) for group, ch in found])
    group_of = {label: group for (group, _), label in zip(found, labels, strict=True)}
    untimed: list[str] = []
    channels = []
    for (_, ch), label in zip(found, labels, strict=True):
        values = ch if streaming else np.asarray(ch[:])
        dtype = getattr(values, "dtype", None)
        if (not streaming and values.ndim != 1) or dtype is None or \
                not np.issubdtype(dtype, np.number):  # fmt: skip
            continue
        size = len(values)
        if size < 2:
            # a channel the file announces but holds no data for (cut short): said
            warnings.warn(InputWarning(f"{p}: channel {label!r} holds {size} samples: "
                                       f"left out"), stacklevel=2)  # fmt: skip
            continue
        increment = _property(p, label, ch.properties, "wf_increment", None)
        start = _property(p, label, ch.properties, "wf_start_offset", 0.0)
        if increment is None or not increment > 0:
            # no waveform timing: the group's own time channel gives it, else the channel
            # is left out, said (a group of scalars must not block the waveforms)
            timed = _group_time(group_of[label], size)
            if timed is None:
                untimed.append(label)
                continue
            increment, start = timed
            if ch.name.lower() in _TIME_NAMES:
                continue
        unit = str(ch.properties.get("unit_string", ""))
        # as float64 a block at a time (a long channel onto a working file)
        as_float = read_into_table(slices_of(values), size)
        channels.append(Channel(label, as_float, 1.0 / increment, unit, start))
    if not channels:
        if untimed:
            raise InputError(f"{p}: no waveform channels: {untimed[0]!r} (and "
                             f"{len(untimed) - 1} more) has no positive wf_increment and its "
                             f"group no time channel")  # fmt: skip
        raise InputError(f"{p}: no waveform channels")
    if untimed:
        shown = ", ".join(untimed[:5]) + (" ..." if len(untimed) > 5 else "")
        warnings.warn(InputWarning(f"{p}: {len(untimed)} channel(s) without waveform timing "
                                   f"(no wf_increment, no time channel in their group) left "
                                   f"out: {shown}"), stacklevel=2)  # fmt: skip
    metadata = {str(k): str(v) for k, v in tdms.properties.items()}
    return Recording(channels, metadata, p)


#: Files from this size are opened and their channels read a block at a time.
_STREAM_FROM_BYTES = 32 << 20

#: A group's channel of these names (any case) is its time base.
_TIME_NAMES = ("time", "t", "timestamp", "timestamps")


def _group_time(group, size: int) -> tuple[float, float] | None:
    """(increment, start) from a group's time channel of ``size`` uniform samples, or None."""
    for ch in group.channels():
        if ch.name.lower() not in _TIME_NAMES:
            continue
        try:
            t = np.asarray(ch[:], dtype=float)
        except (TypeError, ValueError):
            return None  # a time of day as a timestamp, say: no seconds to read
        if t.ndim != 1 or t.size != size or t.size < 2:
            return None
        step = np.diff(t)
        if np.all(step > 0) and np.allclose(step, step.mean(), rtol=1e-3):
            return float((t[-1] - t[0]) / (t.size - 1)), float(t[0])
    return None


def _property(path: Path, label: str, properties, key: str, default):
    """A waveform property as a finite float, or ``default`` when absent."""
    if key not in properties:
        return default
    value = properties[key]
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{path}: channel {label!r}: {key} {value!r} is not a number") from None
    if not np.isfinite(number):
        raise InputError(f"{path}: channel {label!r}: {key} {value!r} is not finite")
    return number


def write_tdms(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write the channels as waveforms of one group, ``equiroad``.

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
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
