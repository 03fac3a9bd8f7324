"""``equiroad identify``: read measurements, identify the car, write a model file."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from equiroad.errors import InputError
from equiroad.io.atomic import atomic_write
from equiroad.io.formats import read_recording
from equiroad.io.model_file import golden_car_text, load_model
from equiroad.io.units import LENGTH, response_to_si, to_si
from equiroad.methods.identification.passive import (
    DEFAULT_HOLDOUT,
    IdentificationFailed,
    identify,
)
from equiroad.models.quarter_car import GOLDEN_CAR, RESPONSE_NAMES, QuarterCar
from equiroad.workflows.reconstruction import common_time_base, select_channels, unit_for

__all__ = ["FORMS", "identify_to", "identify_vehicle_to", "read_calibration"]

#: What identify fits: the passive quarter car, a model from data, or the first that fits.
FORMS = ("auto", "passive", "black-box")


def read_calibration(
    measured_path: str | Path,
    excitation_path: str | Path | None = None,
    targets: Sequence[str] | None = None,
    columns: Mapping[str, str] | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    read_options: Mapping[str, Any] | None = None,
) -> tuple[dict[str, Any], float, Any]:
    """A calibration record's responses in SI and its known excitation, as ``identify``
    reads them.

    Parameters
    ----------
    measured_path, excitation_path, targets, columns, units, resample_hz, read_options
        As for :func:`identify_to`.

    Returns
    -------
    measured : dict
        Response -> its samples (SI).
    fs : float
        Sample rate (Hz).
    excitation : ndarray or None
        The excitation (m), on the same samples.
    """
    from equiroad.workflows.reconstruction import check_units

    check_units(units)
    columns = dict(columns or {})
    read: dict[str, Any] = dict(read_options or {}) | {"resample_hz": resample_hz}
    recording = read_recording(measured_path, **read)
    available = {ch.name for ch in recording.channels}
    if targets:
        names = list(targets)
    else:
        names = [n for n in RESPONSE_NAMES if columns.get(n, n) in available]
    if not names:
        raise InputError(
            f"{measured_path}: no response channel ({', '.join(RESPONSE_NAMES)}); name them "
            "with --target and --column TARGET=COLUMN"
        )
    for name in names:
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"--target: unknown {name!r}; choose from: {', '.join(RESPONSE_NAMES)}"
            )
    channels = common_time_base(
        select_channels(recording, [columns.get(n, n) for n in names], False), resample_hz,
        measured_path,
    )  # fmt: skip
    measured = {
        n: response_to_si(
            ch.values,
            unit_for(units, ch.name, ch.unit) if n.startswith("accel") else ch.unit,
            n,
            f"{measured_path}: channel {ch.name!r}",
        )
        for n, ch in zip(names, channels, strict=True)
    }
    _say_bad_samples(measured, channels, measured_path)
    fs = channels[0].fs
    excitation = None
    if excitation_path is not None:
        road = read_recording(excitation_path, **read)
        (channel,) = common_time_base(select_channels(road, ["excitation"], False), resample_hz,
                                      excitation_path)  # fmt: skip
        if abs(channel.fs - fs) > 1e-9 * fs or channel.values.size != channels[0].values.size:
            raise InputError(
                f"{excitation_path}: excitation has {channel.values.size} samples at "
                f"{channel.fs:g} Hz, the measurement {channels[0].values.size} at {fs:g} Hz"
            )
        excitation = to_si(channel.values, channel.unit, LENGTH, "a length",
                           f"{excitation_path}: channel 'excitation'")  # fmt: skip
    return measured, fs, excitation


def _say_bad_samples(measured, channels, path) -> None:
    """A stretch no sensor measured biases a fit as it does a road: said, a dead
    channel refused (:func:`~equiroad.workflows.reconstruction.channel_bad_samples`)."""
    import warnings

    from equiroad.errors import InputWarning
    from equiroad.workflows.reconstruction import channel_bad_samples

    for (name, values), ch in zip(measured.items(), channels, strict=True):
        lines, _ = channel_bad_samples(ch, values, path, f"nothing to identify {name} from")
        for line in lines:
            warnings.warn(f"{line}: the fit takes it as measured", InputWarning, stacklevel=3)


def identify_to(
    measured_path: str | Path,
    output: str | Path,
    excitation_path: str | Path | None = None,
    targets: Sequence[str] | None = None,
    columns: Mapping[str, str] | None = None,
    prior_path: str | Path | None = None,
    sprung_mass: float | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    read_options: Mapping[str, Any] | None = None,
    holdout: float | None = None,
    band_hz: tuple[float, float] | None = None,
    progress: Any = None,
    form: str = "auto",
) -> tuple[Any, dict[str, Any]]:
    """Identify the car from a recording (and the known excitation) and write its model.

    Parameters
    ----------
    measured_path : str or Path
        A recording with response channels (named as ``simulate`` writes them, or mapped
        by ``columns``).
    output : str or Path
        The model file (TOML, a ``[golden_car]`` table) to write.
    excitation_path : str or Path, optional
        A recording with ``excitation`` (m) on the same samples: the known excitation.
    targets : sequence of str, optional
        The responses to use (default: every response channel the file has).
    columns : mapping, optional
        Response name -> channel name.
    prior_path : str or Path, optional
        A model file for the parameters the data cannot give (Golden Car by default).
    sprung_mass : float, optional
        M (kg) for an SI model.
    units : str, optional
        The accelerations' unit where the file gives none or a wrong one (m/s2, g,
        mm/s2), as for ``reconstruct --units``.
    resample_hz : float, optional
        Put the channels (and the excitation) onto this rate: channels at their own
        rates, or jittered time stamps (:mod:`equiroad.analysis.resampling`).
    read_options : mapping, optional
        The reader's options (CSV: ``delimiter``, ``decimal``, ``time_column``), for the
        measurement and the excitation.
    holdout : float
        The share of the record at its end held out and predicted
        (:func:`~equiroad.methods.identification.passive.identify`).
    band_hz : (float, float), optional
        The band fitted and judged (Hz); by default each response's coherent band.
    progress : callable, optional
        ``progress(done, total)`` over the identification's stages.
    form : str
        ``"passive"`` (the quarter car), ``"black-box"`` (a model from data, a
        ``[state_space]`` file: :mod:`equiroad.methods.identification.black_box`) or ``"auto"``
        (default): the quarter car, and a model from data where, with the excitation
        known, it does not fit (a bound, a poor residual, a held-out part it does not
        predict), said in the summary's ``passive_failure``.

    Returns
    -------
    (Identified, dict)
        The identification and the summary (``--json``).
    """
    measured, fs, excitation = read_calibration(measured_path, excitation_path, targets,
                                                columns, units, resample_hz,
                                                read_options)  # fmt: skip
    samples = next(iter(measured.values())).size
    prior = load_model(prior_path) if prior_path is not None else None
    if prior is not None and not isinstance(prior, QuarterCar):
        raise InputError(f"{prior_path}: the prior must be a linear quarter car")
    if form not in FORMS:
        raise InputError(f"must be one of {', '.join(FORMS)}, got {form!r}", "form")
    if form == "black-box" and excitation is None:
        raise InputError("a model from data needs the excitation (--excitation)", "form")
    passive_failure, passive_model, passive_label = None, None, "the prior (Golden Car)"
    if form != "black-box":
        try:
            result = identify(measured, fs, excitation, prior, sprung_mass, holdout, band_hz,
                              progress)  # fmt: skip
        except IdentificationFailed as exc:
            if form == "passive" or excitation is None:
                raise
            passive_failure = str(exc)
        else:
            poor = result.validation_problems() or result.residual_verdict == "poor"
            if form == "passive" or excitation is None or not poor:
                from equiroad.io.model_file import load_model_uncertainty

                known = load_model_uncertainty(prior_path) if prior_path is not None else None
                return _write_passive(result, measured_path, excitation_path, output, fs,
                                      samples, known)  # fmt: skip
            passive_failure = "; ".join(result.validation_problems()) or (
                f"the residual is {100 * result.residual:.3g} % of the responses' RMS"
            )
            passive_model, passive_label = result.model, "passive fit"
    if form == "auto":
        _check_scales(measured, fs, excitation, measured_path, passive_failure)
    from equiroad.methods.identification.black_box import identify_black_box

    assert excitation is not None
    share = DEFAULT_HOLDOUT if holdout is None else holdout
    fit, removed = identify_black_box(measured, fs, excitation, share, band_hz)
    # the quarter car the user would be left with, beside the model from data (report)
    shown = passive_model or prior or QuarterCar.from_normalised(**GOLDEN_CAR)
    if passive_model is None and prior is not None:
        passive_label = "the prior"
    for name, got in fit.frf.items():
        got["passive"] = shown.frequency_response(got["frequency_hz"])[name]
        got["passive_label"] = passive_label
    out = Path(output)
    from equiroad.io.model_file import state_space_text

    comments = [f"identified by equiroad identify --form black-box from {measured_path} and "
                f"{excitation_path}: order {fit.order}, chosen by the held-out "
                f"{100 * (DEFAULT_HOLDOUT if holdout is None else holdout):.3g} %"]  # fmt: skip
    if passive_failure:
        comments.append(f"a passive quarter car did not fit: {passive_failure}")
    with atomic_write(out) as handle:
        handle.write(state_space_text(fit.model, comments))
    summary = fit.summary() | {"output": str(out), "fs_hz": fs, "conditioning": removed,
                               "samples": int(samples),
                               "passive_failure": passive_failure}  # fmt: skip
    return fit, summary


def _check_scales(measured, fs, excitation, measured_path, passive_failure) -> None:
    """Before a model from data is fitted where the passive car failed: an acceleration
    whose scale no car has is a unit or sensitivity error, not an active car (a body
    channel 3x too large was fitted as one)."""
    from equiroad.methods.identification.passive import SCALE_RANGE, low_band_scale

    low, high = SCALE_RANGE
    for name, (scale, (f_lo, f_hi)) in low_band_scale(measured, fs, excitation).items():
        if not low <= scale <= high:
            raise InputError(f"{measured_path}: {name}: {scale:.3g} times the excitation's "
                             f"acceleration in {f_lo:.3g}-{f_hi:.3g} Hz, where any car's is "
                             f"near 1 ({low:g}-{high:g}): is its unit or sensitivity right "
                             f"(--units)? The passive car did not fit ({passive_failure}), and "
                             f"no model from data is fitted to this; --form black-box fits one "
                             f"anyway")  # fmt: skip


def _write_passive(result, measured_path, excitation_path, output, fs, samples,
                   prior_uncertainty=None):  # fmt: skip
    """The passive quarter car's model file and summary; the assumed parameters' spread
    the prior file's own where it gives one."""
    out = Path(output)
    uncertainty = result.uncertainty(prior_uncertainty)
    spread = {n: ("the prior's covariance" if n in uncertainty.fitted else
                  "the prior's range" if prior_uncertainty is not None
                  and n in prior_uncertainty.assumed else
                  "passenger car to light truck") for n in result.assumed}  # fmt: skip
    comments = [
        "identified by equiroad identify from "
        + str(measured_path)
        + (f" and {excitation_path}" if excitation_path else ""),
        f"fitted: {', '.join(result.fitted)}; assumed (prior): {', '.join(result.assumed) or '-'}",
        "standard errors: " + ", ".join(f"{k} {result.std_errors[k]:.3g}" for k in result.fitted),
    ]
    if spread:
        comments.append("the assumed ones' spread: " + ", ".join(f"{k} {v}" for k, v in
                                                                  spread.items()))  # fmt: skip
    with atomic_write(out) as handle:
        handle.write(golden_car_text(result.parameters, comments, uncertainty))
    summary = result.summary() | {"output": str(out), "fs_hz": fs, "form": "passive",
                                  "samples": int(samples), "assumed_spread": spread}  # fmt: skip
    return result, summary


