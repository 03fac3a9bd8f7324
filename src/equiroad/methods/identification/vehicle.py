"""The half or full car identified from a known excitation: a four-poster run, or a
simulated one, with the road under every corner known and any responses measured.

What is fitted, with the geometry (wheelbase, CG position, tracks) and the
accelerometers' positions taken from the prior (they are measured on the car, not
identified): the body's pitch and roll inertias, the anti-roll bars (where the prior has
one), and per axle (``symmetric=True``, the default: left and right alike) or per
corner the wheel mass, tyre stiffness and damping, suspension stiffness and damping.
As for the quarter car (:mod:`equiroad.methods.identification.passive`), kinematic signals fix
the car only up to a mass scale: every parameter is fitted relative to the sprung mass,
which is the prior's (or given) unless a tyre force is measured, when it is fitted too.

1. Each response's frequency responses to the four roads (a MIMO H1, the roads being
   partly correlated on a real road, uncorrelated on a rig;
   :func:`~equiroad.analysis.spectra.transfer_h1_mimo`) are fitted by weighted least
   squares in log parameters within physical bounds: residuals relative to each
   response's largest measured magnitude, weighted by its multiple coherence,
   gamma^2 / (1 - gamma^2).
2. Refined in the time domain: the car simulated with the roads, its responses fitted to
   the measured ones (each scaled by its RMS, after the first 3 s).

Standard errors and correlations come from that fit's Jacobian and residual, as for the
quarter car; a fit that ends on a bound, or parameters the data cannot tell apart, fail
with the parameters named.

**Without the roads** (``roads=None``): the body's response to the wheels, as the
quarter car's transmissibility. The whole car's inverse system
(:mod:`equiroad.methods.inverse.vehicle`), whose body follows the wheels' measured
accelerations, gives every body acceleration and travel from them; its MIMO H1 from the
four wheels is fitted, then the time histories (both in the fitted band, as the wheels'
double integrals drift with their noise). It fixes the suspension (per axle), the
inertias and the bars per unit mass; the tyres and the wheel masses stay the prior's.
The wheels are the fit's inputs, so their noise biases it (errors in variables): with
1 % noise the suspension came back 0.5 % off, a travel among the outputs (its double
integral carrying that noise) 0.55 % at 34 standard errors.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy import optimize

from equiroad.errors import InputError
from equiroad.methods.identification.block_fit import fit_in_blocks
from equiroad.methods.identification.passive import (
    IDENTIFY_BAND_HZ,
    MIN_COHERENCE,
    MIN_DURATION_S,
    SETTLE_S,
    IdentificationFailed,
)
from equiroad.models.vehicle import CORNER_KEYS, Corner

__all__ = ["VehicleIdentified", "identify_vehicle"]

#: Physical bounds per unit sprung mass of a corner's keys (a small car to a van) and
#: of the body's (inertias in m^2, bars in N m / rad / kg).
_BOUNDS = {
    "unsprung_mass": (0.005, 0.2), "tyre_stiffness": (20.0, 2000.0),
    "tyre_damping": (0.0, 5.0), "suspension_stiffness": (2.0, 200.0),
    "suspension_damping": (0.1, 20.0), "pitch_inertia": (0.1, 10.0),
    "roll_inertia": (0.02, 5.0), "antiroll_front": (0.1, 200.0), "antiroll_rear": (0.1, 200.0),
    "sprung_mass": (50.0, 20000.0),
}  # fmt: skip
_SEGMENT_S = 8.0


@dataclass(frozen=True)
class VehicleIdentified:
    """An identified half or full car.

    Attributes
    ----------
    parameters : dict
        Fitted name (``FL.tyre_stiffness``, ``F.suspension_damping`` per axle,
        ``pitch_inertia``...) -> value in SI.
    std_errors : dict
        The same names -> standard error (SI).
    correlations : dict
        ``"a/b"`` -> correlation of two fitted estimates (the larger ones, above 0.5).
    fitted, assumed : list of str
        What the data gave, and what the prior did (the geometry; the sprung mass
        without a tyre force).
    residual : float
        The time-domain fit's RMS error relative to each response's RMS, in power mean
        over the responses.
    responses : list of str
        The responses used.
    model : HalfCar or FullCar
        The identified car.
    frf : dict
        Response -> ``frequency_hz``, ``measured`` and ``model`` (complex, per metre of
        the first corner's road), for a figure.
    conditioning : dict
        Input -> ``mean``, ``gravity``, ``removed``: what was removed before the fit.
    log_covariance : ndarray, optional
        The fit's covariance of the logarithms of the ``fitted`` values per unit sprung
        mass (its variables), in their order.
    """

    parameters: dict[str, float]
    std_errors: dict[str, float]
    correlations: dict[str, float]
    fitted: list[str]
    assumed: list[str]
    residual: float
    responses: list[str]
    model: Any = field(repr=False)
    frf: dict[str, dict[str, Any]] = field(repr=False, default_factory=dict)
    conditioning: dict[str, dict[str, Any]] = field(default_factory=dict)
    log_covariance: np.ndarray | None = field(repr=False, default=None)

    def uncertainty(self, prior: Any = None) -> Any:
        """What the car is known to, for the band of a reconstruction through it: the
        fitted parameters' log covariance (the sprung mass left out: the roads depend on
        the parameters per unit mass only) and the assumed corner parameters' spread
        (:class:`~equiroad.models.vehicle_uncertainty.VehicleUncertainty`).

        Parameters
        ----------
        prior : VehicleUncertainty, optional
            The prior file's own ``[uncertainty]``: an assumed parameter takes its log
            variance where the prior fitted it, else its range; the passenger-car-to-
            light-truck range times the corner's load only where it says nothing.
        """
        from equiroad.models.vehicle_uncertainty import VehicleUncertainty, assumed_corner_ranges

        keep = [i for i, name in enumerate(self.fitted) if name != "sprung_mass"]
        if self.log_covariance is None:
            covariance = np.zeros((len(keep), len(keep)))
        else:
            covariance = self.log_covariance[np.ix_(keep, keep)]
        fitted = tuple(self.fitted[i] for i in keep)
        ranges = assumed_corner_ranges(self.model, self.assumed)
        if prior is None:
            return VehicleUncertainty(fitted, covariance, ranges)
        carried = [n for n in ranges if n in prior.fitted]
        if carried:  # the prior's covariance of what it fitted, beside the new fit's
            at = [prior.fitted.index(n) for n in carried]
            size = len(fitted) + len(carried)
            joined = np.zeros((size, size))
            joined[: len(fitted), : len(fitted)] = covariance
            joined[len(fitted) :, len(fitted) :] = prior.log_covariance[np.ix_(at, at)]
            fitted, covariance = fitted + tuple(carried), joined
        spread = {n: prior.assumed.get(n, r) for n, r in ranges.items() if n not in carried}
        return VehicleUncertainty(fitted, covariance, spread)

    @property
    def residual_verdict(self) -> str:
        """``good``, ``fair`` or ``poor`` (the corner's rule,
        :data:`~equiroad.methods.identification.passive.RESIDUAL_VERDICTS`)."""
        from equiroad.methods.identification.passive import RESIDUAL_VERDICTS

        return next((word for limit, word in RESIDUAL_VERDICTS if self.residual <= limit),
                    "no model")  # fmt: skip

    def conditioning_text(self) -> str:
        """One line: what was removed from each input before the fit."""
        from equiroad.methods.identification.passive import conditioning_text

        return conditioning_text(self.conditioning)

    def validation_problems(self) -> list[str]:
        """No held-out part is judged for a whole car yet: nothing to say."""
        return []

    def summary(self) -> dict[str, Any]:
        """Plain data (the JSON of ``equiroad identify``)."""
        return {"parameters": dict(self.parameters), "std_errors": dict(self.std_errors),
                "correlations": dict(self.correlations), "fitted": list(self.fitted),
                "assumed": list(self.assumed), "residual": self.residual,
                "residual_pct": 100.0 * self.residual, "residual_verdict": self.residual_verdict,
                "responses": list(self.responses), "model": type(self.model).__name__,
                "conditioning": dict(self.conditioning)}  # fmt: skip


def _band(fs: float) -> tuple[float, float]:
    return IDENTIFY_BAND_HZ[0], min(IDENTIFY_BAND_HZ[1], 0.4 * fs)


def _measured_frfs(x, y, names, fs, inputs):
    """The MIMO H1 in the band, each response's weight from its multiple coherence and
    its scale; a response the inputs hardly explain refused by name."""
    from equiroad.analysis.spectra import coherent_band, transfer_h1_mimo

    low, high = _band(fs)
    f, h1, coherence = transfer_h1_mimo(x, y, fs, segment_s=_SEGMENT_S)
    band = (f >= low) & (f <= high)
    f, h1, coherence = f[band], h1[band], coherence[band]
    inside = np.zeros(coherence.shape, dtype=bool)
    for k, name in enumerate(names):
        # the one band rule (identify's for a corner): each response over its own band
        found = coherent_band(f, coherence[:, k], (low, high), MIN_COHERENCE)
        if found is None or found[1] < 2.0 * found[0]:
            where = "nowhere" if found is None else f"only in {found[0]:g}-{found[1]:g} Hz"
            raise InputError(f"{name}: coherent with {inputs} (multiple gamma^2 >= "
                             f"{MIN_COHERENCE:g}, smoothed) {where} in {low:g}-{high:g} Hz "
                             f"(median {np.median(coherence[:, k]):.2f}); at least an octave "
                             f"is needed", "measured")  # fmt: skip
        inside[:, k] = (f >= found[0]) & (f <= found[1])
    gamma = np.where(inside, np.clip(coherence, 0.0, 0.999), 0.0)
    weight = np.sqrt(gamma / (1.0 - gamma))[:, :, None]
    return f, h1, weight, np.max(np.abs(h1), axis=(0, 2))[None, :, None]


class _Parameters:
    """The fitted names, their place in the car, and the car made from their values."""

    def __init__(self, prior: Any, symmetric: bool, with_mass: bool,
                 keys: tuple[str, ...] = CORNER_KEYS) -> None:  # fmt: skip
        self.prior = prior
        corners = prior.corner_names
        self.groups = ({c[0]: [x for x in corners if x[0] == c[0]] for c in corners}
                       if symmetric else {c: [c] for c in corners})  # fmt: skip
        self.keys = keys
        self.names = [f"{g}.{k}" for g in self.groups for k in keys]
        self.names.append("pitch_inertia")
        if hasattr(prior, "roll_inertia"):
            self.names.append("roll_inertia")
            self.names += [b for b in ("antiroll_front", "antiroll_rear") if getattr(prior, b) > 0]
        self.with_mass = with_mass
        if with_mass:
            self.names.append("sprung_mass")

    def key(self, name: str) -> str:
        return name.rsplit(".", 1)[-1]

    def start(self) -> np.ndarray:
        """The prior's values, per unit mass, as log parameters."""
        mass = self.prior.sprung_mass
        out = []
        for name in self.names:
            key = self.key(name)
            if "." in name:
                value = getattr(self.prior.corners[self.groups[name.split(".")[0]][0]], key)
            else:
                value = getattr(self.prior, key)
            value = value if key == "sprung_mass" else value / mass
            low, high = _BOUNDS[key]
            out.append(math.log(min(max(value, max(low, 1e-4) * 1.01), high * 0.99)))
        return np.array(out)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low = np.log([max(_BOUNDS[self.key(n)][0], 1e-4) for n in self.names])
        high = np.log([_BOUNDS[self.key(n)][1] for n in self.names])
        return low, high

    def car(self, logs: np.ndarray, mass: float) -> Any:
        values = dict(zip(self.names, np.exp(logs), strict=True))
        mass = values.get("sprung_mass", mass)
        corners = dict(self.prior.corners)
        for group, members in self.groups.items():
            for corner in members:
                own = vars(self.prior.corners[corner]) | {
                    k: values[f"{group}.{k}"] * mass for k in self.keys}  # fmt: skip
                corners[corner] = Corner(**own)
        body = {k: values[k] * mass for k in ("pitch_inertia", "roll_inertia", "antiroll_front",
                                              "antiroll_rear") if k in values}  # fmt: skip
        return replace(self.prior, sprung_mass=mass, corners=corners, **body)

    def si(self, name: str, value: float, mass: float) -> float:
        return value if self.key(name) == "sprung_mass" else value * mass


