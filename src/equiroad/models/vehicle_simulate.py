"""Simulating the half and full cars (:mod:`equiroad.models.vehicle`): every response to
the corners' roads, exactly for roads linear between samples (first-order hold), as
:func:`equiroad.models.simulate.simulate` does for the quarter car."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.errors import InputError

__all__ = ["simulate_vehicle"]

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
    from equiroad.models.kernels import propagate_foh_outputs

    corners = model.corner_names
    unknown = [c for c in excitations if c not in corners]
    missing = [c for c in corners if c not in excitations]
    if unknown or missing:
        which = f"unknown corner {unknown[0]!r}" if unknown else f"no road for {missing[0]!r}"
        raise InputError(f"{which}; the corners are {', '.join(corners)}", "excitations")
    roads = [check_signal(excitations[c], fs, f"road {c}") for c in corners]
    if len({h.size for h in roads}) > 1:
        raise InputError("the corners' roads differ in length", "excitations")
    if rates is None:
        speeds = [np.gradient(h, 1.0 / fs, edge_order=2) for h in roads]
    else:
        speeds = [check_signal(rates[c], fs, f"rate {c}") for c in corners]
    u = np.column_stack(roads + speeds)
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    n = u.shape[0]
    out = np.empty((n, c.shape[0]))
    state = np.zeros(a.shape[0])
    for start in range(0, n, _BLOCK):
        stop = min(n, start + _BLOCK)
        propagate_foh_outputs(phi, gam0, gam1, c, d, u[start : min(n, stop + 1)], state,
                              out[start:stop])  # fmt: skip
    return {name: np.ascontiguousarray(out[:, k]) for k, name in enumerate(model.response_names())}
