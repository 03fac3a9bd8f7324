"""ASAM MDF4 measurement files through asammdf (optional extra ``[mdf]``)."""

from __future__ import annotations

import contextlib
import datetime
import gc
import sys
import warnings
from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError, InputWarning
from equiroad.interrupts import swallowed_signal
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.library_log import library_log
from equiroad.io.recording import Channel, Recording, grouped_names
from equiroad.io.registry import FileFormat
from equiroad.io.series_store import read_into_table, release, slices_of, table_for

__all__ = [
    "FORMATS",
    "read_mdf",
    "write_mdf",
]


def _asammdf():
    return optional_import("asammdf", "mdf", "MDF4 files")


def read_mdf(path: str | Path, resample_hz: float | None = None) -> Recording:
    """Read every numeric channel (the time masters excepted) of an MDF file.

    As loggers write them: several channel groups at their own rates, each channel with
    its master's times (a start other than 0 kept); CAN-decoded signals come through
    asammdf's conversion rules in physical units; a name that repeats across groups is
    given as ``GROUP/NAME`` (the group's acquisition name, else ``group<k>``), and
    ``--column`` takes either spelling where it is unique. Samples a channel's
    invalidation bits flag are bridged linearly, with a warning naming the channel, the
    count and the first time. A channel with fewer than 2 samples or no increasing time
    base is an error naming it.

    A display name (an ASAP2 alias) is no channel of its own: each channel is read once,
    under its own name, and ``--column`` takes the display name too where it labels one
    channel (:attr:`Recording.aliases`). A complex channel is split into ``NAME.re`` and
    ``NAME.im``, said. A channel sampled irregularly (a CAN message's, a GNSS fix's)
    never blocks the others: stamps that are a clock's rounding are read at its rate,
    said; other irregular channels are resampled onto ``resample_hz`` where given, else
    left out with a warning naming them and the way on.

    Parameters
    ----------
    path : str or Path
        The file.
    resample_hz : float, optional
        The rate (Hz) an irregular channel is put onto
        (:func:`~equiroad.analysis.resampling.uniform_from_irregular`).
    """
    asammdf = _asammdf()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    failure = None
    hook = sys.unraisablehook
    # a file asammdf cannot open leaves a half-made object whose __del__ fails later, a
    # traceback on stderr beside our one-line error: collected here, quietly
    sys.unraisablehook = swallowed_signal  # a signal's, though, is sent again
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
    channels: list[Channel] = []
    irregular: list[str] = []
    with mdf:
        mdf.configure(read_fragment_size=FRAGMENT_BYTES)  # the long channels' pieces
        # a channel once, under its own name: channels_db also lists display names
        found: dict[tuple[int, int], str] = {}
        for name, where in mdf.channels_db.items():
            for g, i in where:
                if mdf.masters_db.get(g) == i or name.startswith("$"):
                    continue
                own = _own_name(mdf, g, i)
                if (g, i) not in found or name == own:
                    found[(g, i)] = name
        occurrences = sorted(((name, g, i) for (g, i), name in found.items()),
                             key=lambda o: (o[1], o[2]))  # fmt: skip
        labels = grouped_names([(_group_name(mdf, g), name) for name, g, _ in occurrences])
        label_of: dict[tuple[int, int], str] = {}
        for (name, group, index), label in zip(occurrences, labels, strict=True):
            got = _channel(p, mdf, name, group, index, label, resample_hz)
            if got == "irregular":
                irregular.append(label)
            elif got is not None:
                channels.extend(got)
                if len(got) == 1:
                    label_of[(group, index)] = label
        aliases: dict[str, list[str]] = {}
        for name, where in mdf.channels_db.items():
            for g, i in where:
                if (g, i) in label_of and name != found[(g, i)]:
                    aliases.setdefault(name, []).append(label_of[(g, i)])
    if irregular:
        shown = ", ".join(irregular[:5]) + (" ..." if len(irregular) > 5 else "")
        warnings.warn(InputWarning(f"{p}: {len(irregular)} irregularly sampled channel(s) "
                                   f"left out ({shown}): --resample HZ reads them onto a "
                                   f"uniform grid"), stacklevel=2)  # fmt: skip
    if not channels:
        raise InputError(f"{p}: no numeric channels" + (f" sampled uniformly ({shown}: "
                         f"--resample HZ)" if irregular else ""))  # fmt: skip
    taken = {ch.name for ch in channels}
    return Recording(
        channels,
        {},
        p,
        {a: tuple(dict.fromkeys(labels)) for a, labels in aliases.items() if a not in taken},
    )


def _own_name(mdf, group: int, index: int) -> str | None:
    try:
        return str(mdf.groups[group].channels[index].name)
    except (AttributeError, IndexError):
        return None


