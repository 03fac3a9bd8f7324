"""Reconstruct the selected channels of one recording: what ``equiroad reconstruct`` and
``equiroad batch`` run per file.

Channels on different rates need an explicit ``resample_hz``; each channel may have its
own vehicle model (``models={"default": car, "FL": front_left_car}``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.fatigue import DEFAULT_DAMAGE_SLOPE
from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.errors import InputError
from equiroad.io.formats import read_recording
from equiroad.io.recording import Channel
from equiroad.io.results import write_reconstructions
from equiroad.io.units import ACCELERATION, acceleration_to_si, response_to_si
from equiroad.methods.conditioning.steps import Conditioning, MeanRemoval
from equiroad.methods.evidence.plausibility import drifts, implausibilities
from equiroad.methods.reconstruct import default_method, reconstruct, reconstruct_channels
from equiroad.methods.registry import estimator
from equiroad.methods.result import Reconstruction, StoredReconstruction
from equiroad.methods.verdict import Evidence, evidence_of
from equiroad.workflows.channels import (
    DEFAULT_CHANNEL,
    check_model_tables,
    model_for,
    model_summary,
    select_channels,
)

__all__ = [
    "AUTO_VALIDATE",
    "DEFAULT_CHANNEL",
    "SHORT_MID_DRIVE_S",
    "ChannelResult",
    "RecordingReconstruction",
    "channel_bad_samples",
    "check_speed",
    "check_taper",
    "check_units",
    "common_time_base",
    "reconstruct_recording",
    "resample",
    "resimulated_error",
    "resimulation_judged_from",
    "select_channels",
    "unit_for",
    "write_reconstruction_report",
]

#: The highest common rate --resample may ask for (Hz).
MAX_RESAMPLE_HZ = 1e6
#: A channel without a unit whose mean is 1 within this share is asked "in g?".
G_UNIT_TOLERANCE = 0.05
#: ``validate_channels`` that validates every channel named as a response, not used.
AUTO_VALIDATE = "auto"
#: Shorter than this (s), a record taken as mid-drive gets a warning (ChannelResult.notes).
SHORT_MID_DRIVE_S = 5.0


@dataclass(frozen=True)
class ChannelResult:
    """One channel's reconstruction.

    Attributes
    ----------
    name : str
        The channel's name in the recording.
    reconstruction : Reconstruction
        Its reconstruction.
    resimulated_error_m_s2 : float or None
        RMS (m/s^2) of the measurement minus the model driven open loop by the estimate
        (:func:`resimulated_error`); None for a protocol model.
    validation : dict or None
        The held-out check (:func:`equiroad.methods.evidence.validation.validate`): channel ->
        ``rms_error``, ``correlation``, ``in_band_error_pct``, ``damage_ratio``.
    validation_series : dict or None
        Its measured and re-simulated histories (means removed), for the report.
    table : str
        The model file's table its model came from (``"default"``: the shared one).
    unit_assumed : bool
        The channel had no unit (in the file or given) and was read as m/s^2.
    bad_samples : tuple of str
        What in the channel no sensor measured, one line each with its times
        (:mod:`equiroad.analysis.sample_checks`: a dropout, a held value, clipping).
    bad_stretches : tuple of (str, float, float)
        Those of them that are stretches: ``(kind, start_s, end_s)`` in the recording's
        time (a held run; clipping is spread over the record and has none).
    """

    name: str
    reconstruction: Reconstruction
    resimulated_error_m_s2: float | None = None
    validation: dict[str, dict[str, float]] | None = None
    validation_series: dict[str, tuple[np.ndarray, np.ndarray]] | None = field(
        default=None, repr=False
    )
    table: str = "default"
    unit_assumed: bool = False
    bad_samples: tuple[str, ...] = ()
    bad_stretches: tuple[tuple[str, float, float], ...] = ()

    def summary(self) -> dict[str, Any]:
        """``{"channel": name}``, :meth:`Reconstruction.summary` and the re-simulated error.

        Returns
        -------
        dict
            With ``resimulated_accel_error_m_s2`` (RMS of the measurement minus the
            model driven open loop by the estimate) and ``resimulated_accel_error_pct``
            (of the measured RMS), both None for a protocol model (no re-simulation).
            With other targets than the wheel acceleration, ``target`` and ``targets``:
            the measured and re-simulated figures are then the first target's, in its
            unit. ``trusted_band_hz``: where the measurement stands above its noise
            (:mod:`equiroad.methods.evidence.band`), None where nowhere. ``model``: the model it
            used and its table (:func:`~equiroad.workflows.channels.model_summary`).
            ``bad_samples``: what no sensor measured, one line each, and
            ``bad_stretches_s``: ``[kind, start_s, end_s]`` of each stretch.
        """
        rec = self.reconstruction
        out: dict[str, Any] = {"channel": self.name} | rec.summary()
        out["model"] = model_summary(rec.model, self.table)
        error = self.resimulated_error_m_s2
        measured = out["rms_accel_measured_m_s2"]
        out["resimulated_accel_error_m_s2"] = error
        out["resimulated_accel_error_pct"] = (
            None if error is None or measured == 0 else 100 * error / measured
        )
        out["drift"] = self.drift
        out["evidence"] = self.evidence().as_dict()
        if "trusted_band_hz" in rec.details:
            out["trusted_band_hz"] = rec.details["trusted_band_hz"]
        out["implausible"] = self.implausibilities()
        out["bad_samples"] = list(self.bad_samples)
        out["bad_stretches_s"] = [list(stretch) for stretch in self.bad_stretches]
        if self.validation is not None:
            out["validation"] = self.validation
        targets = rec.parameters.get("targets")
        if targets:
            # the "accel" figures above are of the first target, in its own unit
            out["target"] = rec.target
            out["targets"] = list(targets)
        return out

    def evidence(self) -> Evidence:
        """What checks this channel's model: its held-out channels and the model's
        resonance in the road; the re-simulated error as numerical consistency only
        (:mod:`equiroad.methods.verdict`)."""
        rec = self.reconstruction
        error, measured = self.resimulated_error_m_s2, rec.rms_accel_measured
        pct = None if error is None or not measured else 100 * error / measured
        return evidence_of(rec.details, self.validation, pct)

    @functools.cached_property
    def drift(self) -> bool:
        """Whether the excitation drifts
        (:func:`~equiroad.methods.evidence.plausibility.drifts`)."""
        rec = self.reconstruction
        if isinstance(rec, StoredReconstruction):  # judged as its blocks went by
            return bool(rec.figures["drift"])
        return drifts(rec.excitation, rec.fs)

    def implausibilities(self) -> list[str]:
        """Why the excitation is no road's (:mod:`equiroad.methods.evidence.plausibility`)."""
        return list(self._implausibilities)

    @functools.cached_property
    def _implausibilities(self) -> tuple[str, ...]:
        rec = self.reconstruction
        if isinstance(rec, StoredReconstruction):
            return tuple(rec.figures["implausible"])
        return tuple(implausibilities(rec.excitation, rec.fs, drift=self.drift))

    def notes(self) -> list[str]:
        """Lines for the user: a measured mean that is gravity; a short record taken as
        mid-drive."""
        rec = self.reconstruction
        lines = []
        info = rec.conditioning
        if info:
            removal = MeanRemoval(info["mean_m_s2"], info["gravity"], info["mean_removed_m_s2"])
            line = removal.message()
            if line:
                lines.append(f"{self.name}: {line}")
            mean = info["mean_m_s2"]
            if self.unit_assumed and abs(abs(mean) - 1.0) <= G_UNIT_TOLERANCE:
                lines.append(
                    f"{self.name}: in g? it has no unit and was read as m/s², but its mean "
                    f"is {mean:.3g} m/s², as 1 g of gravity in g would be (the road would be "
                    f"{STANDARD_GRAVITY_M_S2:.3g}x too small): give its unit (--units g)"
                )  # fmt: skip
            duration = rec.duration_s
            if info.get("record") == "mid-drive" and duration < SHORT_MID_DRIVE_S:
                lines.append(
                    f"{self.name}: a {duration:.3g} s record taken as mid-drive: its level, "
                    f"ramp and trend cannot be told from the road's own waves this short "
                    f"(measured: 13 % of a 7 Hz sine on 1 s); --record event or from-rest "
                    f"if it starts at rest"
                )
        lines.extend(self.bad_samples)
        return lines


