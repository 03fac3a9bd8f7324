"""One entry point for every estimator: :func:`reconstruct` looks the method up in the
registry (:mod:`equiroad.methods.registry`), passes it the options it takes, and fixes
what no estimator can observe the same way for all of them
(:mod:`equiroad.methods.conditioning.steps`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.registry import ProgressCallback, estimator
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import response_names

__all__ = [
    "DEFAULT_METHOD",
    "FALLBACK_METHOD",
    "FROM_DATA_METHODS",
    "TARGET_METHOD",
    "VRPC_ONLY_OPTIONS",
    "conditioned_excitation",
    "default_method",
    "reconstruct",
    "reconstruct_channels",
]

#: The estimator used when none is named: the causal model inverse (see
#: docs/guide/your-measurement.md, "Why the default is what it is").
DEFAULT_METHOD = "inverse"
#: The estimator for a model the default cannot invert (nonlinear, FMU, user's code).
FALLBACK_METHOD = "vrpc"
#: The default target: the wheel's (unsprung mass's) acceleration alone.
WHEEL = ("accel_unsprung",)
#: Options only Virtual RPC takes: given without a method, they choose it.
VRPC_ONLY_OPTIONS = ("kp", "ki", "kd", "dt", "loop")


#: The estimator used when the target is not the wheel acceleration alone.
TARGET_METHOD = "kalman"
#: The estimators that take a model from data (a ``[state_space]`` file).
FROM_DATA_METHODS = ("kalman", "inverse", "rpc", "vrpc")


def default_method(model: Any = None, targets: tuple[str, ...] = WHEEL) -> str:
    """The estimator used for ``model`` and ``targets`` when none is named.

    Parameters
    ----------
    model : object, optional
        A vehicle model, or None for Table 1.
    targets : tuple of str
        The measured responses (the wheel acceleration by default).

    Returns
    -------
    str
        :data:`DEFAULT_METHOD` when it accepts the model (and the targets), else
        :data:`TARGET_METHOD` for other targets and :data:`FALLBACK_METHOD` for other
        models.
    """
    linear = model is None or estimator(DEFAULT_METHOD).accepts_model(model)
    if hasattr(model, "responses"):
        # a model from data (StateSpaceModel): the smoother, whose road model holds the
        # level below the band (the spectral inverse's wheel road read 85 % off there)
        return TARGET_METHOD
    if tuple(targets) != WHEEL:
        return TARGET_METHOD
    return DEFAULT_METHOD if linear else FALLBACK_METHOD


def _columns(measured: Any, names: tuple[str, ...]) -> list[np.ndarray]:
    """One array per target, from an array (N,) or (N, p) or a mapping by name."""
    if isinstance(measured, Mapping):
        missing = [n for n in names if n not in measured]
        if missing:
            raise InputError(f"no measured channel for target {missing[0]!r}", "measured")
        return [np.asarray(measured[n], dtype=float) for n in names]
    values = np.asarray(measured, dtype=float)
    if values.ndim == 1 and len(names) == 1:
        return [values]
    if values.ndim == 2 and values.shape[1] == len(names):
        return [values[:, k] for k in range(len(names))]
    raise InputError(
        f"has shape {values.shape}: expected one column per target ({', '.join(names)})",
        "measured",
    )


def _check_targets(spec: Any, names: tuple[str, ...]) -> None:
    if names == WHEEL:
        return
    from equiroad.methods.registry import estimator_names

    able = [m for m in estimator_names() if set(names) <= set(estimator(m).targets)
            and (len(names) == 1 or estimator(m).multi_target)]  # fmt: skip
    if not set(names) <= set(spec.targets):
        other = next(n for n in names if n not in spec.targets)
        raise InputError(
            f"method {spec.name!r} cannot use {other!r}; for these targets use: "
            f"{', '.join(able) or 'none'}", "target",
        )  # fmt: skip
    if len(names) > 1 and not spec.multi_target:
        raise InputError(
            f"method {spec.name!r} takes one target; for several use: {', '.join(able)}", "target"
        )


def reconstruct(
    accel: Any,
    fs: float,
    model: Any = None,
    method: str | None = None,
    *,
    target: str | Sequence[str] = "accel_unsprung",
    conditioning: Conditioning | None = None,
    progress: ProgressCallback | None = None,
    model_uncertainty: Any = None,
    **options: Any,
) -> Reconstruction:
    """Reconstruct the kinematic road excitation from a measured wheel acceleration.

    Parameters
    ----------
    accel : array_like, shape (N,) or (N, p), or mapping
        Measured unsprung vertical acceleration (m/s^2), uniformly sampled from t = 0;
        or the measured ``target`` response(s): one column per target, or a mapping
        from target name to its array.
    fs : float
        Sample rate (Hz), at least 50 Hz.
    model : QuarterCar, NonlinearQuarterCar or VehicleModel, optional
        Vehicle model; the paper's Table 1 by default. Each method says which models it
        accepts (:func:`equiroad.methods.registry.describe_estimators`).
    method : str, optional
        A registered estimator: ``"inverse"`` the exact inverse of the linear model
        (the default for a linear model); ``"vrpc"`` the paper's Virtual RPC loop (the
        default for any other model, and when Virtual RPC's own options ``kp``, ``ki``,
        ``kd``, ``dt`` or ``loop`` are given); ``"rpc"`` iterative offline RPC against the model;
        ``"kalman"`` a Kalman filter and RTS smoother on an augmented state; or one added
        with :func:`~equiroad.methods.registry.register_estimator`.
    target : str or sequence of str
        What was measured: ``"accel_unsprung"`` (default), ``"accel_sprung"`` (m/s^2),
        ``"suspension_deflection"`` (m, z_M - z_m) or ``"tyre_force"`` (N, dynamic, +
        in compression), or several at once (``kalman``). Another target than the wheel
        acceleration chooses ``kalman`` when no method is named.
    conditioning : Conditioning, optional
        How the measurement's mean and the excitation's trend and low band are fixed,
        the same for every method (:mod:`equiroad.methods.conditioning.steps`). By default the
        record is taken to start mid-drive: the mean is removed (gravity is detected),
        the trend is removed and the low band is cut at 0.2 Hz. ``Conditioning(record=
        "from-rest")`` for a record that starts at rest, ``"event"`` for one that starts
        and ends at rest; ``Conditioning.as_measured()`` takes the record as it is, from
        rest (the paper's way, as ``verify`` does).
    progress : callable, optional
        ``progress(samples_done, samples_total)`` for estimators that report it (vrpc).
    model_uncertainty : ModelUncertainty, optional
        What is known of the model's parameters (a model file's ``[uncertainty]``,
        :func:`~equiroad.io.model_file.load_model_uncertainty`): ``details
        ["excitation_std"]`` then holds the model's, the noise's and the conditioning's
        parts in the trusted band (:mod:`equiroad.methods.evidence.model_band`), drawn through
        the causal inverse of the target (of the first, for several).
    **options
        The method's options, each with a default: for ``"vrpc"`` ``kp``, ``ki``, ``kd``
        (paper Table 2: 25, 0, 0.194), ``dt`` (s, 1e-5), ``loop`` ("explicit" or
        "implicit") and ``highpass_hz`` (off); for ``"inverse"`` and ``"rpc"``
        ``highpass_hz`` (0.3 Hz) and more; for ``"kalman"`` ``noise`` (m/s^2 or "3%"),
        ``highpass_hz`` (0.1 Hz). ``equiroad methods`` lists them all with their units.

    Returns
    -------
    Reconstruction
        ``.time``, ``.excitation`` (m), ``.accel_simulated``, ``.accel_measured`` (the
        measurement the estimator saw: its mean removed unless kept), ``.conditioning``;
        ``.details["trusted_band_hz"]``: the band (Hz) where the measured channels stand
        above their noise (SNR >= 1, :mod:`equiroad.methods.evidence.band`), the band the result
        trusts, with ``trusted_band_noise`` (each channel's noise RMS, given or estimated).

    Raises
    ------
    InputError
        For an unknown method, an option the method does not take (naming the method's
        valid options), a model it cannot use, or bad input data.
    ReconstructionDiverged
        When a closed loop becomes unstable.

    Examples
    --------
    >>> import numpy as np, equiroad
    >>> fs = 1000.0
    >>> t = np.arange(2000) / fs
    >>> truth = 0.003 * np.sin(2 * np.pi * 5 * t)
    >>> meas = equiroad.simulate(truth, fs).accel_unsprung  # simulated from rest
    >>> rec = equiroad.reconstruct(meas, fs, conditioning=equiroad.Conditioning("from-rest"))
    >>> rec.method, bool(np.max(np.abs(rec.excitation - truth)) < 0.005 * 0.003)
    ('inverse', True)
    """
    prepared = _prepare(accel, fs, model, method, target, conditioning, options)
    rec = _finish(prepared, _estimate(prepared, fs, model, progress), fs)
    return _with_band(rec, accel, fs, prepared, model_uncertainty)


def _with_band(rec: Reconstruction, accel, fs, prepared: _Prepared, uncertainty) -> Reconstruction:
    """``rec`` with the model's uncertainty in its band, when given."""
    if uncertainty is None:
        return rec
    from equiroad.methods.evidence.model_band import with_model_band

    # several targets at once: the band through the first one's causal inverse (the
    # model's error moves every estimate alike; said in excitation_std_parts)
    first = np.asarray(_columns(accel, prepared.names)[0], dtype=float)
    return with_model_band(rec, first, fs, uncertainty, prepared.conditioning,
                           target=prepared.names[0], inverse=_inverse_excitation)  # fmt: skip


def _inverse_excitation(accel, fs: float, model, conditioning, target: str) -> np.ndarray:
    return conditioned_excitation(accel, fs, model, "inverse", conditioning, target)


@dataclasses.dataclass(frozen=True)
class _Prepared:
    """A channel ready for its estimator: the method, its options, the conditioned
    measurements and what the conditioning found."""

    spec: Any
    chosen: Any
    names: tuple[str, ...]
    conditioning: Conditioning
    conditioned: list
    noise: Any


def _prepare(accel, fs, model, method, target, conditioning, options) -> _Prepared:
    names = response_names(target)
    if method is None:
        # Virtual RPC's own settings (gains, internal step, loop) choose it
        vrpc_settings = set(options) & set(VRPC_ONLY_OPTIONS)
        method = "vrpc" if vrpc_settings else default_method(model, names)
    spec = estimator(method)
    _check_targets(spec, names)
    conditioning = Conditioning() if conditioning is None else conditioning
    if "start" in spec.option_names() and options.get("start") is None:
        # an estimator that can use the record's start state gets it from its kind
        moving = conditioning.record == "mid-drive"
        options = {**options, "start": "moving" if moving else "rest"}
    chosen = spec.make_options(options)
    if hasattr(model, "responses") and spec.name not in FROM_DATA_METHODS:
        which = " or ".join(FROM_DATA_METHODS)
        raise InputError(f"method {spec.name!r} does not take a model from data "
                         f"([state_space]); use {which}", "method")  # fmt: skip
    spec.check_model(model)
    band = getattr(model, "band_hz", None)  # a model from data is valid in its band only
    if band is not None and band[1] > fs / 2:
        raise InputError(f"the model from data is valid in {band[0]:g}-{band[1]:g} Hz, above "
                         f"the record's Nyquist frequency {fs / 2:g} Hz: identify it at this "
                         f"rate, or --resample the record", "model")  # fmt: skip
    columns = [check_signal(c, fs, f"measured {n}".replace("accel_unsprung", "acceleration"))
               for c, n in zip(_columns(accel, names), names, strict=True)]  # fmt: skip
    sizes = {c.size for c in columns}
    if len(sizes) > 1:
        raise InputError(f"the targets have different lengths: {sorted(sizes)}", "measured")
    conditioned = [conditioning.condition_measurement(c, n.startswith("accel"))
                   for c, n in zip(columns, names, strict=True)]  # fmt: skip
    return _Prepared(spec, chosen, names, conditioning, conditioned, options.get("noise"))


def conditioned_excitation(accel: Any, fs: float, model: Any, method: str,
                           conditioning: Conditioning,
                           target: str = "accel_unsprung") -> np.ndarray:  # fmt: skip
    """The excitation :func:`reconstruct` gives for one measured response, without its
    figures (trusted band, model check, re-simulation): for draws of models or noise.

    Parameters
    ----------
    accel : array_like
        The measured response: the wheel acceleration (m/s^2) unless ``target`` says
        otherwise.
    fs : float
        Sample rate (Hz).
    model : object
        The vehicle model.
    method : str
        A registered estimator (its default options).
    conditioning : Conditioning
        As for :func:`reconstruct`.
    target : str
        The response measured (:data:`~equiroad.models.responses.RESPONSE_NAMES`).
    """
    p = _prepare(accel, fs, model, method, target, conditioning, {})
    raw = _estimate(p, fs, model, None).excitation
    return raw if p.conditioning.is_identity else p.conditioning.condition_excitation(raw, fs)


def _estimate(p: _Prepared, fs, model, progress) -> Reconstruction:
    used = p.conditioned[0][0]
    if p.names == WHEEL:
        run = p.spec.run
        if p.spec.run_unsimulated is not None and _resimulated_after(p, model):
            run = p.spec.run_unsimulated  # its response is re-simulated once conditioned
        return run(used, fs, model, p.chosen, progress)
    stacked = np.column_stack([u for u, _ in p.conditioned])
    return p.spec.run(stacked if len(p.names) > 1 else used, fs, model, p.chosen, progress,
                      target=p.names)  # fmt: skip


def _resimulated_after(p: _Prepared, model) -> bool:
    """Whether :func:`_finish` re-simulates the conditioned estimate (so the estimator's
    own re-simulation would be thrown away)."""
    from equiroad.methods.evidence.assessment import can_resimulate
    from equiroad.models.quarter_car import QuarterCar

    car = QuarterCar.paper() if model is None else model
    return not p.conditioning.is_identity and not p.spec.in_loop and can_resimulate(car)


def _finish(p: _Prepared, rec: Reconstruction, fs) -> Reconstruction:
    """The estimate conditioned (its unobservable part fixed), its trusted band and,
    for an offline estimate, its response re-simulated."""
    names, conditioning, conditioned = p.names, p.conditioning, p.conditioned
    mean = conditioned[0][1]
    info: dict[str, Any] = {
        **conditioning.describe(), "mean_m_s2": mean.mean_m_s2, "gravity": mean.gravity,
        "mean_removed_m_s2": mean.removed_m_s2,
    }  # fmt: skip
    if names != WHEEL:
        info["targets"] = list(names)
        info["mean_by_target"] = {n: m.mean_m_s2 for n, (_, m) in zip(names, conditioned,
                                                                       strict=True)}  # fmt: skip
    from equiroad.analysis.spectra import welch_psd
    from equiroad.methods.evidence.band import segment_s

    # each measured channel's PSD once: the trusted band's, and the model check's where
    # its segment is the same (a record of 24 s or more)
    spectra = [welch_psd(u, fs, segment_s=segment_s(u.size, fs)) for u, _ in conditioned]
    rec = _with_trusted_band(rec, [u for u, _ in conditioned], names, fs, p.noise,
                             conditioning.describe()["low_band_hz"], spectra)  # fmt: skip
    if conditioning.is_identity:
        return _with_model_check(dataclasses.replace(rec, conditioning=info), conditioned[0][0],
                                 fs, names, spectra[0])  # fmt: skip
    excitation, low_band = conditioning.condition_excitation_parts(rec.excitation, fs)
    simulated = rec.accel_simulated
    from equiroad.methods.evidence.assessment import can_resimulate, open_loop_accel

    resimulation = None
    if not p.spec.in_loop and can_resimulate(rec.model):
        # an offline estimate's own response is re-simulated for the conditioned estimate
        moving = conditioning.record == "mid-drive"
        simulated = open_loop_accel(excitation, fs, rec.model, moving=moving, target=names[0])
        resimulation = (excitation, simulated)
    rec = dataclasses.replace(rec, excitation=excitation, accel_simulated=simulated,
                              conditioning=info, low_band=low_band,
                              resimulation=resimulation)  # fmt: skip
    return _with_model_check(rec, conditioned[0][0], fs, names, spectra[0])


def _with_model_check(rec: Reconstruction, measured, fs, names, spectrum=None) -> Reconstruction:
    """``rec`` with ``details["model_check"]``: the model's resonance in the estimated
    road's spectrum (:func:`equiroad.methods.verdict.resonance_check`), from one target."""
    from equiroad.methods.verdict import resonance_check

    figures: dict[str, Any] | None
    reason: str | None
    if len(names) != 1:
        figures, reason = None, "several targets at once (each target's own check is not run)"
    else:
        noise = (rec.details.get("trusted_band_noise") or {}).get(names[0])
        figures, reason = resonance_check(rec.excitation, measured, fs, rec.model, names[0],
                                          noise, spectrum)  # fmt: skip
    check = figures if figures is not None else {"not_run": reason}
    return dataclasses.replace(rec, details={**rec.details, "model_check": check})


def reconstruct_channels(
    accels: Sequence[Any],
    fs: float,
    models: Sequence[Any],
    method: str | None = None,
    *,
    conditioning: Conditioning | None = None,
    progress: ProgressCallback | None = None,
    model_uncertainty: Any = None,
    **options: Any,
) -> list[Reconstruction]:
    """The wheel accelerations of one record (one rate, one length), each with its own
    model, reconstructed with one method: :func:`reconstruct` for each, except that an
    estimator that can step them together (Virtual RPC's lanes,
    :mod:`equiroad.methods.vrpc.lanes`) does, with the same result to rounding.

    Parameters
    ----------
    accels : sequence of array_like, each shape (N,)
        The measured wheel accelerations (m/s^2).
    fs : float
        Sample rate (Hz).
    models : sequence
        Each channel's vehicle model (None for Table 1's).
    method : str, optional
        As for :func:`reconstruct`.
    conditioning : Conditioning, optional
        As for :func:`reconstruct`, the same for every channel.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` over all channels.
    model_uncertainty : ModelUncertainty, optional
        As for :func:`reconstruct`, for every channel.
    **options
        The method's options, as for :func:`reconstruct`.

    Returns
    -------
    list of Reconstruction
        One per channel, in order.
    """
    if len(accels) != len(models):
        raise InputError(f"{len(accels)} channels and {len(models)} models", "models")
    prepared = [_prepare(a, fs, m, method, WHEEL, conditioning, options)
                for a, m in zip(accels, models, strict=True)]  # fmt: skip
    spec = prepared[0].spec
    together = None
    if spec.run_many is not None and len(prepared) > 1 and all(p.spec is spec for p in prepared):
        together = spec.run_many([p.conditioned[0][0] for p in prepared], fs, list(models),
                                 prepared[0].chosen, progress)  # fmt: skip
    if together is None:
        total = sum(p.conditioned[0][0].size for p in prepared)
        together, done = [], 0
        for p, model in zip(prepared, models, strict=True):
            offset = done

            def one(k: int, n: int, offset: int = offset) -> None:
                if progress is not None:
                    progress(offset + k, total)

            together.append(_estimate(p, fs, model, one))
            done += p.conditioned[0][0].size
    return [_with_band(_finish(p, rec, fs), a, fs, p, model_uncertainty)
            for a, p, rec in zip(accels, prepared, together, strict=True)]  # fmt: skip


def _with_trusted_band(rec, columns, names, fs, noise, low_cut_hz, spectra) -> Reconstruction:
    """``rec`` with ``details["trusted_band_hz"]``: where the measured channels see the
    road (:func:`equiroad.methods.evidence.band.trusted_band`, from their ``spectra``), their noise
    given or estimated; None where they see it nowhere."""
    from equiroad.methods.conditioning.noise import noise_levels
    from equiroad.methods.evidence.band import band_of_snr, snr_of_spectra

    levels, estimated = noise_levels(noise, names, columns, fs, warn=False)
    band = band_of_snr(*snr_of_spectra(spectra, levels, fs), fs,
                       low_cut_hz if isinstance(low_cut_hz, float) else None)  # fmt: skip
    details = {**rec.details, "trusted_band_hz": None if band is None else list(band),
               "trusted_band_noise": dict(zip(names, levels, strict=True)),
               "trusted_band_noise_estimated": estimated}  # fmt: skip
    return dataclasses.replace(rec, details=details)
