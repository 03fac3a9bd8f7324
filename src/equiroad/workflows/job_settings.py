"""The recording's keys of a job (its ``[reconstruct]`` table besides the conditioning's
and the method's own options), each with one definition (:func:`equiroad.options.option`):
the job file, the Python API and the command line's flags (their help) take them from
here. A module of its own, light to import (no numpy): every command's reading flags
build their help from it before any work.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from equiroad.options import option

__all__ = ["BatchSettings"]


@dataclass(frozen=True)
class BatchSettings:
    """The ``[reconstruct]`` keys of a batch config besides the conditioning's
    (``record``, ``keep_mean``, ``low_band_hz``) and the method's own options.

    Parameters
    ----------
    method : str, optional
        The estimator; chosen from its options and the model when absent.
    columns : list of str, optional
        The channels to reconstruct.
    all : bool
        Every wheel-acceleration channel.
    units : str, optional
        The channels' unit, where the file gives none.
    resample_hz : float, optional
        One rate (Hz) for channels on different rates, or jittered or irregular time
        stamps.
    time_column, delimiter, decimal : str, optional
        The CSV reader's options, as ``--time-column``, ``--delimiter``, ``--decimal``.
    input_format : str, optional
        The files' format, as ``--format``.
    bad_samples : str
        ``warn`` (the default) or ``refuse``: a file with a stretch no sensor measured
        is then an error row, as ``--bad-samples refuse``.
    output_format : str
        Any writable format.
    model : str, optional
        A model file, relative to the config's folder.
    targets : list of str, optional
        Measured responses to reconstruct from together, as ``--target``: ``name`` or
        ``name=column`` (``accel_unsprung=FL``); by default each channel is a wheel
        acceleration of its own.
    validate : str or list of str, optional
        Responses to check against measured channels: ``name`` or ``name=column``;
        ``"none"`` for none (by default every channel named as a response).
    damage_slope : float
        Basquin slope of the validation's pseudo-damage ratio.
    speed_channel : str, optional
        A channel of vehicle speed, kept beside the result and never reconstructed, as
        ``--speed-channel``.
    speed_m_s : float, optional
        The vehicle's speed (m/s): the report's spectra over cycles/m, as ``--speed``.
    taper_s : float, optional
        Fade the written excitation in and out over this many seconds (a rig drive
        that starts and ends at rest), as ``--taper``.
    stream : bool, optional
        Block by block in bounded memory (true) or whole in memory (false), as
        ``--stream`` and ``--in-memory``; by default block by block for a long record
        where the method can.
    """

    method: str | None = option(
        None, "", "the estimator; from its options and the model", accepts="a method name (text)"
    )
    columns: Sequence[str] | None = option(
        None, "", "the channels to reconstruct", accepts="a list of channel names"
    )
    all: bool = option(False, "", "every wheel-acceleration channel")
    units: str | None = option(
        None, "", "units the file does not give, or gives wrongly: one for the channels read "
        "(accelerations m/s2, g, mm/s2; a road m, mm), or NAME=UNIT,NAME=UNIT per channel",
        accepts="a unit (text)",
    )  # fmt: skip
    resample_hz: float | None = option(
        None, "Hz", "put channels on their own rates, or jittered or irregular time stamps, "
        "onto this rate", above=0.0,
    )  # fmt: skip
    time_column: str | None = option(
        None, "", "CSV: the time column; the one named time (any case) by default",
        accepts="a column name (text)",
    )  # fmt: skip
    delimiter: str | None = option(
        None, "", "CSV: the delimiter, , ; or tab; sniffed by default", accepts="a delimiter"
    )
    decimal: str | None = option(
        None, "", "CSV: the decimal mark, . or ,; sniffed by default", accepts="a decimal mark"
    )
    input_format: str | None = option(
        None, "", "the file's format: csv, rpc3, mat, mat73, hdf5, mdf, tdms, or a plug-in's "
        "('equiroad formats' lists them); by its extension and content by default",
        accepts="a format name (text)",
    )  # fmt: skip
    bad_samples: str = option(
        "warn", "", "a stretch no sensor measured (held, zeros, clipped): warn (and write, "
        "the segments or figures it lies in said) or refuse (exit 2, nothing written)",
        choices=("warn", "refuse"),
    )  # fmt: skip
    output_format: str = option(
        "csv", "", "any writable format (equiroad formats)", accepts="a format name (text)"
    )
    model: str | None = option(
        None, "", "a model file, relative to the config's folder", accepts="a file name (text)"
    )
    targets: str | Sequence[str] | None = option(
        None,
        "",
        "responses to reconstruct from together: name or name=column",
        accepts="a list of response names",
    )
    validate: str | Sequence[str] | None = option(
        None,
        "",
        "responses to check against measured channels: name or name=column; none for none",
        accepts="a list of channel names",
    )
    damage_slope: float = option(
        5.0, "1", "Basquin slope of the held-out check's pseudo-damage ratio", above=0.0,
        maximum=1e3,
    )  # fmt: skip
    speed_channel: str | None = option(
        None, "", "a channel of vehicle speed, kept and never reconstructed",
        accepts="a channel name (text)",
    )  # fmt: skip
    speed_m_s: float | None = option(
        None, "m/s", "the vehicle's speed: the report's spectra over cycles/m", above=0.0,
        maximum=200.0,
    )  # fmt: skip
    taper_s: float | None = option(
        None, "s", "fade the written excitation in and out over this long", above=0.0
    )
    stream: bool | None = option(
        None, "", "block by block in bounded memory (the same result to rounding) or whole in "
        "memory; by default block by block from 35 min of one channel at 1 kHz, where the "
        "method can",
    )  # fmt: skip