@dataclass(frozen=True)
class RecordingReconstruction:
    """Every reconstructed channel of one recording, on one time base.

    Attributes
    ----------
    source : Path
        The recording read.
    time : ndarray
        Sample times (s) as in the recording (its start time kept).
    channels : tuple of ChannelResult
    method : str
        The estimator.
    options : dict
        The options given to the estimator (the others were at its defaults).
    wall_s : float
        Wall-clock time (s) of the reconstruction, reading included.
    speed : (ndarray, ndarray) or None
        A speed channel read with it (``speed_channel``): times (s) from ``time[0]`` and
        the speed (m/s), at the channel's own rate.
    auxiliary : dict
        Channels read with it and not reconstructed (``auxiliary_channels``: GPS latitude
        and longitude, say), by name, as in the file.
    """

    source: Path
    time: np.ndarray
    channels: tuple[ChannelResult, ...]
    method: str
    options: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0
    speed: tuple[np.ndarray, np.ndarray] | None = None
    auxiliary: dict[str, Channel] = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return self.channels[0].reconstruction.fs

    def summary(self) -> dict[str, Any]:
        """Plain data for the terminal, ``--json``, batch and reports.

        Returns
        -------
        dict
            ``method``, ``samples``, ``fs_hz`` (and ``fs``), ``wall_s``, the first
            channel's figures at the top level (as ``equiroad reconstruct --json`` has
            always had them), the Virtual RPC settings ``kp``, ``ki``, ``kd``, ``loop``,
            ``dt``, ``highpass_hz`` (None where the method has no such setting), and
            ``channels``: one :meth:`ChannelResult.summary` each.
        """
        channels = [c.summary() for c in self.channels]
        first = channels[0]
        params = first["parameters"]
        top = {k: v for k, v in first.items() if k not in ("channel", "method", "parameters")}
        return {
            "method": self.method,
            "samples": int(self.time.size),
            "drift": any(c["drift"] for c in channels),
            **top,
            **{k: params.get(k) for k in ("kp", "ki", "kd", "loop", "highpass_hz", "dt")},
            "wall_s": self.wall_s,
            "channels": channels,
        }

    def save(
        self,
        path: str | Path,
        format: str | None = None,
        overwrite: bool = False,
        taper_s: float | None = None,
        suffix_always: bool = False,
    ) -> Path:
        """Write every channel's reconstruction into one file, in any writable format.

        Parameters
        ----------
        path : str or Path
            Output file; its extension gives the format unless ``format`` does. One
            channel gives the stable columns; several give columns suffixed ``_NAME``;
            RPC III gives a rig drive file of the excitations.
        format : str, optional
            A registered format name.
        overwrite : bool
            Replace an existing file.
        taper_s : float, optional
            Fade the written excitations in and out over this long (s, half cosine), so
            that a rig drive starts and ends at rest. The estimate itself is not changed.
        suffix_always : bool
            Suffix the columns with the channel's name for one channel too (a batch's
            files).

        Returns
        -------
        Path
        """
        named = [(c.name, c.reconstruction) for c in self.channels]
        taper = check_taper(taper_s)
        if taper is not None:
            duration = self.channels[0].reconstruction.duration_s
            if 2 * taper > duration:
                raise InputError(
                    f"tapers of {taper:g} s at both ends do not fit a {duration:.4g} s record",
                    "taper_s",
                )
        stored = [(name, rec) for name, rec in named if isinstance(rec, StoredReconstruction)]
        if len(stored) == len(named):
            from equiroad.workflows.streamed import save_in_blocks

            written = save_in_blocks(path, stored, self.time, format, overwrite, taper,
                                     (self.source,), suffix_always)  # fmt: skip
            if written is not None:
                return written
        if taper is not None:
            named = [
                (name, dataclasses.replace(rec, excitation=fade_ends(rec.time, rec.excitation,
                                                                     taper)))
                for name, rec in named
            ]  # fmt: skip
        return write_reconstructions(path, named, self.time, format, overwrite=overwrite,
                                     inputs=(self.source,),
                                     suffix_always=suffix_always)  # fmt: skip


