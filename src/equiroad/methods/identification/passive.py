"""The quarter car identified from measurements: its parameters per unit sprung mass.

Kinematic signals (accelerations, travel, the road) fix the model only up to a mass
scale, so what is fitted is the Golden-Car form k1 = k_t/M, k2 = k_s/M, c = c_s/M,
u = m/M and ct = c_t/M (:meth:`~equiroad.models.quarter_car.QuarterCar.from_normalised`);
a tyre-force channel fixes M as well.

- **Known excitation** (a rig run, a known road, a simulated pair): each response's
  frequency response to the excitation is estimated (H1, Welch) and the model's fitted
  to it by weighted least squares over the band: residuals relative to the measured
  response, weighted by the coherence, gamma^2 / (1 - gamma^2) (the inverse of the H1
  estimate's relative variance, Bendat and Piersol), in log parameters within physical
  bounds; then refined in the time domain, the model simulated with the excitation and
  its responses fitted to the measured ones (each scaled by its RMS, after the first
  :data:`SETTLE_S`). Standard errors come from that fit's Jacobian and residual (white
  measurement noise), and the correlations from the same covariance.
- **Wheel and body accelerations only** (no road): the body's transmissibility
  a_M / a_m = (c s + k2) / (s^2 + c s + k2) gives k2 and c; the others are taken from a
  prior (the Golden Car by default) and reported as assumed.

The inputs are conditioned first as :func:`equiroad.reconstruct` conditions a record
taken mid-drive (:class:`~equiroad.methods.conditioning.steps.Conditioning`): each response's
mean (gravity, a sensor's offset, a static deflection or load) and drift are removed,
and the excitation's level; ``Identified.conditioning`` says what was removed.

Bad input is refused with the parameter named: too short a record, too little coherence
in the band, parameters the data cannot tell apart (a rank-deficient Jacobian: named),
a fit that ends on a bound, a residual larger than the responses (:data:`MAX_RESIDUAL`)
and a standard error larger than its parameter (:data:`MAX_RELATIVE_STD_ERROR`); the
residual's verdict is ``good`` up to 5 % of the responses' RMS, ``fair`` to 20 %, then
``poor``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from equiroad import working_arrays
from equiroad.analysis.spectra import COHERENT_GAMMA2, coherent_band, transfer_h1
from equiroad.errors import EquiroadError, InputError
from equiroad.methods.identification.block_fit import fit_in_blocks
from equiroad.methods.identification.record_passes import (
    as_floats,
    band_filtered_copy,
    first_non_finite,
    held_out_figures,
    less_mean,
    pass_block,
    sum_in_blocks,
)
from equiroad.methods.identification.transmissibility import (
    TransmissibilityFilter,
    transmissibility,
    transmitted,
)
from equiroad.models.quarter_car import (
    GOLDEN_CAR,
    NORMALISED_KEYS,
    RESPONSE_NAMES,
    QuarterCar,
    response_names,
)
from equiroad.models.uncertainty import ASSUMED_RANGES, ModelUncertainty, ranges_for

__all__ = [
    "DEFAULT_HOLDOUT",
    "IDENTIFY_BAND_HZ",
    "MIN_COHERENCE",
    "MIN_DURATION_S",
    "IdentificationFailed",
    "Identified",
    "check_band",
    "checked_record",
    "conditioned_inputs",
    "conditioning_text",
    "fit_band",
    "identify",
    "low_band_scale",
    "refuse_untrustworthy",
    "transmitted",
]

#: The band (Hz) the frequency responses are fitted over (capped at 0.4 fs).
IDENTIFY_BAND_HZ = (0.5, 30.0)
#: Shortest record (s): a few dozen Welch segments of 4 s.
MIN_DURATION_S = 30.0
#: The coherence (smoothed) a response's band must reach: the one rule of every command
#: (:data:`~equiroad.analysis.spectra.COHERENT_GAMMA2`).
MIN_COHERENCE = COHERENT_GAMMA2
#: The narrowest coherent band a response is fitted over (octaves).
MIN_BAND_OCTAVES = 1.0
#: Seconds left out of the time-domain residual (a record's start transient).
SETTLE_S = 3.0
#: An acceleration's low-band scale (its response over the excitation's acceleration in
#: the lowest octave of its coherent band) outside this range is no car's: measured in
#: 0.5-1 Hz 1.3-1.6 for the body of Table 1's car, the passenger car and the light truck,
#: 1.05-1.11 for their wheels, 0.49 for the actively damped body of
#: tests/methods/identification/test_black_box.py; a body channel 3x too large 3.9-4.8
SCALE_RANGE = (0.25, 2.5)
#: The share of the record held out by default, and the largest one.
DEFAULT_HOLDOUT = 0.2
MAX_HOLDOUT = 0.5
#: A held-out part shorter than this (s) is not judged.
MIN_HOLDOUT_S = 5.0
#: A residual above this share of the responses' RMS is no model (exit 1).
MAX_RESIDUAL = 1.0
#: A standard error above this share of its parameter is no estimate (exit 1).
MAX_RELATIVE_STD_ERROR = 1.0
#: Verdicts of the residual (share of the responses' RMS): the worst that reads as each.
RESIDUAL_VERDICTS = ((0.05, "good"), (0.2, "fair"), (MAX_RESIDUAL, "poor"))
#: Physical bounds of the normalised parameters (a passenger car to a truck corner).
BOUNDS = {
    "k1": (50.0, 5000.0), "k2": (5.0, 500.0), "c": (0.2, 60.0), "u": (0.02, 0.6),
    "ct": (0.0, 20.0), "sprung_mass": (10.0, 20000.0),
}  # fmt: skip
_SEGMENT_S = 4.0
#: Stages progress counts: the frequency-response fit, the refinement, the validation.
_STAGES = 3


class IdentificationFailed(EquiroadError):
    """The fit did not give a model one can trust (exit code 1): it ended on a bound or
    the data cannot tell some parameters apart."""


@dataclass(frozen=True)
class Identified:
    """An identified quarter car.

    Attributes
    ----------
    parameters : dict
        ``k1``, ``k2``, ``c``, ``u``, ``ct`` (per unit sprung mass), and ``sprung_mass``
        (kg) when a force fixed it or it was given.
    std_errors : dict
        Standard errors of the fitted ones (same keys; 0 for assumed ones).
    correlations : dict
        ``"a/b"`` -> correlation of two fitted estimates.
    fitted, assumed : list of str
        Which parameters the data gave and which a prior did.
    residual : float
        The time-domain fit's RMS error relative to each response's RMS, in power mean
        over the responses used (1 = as large as the response).
    responses : list of str
        The responses used.
    frf : dict
        Response -> ``frequency_hz``, ``measured`` and ``model`` (complex), for a figure.
    model : QuarterCar
        The model (SI with ``sprung_mass``, else per unit sprung mass).
    log_covariance : ndarray
        Covariance of the natural logarithms of the fitted parameters (``fitted``'s
        order), from the fit's Jacobian and its coloured residual.
    conditioning : dict
        Input -> ``mean``, ``gravity`` and ``removed``: what was removed before the fit.
    validation : dict
        The held-out part: ``start_s``, ``duration_s``, ``share`` and per response its
        ``band_hz``, ``in_band_error_pct`` and ``correlation`` (empty with no holdout).
    """

    parameters: dict[str, float]
    std_errors: dict[str, float]
    correlations: dict[str, float]
    fitted: list[str]
    assumed: list[str]
    residual: float
    responses: list[str]
    frf: dict[str, dict[str, Any]] = field(repr=False)
    model: QuarterCar = field(repr=False)
    log_covariance: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    conditioning: dict[str, dict[str, Any]] = field(default_factory=dict)
    validation: dict[str, Any] = field(default_factory=dict)

    @property
    def bands(self) -> dict[str, tuple[float, float]]:
        """Each response's band (Hz) the fit used: its coherent band, or the one given."""
        return {name: (float(got["frequency_hz"][0]), float(got["frequency_hz"][-1]))
                for name, got in self.frf.items() if len(got["frequency_hz"])}  # fmt: skip

    def validation_problems(self) -> list[str]:
        """Each held-out response the model does not predict (the thresholds of
        :mod:`equiroad.methods.verdict`), in words."""
        from equiroad.methods.verdict import HELD_OUT_CORRELATION_MIN, HELD_OUT_IN_BAND_MAX_PCT

        said = []
        for name, got in (self.validation.get("responses") or {}).items():
            error, corr = got["in_band_error_pct"], got["correlation"]
            if error > HELD_OUT_IN_BAND_MAX_PCT or corr < HELD_OUT_CORRELATION_MIN:
                said.append(f"{name}: in-band error {error:.3g} % (at most "
                            f"{HELD_OUT_IN_BAND_MAX_PCT:g} %), correlation {corr:.3f} (at "
                            f"least {HELD_OUT_CORRELATION_MIN:g})")  # fmt: skip
        return said

    @property
    def residual_verdict(self) -> str:
        """``good`` (up to 5 % of the responses' RMS), ``fair`` (20 %), ``poor``."""
        return next((word for limit, word in RESIDUAL_VERDICTS if self.residual <= limit),
                    "no model")  # fmt: skip

    def conditioning_text(self) -> str:
        """One line: what was removed from each input before the fit."""
        return conditioning_text(self.conditioning)

    def uncertainty(self, prior: ModelUncertainty | None = None) -> ModelUncertainty:
        """The fitted parameters' covariance and the assumed ones' spread
        (:class:`~equiroad.models.uncertainty.ModelUncertainty`), for the model file.

        Parameters
        ----------
        prior : ModelUncertainty, optional
            What the prior's file says of its own parameters (its ``[uncertainty]``: a
            tyre's data sheet, or an earlier identification with the road known). An
            assumed parameter takes the prior's log variance where the prior fitted it,
            else the prior's range; the passenger-car-to-light-truck range
            (:data:`~equiroad.models.uncertainty.ASSUMED_RANGES`) only where the prior
            says nothing of it.
        """
        keep = [i for i, n in enumerate(self.fitted) if n in NORMALISED_KEYS]
        names = tuple(self.fitted[i] for i in keep)
        covariance = self.log_covariance[np.ix_(keep, keep)] if keep else np.zeros((0, 0))
        assumed = [n for n in self.assumed if n in NORMALISED_KEYS]
        if prior is None:
            return ModelUncertainty(names, covariance, ranges_for(assumed))
        carried = [n for n in assumed if n in prior.fitted]
        if carried:  # the prior's covariance of what it fitted, beside the new fit's
            at = [prior.fitted.index(n) for n in carried]
            block = prior.log_covariance[np.ix_(at, at)]
            size = len(names) + len(carried)
            joined = np.zeros((size, size))
            joined[: len(names), : len(names)] = covariance
            joined[len(names) :, len(names) :] = block
            names, covariance = names + tuple(carried), joined
        ranges = {n: prior.assumed.get(n) or ASSUMED_RANGES[n] for n in assumed if n not in carried}
        return ModelUncertainty(names, covariance, ranges)

    def summary(self) -> dict[str, Any]:
        """Plain data (the JSON of ``equiroad identify``)."""
        return {
            "parameters": dict(self.parameters), "std_errors": dict(self.std_errors),
            "correlations": dict(self.correlations), "fitted": list(self.fitted),
            "assumed": list(self.assumed), "residual": self.residual,
            "residual_pct": 100.0 * self.residual, "residual_verdict": self.residual_verdict,
            "responses": list(self.responses), "conditioning": dict(self.conditioning),
            "validation": dict(self.validation),
            "bands_hz": {k: list(v) for k, v in self.bands.items()},
        }  # fmt: skip


