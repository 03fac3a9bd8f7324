"""One in-memory type for measured data of every file format: a :class:`Recording`."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from equiroad.errors import InputError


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
    """Channels read from one file, with the file's metadata."""

    channels: list[Channel]
    metadata: dict = field(default_factory=dict)
    source: Path | None = None

    def channel(self, name: str) -> Channel:
        """A channel by name, or an :class:`InputError` naming the file and the channels."""
        for ch in self.channels:
            if ch.name == name:
                return ch
        names = ", ".join(ch.name for ch in self.channels) or "none"
        raise InputError(f"{self.source}: no channel {name!r} (channels: {names})")

    def names(self) -> list[str]:
        """Channel names in file order."""
        return [ch.name for ch in self.channels]