def resample(channel: Channel, fs: float) -> Channel:
    """A channel resampled to ``fs`` (Hz): polyphase, anti-aliased
    (:func:`~equiroad.analysis.polyphase.resample_rational`: ``resample_poly``'s numbers,
    a block at a time onto a working file when long).

    Parameters
    ----------
    channel : Channel
        The channel.
    fs : float
        Sample rate (Hz).

    Raises
    ------
    InputError
        When ``fs`` is not a rational multiple of the channel's rate.
    """
    from equiroad.analysis.polyphase import resample_rational

    ratio = Fraction(fs / channel.fs).limit_denominator(10_000)
    if abs(float(ratio) * channel.fs - fs) > 1e-9 * fs:
        raise InputError(
            f"{fs:g} Hz is not a rational multiple of {channel.fs:g} Hz", "resample_hz"
        )
    if ratio == 1:
        return channel
    values = resample_rational(channel.values, ratio.numerator, ratio.denominator)
    return Channel(channel.name, values, fs, channel.unit, channel.start_s)


def common_time_base(
    channels: list[Channel], resample_hz: float | None, source: str | Path
) -> list[Channel]:
    """Put channels on one time base: only on request (``resample_hz``), never silently.

    Parameters
    ----------
    channels : list[Channel]
        The channels.
    resample_hz : float or None
        Common rate (Hz), or None: no resampling.
    source : str or Path
        The file, for messages.

    Raises
    ------
    InputError
        For channels on different rates or lengths without ``resample_hz``.
    """
    if resample_hz is not None:
        from equiroad.analysis.checks import check_sample_rate

        if not (np.isfinite(resample_hz) and 0 < resample_hz <= MAX_RESAMPLE_HZ):
            raise InputError(f"must be a rate in Hz up to {MAX_RESAMPLE_HZ:g}, got "
                             f"{resample_hz!r}", "resample_hz")  # fmt: skip
        check_sample_rate(resample_hz, "resample_hz")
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


def check_units(units: str | None) -> str | None:
    """Validate a unit override for acceleration channels: one unit for all (m/s2, g,
    mm/s2), or ``NAME=UNIT`` per channel, comma-separated.

    Parameters
    ----------
    units : str or None
        The override, or None for each channel's own unit.

    Returns
    -------
    str or None
        ``units``.
    """
    if units is None:
        return None
    for name, unit in _unit_pairs(units).items():
        if unit not in ACCELERATION:
            shown = f"{name}={unit}" if name else unit
            raise InputError(f"unknown unit {shown!r}; use one of m/s2, g, mm/s2 (or "
                             f"NAME=UNIT per channel)", "units")  # fmt: skip
    return units


def _unit_pairs(units: str) -> dict[str, str]:
    """``{"": unit}`` for one unit, ``{name: unit}`` for ``NAME=UNIT,NAME=UNIT``."""
    if "=" not in units:
        return {"": units.strip()}
    pairs = {}
    for part in units.split(","):
        name, sep, unit = part.partition("=")
        if not sep or not name.strip() or not unit.strip():
            raise InputError(f"{part!r} is not NAME=UNIT", "units")
        pairs[name.strip()] = unit.strip()
    return pairs


def unit_for(units: str | None, name: str, own: str) -> str:
    """The unit a channel is read in: the override for all, or the channel's own entry
    of a ``NAME=UNIT`` list, else the file's.

    Parameters
    ----------
    units : str or None
        ``--units`` as given.
    name : str
        The channel.
    own : str
        Its unit in the file.
    """
    if units is None:
        return own
    pairs = _unit_pairs(units)
    return pairs.get("", pairs.get(name, own))


