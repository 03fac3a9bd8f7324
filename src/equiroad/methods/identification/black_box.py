"""A model from data where the car is not a passive quarter car: a stable linear
state-space system fitted to the measured frequency responses (``identify --form
black-box``).

An actively controlled suspension keeps the body's transmissibility near 0.6 down to
0.3 Hz; no passive quarter car does (T(0) = 1), so every passive fit ends on a bound.
What is fitted instead is a rational model for each response, from the excitation h to
each measured response y_k (one denominator for all of them is what the physics says,
but the body's poles, which the wheel hardly sees, then pulled the wheel's response 37 %
off at 0.5 Hz; each its own, the states side by side):

    Y_k(s) / H(s) = N_k(s) / D(s),   deg N_k <= deg D + 1, deg D = n,

over each response's coherent band (:func:`~equiroad.analysis.spectra.coherent_band`,
the one band rule), each bin weighted by gamma^2 / (1 - gamma^2) (the H1 estimate's
inverse relative variance) and by the response's scale. The fit is Sanathanan and
Koerner's iteration (IEEE Trans. Automatic Control 8, 1963): the linearised problem
N_k - H_k D = 0 solved by least squares and re-weighted by 1 / |D| of the previous
step until the denominator settles, in a frequency scaled to the band's geometric
centre (the polynomials stay well conditioned). Poles in the right half-plane are
reflected into the left one and the numerators refitted with the denominator fixed, so
the model is stable by construction. One degree more in the numerators than in the
denominator is what a tyre damper gives the wheel's acceleration (c_t s h / m at high
frequency; a proper fit missed it by 3 % in 0.5-30 Hz): the quotient's two terms are
the feed-through of h and of h', the remainder is realised (``scipy.signal.tf2ss``) and
balanced (``scipy.linalg.matrix_balance``).

The order is chosen by the held-out part of the record (the last 20 % by default): each
candidate fitted to the rest predicts it, and the lowest order within 10 % of the best
on both the held-out frequency response (relative, coherence-weighted) and the held-out
in-band error wins. The model carries that error as its uncertainty.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from equiroad.analysis.spectra import PREWHITENED_SEGMENT_S, prewhitened_frf, transfer_h1
from equiroad.errors import InputError
from equiroad.models.quarter_car import RESPONSE_NAMES
from equiroad.models.state_space import StateSpaceModel

__all__ = [
    "BLACK_BOX_ORDERS",
    "BlackBoxFit",
    "fit_black_box",
    "identify_black_box",
    "prewhitened_frf",
    "rational_fit",
]

#: The orders tried.
BLACK_BOX_ORDERS = (2, 3, 4, 5, 6, 8)
#: Sanathanan-Koerner iterations.
_ITERATIONS = 30
#: An order whose held-out error is within this share of the best one's is as good.
_ORDER_TOLERANCE = 0.10
_SEGMENT_S = PREWHITENED_SEGMENT_S


@dataclass(frozen=True)
class BlackBoxFit:
    """A model from data and how each order did.

    Attributes
    ----------
    model : StateSpaceModel
        The model chosen (its ``error_pct``: the held-out in-band error per response).
    order : int
        Its order (the states of every response's model).
    held_out : dict
        Order tried -> response -> held-out in-band error (%); each response's own
        order is in ``frf[response]["order"]``.
    frf : dict
        Response -> ``frequency_hz``, ``measured`` and ``model`` (complex), for a figure.
    """

    model: StateSpaceModel
    order: int
    held_out: dict[int, dict[str, float]]
    frf: dict[str, dict[str, Any]] = field(repr=False, default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """Plain data (the JSON of ``identify --form black-box``)."""
        return {"form": "black-box", "order": self.order, "responses": list(self.model.responses),
                "band_hz": list(self.model.band_hz), "error_pct": dict(self.model.error_pct),
                "held_out_by_order": {str(k): v for k, v in self.held_out.items()}}  # fmt: skip


def rational_fit(
    frequency_hz: Sequence[np.ndarray],
    frf: Sequence[np.ndarray],
    weight: Sequence[np.ndarray],
    order: int,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """A stable common-denominator rational fit N_k(s) / D(s) of several responses.

    Parameters
    ----------
    frequency_hz, frf, weight : sequence of ndarray
        Per response: its bins (Hz), its measured response (complex) and each bin's
        weight.
    order : int
        deg D (and the largest deg N_k).

    Returns
    -------
    (ndarray, list of ndarray)
        D's (n + 1) and each N_k's (n + 2) coefficients in s, highest power first (D
        monic).
    """
    every = np.concatenate([np.asarray(f, dtype=float) for f in frequency_hz])
    scale = 2 * np.pi * math.exp(float(np.mean(np.log(every[every > 0]))))
    xs = [2j * np.pi * np.asarray(f, dtype=float) / scale for f in frequency_hz]
    hs = [np.asarray(h, dtype=complex) for h in frf]
    # relative errors (over |H|), as identify's passive fit: the body's response spans
    # decades in the band, and an absolute error left its low end unfitted
    ws = [np.sqrt(np.asarray(w, dtype=float) / np.sum(w)) / np.maximum(np.abs(h), 1e-300)
          for w, h in zip(weight, hs, strict=True)]  # fmt: skip
    n, p = order, len(hs)
    m = n + 2  # numerator coefficients: degree n + 1
    den = np.zeros(n + 1)
    den[0] = 1.0  # monic, highest power first (in the scaled frequency)
    nums = [np.zeros(m) for _ in range(p)]
    previous = [np.ones(x.size) for x in xs]
    for _ in range(_ITERATIONS):
        rows, rhs = [], []
        for k, (x, h, w, prev) in enumerate(zip(xs, hs, ws, previous, strict=True)):
            powers = np.vander(x, n + 1)  # x^n ... x^0
            g = (w / prev)[:, None]
            block = np.zeros((x.size, p * m + n), dtype=complex)
            block[:, k * m : (k + 1) * m] = g * np.vander(x, m)
            block[:, p * m :] = -g * h[:, None] * powers[:, 1:]
            rows.append(block)
            rhs.append(g[:, 0] * h * powers[:, 0])
        a = np.concatenate(rows)
        b = np.concatenate(rhs)
        solution = np.linalg.lstsq(np.concatenate([a.real, a.imag]),
                                   np.concatenate([b.real, b.imag]), rcond=None)[0]  # fmt: skip
        den = np.concatenate([[1.0], solution[p * m :]])
        previous = [np.abs(np.polyval(den, x)) for x in xs]
        previous = [np.where(v > 0, v, 1.0) for v in previous]
    den, nums = _refined(xs, hs, ws, den, n, p, m)
    # stable by construction: the right half-plane's poles reflected
    roots = np.roots(den)
    roots = np.where(roots.real > 0, -roots.real + 1j * roots.imag, roots)
    roots = np.where(np.abs(roots.real) < 1e-9, roots - 1e-6, roots)
    den = np.real(np.poly(roots))
    for k, (x, h, w) in enumerate(zip(xs, hs, ws, strict=True)):
        powers = np.vander(x, m) * (w / np.abs(np.polyval(den, x)))[:, None]
        target = h * w / np.abs(np.polyval(den, x)) * np.polyval(den, x)
        a = np.concatenate([powers.real, powers.imag])
        b = np.concatenate([target.real, target.imag])
        nums[k] = np.linalg.lstsq(a, b, rcond=None)[0]
    # back to s: x = s / scale, so a coefficient of x^j is one of s^j / scale^j
    den_s = den * scale ** -np.arange(n, -1, -1.0)
    num_unscale = scale ** -np.arange(n + 1, -1, -1.0)
    return den_s / den_s[0], [num * num_unscale / den_s[0] for num in nums]


def _refined(xs, hs, ws, den, n, p, m):
    """Sanathanan and Koerner's result refined by nonlinear least squares on the weighted
    error itself (its linearisation is biased where |D| is small: spurious, lightly
    damped pole pairs near the data's own)."""
    from scipy import optimize

    start = [den[1:]]
    for x, h, w in zip(xs, hs, ws, strict=True):
        powers = np.vander(x, m) * (w / np.abs(np.polyval(den, x)))[:, None]
        target = h * w / np.abs(np.polyval(den, x)) * np.polyval(den, x)
        start.append(np.linalg.lstsq(np.concatenate([powers.real, powers.imag]),
                                     np.concatenate([target.real, target.imag]),
                                     rcond=None)[0])  # fmt: skip
    x0 = np.concatenate(start)

    def residuals(theta):
        d = np.concatenate([[1.0], theta[:n]])
        out = []
        for k, (x, h, w) in enumerate(zip(xs, hs, ws, strict=True)):
            num = theta[n + k * m : n + (k + 1) * m]
            gap = w * (np.polyval(num, x) / np.polyval(d, x) - h)
            out += [gap.real, gap.imag]
        return np.concatenate(out)

    fit = optimize.least_squares(residuals, x0, method="lm", max_nfev=200 * x0.size)
    theta = fit.x if np.sum(fit.fun**2) <= np.sum(residuals(x0) ** 2) else x0
    return np.concatenate([[1.0], theta[:n]]), [theta[n + k * m : n + (k + 1) * m]
                                                for k in range(p)]  # fmt: skip


def _realise(den: np.ndarray, nums: list[np.ndarray], responses, band) -> StateSpaceModel:
    from scipy import linalg, signal

    n = den.size - 1
    rates, feeds, rests = [], [], []
    for num in nums:
        quotient, rest = np.polydiv(num, den)  # quotient: e s + d
        quotient = np.concatenate([np.zeros(2 - quotient.size), quotient])
        rates.append(quotient[0])
        feeds.append(quotient[1])
        rests.append(np.concatenate([np.zeros(n + 1 - rest.size), rest]))
    import warnings

    with warnings.catch_warnings():
        # the remainders' leading zeros (their degree is below D's) are not a fault
        warnings.simplefilter("ignore", signal.BadCoefficients)
        a, b, c, _ = signal.tf2ss(np.vstack(rests), den)
    _, (scaling, _) = linalg.matrix_balance(a, permute=False, separate=True)
    a = a * scaling[None, :] / scaling[:, None]
    b = b[:, 0] / scaling
    c = c * scaling[None, :]
    return StateSpaceModel(a, b, c, np.array(feeds), tuple(responses), band,
                           e=np.array(rates))  # fmt: skip


def _relative_misfit(model: StateSpaceModel, judged) -> float:
    """The model's relative error against held-out frequency responses, each bin
    weighted by its coherence, in power mean over the responses."""
    total = []
    for name, (f, h1, gamma) in judged.items():
        g = np.clip(gamma, 0.0, 0.999)
        w = g / (1.0 - g)
        gap = np.abs(model.frequency_response(f)[name] / h1 - 1.0) ** 2
        total.append(float(np.sum(w * gap) / np.sum(w)))
    return float(np.sqrt(np.mean(total)))


def fit_black_box(
    excitation: np.ndarray,
    measured: Mapping[str, np.ndarray],
    fs: float,
    bands: Mapping[str, tuple[float, float]],
    fitted_n: int,
    orders: Sequence[int] = BLACK_BOX_ORDERS,
) -> BlackBoxFit:
    """Fit models from data of each order to the record's start, judge them on its end.

    Parameters
    ----------
    excitation : ndarray
        The known excitation h (m), conditioned.
    measured : mapping
        Response -> its history (SI), conditioned, on the same samples.
    fs : float
        Sample rate (Hz).
    bands : mapping
        Response -> its band (Hz) to fit over.
    fitted_n : int
        Samples of the start the models are fitted to; the rest is held out.
    orders : sequence of int
        The orders tried.

    Returns
    -------
    BlackBoxFit
    """
    from equiroad.methods.identification.record_passes import as_floats, band_filtered_copy

    names = [n for n in RESPONSE_NAMES if n in measured]
    if not names:
        raise InputError("give at least one measured response", "measured")
    h = as_floats(excitation)
    fit_f, fit_h, fit_w = [], [], []
    figures: dict[str, dict[str, Any]] = {}
    n = h.size
    judged = {name: prewhitened_frf(h[fitted_n:], measured[name][fitted_n:], fs, bands[name])
              for name in names} if n - fitted_n > 4 * fs else {}  # fmt: skip
    for name in names:
        f, h1, gamma = prewhitened_frf(h[:fitted_n], measured[name][:fitted_n], fs, None)
        low, high = bands[name]
        inside = (f >= low) & (f <= high)
        g = np.clip(gamma[inside], 0.0, 0.999)
        fit_f.append(f[inside])
        fit_h.append(h1[inside])
        fit_w.append(g / (1.0 - g))
        figures[name] = {"frequency_hz": f[inside], "measured": h1[inside]}
    band = (min(b[0] for b in bands.values()), max(b[1] for b in bands.values()))
    held: dict[int, dict[str, float]] = {}
    parts: list[StateSpaceModel] = []
    part = slice(fitted_n, n) if fitted_n < n else slice(0, n)
    for k, name in enumerate(names):
        # each response its own rational model: a common denominator let the body's
        # poles, which the wheel hardly sees, pull the wheel's response 37 % off at
        # 0.5 Hz, where the road is
        found: dict[int, tuple[StateSpaceModel, float, float]] = {}
        measured_band = band_filtered_copy(as_floats(measured[name]), fs, bands[name])
        for order in orders:
            try:
                den, nums = rational_fit([fit_f[k]], [fit_h[k]], [fit_w[k]], order)
                model = _realise(den, nums, [name], bands[name])
            except (InputError, np.linalg.LinAlgError, ValueError):
                continue  # an order the data cannot carry
            error = _held_out_error(model, h, fs, name, bands[name], measured_band, part)
            if not np.isfinite(error):
                continue
            held.setdefault(order, {})[name] = error
            # judged on the held-out part twice: its own frequency response, relative
            # over the band (the in-band error in time is the resonance's), and that
            # in-band error (the misfit alone sits on the held-out H1's noise: order 3
            # passed it within 8 % of order 4 and put the body's road 3.3 % off, not 0.9)
            misfit = _relative_misfit(model, {name: judged[name]}) if judged else error
            found[order] = (model, misfit, error)
        if not found:
            raise InputError(f"{name}: no model from data of orders "
                             f"{', '.join(map(str, orders))} fits it", "measured")  # fmt: skip
        best_misfit = min(v[1] for v in found.values())
        best_error = min(v[2] for v in found.values())
        top = 1 + _ORDER_TOLERANCE
        order = min(o for o, (_, misfit, error) in found.items()
                    if misfit <= best_misfit * top and error <= best_error * top)  # fmt: skip
        parts.append(found[order][0])
        figures[name]["order"] = order
    chosen = _stacked(parts, band, {m.responses[0]: held[figures[m.responses[0]]["order"]]
                                    [m.responses[0]] for m in parts})  # fmt: skip
    response = chosen.frequency_response
    for name, got in figures.items():
        got["model"] = response(got["frequency_hz"])[name]
    return BlackBoxFit(chosen, chosen.order, held, figures)


def _held_out_error(model: StateSpaceModel, h: np.ndarray, fs: float, name: str, band,
                    measured_band: np.ndarray, part: slice) -> float:  # fmt: skip
    """The model's in-band error (%) on the held-out part: simulated a block at a time
    into a working array, band-filtered as the measurement was, the RMS summed."""
    from equiroad import working_arrays
    from equiroad.methods.identification.record_passes import band_filtered_copy, held_out_figures
    from equiroad.models.quarter_car import RESPONSE_NAMES
    from equiroad.models.simulate import simulate_in_blocks

    column = RESPONSE_NAMES.index(name)
    simulated = working_arrays.table_for(h.size, 1)[:, 0]
    for start, y in simulate_in_blocks(h, fs, model):  # type: ignore[arg-type]
        simulated[start : start + y.shape[0]] = y[:, column]
        working_arrays.release(simulated, h)
    error, scale, _ = held_out_figures(band_filtered_copy(simulated, fs, band)[part],
                                        measured_band[part])  # fmt: skip
    return 100.0 * error / (scale or 1.0)


def _stacked(parts: list[StateSpaceModel], band, errors) -> StateSpaceModel:
    """One system of several single-response models: their states side by side."""
    from scipy import linalg

    a = linalg.block_diag(*(m.a for m in parts))
    b = np.concatenate([m.b for m in parts])
    c = np.zeros((len(parts), a.shape[0]))
    start = 0
    for k, m in enumerate(parts):
        c[k, start : start + m.order] = m.c[0]
        start += m.order
    return StateSpaceModel(a, b, c, np.array([m.d[0] for m in parts]),
                           tuple(m.responses[0] for m in parts), band, errors,
                           e=np.array([m.e[0] for m in parts]))  # fmt: skip


def identify_black_box(
    measured: Mapping[str, np.ndarray],
    fs: float,
    excitation: np.ndarray,
    holdout: float = 0.2,
    band_hz: tuple[float, float] | None = None,
) -> tuple[BlackBoxFit, dict[str, Any]]:
    """A model from data for a record with its excitation known, conditioned, banded and
    held out as :func:`~equiroad.methods.identification.passive.identify` does it.

    Parameters
    ----------
    measured : mapping
        Response -> its history (SI).
    fs : float
        Sample rate (Hz).
    excitation : ndarray
        The known excitation (m).
    holdout : float
        The share of the record at its end held out (orders are chosen by it).
    band_hz : (float, float), optional
        The band (Hz); by default each response's coherent band.

    Returns
    -------
    (BlackBoxFit, dict)
        The fit, and what the conditioning removed.
    """
    from equiroad.methods.identification import passive
    from equiroad.methods.identification.record_passes import as_floats, less_mean

    signals, removed = passive.conditioned_inputs(measured)
    h = as_floats(excitation)
    n = passive.checked_record({**signals, "excitation": h}, fs)
    h, level = less_mean(h)
    removed["excitation"] = {"mean": level, "gravity": False, "removed": level}
    share = float(holdout)
    if not (math.isfinite(share) and 0.0 < share <= passive.MAX_HOLDOUT):
        raise InputError(f"must be above 0 (the order is chosen by the held-out part) and at "
                         f"most {passive.MAX_HOLDOUT:g}, got {holdout!r}", "holdout")  # fmt: skip
    fitted_n = n - round(share * n)
    band_hz = passive.check_band(band_hz, fs)
    bands = {}
    for name, y in signals.items():
        f, _, gamma = transfer_h1(h[:fitted_n], y[:fitted_n], fs, segment_s=_SEGMENT_S)
        bands[name] = passive.fit_band(f, gamma, fs, name, band_hz, "the excitation")
    return fit_black_box(h, signals, fs, bands, fitted_n), removed
