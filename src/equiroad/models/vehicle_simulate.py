"""Simulating the half and full cars (:mod:`equiroad.models.vehicle`): every response to
the corners' roads, exactly for roads linear between samples (first-order hold), as
:func:`equiroad.models.simulate.simulate` does for the quarter car."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["propagate_outputs", "simulate_vehicle"]

#: Samples per kernel call: the outputs of a block at a time, no state history.
_BLOCK = 2**16


def simulate_vehicle(
    excitations: Mapping[str, Any],
    fs: float,
    model: Any,
    rates: Mapping[str, Any] | None = None,
) -> dict[str, np.ndarray]:
    """Every response of a half or full car driven by its corners' roads, from rest.

    Parameters
    ----------
    excitations : mapping
        Corner name (``FL``... or ``F``, ``R``) -> its road h (m), sampled at ``fs``,
        all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The vehicle.
    rates : mapping, optional
        Corner -> h' (m/s); by central differences of h when None (as ``simulate``).

    Returns
    -------
    dict
        Response name (:meth:`~equiroad.models.vehicle.FullCar.response_names`) -> its
        history (SI units).

    Raises
    ------
    InputError
        For a missing or unknown corner, or roads of different lengths.
    """
    from equiroad.models.discretize import foh

    roads = model.corner_columns(excitations, fs, "road", "excitations")
    if rates is None:
        speeds = np.gradient(roads, 1.0 / fs, axis=0, edge_order=2)
    else:
        speeds = model.corner_columns(rates, fs, "rate", "rates")
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    out = propagate_outputs(phi, gam0, gam1, c, d, np.hstack([roads, speeds]),
                            np.zeros(a.shape[0]))  # fmt: skip
    return {name: np.ascontiguousarray(out[:, k]) for k, name in enumerate(model.response_names())}


def propagate_outputs(phi, gam0, gam1, c, d, u: np.ndarray, state: np.ndarray) -> np.ndarray:
    """The outputs (N, outputs) of :func:`~equiroad.models.kernels.propagate_foh_outputs`
    over a whole record of inputs ``u`` (N, inputs), a block at a time from ``state``
    (updated): the one loop over blocks the whole car's simulation, inverse and Virtual
    RPC share.

    Parameters
    ----------
    phi, gam0, gam1, c, d : ndarray
        As for the kernel (an empty ``gam1``: a plain map over a sample).
    u : ndarray, shape (N, inputs)
        The inputs.
    state : ndarray
        The state at the first sample.
    """
    from equiroad.models.kernels import propagate_foh_outputs

    n = u.shape[0]
    out = np.empty((n, c.shape[0]))
    hold = gam1.shape[0] > 0
    for start in range(0, n, _BLOCK):
        stop = min(n, start + _BLOCK)
        rows = u[start : min(n, stop + 1)] if hold else u[start:stop]
        propagate_foh_outputs(phi, gam0, gam1, c, d, np.ascontiguousarray(rows), state,
                              out[start:stop])  # fmt: skip
    return out