def reconstruct_recording(
    path: str | Path,
    columns: Sequence[str] | None = None,
    all_channels: bool = False,
    units: str | None = None,
    resample_hz: float | None = None,
    models: dict[str, Any] | None = None,
    file_format: str | None = None,
    method: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    conditioning: Conditioning | None = None,
    targets: Sequence[str] | None = None,
    target_columns: Mapping[str, str] | None = None,
    validate_channels: Mapping[str, str] | str | None = AUTO_VALIDATE,
    damage_slope: float = DEFAULT_DAMAGE_SLOPE,
    speed_channel: str | None = None,
    auxiliary_channels: Sequence[str] = (),
    read_options: Mapping[str, Any] | None = None,
    stream: bool | None = None,
    model_uncertainty: Any = None,
    **options: Any,
) -> RecordingReconstruction:
    """Read a recording and reconstruct the selected channels.

    Parameters
    ----------
    path : str or Path
        The recording, in any registered format.
    columns : sequence of str, optional
        Channel names (default: ``accel_unsprung``).
    all_channels : bool
        Reconstruct every channel.
    units : str, optional
        Overrides the channels' units (m/s2, g, mm/s2); by default each channel's own
        (an empty unit is taken as m/s^2).
    resample_hz : float, optional
        Common rate (Hz) for channels on different rates.
    models : dict, optional
        ``{"default": model, "FL": model, ...}``: a model per channel name, else the
        default; the paper's car when there is none.
    file_format : str, optional
        The input's format when its extension does not tell it.
    method : str, optional
        A registered estimator (:func:`equiroad.reconstruct`); by default the one
        recommended for the first channel's model.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` over all channels together.
    conditioning : Conditioning, optional
        How the unobservable part is fixed (:mod:`equiroad.methods.conditioning.steps`); by
        default the record is taken to start mid-drive.
    targets : sequence of str, optional
        The measured responses to reconstruct from together (``accel_unsprung``,
        ``accel_sprung``, ``suspension_deflection``, ``tyre_force``): one result, from
        the channels of those names or of ``target_columns``. By default each selected
        channel is a wheel acceleration of its own.
    target_columns : mapping, optional
        Target name -> channel name, where a channel is not named as its target.
    validate_channels : mapping or "auto" or None
        Response name -> channel name of measured channels that were not targets, each
        re-simulated from the estimate and compared (the held-out check) for the first
        (or only) reconstruction. ``"auto"`` (the default): every channel named as a
        response (``accel_sprung``, ``suspension_deflection``, ``tyre_force``,
        ``accel_unsprung``) that is not reconstructed, where one wheel is reconstructed
        in memory (a streamed record is not checked: its evidence says so); None: none.
    damage_slope : float
        Basquin slope of the validation's pseudo-damage ratio.
    speed_channel : str, optional
        A channel of vehicle speed (m/s, km/h or mph by its unit), at its own rate: kept
        as the result's ``speed`` (times from the result's start, m/s) and never
        reconstructed (not even with ``all_channels``).
    auxiliary_channels : sequence of str
        Channels to keep as they are in the result's ``auxiliary`` (GPS latitude and
        longitude, say), never reconstructed.
    read_options : mapping, optional
        The reader's options (CSV: ``delimiter``, ``decimal``, ``time_column``).
    stream : bool, optional
        Reconstruct block by block in bounded memory (:mod:`equiroad.workflows.streamed`;
        the same result to rounding): True asks for it (an error where it cannot),
        False never; by default a long record (:data:`~equiroad.workflows.streamed.
        STREAM_FROM_SAMPLES` samples in all) streams where its estimator can.
    model_uncertainty : ModelUncertainty, optional
        What is known of the model's parameters: the band holds it
        (:mod:`equiroad.methods.evidence.model_band`; any target, in memory: such a record is
        not streamed).
    **options
        The estimator's options; one it does not take is an error before any file is
        read.

    Returns
    -------
    RecordingReconstruction
        The common sample times and one :class:`ChannelResult` per channel (one for all
        the targets together).
    """
    start = _time.perf_counter()
    models = models or {}
    names = tuple(targets or ("accel_unsprung",))
    if method is None:
        method = default_method(models.get("default"), names)
    estimator(method).make_options(options)  # an unknown option fails before any work
    check_units(units)
    unknown = [t for t in target_columns or {} if t not in names]
    if unknown:
        raise InputError(
            f"--column {unknown[0]}=...: {unknown[0]!r} is not a --target "
            f"(targets: {', '.join(names)})", "column",
        )  # fmt: skip
    from equiroad.workflows.streamed import OpenedRecording

    auto = isinstance(validate_channels, str) and validate_channels == AUTO_VALIDATE
    if isinstance(validate_channels, str) and not auto:
        raise InputError(f"must be a mapping, {AUTO_VALIDATE!r} or None, got "
                         f"{validate_channels!r}", "validate_channels")  # fmt: skip
    given = None if auto else validate_channels
    may_stream = stream is not False and names == ("accel_unsprung",) and not target_columns \
        and model_uncertainty is None  # fmt: skip
    if stream and not may_stream:
        raise InputError("streams the wheel accelerations alone, without --target",
                         "stream")  # fmt: skip
    read = dict(read_options or {}) | {"resample_hz": resample_hz}
    opened = (OpenedRecording.open(path, file_format, read) if may_stream
              else OpenedRecording(read_recording(path, file_format, **read)))  # fmt: skip
    recording = opened.recording
    speed = None
    if speed_channel is not None:  # its unit checked before the work; its times after
        from equiroad.workflows.profiles import speed_values

        speed_source = opened.whole(recording.channel(speed_channel))
        speed = speed_values(speed_source, f"{path}: channel {speed_channel!r}")
    auxiliary = {name: opened.whole(recording.channel(name)) for name in auxiliary_channels}
    held = given.values() if isinstance(given, Mapping) else ()  # never a wheel (with --all)
    kept = {speed_channel, *auxiliary, *held} - {None}
    result = None
    if may_stream:
        wheels = _wheels(recording, kept)
        result = _streamed(opened, wheels, path, columns, all_channels, units, resample_hz,
                           models, method, progress, conditioning, start, options,
                           stream)  # fmt: skip
    if result is None:
        if opened.layout is not None:  # opened to stream, and run in memory after all
            recording = read_recording(path, file_format, **read)
        result = _reconstructed(_wheels(recording, kept), path, names, columns, all_channels,
                                units, resample_hz, models, method, progress, conditioning,
                                target_columns, start, options, model_uncertainty)  # fmt: skip
    if units is not None:
        _say_overridden_units(path, recording, result, units)
    if speed is not None:
        from equiroad.workflows.profiles import speed_times

        # its times from the record's start (the same numbers as channel.time - time[0],
        # a block at a time: not an hours-long series in memory)
        times = speed_times(speed_source, float(result.time[0]))
        result = dataclasses.replace(result, speed=(times, speed))
    if auxiliary:
        result = dataclasses.replace(result, auxiliary=auxiliary)
    if auto:
        given = _held_out_by_name(result, recording, kept, names, target_columns)
    return _validated(result, opened, recording, path, resample_hz, given, damage_slope)


