"""Models against a measured frequency response: the passive quarter car, a model from
data and any model given, side by side (``equiroad compare --frf``).

Each response's H1 from the known excitation is taken as the model from data takes it
(:func:`~equiroad.analysis.spectra.prewhitened_frf`) and judged in its coherent band
(:func:`~equiroad.methods.identification.passive.fit_band`), where each model's response is
compared with it: the coherence-weighted relative error, RMS over the band's bins
(weights gamma^2 / (1 - gamma^2), as the fits weigh them), and the largest error in dB.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["compare_frfs", "model_responses"]


def model_responses(model: Any) -> tuple[str, ...]:
    """The responses a model gives: a model from data's own, a quarter car's every one.

    Parameters
    ----------
    model : QuarterCar or StateSpaceModel
    """
    from equiroad.models.quarter_car import RESPONSE_NAMES

    return tuple(getattr(model, "responses", RESPONSE_NAMES))


def compare_frfs(
    measured: Mapping[str, np.ndarray],
    fs: float,
    excitation: np.ndarray,
    models: Mapping[str, Any],
    band_hz: tuple[float, float] | None = None,
) -> dict[str, dict[str, Any]]:
    """Each response's measured frequency response and every model's beside it.

    Parameters
    ----------
    measured : mapping
        Response -> its history (SI), on the excitation's samples.
    fs : float
        Sample rate (Hz).
    excitation : ndarray
        The known excitation (m).
    models : mapping
        Label -> a linear model (QuarterCar or StateSpaceModel).
    band_hz : (float, float), optional
        The band judged (Hz); by default each response's coherent band.

    Returns
    -------
    dict
        Response -> ``band_hz``, ``frequency_hz``, ``measured`` (complex H1 in the band),
        ``coherence``, ``curves`` (label -> complex response) and ``figures`` (label ->
        ``relative_error_pct`` and ``max_error_db``; a model that does not map the
        response is absent).
    """
    from equiroad.analysis.spectra import prewhitened_frf
    from equiroad.methods.identification import passive

    signals, _ = passive.conditioned_inputs(measured)
    h = np.asarray(excitation, dtype=float)
    passive.checked_record({**signals, "excitation": h}, fs)
    h = h - float(np.mean(h))
    band_hz = passive.check_band(band_hz, fs)
    out: dict[str, dict[str, Any]] = {}
    for name, y in signals.items():
        f, h1, gamma = prewhitened_frf(h, y, fs, None)
        band = passive.fit_band(f, gamma, fs, name, band_hz, "the excitation")
        inside = (f >= band[0]) & (f <= band[1])
        f, h1, gamma = f[inside], h1[inside], gamma[inside]
        g = np.clip(gamma, 0.0, 0.999)
        weight = g / (1.0 - g)
        curves, figures = {}, {}
        for label, model in models.items():
            if name not in model_responses(model):
                continue
            response = np.asarray(model.frequency_response(f)[name])
            gap = np.abs(response / h1 - 1.0)
            curves[label] = response
            figures[label] = {
                "relative_error_pct": 100.0 * float(np.sqrt(np.sum(weight * gap**2) /
                                                           np.sum(weight))),
                "max_error_db": float(np.max(np.abs(20 * np.log10(np.abs(response / h1))))),
            }  # fmt: skip
        out[name] = {"band_hz": [float(band[0]), float(band[1])], "frequency_hz": f,
                     "measured": h1, "coherence": gamma, "curves": curves,
                     "figures": figures}  # fmt: skip
    return out