def _folded(exc: Exception) -> str:
    """A library's message on one line (asammdf's span several)."""
    return " ".join(str(exc).split())


def _group_name(mdf, group: int) -> str:
    name = getattr(mdf.groups[group].channel_group, "acq_name", None)
    return str(name) if name else f"group{group}"


def _channel(p: Path, mdf, name: str, group: int, index: int, label: str,
             resample_hz: float | None = None):  # fmt: skip
    """One channel, checked (two for a complex one, its parts); None for one that is not
    a numeric time series, ``"irregular"`` for one sampled irregularly. A long uniform
    channel is read a fragment at a time (:func:`_long_channel`), any other whole."""
    if mdf.groups[group].channel_group.cycles_nr >= STREAM_FROM_SAMPLES:
        got = _long_channel(p, mdf, name, group, index, label)
        if got is not None:
            return got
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
        _time_goes_back(p, label, t, int(np.argmax(~(step > 0))))
    fs = float((t.size - 1) / (t[-1] - t[0]))
    start = float(t[0])
    resampled = None
    if np.any(np.abs(step - np.median(step)) > 1e-3 * np.median(step)):
        from equiroad.analysis.resampling import rounded_clock

        line = rounded_clock(t)
        if line is not None:
            fs, start, jitter = line
            said = (
                f"{p}: channel {label!r}: time stamps within {jitter * 1e3:.3g} ms of a "
                f"uniform {fs:.6g} Hz clock: read as uniform at {fs:.6g} Hz"
            )
            warnings.warn(InputWarning(said), stacklevel=3)
        elif resample_hz is None or np.iscomplexobj(values):
            return "irregular"
        else:
            resampled = (t, float(resample_hz))
    if np.iscomplexobj(values):
        warnings.warn(InputWarning(f"{p}: channel {label!r} is complex: read as its parts "
                                   f"{label}.re and {label}.im"), stacklevel=3)  # fmt: skip
        unit = signal.unit or ""
        return [
            Channel(f"{label}.re", values.real.astype(float), fs, unit, start),
            Channel(f"{label}.im", values.imag.astype(float), fs, unit, start),
        ]
    # as float64 a block at a time: a long channel onto a working file, so that the
    # channels read before it are not held in memory beside it
    values = read_into_table(slices_of(values), values.size)
    invalid = signal.invalidation_bits
    if invalid is not None:
        values = _bridged(p, label, values, t, np.asarray(invalid, dtype=bool))
    if resampled is not None:
        from equiroad.analysis.resampling import uniform_from_irregular

        times, fs = resampled
        done = uniform_from_irregular(times, {"x": values}, fs, f"{p}: channel {label!r}")
        warnings.warn(InputWarning(f"{p}: channel {label!r}: {done.describe(fs)}"),
                      stacklevel=3)  # fmt: skip
        values, start = done.columns["x"], done.start_s
    return [Channel(label, values, fs, signal.unit or "", start)]


