"""One in-memory type for measured data of every file format: a :class:`Recording`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "Channel",
    "Recording",
    "check_one_time_base",
    "check_unique_names",
    "grouped_names",
]


@dataclass
class Channel:
    """One uniformly sampled channel.

    Attributes
    ----------
    name : str
    values : ndarray
        Samples, in ``unit``.
    fs : float
        Sample rate (Hz).
    unit : str
        Unit text as in the file ("m/s2", "g", "mm", ...); "" when unknown.
    start_s : float
        Time of the first sample (s).
    """

    name: str
    values: np.ndarray
    fs: float
    unit: str = ""
    start_s: float = 0.0

    @property
    def duration_s(self) -> float:
        """Length (s) from the first to the last sample."""
        return (self.values.size - 1) / self.fs if self.values.size else 0.0

    @property
    def time(self) -> np.ndarray:
        """Sample times (s)."""
        return self.start_s + np.arange(self.values.size) / self.fs


@dataclass
class Recording:
    """Channels read from one file, with the file's metadata.

    Attributes
    ----------
    channels : list of Channel
        The channels, in file order.
    metadata : dict
        The file's own header values (RPC III parameters, say).
    source : Path or None
        The file read.
    aliases : dict
        Other names channels are known by in the file (an MDF channel's display name,
        an ASAP2 label) -> the names of the channels it labels (one, or several: then it
        chooses none).
    """

    channels: list[Channel]
    metadata: dict = field(default_factory=dict)
    source: Path | None = None
    aliases: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @classmethod
    def of(cls, channels: list[Channel], source: str | Path, none_found: str) -> Recording:
        """The channels a reader found in ``source``, or an :class:`InputError` saying what
        it found none of.

        Parameters
        ----------
        channels : list of Channel
            The channels read.
        source : str or Path
            The file.
        none_found : str
            What the file has none of (``"numeric channel vectors"``), for the error.
        """
        if not channels:
            raise InputError(f"{source}: no {none_found}")
        return cls(channels, {}, Path(source))

    def channel(self, name: str) -> Channel:
        """A channel by name, or an :class:`InputError` naming the file and the channels.

        Parameters
        ----------
        name : str
            The channel's name; a channel read as ``GROUP/NAME`` also by ``NAME`` alone
            where that is unique; one with a display name (:attr:`aliases`) also by that.
        """
        for ch in self.channels:
            if ch.name == name:
                return ch
        labelled = self.aliases.get(name, ())
        if len(labelled) == 1:
            return self.channel(labelled[0])
        if labelled:
            raise InputError(f"{self.source}: {name!r} is the display name of several "
                             f"channels: give one of {', '.join(labelled)}")  # fmt: skip
        # a name that repeats across a file's groups is read as GROUP/NAME
        grouped = [ch for ch in self.channels if ch.name.rpartition("/")[2] == name]
        if len(grouped) == 1:
            return grouped[0]
        if grouped:
            which = ", ".join(ch.name for ch in grouped)
            raise InputError(f"{self.source}: channel {name!r} is in several groups: give one "
                             f"of {which}")  # fmt: skip
        names = ", ".join(ch.name for ch in self.channels) or "none"
        raise InputError(f"{self.source}: no channel {name!r} (channels: {names})")

    def names(self) -> list[str]:
        """Channel names in file order."""
        return [ch.name for ch in self.channels]

    def summary(self) -> dict:
        """Channels, units, rates and durations as plain data (``equiroad info``).

        Returns
        -------
        dict
            ``{"file": str, "metadata": {key: text}, "channels": [{"name", "unit", "fs",
            "samples", "duration_s", "mean", "rms", "min", "max", "non_finite"}, ...]}``: the
            file's own
            header values (an RPC III file's keywords, a vendor's included); ``fs`` in Hz, the
            statistics in the channel's own unit (so an offset, or 1 g of gravity in an
            accelerometer, shows as a mean far from zero), of its finite samples; how
            many are NaN or inf in ``non_finite``.
        """
        return {
            "file": str(self.source),
            "metadata": {str(k): str(v) for k, v in self.metadata.items()},
            "channels": [
                {
                    "name": ch.name,
                    "unit": ch.unit,
                    "fs": ch.fs,
                    "samples": int(ch.values.size),
                    "duration_s": ch.duration_s,
                    **_statistics(ch.values),
                }
                for ch in self.channels
            ],
        }


def _statistics(values: np.ndarray) -> dict[str, float | int | None]:
    """Mean, RMS, minimum and maximum of the finite samples (None when there are none),
    and how many are not finite (``non_finite``): summed a block at a time, a mapped
    channel's pages given back as it goes (``info`` on hours of a channel holds a block,
    not three copies of the channel)."""
    from equiroad.working_arrays import BLOCK_ROWS, release, spans

    x = np.asarray(values)
    count = total = squares = 0.0
    low, high = np.inf, -np.inf
    for a, b in spans(int(x.size), BLOCK_ROWS):
        block = np.asarray(x[a:b], dtype=float)
        finite = block[np.isfinite(block)]
        release(x)
        if finite.size:
            count += finite.size
            total += float(np.sum(finite))
            squares += float(np.dot(finite, finite))
            low, high = min(low, float(np.min(finite))), max(high, float(np.max(finite)))
    missing = int(x.size - count)
    if count == 0:
        return {"mean": None, "rms": None, "min": None, "max": None, "non_finite": missing}
    return {"mean": total / count, "rms": float(np.sqrt(squares / count)), "min": low,
            "max": high, "non_finite": missing}  # fmt: skip


def grouped_names(pairs: list[tuple[str, str]]) -> list[str]:
    """Channel names of a file with groups (MDF4 channel groups, TDMS groups): a name as
    it is where it is unique, ``GROUP/NAME`` where it repeats across groups.

    Parameters
    ----------
    pairs : list of (str, str)
        Each channel's group and name, in file order.
    """
    names = [name for _, name in pairs]
    return [name if names.count(name) == 1 else f"{group}/{name}" for group, name in pairs]


def check_unique_names(path: str | Path, recording: Recording, what: str = "channel") -> None:
    """Refuse to write two channels of one name (a file keeps one of them).

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    what : str
        What each channel becomes in the file, for the message ("a CSV column").
    """
    names = recording.names()
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        raise InputError(f"{path}: two channels named {twice!r}: {what} each needs its own name")


def check_one_time_base(path: str | Path, recording: Recording) -> None:
    """Refuse to write channels on different rates or lengths into a one-time-base file.

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.

    Raises
    ------
    InputError
        When there are no channels, or one differs in rate or length from the first.
    """
    if not recording.channels:
        raise InputError(f"{path}: nothing to write (no channels)")
    first = recording.channels[0]
    for ch in recording.channels[1:]:
        if abs(ch.fs - first.fs) > 1e-9 * first.fs or ch.values.size != first.values.size:
            raise InputError(
                f"{path}: channel {ch.name!r} is at {ch.fs:g} Hz with {ch.values.size} samples, "
                f"{first.name!r} at {first.fs:g} Hz with {first.values.size}: one time base needed"
            )
