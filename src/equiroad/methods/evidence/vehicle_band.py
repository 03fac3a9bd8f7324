"""The whole car's band: :mod:`equiroad.methods.evidence.model_band` for a half or full car.

Every corner's band is found as the quarter car's is, through the whole car's causal
inverse from the four wheels (:mod:`equiroad.methods.inverse.vehicle`; 30 ms a pass for
a minute at 500 Hz):

- the model's part, where the model file carries a
  :class:`~equiroad.models.vehicle_uncertainty.VehicleUncertainty`: the roads through
  cars drawn from it, against the roads through the car itself;
- the noise's part: each wheel's noise (estimated from its spectral floor) drawn
  independently and taken through the same inverse;
- the conditioning's own part (:func:`~equiroad.methods.evidence.model_band.conditioning_variance`).

Each part is taken in the corner's trusted band: where its wheel's acceleration stands
above its own noise (:func:`~equiroad.methods.evidence.band.trusted_band`). A car given without an
uncertainty keeps the noise's and the conditioning's parts, and says so.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.methods.conditioning import windows
from equiroad.methods.evidence.model_band import (
    MODEL_DRAWS,
    NOISE_DRAWS,
    SMOOTH_MODEL_S,
    SMOOTH_STATIONARY_S,
    conditioning_variance,
    moving_mean,
)
from equiroad.working_arrays import (
    BLOCK_ROWS,
    SERIES_MAPPED_FROM,
    offloaded,
    release,
    spans,
    table_for,
)

__all__ = ["vehicle_band"]


def vehicle_band(
    wheels: Mapping[str, np.ndarray],
    roads: Mapping[str, np.ndarray],
    fs: float,
    model: Any,
    conditioning: Any,
    uncertainty: Any = None,
    draws: int = MODEL_DRAWS,
    seed: int = 0,
) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
    """Every corner's one-sigma band (m) and what it is made of (module notes).

    Parameters
    ----------
    wheels : mapping
        Corner -> its wheel's acceleration as the estimate saw it (m/s^2, conditioned);
        every corner of ``model``.
    roads : mapping
        Corner -> its estimated road (m, conditioned).
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    conditioning : Conditioning
        What the estimate had.
    uncertainty : VehicleUncertainty, optional
        What the car's parameters are known to; None for the noise's part alone.
    draws : int
        Cars drawn.
    seed : int
        Random seed (the band is reproducible).

    Returns
    -------
    std : dict
        Corner -> ``excitation_std`` (m, per sample).
    parts : dict
        Corner -> ``trusted_band_hz``, ``noise_rms_m_s2``, ``model_median_m``,
        ``noise_median_m``, ``low_band_median_m`` and ``model_draws``.
    """
    from equiroad.methods.conditioning.noise import estimate_noise_rms
    from equiroad.methods.evidence.band import trusted_band
    from equiroad.methods.inverse.vehicle import vehicle_inverse

    corners = tuple(model.corner_names)
    low_cut = conditioning.low_band_hz
    levels = {c: float(estimate_noise_rms(wheels[c], fs)) for c in corners}
    bands = {c: trusted_band([wheels[c]], [levels[c]], fs,
                             float(low_cut) if low_cut else None) for c in corners}  # fmt: skip
    release(*wheels.values())  # read whole by the spectra: a long record's pages back

    n = next(iter(wheels.values())).size
    # a long record's series a block or a window at a time, on working files
    # (methods.conditioning.windows: the whole record's numbers to rounding)
    long = n >= windows.WINDOWED_FROM_SAMPLES

    def in_band(corner: str, x: np.ndarray) -> np.ndarray:
        band = bands[corner]
        if band is None:
            return x
        return windows.band_filtered(windows.reader(x), n, fs, band, SERIES_MAPPED_FROM)

    def through(car: Any, accels: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        raw = vehicle_inverse(accels, fs, car, outputs=("excitation",))
        out = {}
        for c in corners:  # each raw road let go as its conditioned one is made
            x = raw.pop(f"excitation_{c}")
            road = windows.condition_excitation_parts(conditioning, x, fs, SERIES_MAPPED_FROM,
                                                      with_part=False)[0]  # fmt: skip
            out[c] = road if long else offloaded(road, SERIES_MAPPED_FROM)
            release(x)
        return out

    def accumulate(total: dict[str, Any], c: str, part: np.ndarray) -> None:
        banded = in_band(c, part)
        for a, b in spans(n, BLOCK_ROWS):
            total[c][a:b] += np.square(banded[a:b])
            release(total[c], banded, part)

    def difference(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
        for a, b in spans(n, BLOCK_ROWS):
            out[a:b] = x[a:b] - y[a:b]
            release(x, y, out)
        return np.asarray(out)

    # no model's part without an uncertainty: a zero, not a record of zeros per corner
    model_var: dict[str, Any] = {c: 0.0 for c in corners}
    drawn = uncertainty.draws(model, draws, seed) if uncertainty is not None else []
    if drawn:
        centre = through(model, wheels)
        model_var = {c: _zeros(n) for c in corners}
        for car in drawn:
            other = through(car, wheels)
            for c in corners:
                accumulate(model_var, c, difference(other[c], centre[c]))
                release(centre[c], other[c])
            del other  # one draw's roads at a time
        del centre
        for c in corners:
            _divide(model_var[c], len(drawn))
            mean = moving_mean(model_var[c], round(SMOOTH_MODEL_S * fs))
            model_var[c] = mean if long else offloaded(mean, SERIES_MAPPED_FROM)
            del mean
    rng = np.random.default_rng(seed + 1)
    noise_var = {c: _zeros(n) for c in corners}
    for _ in range(NOISE_DRAWS):
        noise = {}
        for c in corners:  # drawn in the corners' order, each let go once conditioned
            drawn_noise = _drawn(rng, levels[c], n)
            used = windows.condition_measurement(conditioning, drawn_noise, True,
                                                 SERIES_MAPPED_FROM)[0]  # fmt: skip
            noise[c] = used if long else offloaded(used, SERIES_MAPPED_FROM)
            del drawn_noise, used
        out = through(model, noise)
        del noise
        for c in corners:
            accumulate(noise_var, c, out[c])
        del out  # one draw's records at a time
    std, parts = {}, {}
    for k, c in enumerate(corners):
        band = bands[c]
        noise_c = noise_var.pop(c)
        _divide(noise_c, NOISE_DRAWS)
        noise_c = moving_mean(noise_c, round(SMOOTH_STATIONARY_S * fs))
        low_c = moving_mean(
            conditioning_variance(roads[c], fs, conditioning, lambda x, c=c: in_band(c, x),
                                  seed + 2 + k),
            round(SMOOTH_STATIONARY_S * fs),
        )  # fmt: skip
        release(roads[c])
        std[c] = _root_of_sum(model_var[c], noise_c, low_c, n)
        parts[c] = {
            "trusted_band_hz": None if band is None else [float(v) for v in band],
            "noise_rms_m_s2": levels[c],
            "model_median_m": _root_median(model_var[c]) if drawn else 0.0,
            "noise_median_m": _root_median(noise_c),
            "low_band_median_m": _root_median(low_c),
            "model_draws": len(drawn),
        }
        del noise_c, low_c
    return std, parts


def _divide(x: np.ndarray, divisor: float) -> None:
    """``x /= divisor``, a block at a time."""
    for a, b in spans(x.size, BLOCK_ROWS):
        x[a:b] /= divisor
        release(x)


def _drawn(rng: np.random.Generator, level: float, n: int) -> np.ndarray:
    """``level * rng.standard_normal(n)``, drawn a block at a time (the same numbers) onto
    a working array where long."""
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = level * rng.standard_normal(b - a)
        release(out)
    return np.asarray(out)


def _root_of_sum(model_var: Any, noise_var: np.ndarray, low_var: np.ndarray, n: int) -> np.ndarray:
    """``sqrt(model_var + noise_var + low_var)`` a block at a time (``model_var`` a
    series, or 0.0 without an uncertainty)."""
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    scalar = np.ndim(model_var) == 0
    for a, b in spans(n, BLOCK_ROWS):
        model = model_var if scalar else model_var[a:b]
        out[a:b] = np.sqrt(model + noise_var[a:b] + low_var[a:b])
        release(out, noise_var, low_var, *(() if scalar else (model_var,)))
    return np.asarray(out)


def _root_median(variance: np.ndarray) -> float:
    """``np.median(np.sqrt(variance))``: the root of the variance's median where its
    length is odd (the root is monotonic: the same number); for an even length the
    mean of the roots of its two middle values, as numpy's median takes them."""
    from equiroad.analysis.order_statistics import SELECTED_WHOLE_BELOW, kth_smallest

    n = variance.size
    if n < SELECTED_WHOLE_BELOW:
        return float(np.median(np.sqrt(variance)))
    if n % 2:
        return float(np.sqrt(kth_smallest(variance, n // 2)))
    low, high = (kth_smallest(variance, k) for k in (n // 2 - 1, n // 2))
    return float(np.mean([np.sqrt(low), np.sqrt(high)]))


def _zeros(n: int) -> np.ndarray:
    """A record of zeros, a working array for a long record."""
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = 0.0
        release(out)
    return out