def conditioning_text(removed: Mapping[str, Mapping[str, Any]]) -> str:
    """One line: what was removed from each input before a fit.

    Parameters
    ----------
    removed : mapping
        Input -> ``mean``, ``gravity`` (:func:`conditioned_inputs`).
    """
    parts = []
    for name, what in removed.items():
        mean = what["mean"]
        if what["gravity"]:
            parts.append(f"{name} mean {mean:.4g} m/s^2 ({mean / 9.80665:+.4f} g: gravity)")
        elif name.startswith("accel"):
            parts.append(f"{name} mean {mean:.4g} m/s^2")
        elif name.startswith("excitation"):
            parts.append(f"{name} mean {mean:.4g} m")
        else:
            parts.append(f"{name} mean {mean:.4g}")
    return "removed before the fit (with each response's drift): " + "; ".join(parts)


def _car(values: Mapping[str, float], sprung_mass: float | None) -> QuarterCar:
    normalised = {k: float(values[k]) for k in NORMALISED_KEYS}
    return QuarterCar.from_normalised(**normalised, sprung_mass=sprung_mass or 1.0)


def checked_record(signals: Mapping[str, np.ndarray], fs: float) -> int:
    """The record's length, its channels checked: one length, finite, long enough.

    Parameters
    ----------
    signals : mapping
        Name -> samples.
    fs : float
        Sample rate (Hz).
    """
    sizes = {np.asarray(v).size for v in signals.values()}
    if len(sizes) != 1:
        raise InputError(f"the channels have different lengths: {sorted(sizes)}", "measured")
    n = sizes.pop()
    if n / fs < MIN_DURATION_S:
        raise InputError(
            f"{n / fs:.3g} s is too short to identify a car (at least {MIN_DURATION_S:g} s)",
            "measured",
        )
    for name, values in signals.items():
        if first_non_finite(np.asarray(values)) is not None:
            raise InputError(f"{name}: has non-finite samples", "measured")
    return n