def identify_vehicle(
    measured: Mapping[str, Any],
    roads: Mapping[str, Any] | None,
    fs: float,
    prior: Any,
    sprung_mass: float | None = None,
    symmetric: bool = True,
) -> VehicleIdentified:
    """Identify a half or full car from its measured responses to known roads.

    Parameters
    ----------
    measured : mapping
        Response name (:meth:`~equiroad.models.vehicle.FullCar.response_names`) -> its
        history in SI.
    roads : mapping or None
        Corner -> its known road (m), on the same samples; None: from the wheels' and
        the body's accelerations alone (module notes: the body's transmissibility).
    fs : float
        Sample rate (Hz).
    prior : HalfCar or FullCar
        The geometry, the start and what the data cannot give.
    sprung_mass : float, optional
        M (kg); the prior's by default; fitted when a tyre force is measured.
    symmetric : bool
        Left and right corners of an axle alike.

    Returns
    -------
    VehicleIdentified

    Raises
    ------
    InputError
        Too short a record, unknown channels, too little coherence.
    IdentificationFailed
        A fit on a bound, or parameters the data cannot tell apart (named).
    """
    from equiroad.methods.identification.passive import conditioned_inputs, refuse_untrustworthy
    from equiroad.methods.vehicle_reconstruct import response_kind

    # gravity, offsets and drift out, as identify does for a corner (conditioned_inputs)
    measured, removed = conditioned_inputs(
        measured, lambda n: _kind(prior, n, response_kind).startswith("accel")
    )
    names, y = prior.response_columns(measured, fs)
    if roads is None:
        found = _from_transmissibility(names, y, fs, prior, sprung_mass, symmetric)
        found = replace(found, conditioning=removed)
        refuse_untrustworthy(found)
        return found
    from equiroad.methods.identification.record_passes import as_floats, less_mean

    taken = {c: less_mean(as_floats(v)) for c, v in roads.items()}
    levels = {c: level for c, (_, level) in taken.items()}
    roads = {c: values for c, (values, _) in taken.items()}
    removed |= {f"excitation_{c}": {"mean": m, "gravity": False, "removed": m}
                for c, m in levels.items()}  # fmt: skip
    h = prior.corner_columns(roads, fs, "road", "roads")
    if h.shape[0] != y.shape[0]:
        raise InputError("the roads and the responses differ in length", "roads")
    if h.shape[0] < MIN_DURATION_S * fs:
        raise InputError(f"{h.shape[0] / fs:.3g} s is too short to identify a car (at least "
                         f"{MIN_DURATION_S:g} s)", "measured")  # fmt: skip
    if sprung_mass is not None and not (math.isfinite(sprung_mass) and sprung_mass > 0):
        raise InputError(f"must be a positive mass in kg, got {sprung_mass!r}", "sprung_mass")
    mass = float(sprung_mass or prior.sprung_mass)
    with_mass = any(n.startswith("tyre_force") for n in names)
    params = _Parameters(replace(prior, sprung_mass=mass), symmetric, with_mass)
    f, h1, weight, scale = _measured_frfs(h, y, names, fs, "the roads")

    def frf_residuals(logs: np.ndarray) -> np.ndarray:
        response = params.car(logs, mass).frequency_response(f)
        model = np.stack([response[n] for n in names], axis=1)
        gap = (model - h1) / scale * weight
        return np.concatenate([gap.real.ravel(), gap.imag.ravel()]) / math.sqrt(gap.size)

    lower, upper = params.bounds()
    x0 = np.clip(params.start(), lower + 1e-9, upper - 1e-9)
    fit = optimize.least_squares(frf_residuals, x0, bounds=(lower, upper), x_scale="jac",
                                 xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=400)  # fmt: skip
    settle = min(round(SETTLE_S * fs), h.shape[0] // 4)
    count = (h.shape[0] - settle) * len(names)
    scale = _column_scales(y, settle) * math.sqrt(count)
    order = [prior.response_names().index(n) for n in names]

    def residual_blocks(points):
        from equiroad.models.vehicle_simulate import simulate_vehicle_in_blocks

        # blocks of 16 384: a point per parameter and one more in step (a full car's 17
        # points held 500 MB of blocks of 65 536)
        runs = (simulate_vehicle_in_blocks(h, fs, params.car(p, mass), 1 << 14) for p in points)
        yield from _against(zip(*runs, strict=True), y, order, scale, settle, (h, y))

    refined = fit_in_blocks(residual_blocks, np.clip(fit.x, lower + 1e-9, upper - 1e-9),
                            lower, upper, max_passes=60)  # fmt: skip
    found = replace(_result(refined, params, mass, names, f, h1), conditioning=removed)
    refuse_untrustworthy(found)
    return found


def _band_filtered_columns(table: np.ndarray, fs: float, band: tuple[float, float]):
    """Each column band-filtered (:func:`~equiroad.analysis.metrics.band_filter`:
    scipy's sosfiltfilt, the same numbers) a block at a time into a working table."""
    from equiroad import working_arrays
    from equiroad.analysis.blockwise_filters import band_filtered

    n, width = table.shape
    out = working_arrays.table_for(n, width)
    for j in range(width):
        column = table[:, j]
        band_filtered(lambda a, b, v=column: np.asarray(v[a:b], dtype=float), n, fs, band,
                      (column, out), out[:, j])  # fmt: skip
    return out


def _kind(prior, name, response_kind) -> str:
    """A response's kind, or "" for a name that is none of the car's (refused later)."""
    try:
        return response_kind(prior, name)
    except InputError:  # an unknown name: the column check refuses it by name
        return ""


def _column_scales(y: np.ndarray, settle: int) -> np.ndarray:
    """Each column's standard deviation after ``settle`` samples (1 for a flat one), a
    block at a time."""
    from equiroad import working_arrays

    n, width = y.shape[0] - settle, y.shape[1]
    spans = list(working_arrays.spans(y.shape[0], working_arrays.BLOCK_ROWS, settle))
    mean = sum(np.sum(np.asarray(y[a:b]), axis=0) for a, b in spans) / n
    spread = np.zeros(width)
    for a, b in spans:
        spread += np.sum((np.asarray(y[a:b]) - mean) ** 2, axis=0)
        working_arrays.release(y)
    std = np.sqrt(spread / n)
    return np.where(std > 0, std, 1.0)


def _against(blocks, y: np.ndarray, order, scale: np.ndarray, settle: int, give_back):
    """Each point's simulated blocks less the measured columns ``y`` (after ``settle``),
    per channel, scaled: what :func:`~equiroad.methods.identification.block_fit.
    fit_in_blocks` takes."""
    from equiroad import working_arrays

    for per_point in blocks:
        start = per_point[0][0]
        stop = start + per_point[0][1].shape[0]
        lo = max(settle, start)
        if lo < stop:
            measured = np.asarray(y[lo:stop])
            yield [[(out[lo - start :, row] - measured[:, k]) / scale[k]
                    for k, row in enumerate(order)] for _, out in per_point]  # fmt: skip
        working_arrays.release(*give_back)


def _result(refined, params: _Parameters, mass: float, names, f, h1) -> VehicleIdentified:
    fit, factor = refined
    values = np.exp(fit.x)
    on_bound = [n for n, flag in zip(params.names, fit.active_mask, strict=True)
                if flag != 0 and not (flag < 0 and params.key(n) == "tyre_damping")]  # fmt: skip
    if on_bound:
        raise IdentificationFailed(
            f"the fit of {', '.join(on_bound)} ended on its bound: the data do not determine "
            f"it, or the car is outside the physical range")  # fmt: skip
    r_factor = fit.jacobian_r  # J^T J = R^T R; J's singular values and vectors are R's
    singular = np.linalg.svd(r_factor, compute_uv=False)
    if singular[-1] < 1e-9 * singular[0]:
        null = np.abs(np.linalg.svd(r_factor)[2][-1])
        involved = [params.names[i] for i in np.argsort(null)[::-1] if null[i] > 0.3]
        raise IdentificationFailed(f"the data cannot tell {', '.join(involved)} apart (the "
                                   f"fit's Jacobian is rank deficient): give a response that "
                                   f"sees them")  # fmt: skip
    dof = max(fit.size - len(params.names), 1)
    sigma2 = fit.cost / dof
    cov = sigma2 * factor * np.linalg.inv(r_factor.T @ r_factor)
    std = np.sqrt(np.diag(cov))
    fitted_mass = float(values[params.names.index("sprung_mass")]) if params.with_mass else mass
    parameters = {n: params.si(n, float(v), fitted_mass)
                  for n, v in zip(params.names, values, strict=True)}  # fmt: skip
    std_errors = {n: parameters[n] * float(s) for n, s in zip(params.names, std, strict=True)}
    correlations = {}
    for i in range(len(params.names)):
        for j in range(i + 1, len(params.names)):
            rho = float(cov[i, j] / (std[i] * std[j]))
            if abs(rho) > 0.5:
                correlations[f"{params.names[i]}/{params.names[j]}"] = rho
    car = params.car(fit.x, mass)
    response = car.frequency_response(f)
    frf = {n: {"frequency_hz": f, "measured": h1[:, k, 0], "model": response[n][:, 0]}
           for k, n in enumerate(names)}  # fmt: skip
    assumed = ["wheelbase", "cg_to_front_axle", "tracks", "accelerometer positions"]
    if not params.with_mass:
        assumed.append("sprung_mass")
    # each channel's time-domain residual is scaled to its RMS over sqrt(samples)
    return VehicleIdentified(parameters, std_errors, correlations, list(params.names), assumed,
                             float(np.sqrt(fit.cost)), list(names), car, frf,
                             log_covariance=cov)  # fmt: skip


#: What the body's transmissibility fixes: the suspension, the inertias and the bars.
_BODY_KEYS = ("suspension_stiffness", "suspension_damping")


def _body_system(car: Any, outputs: tuple[str, ...]):
    """``(A, B, C, D)`` from the wheels' accelerations to body accelerations and
    travels: the whole car's inverse system (:mod:`equiroad.methods.inverse.vehicle`),
    whose body follows the wheels, with the body's rows as outputs."""
    from equiroad.methods.inverse.vehicle import vehicle_inverse_system

    a, b, _, _, _ = vehicle_inverse_system(car)
    nc, nb = len(car.corner_names), len(car._body_inertias())
    ip, iw = 2 * nc, 2 * nc + nb  # the body's coordinates, then their rates
    points = {p.name: (p.x, p.y) for p in car.accelerometers}
    points |= {f"accel_sprung_{c}": xy for c, xy in zip(car.corner_names, car._positions(),
                                                       strict=True)}  # fmt: skip
    rows_c, rows_d = [], []
    for name in outputs:
        if name in points:  # g . p''
            g = car.attachment(*points[name])
            rows_c.append(g @ a[iw : iw + nb])
            rows_d.append(g @ b[iw : iw + nb])
        else:  # a travel z_b - z_w
            corner = name[len("suspension_deflection_") :]
            i = car.corner_names.index(corner)
            row = np.zeros(a.shape[0])
            row[ip : ip + nb] = car.attachment(*car._positions()[i])
            row[i] = -1.0
            rows_c.append(row)
            rows_d.append(np.zeros(nc))
    return a, b, np.array(rows_c), np.array(rows_d)


def _from_transmissibility(names, y, fs, prior, sprung_mass, symmetric) -> VehicleIdentified:
    """The suspension, inertias and bars from the body's response to the wheels."""
    from equiroad.models.discretize import foh

    wheels = [f"accel_unsprung_{c}" for c in prior.corner_names]
    missing = [w for w in wheels if w not in names]
    outputs = tuple(n for n in names if n not in wheels)
    bad = [n for n in outputs if not (n.startswith(("accel_sprung_", "suspension_deflection_"))
                                      or n in {p.name for p in prior.accelerometers})]  # fmt: skip
    if missing or not outputs or bad:
        why = (f"no {missing[0]}" if missing else f"{bad[0]} is neither" if bad
               else "no body acceleration or travel")  # fmt: skip
        raise InputError(f"without the roads, every wheel's acceleration and some body "
                         f"accelerations or travels are needed ({why})", "measured")  # fmt: skip
    if y.shape[0] < MIN_DURATION_S * fs:
        raise InputError(f"{y.shape[0] / fs:.3g} s is too short to identify a car (at least "
                         f"{MIN_DURATION_S:g} s)", "measured")  # fmt: skip
    mass = float(sprung_mass or prior.sprung_mass)
    params = _Parameters(replace(prior, sprung_mass=mass), symmetric, False, _BODY_KEYS)
    from equiroad.models.vehicle import stacked_columns

    x_in = stacked_columns([y[:, names.index(w)] for w in wheels])
    y_out = stacked_columns([y[:, names.index(o)] for o in outputs])
    low, high = _band(fs)
    f, h1, weight, scale = _measured_frfs(x_in, y_out, outputs, fs, "the wheels")
    s_values = 2j * np.pi * f

    def model_frf(logs: np.ndarray) -> np.ndarray:
        a, b, c, d = _body_system(params.car(logs, mass), outputs)
        eye = np.eye(a.shape[0])
        return np.stack([c @ np.linalg.solve(sv * eye - a, b) + d for sv in s_values])

    def residuals(logs: np.ndarray) -> np.ndarray:
        gap = (model_frf(logs) - h1) / scale * weight
        return np.concatenate([gap.real.ravel(), gap.imag.ravel()]) / math.sqrt(gap.size)

    lower, upper = params.bounds()
    x0 = np.clip(params.start(), lower + 1e-9, upper - 1e-9)
    fit = optimize.least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac",
                                 xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=400)  # fmt: skip
    # refined in the time domain: the measured wheels through the body's system, both
    # sides in the fitted band (the wheels' double integrals drift from their noise).
    # The band filter is applied to the wheels before the system, not to each simulated
    # response after it (a linear system and a filter commute, less their edges): one
    # filtering, and each evaluation a pass of the system a block at a time
    settle = min(round(SETTLE_S * fs), y.shape[0] // 4)
    x_band, y_band = (_band_filtered_columns(v, fs, (low, high)) for v in (x_in, y_out))
    count = (y.shape[0] - settle) * len(outputs)
    scale = _column_scales(y_band, settle) * math.sqrt(count)
    n = y.shape[0]

    def residual_blocks(points):
        from equiroad.models.vehicle_simulate import outputs_in_blocks

        runs = []
        for p in points:
            a, b, c, d = _body_system(params.car(p, mass), outputs)
            phi, gam0, gam1 = foh(a, b, 1.0 / fs)
            runs.append(outputs_in_blocks(phi, gam0, gam1, c, d, lambda lo, hi: x_band[lo:hi],
                                          n, np.zeros(a.shape[0])))  # fmt: skip
        yield from _against(zip(*runs, strict=True), y_band, range(len(outputs)), scale, settle,
                            (x_band, y_band))  # fmt: skip

    refined = fit_in_blocks(residual_blocks, np.clip(fit.x, lower + 1e-9, upper - 1e-9),
                            lower, upper, max_passes=60)  # fmt: skip
    result = _result(refined, params, mass, list(outputs), f, h1)
    assumed = result.assumed + [f"{g}.{k}" for g in params.groups
                                for k in CORNER_KEYS if k not in _BODY_KEYS]  # fmt: skip
    frf_model = model_frf(refined[0].x)
    frf = {n: {"frequency_hz": f, "measured": h1[:, k, 0], "model": frf_model[:, k, 0]}
           for k, n in enumerate(outputs)}  # fmt: skip
    return replace(result, assumed=assumed, responses=list(names), frf=frf)
