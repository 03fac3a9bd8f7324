"""ASAM MDF4 measurement files through asammdf (optional extra ``[mdf]``)."""

from __future__ import annotations

import gc
import sys
import warnings
from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError, InputWarning
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.library_log import library_log
from equiroad.io.recording import Channel, Recording, grouped_names
from equiroad.io.registry import FileFormat

__all__ = [
    "FORMATS",
    "read_mdf",
    "write_mdf",
]


def _asammdf():
    return optional_import("asammdf", "mdf", "MDF4 files")


def read_mdf(path: str | Path) -> Recording:
    """Read every numeric channel (the time masters excepted) of an MDF file.

    As loggers write them: several channel groups at their own rates, each channel with
    its master's times (a start other than 0 kept); CAN-decoded signals come through
    asammdf's conversion rules in physical units; a name that repeats across groups is
    given as ``GROUP/NAME`` (the group's acquisition name, else ``group<k>``), and
    ``--column`` takes either spelling where it is unique. Samples a channel's
    invalidation bits flag are bridged linearly, with a warning naming the channel, the
    count and the first time. A channel with fewer than 2 samples or no increasing time
    base is an error naming it.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    asammdf = _asammdf()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    failure = None
    hook = sys.unraisablehook
    # a file asammdf cannot open leaves a half-made object whose __del__ fails later, a
    # traceback on stderr beside our one-line error: collected here, quietly
    sys.unraisablehook = lambda _: None
    try:
        with warnings.catch_warnings(), library_log("asammdf"):
            warnings.simplefilter("ignore")  # its warnings come with the error below
            try:
                mdf = asammdf.MDF(str(p))
            except Exception as exc:  # asammdf raises several kinds for a bad file
                failure = _folded(exc)
            gc.collect()
    finally:
        sys.unraisablehook = hook
    if failure is not None:
        raise InputError(f"{p}: not a readable MDF file ({failure})")
    channels = []
    with mdf:
        occurrences = [(name, g, i) for name, where in mdf.channels_db.items() for g, i in where
                       if mdf.masters_db.get(g) != i and not name.startswith("$")]  # fmt: skip
        occurrences.sort(key=lambda o: (o[1], o[2]))
        labels = grouped_names([(_group_name(mdf, g), name) for name, g, _ in occurrences])
        for (name, group, index), label in zip(occurrences, labels, strict=True):
            channel = _channel(p, mdf, name, group, index, label)
            if channel is not None:
                channels.append(channel)
    if not channels:
        raise InputError(f"{p}: no numeric channels")
    return Recording(channels, {}, p)


def _folded(exc: Exception) -> str:
    """A library's message on one line (asammdf's span several)."""
    return " ".join(str(exc).split())


def _group_name(mdf, group: int) -> str:
    name = getattr(mdf.groups[group].channel_group, "acq_name", None)
    return str(name) if name else f"group{group}"


def _channel(p: Path, mdf, name: str, group: int, index: int, label: str) -> Channel | None:
    """One channel, checked; None for one that is not a numeric time series."""
    try:
        with warnings.catch_warnings(), library_log("asammdf"):
            warnings.simplefilter("ignore")
            signal = mdf.get(name, group=group, index=index, ignore_invalidation_bits=True)
    except Exception as exc:
        raise InputError(f"{p}: channel {label!r} cannot be read ({_folded(exc)})") from None
    t = np.asarray(signal.timestamps, dtype=float)
    values = np.asarray(signal.samples)
    if values.ndim != 1 or not np.issubdtype(values.dtype, np.number):
        return None
    if t.size < 2:
        return None
    step = np.diff(t)
    if not np.all(step > 0):
        k = int(np.argmax(~(step > 0)))
        raise InputError(f"{p}: channel {label!r}: time does not increase at sample {k + 1} "
                         f"(t = {t[k + 1]!r} s after {t[k]!r} s)")  # fmt: skip
    if np.any(np.abs(step - np.median(step)) > 1e-3 * np.median(step)):
        raise InputError(
            f"{p}: channel {label!r} is not uniformly sampled (use --resample after "
            "converting it to a uniform base)"
        )
    values = values.astype(float)
    invalid = signal.invalidation_bits
    if invalid is not None:
        flags = np.asarray(invalid, dtype=bool)
        if flags.any():
            if flags.all():
                raise InputError(f"{p}: channel {label!r}: every sample is flagged invalid")
            good = ~flags
            values = np.interp(np.arange(values.size), np.flatnonzero(good), values[good])
            first = float(t[np.argmax(flags)])
            warnings.warn(InputWarning(
                f"{p}: channel {label!r}: {int(flags.sum())} samples flagged invalid (the "
                f"first at t = {first:.6g} s), bridged linearly"), stacklevel=3)  # fmt: skip
    fs = float((t.size - 1) / (t[-1] - t[0]))
    return Channel(label, values, fs, signal.unit or "", float(t[0]))


def write_mdf(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write the channels as one MDF 4.10 data group.

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    overwrite : bool
        Replace an existing file.
    """
    asammdf = _asammdf()
    out = check_output_path(path, overwrite=overwrite)
    signals = [
        asammdf.Signal(samples=ch.values, timestamps=ch.time, name=ch.name, unit=ch.unit)
        for ch in recording.channels
    ]
    mdf = asammdf.MDF(version="4.10")
    mdf.append(signals)
    with atomic_path(out, ".mf4") as tmp:
        mdf.save(str(tmp), overwrite=True)
        mdf.close()
    return out


FORMATS = (FileFormat("mdf", "ASAM MDF4", (".mf4", ".mdf"), read_mdf, write_mdf, extra="mdf"),)
