"""The whole car's spectral inverse from any measured responses, and the matrix
operations it shares with the whole car's RPC (:mod:`equiroad.methods.rpc.vehicle`).

The car's frequency responses G(f) (responses x corners, from its second-order
equations, :meth:`~equiroad.models.vehicle.FullCar.frequency_response`; an acceleration
in the displacement domain, integrated twice from the record's start, as the quarter
car's inverse takes it) are inverted per frequency by weighted, regularised least
squares, each response weighted by the inverse of its measured RMS above the high-pass
(so that m/s^2, metres and newtons count alike)::

    H = (G_w^H G_w + lambda I)^-1 G_w^H Y_w,   lambda = eps tr(G_w^H G_w) / corners

with the quarter car's high-pass weight (here 0.15 Hz by default: no acceleration sees a
road's level) and low-pass (default 100 Hz or fs/4) weights, on the record padded by odd reflection
(as :func:`~equiroad.methods.conditioning.regularisation.apply_response`). It is what the quarter
car's spectral inverse is for several targets: least squares with more responses than
corners, least norm with fewer. G is evaluated at :data:`GRID_POINTS` frequencies and
interpolated linearly between them onto the record's FFT grid; the matrix is applied a
block of frequencies at a time, so memory stays bounded on long records.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    apply_response,
    check_highpass,
    highpass_weight,
    lowpass_weight,
    padded_length,
)

__all__ = [
    "DEFAULT_HIGHPASS_HZ",
    "DEFAULT_REGULARISATION",
    "GRID_POINTS",
    "apply_matrix",
    "displacement_domain",
    "highpassed_rms",
    "interpolated",
    "least_squares_inverse",
    "vehicle_spectral_inverse",
]

#: The least-squares inverse's regularisation eps, relative to G's mean power (its
#: bias is about eps where G is well conditioned).
DEFAULT_REGULARISATION = 1e-4
#: The spectral inverse's high-pass (Hz): 0.3 Hz, the quarter car's, took 1.5 % of an
#: ISO road's in-band RMS (its weight is 0.983 at 0.5 Hz, where that RMS sits).
DEFAULT_HIGHPASS_HZ = 0.15
#: Frequencies G is evaluated at (log-spaced to Nyquist), interpolated between.
GRID_POINTS = 3000
#: FFT bins per block when the matrix is applied.
_BLOCK = 2**15
#: Least multiple coherence of a response for its row to be used (an identified G).
MIN_COHERENCE = 0.5


def _is_acceleration(model: Any, name: str) -> bool:
    return name.startswith("accel") or name in {a.name for a in model.accelerometers}


def displacement_domain(model: Any, names: tuple[str, ...], values: np.ndarray,
                        fs: float) -> np.ndarray:  # fmt: skip
    """The responses with each acceleration integrated twice from the record's start
    (a travel or a force as it is): the domain the whole car's FRF matrices are
    inverted in.

    Parameters
    ----------
    model : HalfCar or FullCar
        The car (its accelerometers' names).
    names : tuple of str
        The responses, one per column.
    values : ndarray, shape (N, responses)
        Their samples (SI).
    fs : float
        Sample rate (Hz).
    """
    out = np.array(values, dtype=float)
    for k, name in enumerate(names):
        if _is_acceleration(model, name):
            out[:, k] = double_integrate(out[:, k], fs)[0]
    return out


def least_squares_inverse(frf: np.ndarray, coherence: np.ndarray | None, scale: np.ndarray,
                          regularisation: float) -> np.ndarray:  # fmt: skip
    """Per frequency (corners x responses): the regularised weighted least-squares
    inverse of ``frf`` (module notes).

    Parameters
    ----------
    frf : ndarray, shape (frequencies, responses, corners)
        The responses per metre of each corner's road.
    coherence : ndarray, shape (frequencies, responses), optional
        An identified FRF's multiple coherence: rows below 0.5 are left out.
    scale : ndarray, shape (responses,)
        Each response's weight is its inverse.
    regularisation : float
        eps (module notes).
    """
    weighted = frf / scale[None, :, None]
    if coherence is not None:
        weighted = np.where((coherence >= MIN_COHERENCE)[:, :, None], weighted, 0.0)
    weighted = np.nan_to_num(weighted)
    gram = np.einsum("fpi,fpj->fij", weighted.conj(), weighted)
    power = np.trace(gram, axis1=1, axis2=2).real / frf.shape[2]
    eye = np.eye(frf.shape[2])
    lam = regularisation * np.maximum(power, 1e-300)
    rhs = weighted.conj().transpose(0, 2, 1) / scale[None, None, :]
    return np.linalg.solve(gram + lam[:, None, None] * eye, rhs)


def highpassed_rms(values: np.ndarray, fs: float, cutoff_hz: float) -> np.ndarray:
    """Each column's RMS above the high-pass (1 where it has none): a channel's weight.
    A mid-drive acceleration integrated twice from rest drifts, and no road of the
    regularised inverse makes that drift.

    Parameters
    ----------
    values : ndarray, shape (N, p)
        The channels.
    fs : float
        Sample rate (Hz).
    cutoff_hz : float
        The high-pass (Hz).
    """

    def above(f: np.ndarray) -> np.ndarray:
        return highpass_weight(f, cutoff_hz)

    rms = np.array([np.sqrt(np.mean(apply_response(col, fs, above, 4.0 / cutoff_hz, "even") ** 2))
                    for col in np.asarray(values, dtype=float).T])  # fmt: skip
    return np.where(rms > 0, rms, 1.0)


def interpolated(grid_hz: np.ndarray, matrix: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """The matrices at any frequencies, linear between ``grid_hz`` (held beyond it).

    Parameters
    ----------
    grid_hz : ndarray
        Ascending frequencies (Hz).
    matrix : ndarray, shape (len(grid_hz), m, p)
        The matrix at each.
    """

    def at(f: np.ndarray) -> np.ndarray:
        k = np.clip(np.searchsorted(grid_hz, f), 1, grid_hz.size - 1)
        w = np.clip((f - grid_hz[k - 1]) / (grid_hz[k] - grid_hz[k - 1]), 0.0, 1.0)
        return matrix[k - 1] * (1 - w)[:, None, None] + matrix[k] * w[:, None, None]

    return at


def apply_matrix(inverse_at: Callable[[np.ndarray], np.ndarray], values: np.ndarray,
                 fs: float, pad_s: float) -> np.ndarray:  # fmt: skip
    """Drives (N, m) from responses (N, p) by a matrix per frequency, non-causally, on a
    record padded by odd reflection, a block of frequencies at a time.

    Parameters
    ----------
    inverse_at : callable
        ``inverse_at(f_hz) -> (len(f), m, p)``.
    values : ndarray, shape (N, p)
        The responses.
    fs : float
        Sample rate (Hz).
    pad_s : float
        Padding (s) each side.
    """
    n = values.shape[0]
    n_fft = padded_length(n, fs, pad_s)
    lead = (n_fft - n) // 2
    buf = np.pad(values, ((lead, n_fft - n - lead), (0, 0)), mode="reflect", reflect_type="odd")
    f = np.fft.rfftfreq(n_fft, 1.0 / fs)
    spectrum = np.fft.rfft(buf, axis=0)
    del buf
    out = None
    for start in range(0, f.size, _BLOCK):
        stop = min(f.size, start + _BLOCK)
        block = np.einsum("fij,fj->fi", inverse_at(f[start:stop]), spectrum[start:stop])
        if out is None:
            out = np.empty((f.size, block.shape[1]), complex)
        out[start:stop] = block
    assert out is not None
    return np.fft.irfft(out, n=n_fft, axis=0)[lead : lead + n]


def vehicle_spectral_inverse(
    measured: Mapping[str, Any],
    fs: float,
    model: Any,
    highpass_hz: float = DEFAULT_HIGHPASS_HZ,
    lowpass_hz: float | None = None,
    regularisation: float = DEFAULT_REGULARISATION,
) -> dict[str, np.ndarray]:
    """Every corner's road from any measured responses of the car (module notes).

    Parameters
    ----------
    measured : mapping
        Response name -> its samples (SI), all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    highpass_hz : float
        The high-pass regularisation (Hz), :data:`DEFAULT_HIGHPASS_HZ` by default.
    lowpass_hz : float, optional
        The low-pass regularisation (Hz); 100 Hz or fs/4 by default.
    regularisation : float
        eps of the least-squares inverse.

    Returns
    -------
    dict
        ``excitation_<corner>`` (m).
    """
    names, y = model.response_columns(measured, fs)
    cutoff = check_highpass(highpass_hz, fs)
    if cutoff is None:
        raise InputError("the spectral inverse needs a high-pass cut-off", "highpass_hz")
    top = check_highpass(min(100.0 if lowpass_hz is None else lowpass_hz, 0.25 * fs), fs,
                         "lowpass_hz") or 0.25 * fs  # fmt: skip
    if not (regularisation > 0):
        raise InputError(f"must be positive, got {regularisation!r}", "regularisation")
    pad = 4.0 / cutoff
    # accelerations in the displacement domain, integrated twice from the record's
    # start, as the quarter car's inverse takes them: their FRF is then flat at low
    # frequency, and a mid-drive record's unknown start is a line the reflection keeps
    accelerations = [_is_acceleration(model, n) for n in names]
    y = displacement_domain(model, names, y, fs)
    scale = highpassed_rms(y, fs, cutoff)
    grid = np.concatenate([[0.0], np.geomspace(min(0.01, 0.1 * cutoff), fs / 2, GRID_POINTS)])
    response = model.frequency_response(grid[1:])
    frf = np.zeros((grid.size, len(names), len(model.corner_names)), complex)
    frf[1:] = np.stack([response[n] for n in names], axis=1)
    jw2 = (2j * np.pi * grid[1:]) ** 2
    for k, is_acceleration in enumerate(accelerations):
        if is_acceleration:
            frf[1:, k] /= jw2[:, None]
    matrix = least_squares_inverse(frf, None, scale, regularisation)
    matrix *= (highpass_weight(grid, cutoff) * lowpass_weight(grid, top))[:, None, None]
    roads = apply_matrix(interpolated(grid, matrix), y, fs, pad)
    return {f"excitation_{c}": np.ascontiguousarray(roads[:, i])
            for i, c in enumerate(model.corner_names)}  # fmt: skip