def _band(fs: float) -> tuple[float, float]:
    return IDENTIFY_BAND_HZ[0], min(IDENTIFY_BAND_HZ[1], 0.4 * fs)


def identify(
    measured: Mapping[str, np.ndarray],
    fs: float,
    excitation: np.ndarray | None = None,
    prior: QuarterCar | None = None,
    sprung_mass: float | None = None,
    holdout: float | None = None,
    band_hz: tuple[float, float] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Identified:
    """Identify the quarter car's normalised parameters from measurements.

    Parameters
    ----------
    measured : mapping
        Response name (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`) -> its
        history in SI, on uniform samples.
    fs : float
        Sample rate (Hz).
    excitation : ndarray, optional
        The known excitation h (m) on the same samples; without it only the body's
        transmissibility is used (``accel_unsprung`` and ``accel_sprung`` needed).
    prior : QuarterCar, optional
        Where the parameters the data cannot give come from (the Golden Car by default).
    sprung_mass : float, optional
        M (kg) for an SI model; fitted instead when ``tyre_force`` is measured.
    holdout : float, optional
        The share of the record at its end left out of the fit and predicted by the
        model fitted to the rest (``Identified.validation``); 0 fits the whole record
        and validates nothing. By default :data:`DEFAULT_HOLDOUT`, less where the record
        cannot spare it (the fit keeps :data:`MIN_DURATION_S`); a share given is kept or
        refused.
    band_hz : (float, float), optional
        The band (Hz) the frequency responses are fitted over and the held-out part is
        judged in; by default each response's coherent band (gamma^2 >= 0.5, smoothed:
        :func:`~equiroad.analysis.spectra.coherent_band`) within
        :data:`IDENTIFY_BAND_HZ`.
    progress : callable, optional
        ``progress(done, total)`` over the stages (the frequency-response fit, the
        time-domain refinement, the held-out validation).

    Returns
    -------
    Identified

    Raises
    ------
    InputError
        Too short a record, unknown or missing channels, too little coherence.
    IdentificationFailed
        A fit on a bound, or parameters the data cannot tell apart (named).
    """
    if measured:
        response_names(list(measured), "measured")
    if not measured:
        raise InputError("give at least one measured response", "measured")
    signals, removed = conditioned_inputs(measured)
    if sprung_mass is not None and not (math.isfinite(sprung_mass) and sprung_mass > 0):
        raise InputError(f"must be a positive mass in kg, got {sprung_mass!r}", "sprung_mass")
    prior_values = prior.normalised() if prior is not None else dict(GOLDEN_CAR)
    share = DEFAULT_HOLDOUT if holdout is None else float(holdout)
    if not (math.isfinite(share) and 0.0 <= share <= MAX_HOLDOUT):
        raise InputError(f"must be a share from 0 to {MAX_HOLDOUT:g} of the record, got "
                         f"{holdout!r}", "holdout")  # fmt: skip
    h = None if excitation is None else as_floats(excitation)
    n = checked_record(signals if h is None else {**signals, "excitation": h}, fs)
    fitted_n = n - round(share * n)
    if holdout is None and fitted_n / fs < MIN_DURATION_S:
        # by default a short record holds out what it can spare, down to none
        fitted_n = max(min(n, math.ceil(MIN_DURATION_S * fs)), fitted_n)
    if fitted_n / fs < MIN_DURATION_S:
        raise InputError(
            f"{n / fs:.3g} s less the held-out {100 * share:.3g} % leaves {fitted_n / fs:.3g} "
            f"s to fit, at least {MIN_DURATION_S:g} s are needed (a longer record, or a "
            f"smaller --holdout)", "measured",
        )  # fmt: skip
    band_hz = check_band(band_hz, fs)
    calibration = {k: v[:fitted_n] for k, v in signals.items()}
    say = progress or (lambda done, total: None)
    say(0, _STAGES)
    if h is None:
        found = _from_transmissibility(calibration, fs, prior_values, sprung_mass, band_hz, say)
    else:
        h, level = less_mean(h)
        removed["excitation"] = {"mean": level, "gravity": False, "removed": level}
        found = _from_known_excitation(calibration, h[:fitted_n], fs, prior_values,
                                       sprung_mass, band_hz, say)  # fmt: skip
    say(2, _STAGES)
    validation = _held_out(found, signals, h, fs, fitted_n) if fitted_n < n else {}
    say(_STAGES, _STAGES)
    found = dataclasses.replace(found, conditioning=removed, validation=validation)
    refuse_untrustworthy(found)
    return found


def _held_out(found: Identified, signals, h, fs: float, fitted_n: int) -> dict[str, Any]:
    """The model fitted to the record's start, predicting its held-out end: each
    response's in-band error and correlation (the model run over the whole record, so
    that its state at the held-out part's start is the data's), a block at a time."""
    n = next(iter(signals.values())).size
    bands = found.bands
    out: dict[str, Any] = {"start_s": fitted_n / fs, "duration_s": (n - fitted_n) / fs,
                           "share": (n - fitted_n) / n, "responses": {}}  # fmt: skip
    if (n - fitted_n) / fs < MIN_HOLDOUT_S:
        out["not_run"] = f"the held-out part is shorter than {MIN_HOLDOUT_S:g} s"
        return out
    predicted = _predicted(found, signals, h, fs, n)
    part = slice(fitted_n, n)
    for name, model in predicted.items():
        band = bands.get(name) or bands.get("transmissibility") or _band(fs)
        a, b = (band_filtered_copy(x, fs, band) for x in (model, signals[name]))
        error, scale, corr = held_out_figures(a[part], b[part])
        out["responses"][name] = {
            "band_hz": [float(band[0]), float(band[1])],
            "in_band_error_pct": 100.0 * error / (scale or 1.0),
            "correlation": corr,
        }
    return out


def _predicted(found: Identified, signals, h, fs: float, n: int) -> dict[str, np.ndarray]:
    """The fitted model's responses over the whole record, into working arrays."""
    if h is None:
        wheel = signals["accel_unsprung"]
        body = working_arrays.table_for(n, 1)[:, 0]
        pipe = TransmissibilityFilter(lambda a, b: wheel[a:b], n, fs)
        for start, (y,) in pipe.blocks([(found.parameters["k2"], found.parameters["c"])]):
            body[start : start + y.size] = y
            working_arrays.release(body, wheel)
        return {"accel_sprung": body}
    from equiroad.models.simulate import simulate_in_blocks

    rows = {k: RESPONSE_NAMES.index(k) for k in signals}
    table = working_arrays.table_for(n, len(rows))
    for start, y in simulate_in_blocks(h, fs, found.model):
        table[start : start + y.shape[0]] = y[:, list(rows.values())]
        working_arrays.release(table, h)
    return {k: table[:, i] for i, k in enumerate(rows)}


def low_band_scale(
    measured: Mapping[str, np.ndarray], fs: float, excitation: np.ndarray
) -> dict[str, tuple[float, tuple[float, float]]]:
    """Each acceleration's scale against the excitation's own acceleration where the
    car follows the road: the median of |H1| / (2 pi f)^2 over the lowest octave of its
    coherent band. Any car's is near 1 there (:data:`SCALE_RANGE`); a unit or
    sensitivity error is not (a body channel 3x too large: 3.9-4.8).

    Parameters
    ----------
    measured : mapping
        Response -> its history (SI); only accelerations are judged.
    fs : float
        Sample rate (Hz).
    excitation : ndarray
        The known excitation (m).

    Returns
    -------
    dict
        Acceleration -> (scale, (low, high) Hz): the octave judged.
    """
    from equiroad.analysis.spectra import prewhitened_frf

    signals, _ = conditioned_inputs(measured)
    h = np.asarray(excitation, dtype=float)
    h = h - float(np.mean(h))
    out = {}
    for name, y in signals.items():
        if not name.startswith("accel"):
            continue
        f, h1, gamma = prewhitened_frf(h, y, fs, None)
        found = coherent_band(f, gamma)
        if found is None:
            continue
        low = max(found[0], IDENTIFY_BAND_HZ[0])
        octave = (f >= low) & (f <= 2.0 * low)
        if not np.any(octave):
            continue
        ratio = np.abs(h1[octave]) / (2.0 * np.pi * f[octave]) ** 2
        out[name] = (float(np.median(ratio)), (float(low), float(2.0 * low)))
    return out


def conditioned_inputs(
    measured: Mapping[str, Any], is_acceleration: Callable[[str], bool] | None = None
) -> tuple[dict[str, np.ndarray], dict]:
    """Each response with its mean and drift removed as :func:`equiroad.reconstruct`
    removes them from a record taken mid-drive (:class:`~equiroad.methods.conditioning.steps.
    Conditioning`): gravity, a sensor's offset, a static deflection or load are no part of
    the dynamics the model is fitted to (with them in, a rig run in g gave a residual 7
    times the response and standard errors 5-800 times the parameters).

    Parameters
    ----------
    measured : mapping
        Response name -> its history (SI).
    is_acceleration : callable, optional
        Whether a response is an acceleration (its mean may be gravity); by default its
        name starts with ``accel``.

    Returns
    -------
    (dict, dict)
        The conditioned responses, and per response ``mean``, ``gravity``, ``removed``.
    """
    from equiroad.methods.conditioning.steps import Conditioning

    accel = is_acceleration or (lambda name: name.startswith("accel"))

    mid_drive = Conditioning()
    signals, removed = {}, {}
    for name, values in measured.items():
        x = as_floats(values)
        if x.size == 0 or first_non_finite(x) is not None:
            signals[name] = x  # refused with its name by the record's check
            continue
        used, mean = _conditioned_in_blocks(x, mid_drive, accel(name))
        signals[name] = used
        removed[name] = {"mean": mean.mean_m_s2, "gravity": mean.gravity,
                         "removed": mean.removed_m_s2}  # fmt: skip
    return signals, removed


def _conditioned_in_blocks(x: np.ndarray, mid_drive: Any, acceleration: bool):
    """:meth:`~equiroad.methods.conditioning.steps.Conditioning.condition_measurement` a
    block at a time (its mean and Hann-weighted line summed in one pass, taken off in a
    second, into a working array): a long record's conditioned copy on disk, not in
    memory."""
    from equiroad.methods.streaming import TrendFit

    n = x.size
    trend = TrendFit(n, 1)
    total = 0.0
    for a, b in working_arrays.spans(n, pass_block()):
        block = np.asarray(x[a:b], dtype=float)
        total += float(np.sum(block))
        trend.add(block, a)
        working_arrays.release(x)
    removal = mid_drive.mean_removal(total / n, acceleration)
    removed = removal.removed_m_s2
    line = trend.coefficients(less=removed) if mid_drive.detrends_measurement else None
    out = working_arrays.table_for(n, 1)[:, 0]
    for a, b in working_arrays.spans(n, pass_block()):
        block = np.asarray(x[a:b], dtype=float) - removed
        out[a:b] = block if line is None else trend.subtract(block, a, line)
        working_arrays.release(out, x)
    return out, removal


def refuse_untrustworthy(found: Any) -> None:
    """A residual larger than the response, or a standard error larger than its
    parameter, is no model (exit 1, named).

    Parameters
    ----------
    found : Identified or VehicleIdentified
        An identification (its ``residual``, ``responses``, ``fitted``, ``parameters``
        and ``std_errors``).

    Raises
    ------
    IdentificationFailed
        Naming the residual, or each parameter the data do not fix.
    """
    if found.residual > MAX_RESIDUAL:
        raise IdentificationFailed(
            f"the model's residual is {100 * found.residual:.3g} % of the responses' RMS "
            f"(at most {100 * MAX_RESIDUAL:g} %): the model does not reproduce the data "
            f"({', '.join(found.responses)}); is it a passive quarter car?"
        )
    limit = MAX_RELATIVE_STD_ERROR
    loose = [k for k in found.fitted if found.std_errors[k] > limit * abs(found.parameters[k])]
    if loose:
        said = ", ".join(f"{k} = {found.parameters[k]:.4g} ± {found.std_errors[k]:.3g}"
                         for k in loose)  # fmt: skip
        raise IdentificationFailed(
            f"the data do not fix {said} (a standard error larger than the parameter): "
            f"give a response that sees them, or fix them with --prior"
        )


def fit_band(
    f: np.ndarray,
    coherence: np.ndarray,
    fs: float,
    name: str,
    band_hz: tuple[float, float] | None,
    against: str,
) -> tuple[float, float]:
    """The band a response's frequency response is fitted over: the one given, else its
    coherent band (:func:`~equiroad.analysis.spectra.coherent_band`) within
    :data:`IDENTIFY_BAND_HZ`, at least :data:`MIN_BAND_OCTAVES` wide.

    Parameters
    ----------
    f, coherence : ndarray
        The bins (Hz) and the response's coherence with its input.
    fs : float
        Sample rate (Hz).
    name : str
        The response, for the refusal.
    band_hz : (float, float) or None
        A band given (checked by :func:`check_band`), taken as it is.
    against : str
        What the input is, for the refusal ("the excitation", "the wheel").
    """
    if band_hz is not None:
        return band_hz
    low, high = _band(fs)
    found = coherent_band(f, coherence, (low, high), MIN_COHERENCE)
    if found is None or found[1] < found[0] * 2.0**MIN_BAND_OCTAVES:
        where = "nowhere" if found is None else f"only in {found[0]:g}-{found[1]:g} Hz"
        inside = (f >= low) & (f <= high)
        raise InputError(
            f"{name}: coherent with {against} (gamma^2 >= {MIN_COHERENCE:g}, smoothed) "
            f"{where} in {low:g}-{high:g} Hz (median {np.median(coherence[inside]):.2f}); at "
            f"least {MIN_BAND_OCTAVES:g} octave is needed (--band LO HI sets the band)",
            "measured",
        )  # fmt: skip
    return found


def check_band(band_hz: Any, fs: float) -> tuple[float, float] | None:
    """A band given by the user: two frequencies, low below high, within Nyquist.

    Parameters
    ----------
    band_hz : pair of float or None
        The band (Hz), or None.
    fs : float
        Sample rate (Hz).
    """
    if band_hz is None:
        return None
    try:
        low, high = (float(v) for v in band_hz)
    except (TypeError, ValueError):
        raise InputError(f"must be two frequencies LO HI in Hz, got {band_hz!r}", "band") from None
    if not (math.isfinite(low) and math.isfinite(high) and 0 < low < high <= fs / 2):
        raise InputError(f"must be 0 < LO < HI <= {fs / 2:g} Hz (half the sample rate), got "
                         f"{low:g} {high:g}", "band")  # fmt: skip
    return low, high


def _measured_frfs(h, signals, fs, band_hz=None):
    frfs = {}
    for name, y in signals.items():
        f, h1, coherence = transfer_h1(h, y, fs, segment_s=_SEGMENT_S)
        low, high = fit_band(f, coherence, fs, name, band_hz, "the excitation")
        band = (f >= low) & (f <= high)
        gamma = np.clip(coherence[band], 0.0, 0.999)
        frfs[name] = (f[band], h1[band], gamma / (1.0 - gamma))
    return frfs


def _from_known_excitation(signals, h, fs, prior_values, sprung_mass, band_hz=None,
                           say=lambda done, total: None):  # fmt: skip
    frfs = _measured_frfs(h, signals, fs, band_hz)
    names = list(NORMALISED_KEYS)
    with_mass = "tyre_force" in signals
    if with_mass:
        names.append("sprung_mass")
    start = {**prior_values, "sprung_mass": sprung_mass or 500.0}
    start["ct"] = max(start.get("ct", 0.0), 0.05)  # the log parameter needs it above 0
    x0 = np.log([min(max(start[k], BOUNDS[k][0] * 1.01 + 1e-6), BOUNDS[k][1] * 0.99)
                 for k in names])  # fmt: skip
    lower = np.log([max(BOUNDS[k][0], 1e-4) for k in names])
    upper = np.log([BOUNDS[k][1] for k in names])

    def residuals(logs):
        values = dict(zip(names, np.exp(logs), strict=True))
        car = _car(values, values.get("sprung_mass", sprung_mass))
        return np.concatenate([
            _relative_residual(car.frequency_response(f)[name], measured_frf, weight)
            for name, (f, measured_frf, weight) in frfs.items()
        ])  # fmt: skip

    fit = optimize.least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac",
                                 xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=2000)  # fmt: skip
    say(1, _STAGES)
    # refined in the time domain: the spectral estimate carries Welch's leakage bias near
    # the resonances (measured 0.3-2 % noise-free), the responses themselves do not
    from equiroad.models.simulate import simulate_in_blocks

    settle = min(round(SETTLE_S * fs), h.size // 4)
    scaled = _scaled_after(signals, settle)
    order = [RESPONSE_NAMES.index(k) for k in signals]

    def residual_blocks(points):
        cars = [_car(v, v.get("sprung_mass", sprung_mass))
                for v in (dict(zip(names, np.exp(p), strict=True)) for p in points)]  # fmt: skip
        for blocks in zip(*(simulate_in_blocks(h, fs, car) for car in cars), strict=True):
            start, stop = blocks[0][0], blocks[0][0] + blocks[0][1].shape[0]
            lo = max(settle, start)
            if lo >= stop:
                continue
            yield [[(y[lo - start :, row] - v[lo:stop]) / scaled[k]
                    for row, (k, v) in zip(order, signals.items(), strict=True)]
                   for _, y in blocks]  # fmt: skip
            working_arrays.release(h, *signals.values())

    x_frf = np.clip(fit.x, lower + 1e-9, upper - 1e-9)
    refined = fit_in_blocks(residual_blocks, x_frf, lower, upper)
    return _result(refined, names, frfs, sprung_mass, assumed=[], prior_values=prior_values,
                   channels=len(signals))  # fmt: skip


def _scaled_after(signals: Mapping[str, np.ndarray], settle: int) -> dict[str, float]:
    """Each response's residual scale: its RMS after ``settle`` samples times the root of
    their count (the time-domain residual's sum of squares is then each response's
    share of error squared)."""
    out = {}
    for name, values in signals.items():
        count = values.size - settle
        mean = sum_in_blocks(values, settle, lambda b: b) / count
        spread = math.sqrt(sum_in_blocks(values, settle, lambda b, m=mean: (b - m) ** 2) / count)
        out[name] = (spread or 1.0) * math.sqrt(count)
    return out


def _from_transmissibility(signals, fs, prior_values, sprung_mass, band_hz=None,
                           say=lambda done, total: None):  # fmt: skip
    need = [k for k in ("accel_unsprung", "accel_sprung") if k not in signals]
    if need:
        raise InputError(
            f"without the excitation, the wheel and body accelerations are needed (no {need[0]})",
            "measured",
        )  # fmt: skip
    checked_record(signals, fs)
    wheel, body = signals["accel_unsprung"], signals["accel_sprung"]
    f, h1, coherence = transfer_h1(wheel, body, fs, segment_s=_SEGMENT_S)
    low, high = fit_band(f, coherence, fs, "accel_sprung", band_hz, "the wheel")
    band = (f >= low) & (f <= high)
    gamma = np.clip(coherence[band], 0.0, 0.999)
    frfs = {"transmissibility": (f[band], h1[band], gamma / (1.0 - gamma))}
    names = ["k2", "c"]
    x0 = np.log([prior_values["k2"], max(prior_values["c"], 0.5)])
    lower = np.log([BOUNDS[k][0] for k in names])
    upper = np.log([BOUNDS[k][1] for k in names])

    def residuals(logs):
        k2, c = np.exp(logs)
        fb, measured_frf, weight = frfs["transmissibility"]
        return _relative_residual(transmissibility(fb, k2, c), measured_frf, weight)

    fit = optimize.least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac",
                                 xtol=1e-12, ftol=1e-12, gtol=1e-12)  # fmt: skip
    say(1, _STAGES)
    # refined in the time domain, as for a known excitation: the measured wheel
    # acceleration through the transmissibility against the body's, a block at a time
    settle = min(round(SETTLE_S * fs), wheel.size // 4)
    (scale,) = _scaled_after({"accel_sprung": body}, settle).values()
    pipe = TransmissibilityFilter(lambda a, b: wheel[a:b], wheel.size, fs)

    def residual_blocks(points):
        for start, bodies in pipe.blocks([tuple(np.exp(p)) for p in points]):
            stop = start + bodies[0].size
            lo = max(settle, start)
            if lo < stop:
                yield [[(b[lo - start :] - body[lo:stop]) / scale] for b in bodies]
            working_arrays.release(wheel, body)

    refined = fit_in_blocks(residual_blocks, np.clip(fit.x, lower + 1e-9, upper - 1e-9), lower,
                            upper)  # fmt: skip
    assumed = [k for k in NORMALISED_KEYS if k not in names]
    return _result(refined, names, frfs, sprung_mass, assumed=assumed,
                   prior_values=prior_values, channels=1)  # fmt: skip


def _relative_residual(model_frf, measured_frf, weight) -> np.ndarray:
    """Real and imaginary parts of (model - measured) / |measured|, each bin weighted by
    the square root of its share of the coherence weights."""
    relative = (model_frf - measured_frf) / np.abs(measured_frf)
    w = np.sqrt(weight / np.sum(weight))
    return np.concatenate([w * relative.real, w * relative.imag])


def _result(refined, names, frfs, sprung_mass, assumed, prior_values, channels):
    fit, factor = refined
    values = dict(zip(names, np.exp(fit.x), strict=True))
    lower, upper = fit.active_mask < 0, fit.active_mask > 0
    # tyre damping at its floor is a car without it (the Golden Car has none), not a fit
    # that failed
    on_bound = [n for n, lo, hi in zip(names, lower, upper, strict=True)
                if hi or (lo and n != "ct")]  # fmt: skip
    if "ct" in names and lower[names.index("ct")]:
        values["ct"] = 0.0
    if on_bound:
        raise IdentificationFailed(
            f"the fit of {', '.join(on_bound)} ended on its bound "
            f"({', '.join(f'{n} = {values[n]:.4g}' for n in on_bound)}): the data do not "
            "determine it, or the car is outside the physical range"
        )
    r_factor = fit.jacobian_r  # J^T J = R^T R; J's singular values and vectors are R's
    dof = max(fit.size - len(names), 1)
    sigma2 = fit.cost / dof
    singular = np.linalg.svd(r_factor, compute_uv=False)
    if singular[-1] < 1e-9 * singular[0]:
        _, _, vt = np.linalg.svd(r_factor)
        null = np.abs(vt[-1])
        involved = [names[i] for i in np.argsort(null)[::-1] if null[i] > 0.3]
        raise IdentificationFailed(
            f"the data cannot tell {', '.join(involved)} apart (the fit's Jacobian is rank "
            "deficient): give a response that sees them, or fix them with --prior"
        )
    # the residual of a time-domain fit is coloured (noise through the model): its
    # samples are worth fewer independent ones, n / (1 + 2 sum rho_k)
    cov_log = sigma2 * factor * np.linalg.inv(r_factor.T @ r_factor)
    std_log = np.sqrt(np.diag(cov_log))
    parameters = {k: float(prior_values.get(k, 0.0)) for k in NORMALISED_KEYS}
    std_errors = {k: 0.0 for k in NORMALISED_KEYS}
    for i, name in enumerate(names):
        parameters[name] = float(values[name])
        std_errors[name] = float(values[name] * std_log[i])  # d exp(x) = exp(x) dx
    correlations = {}
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            correlations[f"{names[i]}/{names[j]}"] = float(
                cov_log[i, j] / (std_log[i] * std_log[j])
            )
    mass = parameters.get("sprung_mass", sprung_mass)
    if "sprung_mass" not in names and sprung_mass is not None:
        parameters["sprung_mass"] = float(sprung_mass)
    car = _car(parameters, mass)
    frf_figure = {}
    for name, (f, measured_frf, _) in frfs.items():
        if name == "transmissibility":
            model = transmissibility(f, parameters["k2"], parameters["c"])
        else:
            model = car.frequency_response(f)[name]
        frf_figure[name] = {"frequency_hz": f, "measured": measured_frf, "model": model}
    return Identified(
        parameters=parameters, std_errors=std_errors, correlations=correlations,
        fitted=list(names), assumed=list(assumed),
        # each channel's time-domain residual is scaled to its RMS over sqrt(samples)
        residual=float(np.sqrt(fit.cost / channels)),
        responses=[n for n in frfs], frf=frf_figure, model=car, log_covariance=cov_log,
    )  # fmt: skip
