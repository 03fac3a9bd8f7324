"""Reconstruct the selected channels of one recording: what ``reconstruct`` and ``batch``
run per file. Channels on different rates need an explicit ``resample_hz``; each channel
may have its own vehicle model."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy import signal

from equiroad.errors import InputError
from equiroad.io.formats import read_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.units import acceleration_to_si
from equiroad.methods.reconstruct import reconstruct
from equiroad.methods.result import Reconstruction


@dataclass
class ChannelResult:
    """One channel's reconstruction."""

    name: str
    reconstruction: Reconstruction


def select_channels(
    recording: Recording,
    columns: list[str] | None,
    all_channels: bool,
    default: str = "accel_unsprung",
) -> list[Channel]:
    """The channels to reconstruct: ``--column`` names, ``--all``, or the default name."""
    if all_channels:
        return list(recording.channels)
    names = columns or [default]
    return [recording.channel(name) for name in names]


def resample(channel: Channel, fs: float) -> Channel:
    """A channel resampled to ``fs`` (polyphase, anti-aliased)."""
    ratio = Fraction(fs / channel.fs).limit_denominator(10_000)
    if abs(float(ratio) * channel.fs - fs) > 1e-9 * fs:
        raise InputError(f"--resample: {fs:g} Hz is not a rational multiple of {channel.fs:g} Hz")
    values = signal.resample_poly(channel.values, ratio.numerator, ratio.denominator)
    return Channel(channel.name, values, fs, channel.unit, channel.start_s)


def common_time_base(channels: list[Channel], resample_hz: float | None, source) -> list[Channel]:
    """Put channels on one time base: only on request (``resample_hz``), never silently."""
    if resample_hz is not None:
        if not (np.isfinite(resample_hz) and resample_hz > 0):
            raise InputError(f"--resample: must be a positive rate in Hz, got {resample_hz!r}")
        channels = [resample(ch, resample_hz) for ch in channels]
        n = min(ch.values.size for ch in channels)
        return [Channel(ch.name, ch.values[:n], ch.fs, ch.unit, ch.start_s) for ch in channels]
    rates = {ch.name: ch.fs for ch in channels}
    if len({round(v, 9) for v in rates.values()}) > 1:
        listed = ", ".join(f"{k} {v:g} Hz" for k, v in rates.items())
        raise InputError(f"{source}: channels on different rates ({listed}); give --resample HZ")
    sizes = {ch.values.size for ch in channels}
    if len(sizes) > 1:
        raise InputError(f"{source}: channels of different lengths; give --resample HZ")
    return channels


def reconstruct_recording(
    path: str | Path,
    columns: list[str] | None = None,
    all_channels: bool = False,
    units: str | None = None,
    resample_hz: float | None = None,
    models: dict | None = None,
    file_format: str | None = None,
    **settings,
) -> tuple[np.ndarray, list[ChannelResult]]:
    """Read a recording and reconstruct the selected channels.

    Parameters
    ----------
    path : str or Path
    columns : list of str, optional
        Channel names (default: ``accel_unsprung``).
    all_channels : bool
        Reconstruct every channel.
    units : str, optional
        Overrides the channels' units (m/s2, g, mm/s2).
    resample_hz : float, optional
        Common rate for channels on different rates.
    models : dict, optional
        ``{"default": model, "FL": model, ...}``.
    file_format : str, optional
        The input's format when its extension does not tell it.
    **settings
        Passed to :func:`equiroad.reconstruct` (method, gains, ...).

    Returns
    -------
    time, results
        The common sample times (s) and one :class:`ChannelResult` per channel.
    """
    recording = read_recording(path, file_format)
    channels = select_channels(recording, columns, all_channels)
    channels = common_time_base(channels, resample_hz, path)
    models = models or {}
    results = []
    for ch in channels:
        unit = units if units is not None else ch.unit
        accel = acceleration_to_si(ch.values, unit, f"{path}: channel {ch.name!r}")
        model = models.get(ch.name, models.get("default"))
        rec = reconstruct(accel, ch.fs, model, **settings)
        results.append(ChannelResult(ch.name, rec))
    return channels[0].time, results