def _say_overridden_units(path, recording, result, units: str) -> None:
    """One line per channel whose own unit in the file ``--units`` overrode with another
    scale: a g channel read as m/s2 is 9.8 times too small, and nothing else tells."""
    import warnings

    from equiroad.errors import InputWarning

    for channel in result.channels:
        if channel.name not in recording.names():
            continue
        own = recording.channel(channel.name).unit
        used = unit_for(units, channel.name, own)
        if own in ACCELERATION and used in ACCELERATION and not math.isclose(
                ACCELERATION[own], ACCELERATION[used]):  # fmt: skip
            ratio = ACCELERATION[used] / ACCELERATION[own]
            warnings.warn(InputWarning(
                f"{path}: channel {channel.name!r} read in {used} (--units), not in the "
                f"file's own {own}: {ratio:.4g} times the acceleration the file gives"),
                stacklevel=3)  # fmt: skip


def _held_out_by_name(result, recording, kept, names, target_columns) -> dict[str, str] | None:
    """The channels named as responses that were not reconstructed (``"auto"``): one
    wheel reconstructed in memory, or none."""
    from equiroad.models.quarter_car import RESPONSE_NAMES

    if len(result.channels) != 1:
        return None
    used = {result.channels[0].name, *names, *(target_columns or {}).values(), *kept}
    present = {ch.name for ch in recording.channels}
    held = {n: n for n in RESPONSE_NAMES if n in present and n not in used}
    return held or None


def _wheels(recording, kept: set) -> Any:
    """The recording less its speed and GPS channels, which are never reconstructed: not
    with --all, and a file's only other channel is its wheel's without --column."""
    if not kept:
        return recording
    return dataclasses.replace(
        recording, channels=[c for c in recording.channels if c.name not in kept]
    )