def identify_vehicle_to(
    measured_path: str | Path,
    output: str | Path,
    excitation_path: str | Path | None,
    prior: Any,
    prior_path: str | Path,
    targets: Sequence[str] | None = None,
    sprung_mass: float | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    read_options: Mapping[str, Any] | None = None,
) -> tuple[Any, dict[str, Any]]:
    """Identify a half or full car from a recording of its responses and a recording of
    the roads under its corners, and write its model file.

    Parameters
    ----------
    measured_path : str or Path
        A recording with the car's response channels (named as ``simulate`` writes them).
    output : str or Path
        The model file (TOML, a ``[full_car]`` or ``[half_car]`` table) to write.
    excitation_path : str or Path or None
        A recording with ``excitation_FL`` ... (m) on the same samples; None: from the
        wheels' and the body's accelerations alone (the body's transmissibility).
    prior : HalfCar or FullCar
        The geometry, the start and what the data cannot give.
    prior_path : str or Path
        Its file, for the output's comments.
    targets : sequence of str, optional
        The responses to use (default: every response of the car the file has).
    sprung_mass : float, optional
        M (kg); the prior's by default.
    units, resample_hz, read_options
        As for :func:`identify_to`.

    Returns
    -------
    (VehicleIdentified, dict)
        The identification and the summary (``--json``).
    """
    from equiroad.io.model_file import vehicle_model_text
    from equiroad.methods.identification.vehicle import identify_vehicle
    from equiroad.methods.vehicle_reconstruct import response_kind
    from equiroad.workflows.reconstruction import check_units

    check_units(units)
    read: dict[str, Any] = dict(read_options or {}) | {"resample_hz": resample_hz}
    recording = read_recording(measured_path, **read)
    available = set(recording.names())
    names = list(targets) if targets else [n for n in prior.response_names() if n in available]
    if not names:
        raise InputError(f"{measured_path}: no response channel of the car (such as "
                         f"accel_unsprung_{prior.corner_names[0]})")  # fmt: skip
    channels = common_time_base(select_channels(recording, names, False), resample_hz,
                                measured_path)  # fmt: skip

    def unit_of(name, channel):
        accel = response_kind(prior, name).startswith("accel")
        return unit_for(units, channel.name, channel.unit) if accel else channel.unit

    measured = {n: response_to_si(ch.values, unit_of(n, ch), response_kind(prior, n),
                                  f"{measured_path}: channel {ch.name!r}")
                for n, ch in zip(names, channels, strict=True)}  # fmt: skip
    fs = channels[0].fs
    roads: dict[str, Any] | None = None
    if excitation_path is not None:
        road = read_recording(excitation_path, **read)
        wanted = [f"excitation_{c}" for c in prior.corner_names]
        roads = {}
        corners = common_time_base(select_channels(road, wanted, False), resample_hz,
                                   excitation_path)  # fmt: skip
        for corner, channel in zip(prior.corner_names, corners, strict=True):
            if abs(channel.fs - fs) > 1e-9 * fs or channel.values.size != channels[0].values.size:
                raise InputError(f"{excitation_path}: {channel.name} has {channel.values.size} "
                                 f"samples at {channel.fs:g} Hz, the measurement "
                                 f"{channels[0].values.size} at {fs:g} Hz")  # fmt: skip
            roads[corner] = to_si(channel.values, channel.unit, LENGTH, "a length",
                                  f"{excitation_path}: channel {channel.name!r}")  # fmt: skip
    result = identify_vehicle(measured, roads, fs, prior, sprung_mass)
    out = Path(output)
    source = f" and {excitation_path}" if excitation_path is not None else " (no roads)"
    comments = [f"identified by equiroad identify from {measured_path}{source}, "
                f"prior {prior_path}",
                f"fitted: {', '.join(result.fitted)}; assumed (prior): "
                f"{', '.join(result.assumed)}"]  # fmt: skip
    from equiroad.io.model_file import load_vehicle_uncertainty

    uncertainty = result.uncertainty(load_vehicle_uncertainty(prior_path))
    with atomic_write(out) as handle:
        handle.write(vehicle_model_text(result.model, comments, uncertainty))
    summary = result.summary() | {"output": str(out), "fs_hz": fs,
                                  "samples": int(channels[0].values.size)}  # fmt: skip
    return result, summary
