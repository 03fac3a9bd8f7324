"""The estimate's band with the model's uncertainty in it, not the noise's alone.

A model identified from data knows some parameters to their covariance and assumes the
others (:class:`~equiroad.models.uncertainty.ModelUncertainty`). Its part of the band is
found by draws: the measurement is reconstructed through each drawn model with the
causal inverse (0.1 s a pass for an hour at 1 kHz, so draws are cheap) and conditioned as
the estimate was; the model part's variance at each sample is the mean square of the
draws' differences from the reconstruction through the identified model itself (so a
prior's offset from the middle of its range counts as well as its spread). The noise part
is the measurement's noise (given or estimated from its spectral floor) propagated through
the same inverse, conditioning and band by draws of white noise (for every method: the
Kalman smoother's own posterior spans every frequency, not the trusted band). Both parts
are added in variance: ``excitation_std``.

A third part is the conditioning's own: its trend removal and low band take from the
road what lies near and below the low band, which no estimate can see; its variance is
found by draws of roads of the estimate's own spectrum (``low_band_median_m``).

The model part is taken through the causal inverse whatever the method: every estimator
inverts the same model, and the model's error moves their roads alike (it is the road seen
through G_true / G_model).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from equiroad.methods.result import Reconstruction
from equiroad.working_arrays import BLOCK_ROWS, SERIES_MAPPED_FROM, release, spans, table_for

__all__ = [
    "MODEL_DRAWS",
    "NOISE_DRAWS",
    "SMOOTH_MODEL_S",
    "SMOOTH_STATIONARY_S",
    "conditioning_variance",
    "moving_mean",
    "with_model_band",
]

#: Models drawn for the model part.
MODEL_DRAWS = 24
#: White-noise records drawn for the noise part (where the estimator gives none).
NOISE_DRAWS = 6
#: Windows (s) over which the draws' variances are averaged: the model's part, and the
#: stationary parts (the noise's, the low band's).
SMOOTH_MODEL_S = 1.0
SMOOTH_STATIONARY_S = 4.0


def moving_mean(x: np.ndarray, window: int) -> np.ndarray:
    """``x`` averaged over ``window`` samples (at most its length), edges held.

    Parameters
    ----------
    x : ndarray
        The series.
    window : int
        Samples averaged over.
    """
    from scipy.ndimage import uniform_filter1d

    from equiroad.methods.conditioning import windows

    size = max(1, min(window, x.size))
    if x.size < windows.WINDOWED_FROM_SAMPLES:
        return uniform_filter1d(x, size=size, mode="nearest")
    # a long record a block at a time, each reading half a window beyond its ends (the
    # edges' own "nearest" where a block meets them): to rounding of the whole's
    out = table_for(x.size, 1, SERIES_MAPPED_FROM)[:, 0]
    reach = size // 2 + 1
    for a, b in spans(x.size, BLOCK_ROWS):
        first, last = max(0, a - reach), min(x.size, b + reach)
        out[a:b] = uniform_filter1d(np.asarray(x[first:last]), size=size,
                                    mode="nearest")[a - first : b - first]  # fmt: skip
        release(x, out)
    return out


def with_model_band(
    rec: Reconstruction,
    measured: np.ndarray,
    fs: float,
    uncertainty: Any,
    conditioning: Any,
    draws: int = MODEL_DRAWS,
    seed: int = 0,
    target: str = "accel_unsprung",
    *,
    inverse: Callable[..., np.ndarray],
) -> Reconstruction:
    """``rec`` with ``details["excitation_std"]`` holding the model's and the noise's parts.

    Parameters
    ----------
    rec : Reconstruction
        A reconstruction by :func:`equiroad.reconstruct`.
    measured : ndarray
        The measurement it was made from, as given: the wheel acceleration (m/s^2) or
        the response ``target`` names (its first target, where it had several).
    fs : float
        Sample rate (Hz).
    uncertainty : ModelUncertainty
        What is known of the model's parameters.
    conditioning : Conditioning
        The conditioning the estimate had.
    draws : int
        Models drawn.
    seed : int
        Random seed (the band is reproducible).
    target : str
        The response ``measured`` is.
    inverse : callable
        ``inverse(accel, fs, model, conditioning, target)``: the conditioned excitation
        of the causal inverse for one measured response, as the pipeline gives it
        (:func:`equiroad.methods.reconstruct.conditioned_excitation` with
        ``method="inverse"``; passed in by the pipeline that calls this).

    Returns
    -------
    Reconstruction
        ``details``: ``excitation_std`` (m, per sample), ``excitation_std_parts`` (the
        model's and the noise's medians, m), ``model_draws``.
    """
    from equiroad.analysis.metrics import band_filter

    model = rec.model
    accel = np.asarray(measured, dtype=float)
    band = rec.details.get("trusted_band_hz")

    def in_band(x: np.ndarray) -> np.ndarray:
        return band_filter(x, fs, tuple(band)) if band else x

    centre = inverse(accel, fs, model, conditioning, target)
    model_var = np.zeros(accel.size)
    for drawn in uncertainty.draws(model, draws, seed):
        other = inverse(accel, fs, drawn, conditioning, target)
        model_var += in_band(other - centre) ** 2
    model_var /= max(draws, 1)
    # the noise's part by draws through the same inverse and band, whatever the method:
    # an estimator's own posterior (the Kalman smoother's) spans every frequency, the
    # band the trusted band only (it read 15 mm for a body target where the road's
    # in-band error was a tenth of that)
    level = (rec.details.get("trusted_band_noise") or {}).get(target)
    if level is None:
        from equiroad.methods.conditioning.noise import estimate_noise_rms

        level = estimate_noise_rms(accel, fs)
    rng = np.random.default_rng(seed + 1)
    noise_var = np.zeros(accel.size)
    for _ in range(NOISE_DRAWS):
        noise = float(level) * rng.standard_normal(accel.size)
        through = inverse(noise, fs, model, conditioning, target)
        noise_var += in_band(through) ** 2
    noise_var /= NOISE_DRAWS
    noise_from = "the measurement's noise through the inverse"
    low_var = conditioning_variance(rec.excitation, fs, conditioning, in_band, seed + 2)
    # a few draws give each sample's variance to +-30-60 %: averaged over time (the noise
    # and the low band are stationary; the model's part follows the road, so over less)
    model_var = moving_mean(model_var, round(SMOOTH_MODEL_S * fs))
    low_var = moving_mean(low_var, round(SMOOTH_STATIONARY_S * fs))
    noise_var = moving_mean(noise_var, round(SMOOTH_STATIONARY_S * fs))
    std = np.sqrt(model_var + noise_var + low_var)
    details = {
        **rec.details,
        "excitation_std": std,
        "excitation_std_parts": {
            "model_median_m": float(np.median(np.sqrt(model_var))),
            "noise_median_m": float(np.median(np.sqrt(noise_var))),
            "low_band_median_m": float(np.median(np.sqrt(low_var))),
            "noise_from": noise_from,
            "model_draws": int(draws),
            "from_target": target,
        },
    }
    return dataclasses.replace(rec, details=details)


def conditioning_variance(
    estimate: np.ndarray, fs: float, conditioning: Any, in_band: Any, seed: int
) -> np.ndarray:
    """The conditioning's own error in the trusted band: what its trend removal and low
    band do to a road of the estimate's spectrum (continued below the low band along the
    power law of the octave above it), by draws. Near the low band's edge this is the
    largest part: noise-free, 84 % of the in-band error lay below 0.3 Hz.

    Parameters
    ----------
    estimate : ndarray
        The conditioned estimate (m).
    fs : float
        Sample rate (Hz).
    conditioning : Conditioning
        What the estimate had.
    in_band : callable
        The trusted band's filter.
    seed : int
        Random seed.

    Returns
    -------
    ndarray
        The variance (m^2) at each sample.
    """
    from scipy import signal

    from equiroad.methods.conditioning import windows

    n = estimate.size
    if conditioning.is_identity or n < 64:
        return np.zeros(n)
    long = n >= windows.WINDOWED_FROM_SAMPLES
    seg = int(min(n, 16 * fs))
    if long:  # a mapped estimate read a block of segments at a time
        from equiroad.analysis.spectra import welch_in_blocks

        f_w, s_w = welch_in_blocks(estimate, fs, seg, after_block=lambda: release(estimate))
    else:
        f_w, s_w = signal.welch(estimate, fs, nperseg=seg)
    low = float(conditioning.low_band_hz or 0.2)
    fit = (f_w >= 2 * low) & (f_w <= 4 * low) & (s_w > 0)
    if np.count_nonzero(fit) < 3:
        return np.zeros(n)
    slope, offset = np.polyfit(np.log(f_w[fit]), np.log(s_w[fit]), 1)
    slope = min(slope, -1.0)  # a road's spectrum falls with frequency

    def amplitude(freq: np.ndarray) -> np.ndarray:
        psd = np.interp(freq, f_w, s_w)
        below = (freq < 2 * low) & (freq > 0)
        psd[below] = np.exp(offset + slope * np.log(freq[below]))
        psd[freq == 0] = 0.0
        return np.sqrt(psd * fs * n / 2)

    rng = np.random.default_rng(seed)
    if long:
        return _long_conditioning_variance(n, fs, conditioning, in_band, rng, amplitude)
    freq = np.fft.rfftfreq(n, 1 / fs)
    scale = amplitude(freq)
    out = np.zeros(n)
    for _ in range(NOISE_DRAWS):
        # (re + 1j im) / sqrt(2) * amplitude, the same operations in place: a long record's
        # draw was four spectra at once
        coeff = np.empty(freq.size, dtype=complex)
        coeff.real = rng.standard_normal(freq.size)
        coeff.imag = rng.standard_normal(freq.size)
        coeff /= np.sqrt(2)
        coeff *= scale
        road = np.fft.irfft(coeff, n)
        del coeff
        error = conditioning.condition_excitation(road, fs)
        error -= road
        del road
        error = in_band(error)
        out += np.square(error, out=error)
        del error
    return out / NOISE_DRAWS


def _long_conditioning_variance(n, fs, conditioning, in_band, rng, amplitude) -> np.ndarray:
    """:func:`conditioning_variance`'s draws for a long record, on working files: each
    road synthesised from its drawn spectrum out of core (the same random numbers in the
    same order; irfft's road to rounding), conditioned a window at a time, and its
    error's square summed a block at a time."""
    from equiroad.analysis.large_fft import synthesise_out_of_core
    from equiroad.methods.conditioning import windows

    step = 1.0 / (n * (1 / fs))  # rfftfreq's

    def coefficients(a: int, b: int, real: np.ndarray) -> np.ndarray:
        coeff = np.empty(b - a, dtype=complex)
        coeff.real = real
        coeff.imag = rng.standard_normal(b - a)
        coeff /= np.sqrt(2)
        coeff *= amplitude(np.arange(a, b) * step)
        return coeff

    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = 0.0
        release(out)
    for _ in range(NOISE_DRAWS):
        road = synthesise_out_of_core(lambda a, b: rng.standard_normal(b - a), coefficients,
                                      n, SERIES_MAPPED_FROM)  # fmt: skip
        error = windows.condition_excitation_parts(conditioning, road, fs, SERIES_MAPPED_FROM,
                                                   with_part=False)[0]  # fmt: skip
        for a, b in spans(n, BLOCK_ROWS):
            error[a:b] -= road[a:b]
            release(error, road)
        del road
        error = in_band(error)
        for a, b in spans(n, BLOCK_ROWS):
            out[a:b] += np.square(error[a:b])
            release(error, out)
        del error
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] /= NOISE_DRAWS
        release(out)
    return out