def _streamed(opened, wheels, path, columns, all_channels, units, resample_hz, models, method,
              progress, conditioning, start, options,
              stream) -> RecordingReconstruction | None:  # fmt: skip
    """The wheels reconstructed block by block (:mod:`equiroad.workflows.streamed`), when
    the record is long enough (or ``stream`` asks) and its estimator can; else None.
    Channels put on ``resample_hz`` are resampled a block at a time onto working files
    (a file that is resampled is read whole: ``opened`` has no layout)."""
    import warnings

    from equiroad.workflows.streamed import (
        STREAM_FROM_SAMPLES,
        mapped_time,
        reconstruct_streamed,
        stream_refusal,
    )

    with warnings.catch_warnings(record=True) as caught:  # said once, by the path taken
        warnings.simplefilter("always")
        channels = select_channels(wheels, columns, all_channels)
        check_model_tables(models, [ch.name for ch in channels], str(path))
    chosen = [model_for(models, ch.name) for ch in channels]
    refusal = stream_refusal(method, estimator(method).make_options(options),
                             [model for model, _ in chosen])  # fmt: skip
    if resample_hz is not None:
        # resampled here only when it streams, or runs a wheel at a time: else the
        # in-memory path resamples it (once)
        resampled = max(ch.values.size * resample_hz / ch.fs for ch in channels)
        if not (stream or resampled * len(channels) >= STREAM_FROM_SAMPLES):
            return None
        if (
            refusal
            and not stream
            and not _one_wheel_at_a_time(channels, [model for model, _ in chosen], method)
        ):
            return None
        channels = common_time_base(channels, resample_hz, path)
    sizes = {opened.samples(ch) for ch in channels}
    rates = {round(ch.fs, 9) for ch in channels}
    if len(sizes) > 1 or len(rates) > 1:
        refusal = refusal or "the channels differ in rate or length (--resample)"
    if stream and refusal:
        raise InputError(f"cannot stream: {refusal} (--in-memory runs it whole)", "stream")
    samples = sizes.pop()
    if not (stream or samples * len(channels) >= STREAM_FROM_SAMPLES):
        return None
    cars = [model for model, _ in chosen]
    # an estimator that sees the whole record: the wheels one after another, each in
    # memory, each result moved to working files (bounded by one wheel's work)
    by_wheel = refusal is not None and len(sizes | {samples}) == 1 and len(rates) == 1 \
        and _one_wheel_at_a_time(channels, cars, method)  # fmt: skip
    if refusal and not by_wheel:
        return None
    for warning in caught:
        warnings.warn_explicit(warning.message, warning.category, warning.filename,
                               warning.lineno)  # fmt: skip
    check_units(units)
    flagged = _bad_samples_in_blocks(opened.source(channels, units), channels, path)
    fs, start_s = channels[0].fs, channels[0].start_s
    if by_wheel:

        def accel_of(ch: Channel) -> np.ndarray:
            return acceleration_to_si(opened.whole(ch).values, unit_for(units, ch.name, ch.unit),
                                      f"{path}: channel {ch.name!r}")  # fmt: skip

        recs = _stored_one_by_one(channels, accel_of, cars, samples, method, conditioning,
                                  progress, options, mapped_time(samples, fs))  # fmt: skip
    else:
        source = opened.source(channels, units)
        recs = reconstruct_streamed(source, cars, method, options, conditioning, progress)
        fs, start_s = source.fs, source.start_s
    time = recs[0].time if start_s == 0 else mapped_time(samples, fs, start_s)
    return RecordingReconstruction(Path(path), time, _channel_results(channels, recs, chosen,
                                                                      flagged, units),
                                   method, dict(options), _time.perf_counter() - start)  # fmt: skip


def _channel_results(channels, recs, chosen, flagged, units) -> tuple[ChannelResult, ...]:
    """Each channel's result: its reconstruction, the re-simulated error, its model's
    table, its unit and its bad samples."""
    return tuple(ChannelResult(ch.name, rec, resimulated_error(rec, bad[1]), table=table,
                               unit_assumed=units is None and not ch.unit.strip(),
                               bad_samples=bad[0], bad_stretches=bad[1])
                 for ch, rec, (_, table), bad in zip(channels, recs, chosen, flagged,
                                                     strict=True))  # fmt: skip


def _bad_samples_in_blocks(source, channels, path):
    """:func:`channel_bad_samples` of every channel of a block source, the channels
    read together a block at a time (one compiled pass each, no channel whole)."""
    from equiroad.analysis.sample_checks import BadSampleScan
    from equiroad.workflows.streamed import BLOCK_SAMPLES

    scans = [BadSampleScan(ch.fs, ch.start_s) for ch in channels]
    for start in range(0, source.samples, BLOCK_SAMPLES):
        block = source.read(start, min(start + BLOCK_SAMPLES, source.samples))
        for g, scan in enumerate(scans):
            scan.add(block[:, g])
    return [_said(ch, scan.result(), path) for ch, scan in zip(channels, scans, strict=True)]


def channel_bad_samples(
    channel: Channel, values: np.ndarray, path, dead: str = "no road to reconstruct"
) -> tuple[tuple[str, ...], tuple[tuple[str, float, float], ...]]:
    """What in a channel no sensor measured (:mod:`equiroad.analysis.sample_checks`), as
    lines and as stretches ``(kind, start_s, end_s)``; a dead channel refused.

    Parameters
    ----------
    channel : Channel
        The channel read (its name, rate and start).
    values : ndarray
        Its samples (SI), the ones the command uses.
    path : str or Path
        The file, for the lines.
    dead : str
        What a dead channel leaves the command without, for its refusal.
    """
    from equiroad.analysis.sample_checks import bad_samples

    return _said(channel, bad_samples(values, channel.fs, channel.start_s), path, dead)


def _said(channel, found, path, dead: str = "no road to reconstruct"):
    """A channel's bad samples as lines and stretches; a dead channel refused."""
    lines = tuple(found.lines(f"{path}: channel {channel.name!r}"))
    if found.dead:
        raise InputError(f"{lines[0]}: {dead} (a sensor unplugged, or the wrong channel)")
    return lines, tuple((kind, start, end) for kind, start, end, _ in found.held)