def write_mdf(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write the channels as one MDF 4.10 data group.

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
    """
    asammdf = _asammdf()
    out = check_output_path(path, overwrite=overwrite)
    signals = [
        asammdf.Signal(samples=ch.values, timestamps=ch.time, name=ch.name, unit=ch.unit)
        for ch in recording.channels
    ]
    mdf = asammdf.MDF(version="4.10")
    mdf.header.start_time = _EPOCH  # a fixed start: the same data, the same bytes
    mdf.append(signals)
    with atomic_path(out, ".mf4") as tmp:
        mdf.save(str(tmp), overwrite=True)
        mdf.close()
        _without_history_times(tmp)
    return out


#: The start time a written file's header says (its channels' times are the record's).
_EPOCH = datetime.datetime(1970, 1, 1, tzinfo=datetime.UTC)
#: Where an MDF4 file-history block keeps its time (ns): after its 24-byte header and
#: two links (ASAM MDF 4.1, FHBLOCK).
_FH_TIME_OFFSET = 24 + 2 * 8


def _without_history_times(path) -> None:
    """Zero the time of each file-history block asammdf wrote (the moment it saved: a
    rerun's file differed from the first by it alone)."""
    with open(path, "r+b") as handle:
        data = handle.read()
        at = data.find(b"##FH")
        while at >= 0:
            if at % 8 == 0:  # blocks start on 8-byte boundaries
                handle.seek(at + _FH_TIME_OFFSET)
                handle.write(b"\0" * 8)
            at = data.find(b"##FH", at + 4)


FORMATS = (FileFormat("mdf", "ASAM MDF4", (".mf4", ".mdf"), read_mdf, write_mdf, extra="mdf"),)


def _time_goes_back(p: Path, label: str, t: np.ndarray, k: int) -> None:
    raise InputError(f"{p}: channel {label!r}: time does not increase at sample {k + 1} "
                     f"(t = {t[k + 1]!r} s after {t[k]!r} s)")  # fmt: skip


def _bridged(p: Path, label: str, values: np.ndarray, t: np.ndarray,
             flags: np.ndarray) -> np.ndarray:  # fmt: skip
    """``values`` with the samples its invalidation bits flag bridged linearly (in
    place), said."""
    if not flags.any():
        return values
    if flags.all():
        raise InputError(f"{p}: channel {label!r}: every sample is flagged invalid")
    good = ~flags
    # in place, the flagged samples alone (at a good one the line is its value exactly)
    values[flags] = np.interp(np.flatnonzero(flags), np.flatnonzero(good), values[good])
    first = float(t[np.argmax(flags)])
    warnings.warn(InputWarning(
        f"{p}: channel {label!r}: {int(flags.sum())} samples flagged invalid (the "
        f"first at t = {first:.6g} s), bridged linearly"), stacklevel=4)  # fmt: skip
    return values


def _long_channel(p: Path, mdf, name: str, group: int, index: int, label: str):
    """A long channel read a data fragment at a time (asammdf's ``iter_get``), its
    samples and its master's times onto working files, its time base checked a block at
    a time: the channel whole reading gives, or None where it is not one real, uniformly
    sampled numeric series of its group's length (read whole then: a clock's rounded
    stamps, an irregular channel, a complex one, a group without a master channel)."""
    from equiroad.analysis.time_steps import first_step, median_step

    master = mdf.masters_db.get(group)
    n = int(mdf.groups[group].channel_group.cycles_nr)
    if master is None:
        return None
    values, t = table_for(n, 1)[:, 0], table_for(n, 1)[:, 0]
    flags: np.ndarray | None = None
    given_back = _file_pages(mdf)
    try:
        with warnings.catch_warnings(), library_log("asammdf"):
            warnings.simplefilter("ignore")
            at = 0
            for samples, bits in mdf.iter_get(name, group=group, index=index, samples_only=True):
                samples = np.asarray(samples)
                k = samples.size
                if (samples.ndim != 1 or not np.issubdtype(samples.dtype, np.number)
                        or np.iscomplexobj(samples) or at + k > n):  # fmt: skip
                    return None
                values[at : at + k] = samples
                if bits is not None and np.any(bits):
                    flags = np.zeros(n, dtype=bool) if flags is None else flags
                    flags[at : at + k] = np.asarray(bits, dtype=bool)
                at += k
                release(values)
                given_back()
            if at != n:
                return None
            at = 0
            for times, _ in mdf.iter_get(group=group, index=master, samples_only=True):
                k = np.size(times)
                if at + k > n:
                    return None
                t[at : at + k] = times
                at += k
                release(t)
                given_back()
    except Exception as exc:
        raise InputError(f"{p}: channel {label!r} cannot be read ({_folded(exc)})") from None
    if at != n or n < 2:
        return None
    back = first_step(t, lambda step: ~(step > 0))
    if back is not None:
        _time_goes_back(p, label, t, back)
    middle = median_step(t)
    if first_step(t, lambda step: np.abs(step - middle) > 1e-3 * middle) is not None:
        return None
    fs = float((n - 1) / (t[-1] - t[0]))
    if flags is not None:
        values = _bridged(p, label, values, t, flags)
    return [Channel(label, values, fs, _unit(mdf, group, index), float(t[0]))]


def _file_pages(mdf):
    """A call that gives back the pages of the file asammdf has mapped (it reads through
    a map of the whole file: each channel's pass left it resident, 524 MB of a 518 MB
    file), so that a pass holds one fragment's; a no-op where it reads otherwise."""
    import mmap

    mapped = getattr(getattr(mdf, "_mdf", mdf), "_file", None)
    if not (isinstance(mapped, mmap.mmap) and hasattr(mapped, "madvise")):
        return lambda: None

    def give_back() -> None:
        with contextlib.suppress(OSError, ValueError):
            mapped.madvise(mmap.MADV_DONTNEED)

    return give_back


def _unit(mdf, group: int, index: int) -> str:
    """A channel's unit as asammdf's ``get`` gives it: its conversion's, else its own."""
    channel = mdf.groups[group].channels[index]
    conversion = getattr(channel, "conversion", None)
    return str(getattr(conversion, "unit", "") or getattr(channel, "unit", "") or "")


#: A channel group of this many records or more has its channels read a data fragment
#: at a time (asammdf's whole-channel read holds the samples, the times and their
#: copies: 760 MB for one channel of three hours at 1 kHz).
STREAM_FROM_SAMPLES = 1 << 20
#: The raw record bytes asammdf reads at a time for the fragments (its configure).
FRAGMENT_BYTES = 16 << 20