def _reconstructed(recording, path, names, columns, all_channels, units, resample_hz, models,
                   method, progress, conditioning, target_columns, start, options,
                   model_uncertainty=None):  # fmt: skip
    """The channels (or the targets together) of a recording read, reconstructed."""
    if names != ("accel_unsprung",) or target_columns:
        return _reconstruct_targets(
            recording, path, names, dict(target_columns or {}), resample_hz, models, method,
            progress, conditioning, start, options, model_uncertainty,
        )  # fmt: skip
    channels = select_channels(recording, columns, all_channels)
    check_model_tables(models, [ch.name for ch in channels], str(path))
    channels = common_time_base(channels, resample_hz, path)
    _check_rates(channels, path)
    accels = [acceleration_to_si(ch.values, unit_for(units, ch.name, ch.unit),
                                 f"{path}: channel {ch.name!r}") for ch in channels]  # fmt: skip
    flagged = [channel_bad_samples(ch, a, path) for ch, a in zip(channels, accels, strict=True)]
    chosen = [model_for(models, ch.name) for ch in channels]
    # one rate and length (common_time_base): the channels step together where the
    # estimator can (Virtual RPC's lanes), else one after another
    recs = reconstruct_channels(
        accels, channels[0].fs, [model for model, _ in chosen], method,
        conditioning=conditioning, progress=progress, model_uncertainty=model_uncertainty,
        **options,
    )  # fmt: skip
    return RecordingReconstruction(
        Path(path),
        channels[0].time,
        _channel_results(channels, recs, chosen, flagged, units),
        method,
        dict(options),
        _time.perf_counter() - start,
    )


def _one_wheel_at_a_time(channels, cars, method) -> bool:
    """Whether the wheels of a long record that cannot stream run one after another in
    memory, each result moved to working files (:mod:`equiroad.workflows.stored`):
    several wheels that their estimator cannot step together, each a quarter car that
    can be re-simulated."""
    from equiroad.methods.evidence.assessment import can_resimulate
    from equiroad.models.quarter_car import QuarterCar

    return (len(channels) > 1 and estimator(method).run_many is None
            and all(can_resimulate(QuarterCar.paper() if car is None else car)
                    for car in cars))  # fmt: skip


def _stored_one_by_one(channels, accel_of, cars, samples, method, conditioning, progress,
                       options, time) -> list[StoredReconstruction]:  # fmt: skip
    """Each wheel reconstructed in memory in turn (``accel_of(channel)`` reads it), its
    result moved to working files before the next one is read."""
    from equiroad.io.series_store import SeriesStore, trim_heap
    from equiroad.workflows.stored import store_reconstruction

    store = SeriesStore()
    total = samples * len(channels)
    recs = []
    for g, (ch, car) in enumerate(zip(channels, cars, strict=True)):
        done = g * samples

        def each(k: int, n: int, done: int = done) -> None:
            if progress is not None:
                progress(done + k, total)

        rec = reconstruct_channels([accel_of(ch)], ch.fs, [car], method,
                                   conditioning=conditioning, progress=each,
                                   **options)[0]  # fmt: skip
        recs.append(store_reconstruction(rec, store, f"{g}.", time))
        del rec
        trim_heap()  # the wheel's arrays freed: their heap back before the next one's
    store.close()
    return recs


def _validated(result, opened, recording, path, resample_hz, validate_channels, damage_slope):
    """``result`` with the held-out check of its first channel, when channels are given
    (from the ``recording`` already read; a streamed result's a block at a time, its
    channels read from ``opened``)."""
    if not validate_channels:
        return result
    from equiroad.methods.evidence.validation import validate
    from equiroad.workflows.streamed_validation import in_working_array, validate_in_blocks

    names = list(validate_channels)
    first = result.channels[0]
    stored = isinstance(first.reconstruction, StoredReconstruction)
    channels = select_channels(recording, [validate_channels[n] for n in names], False)
    if stored:
        channels = [opened.whole(ch) for ch in channels]
    channels = common_time_base(channels, resample_hz, path)

    def in_si(n: str, ch: Channel) -> np.ndarray:
        source = f"{path}: channel {ch.name!r}"
        if not stored:
            return response_to_si(ch.values, ch.unit, n, source)
        return in_working_array(lambda a, b: response_to_si(ch.values[a:b], ch.unit, n, source),
                                ch.values.size, (ch.values,))  # fmt: skip

    held_out = {n: in_si(n, ch) for n, ch in zip(names, channels, strict=True)}
    series: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    check = validate_in_blocks if stored else validate
    checked = check(first.reconstruction, held_out, damage_slope, series)
    validated = dataclasses.replace(first, validation=checked, validation_series=series)
    return dataclasses.replace(result, channels=(validated, *result.channels[1:]))


def _check_rates(channels, path) -> None:
    """A reconstruction's floor on the rate (the band), naming the file and the channel:
    the readers take any rate (info and convert read a 1 Hz channel)."""
    from equiroad.analysis.checks import check_sample_rate

    for ch in channels:
        check_sample_rate(ch.fs, f"{path}: channel {ch.name!r}")


def _reconstruct_targets(
    recording, path, names, target_columns, resample_hz, models, method, progress,
    conditioning, start, options, model_uncertainty=None,
) -> RecordingReconstruction:  # fmt: skip
    """Several measured responses of one wheel, reconstructed from together."""
    wanted = [target_columns.get(t, t) for t in names]
    channels = common_time_base(select_channels(recording, wanted, False), resample_hz, path)
    _check_rates(channels, path)
    measured = {
        t: response_to_si(ch.values, ch.unit, t, f"{path}: channel {ch.name!r}")
        for t, ch in zip(names, channels, strict=True)
    }
    model, _ = model_for(models, channels[0].name)
    rec = reconstruct(
        measured, channels[0].fs, model, method, target=names, conditioning=conditioning,
        progress=progress, model_uncertainty=model_uncertainty, **options,
    )  # fmt: skip
    label = "+".join(ch.name for ch in channels)
    return RecordingReconstruction(
        Path(path), channels[0].time, (ChannelResult(label, rec, resimulated_error(rec)),),
        method, dict(options), _time.perf_counter() - start,
    )  # fmt: skip


def resimulated_error(
    rec: Reconstruction, unmeasured: Sequence[tuple[str, float, float]] = ()
) -> float | None:
    """RMS (m/s^2) of the measurement minus the model driven open loop by the estimate.

    Unlike the in-loop error, this is what a rig or a simulation driven by the drive
    file would reproduce. A mid-drive record is judged after its first 2 s
    (:func:`resimulation_judged_from`), as the held-out check is; the stretches no
    sensor measured (a dropout, a held value, a clip) are left out, as the report's
    figures leave them out.

    Parameters
    ----------
    rec : Reconstruction
        The reconstruction.
    unmeasured : sequence of (str, float, float)
        ``(kind, start_s, end_s)`` of each stretch no sensor measured (on the
        reconstruction's time), left out of the RMS.

    Returns
    -------
    float or None
        None when the reconstruction carries no model (a protocol model).
    """
    from equiroad.methods.evidence.assessment import resimulate

    stretches = [(a, b) for _, a, b in unmeasured]
    if isinstance(rec, StoredReconstruction) and not stretches:  # summed as its blocks went by
        return float(rec.figures["resimulated_error_m_s2"])
    simulated = rec.resimulated if isinstance(rec, StoredReconstruction) else resimulate(rec)
    if simulated is None:
        return None
    start = resimulation_judged_from(rec)
    if stretches:  # a block at a time (a long record's series are mapped)
        from equiroad.report.long_series import Series, rms

        error = Series(np.subtract, rec.accel_measured[start:], simulated[start:])
        return rms(error, rec.time[start:], stretches)
    return float(np.sqrt(np.mean((rec.accel_measured - simulated)[start:] ** 2)))


def resimulation_judged_from(rec: Reconstruction) -> int:
    """The first sample the re-simulated error is judged on: mid-drive after
    :data:`~equiroad.methods.evidence.validation.MID_DRIVE_SETTLE_S` (the re-simulation starts on
    a lead-in, not in the car's state: a body-acceleration target's figure on 40 s read
    14.6 % with its start, 0.88 % without), else the first.

    Parameters
    ----------
    rec : Reconstruction
        The reconstruction (its ``conditioning`` names the record's kind).
    """
    from equiroad.methods.evidence.validation import MID_DRIVE_SETTLE_S

    if (rec.conditioning or {}).get("record") != "mid-drive":
        return 0
    return min(round(MID_DRIVE_SETTLE_S * rec.fs), rec.accel_measured.size // 4)


def check_taper(taper_s: float | None) -> float | None:
    """Validate an output taper (s): positive and finite, or None.

    Parameters
    ----------
    taper_s : float or None
        Length of each half-cosine fade (s).
    """
    if taper_s is None:
        return None
    if not (np.isfinite(taper_s) and taper_s > 0):
        raise InputError(f"must be a positive number of seconds, got {taper_s!r}", "taper_s")
    return float(taper_s)


def check_speed(speed_m_s: float | None) -> float | None:
    """Validate a vehicle speed (m/s) given for a report: positive and finite, or None.

    Parameters
    ----------
    speed_m_s : float or None
        The speed.

    Returns
    -------
    float or None
        ``speed_m_s``.
    """
    if speed_m_s is not None and not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise InputError(f"must be a positive speed in m/s, got {speed_m_s!r}", "speed_m_s")
    return speed_m_s


def write_reconstruction_report(
    result: RecordingReconstruction,
    report_dir: str | Path,
    settings: dict[str, Any] | None = None,
    model_file: str | Path | None = None,
    speed_m_s: float | None = None,
    command: str = "reconstruct",
) -> Path:
    """The HTML report of a recording's reconstruction (figures, metrics, metadata).

    Parameters
    ----------
    result : RecordingReconstruction
    report_dir : str or Path
        A new or empty folder, or one holding an earlier equiroad report.
    settings : dict, optional
        Settings to list on the page (the estimator's own are added).
    model_file : str or Path, optional
        The model file used, listed with its digest among the inputs.
    speed_m_s : float, optional
        Vehicle speed: PSDs over cycles/m.
    command : str
        The command named on the page.

    Returns
    -------
    Path
        The report's ``index.html``.
    """
    from equiroad.report.pages import reconstruction_report, run_metadata

    check_speed(speed_m_s)
    shown = {"method": result.method} | result.options | dict(settings or {})
    shown["speed_m_s"] = speed_m_s
    inputs = (result.source,) if model_file is None else (result.source, Path(model_file))
    models = {c.name: c.reconstruction.model for c in result.channels}
    meta = run_metadata(command, shown, models, inputs)
    pairs = [(c.name, c.reconstruction) for c in result.channels]
    held_out = {
        c.name: (c.validation, c.validation_series) for c in result.channels
        if c.validation and c.validation_series
    }  # fmt: skip
    summaries = {c.name: c.summary() for c in result.channels}
    start = float(result.time[0]) if len(result.time) else 0.0  # stretches: the file's time
    unmeasured = {c.name: [(a - start, b - start) for _, a, b in c.bad_stretches]
                  for c in result.channels if c.bad_stretches}  # fmt: skip
    return reconstruction_report(report_dir, pairs, meta, speed_m_s, held_out=held_out,
                                 summaries=summaries, unmeasured=unmeasured)  # fmt: skip
