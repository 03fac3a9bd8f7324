"""Simulating the half and full cars (:mod:`equiroad.models.vehicle`): every response to
the corners' roads, exactly for roads linear between samples (first-order hold), as
:func:`equiroad.models.simulate.simulate` does for the quarter car."""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "LeadIn",
    "outputs_in_blocks",
    "propagate_outputs",
    "simulate_vehicle",
    "simulate_vehicle_in_blocks",
]

#: Samples per kernel call: the outputs of a block at a time, no state history.
_BLOCK = 2**16


def simulate_vehicle(
    excitations: Mapping[str, Any],
    fs: float,
    model: Any,
    rates: Mapping[str, Any] | None = None,
    responses: Sequence[str] | None = None,
    lead_in: LeadIn | None = None,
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
    responses : sequence of str, optional
        The responses wanted (:meth:`~equiroad.models.vehicle.FullCar.response_names`);
        all by default. Each is its own output row, so a few are the same numbers as all,
        in a fraction of the memory.
    lead_in : LeadIn, optional
        Samples driven before the excitations, from rest, the excitations shifted by
        its offsets; their responses are not returned: the numbers of the lead-in and
        the shifted excitations joined, without a copy of either.

    Returns
    -------
    dict
        Response name -> its history (SI units); a long record's mapped from working
        files (:func:`~equiroad.working_arrays.table_for`), resident only while used.

    Raises
    ------
    InputError
        For a missing or unknown corner or response, or roads of different lengths.
    """
    from equiroad import working_arrays
    from equiroad.models.discretize import foh

    roads: Any = model.corner_columns(excitations, fs, "road", "excitations")
    speeds: Any = None if rates is None else model.corner_columns(rates, fs, "rate", "rates")
    read = (roads, speeds)  # what the blocks read: their pages given back as they go
    skip = 0
    if lead_in is not None:  # read through, never joined into new columns
        corners = model.corner_names
        skip = next(iter(lead_in.roads.values())).size
        for j, corner in enumerate(corners):  # the checked columns are a copy already
            for a, b in working_arrays.spans(roads.shape[0]):
                roads[a:b, j] -= lead_in.offsets[corner]
                working_arrays.release(roads)
        roads = _Joined([lead_in.roads[c] for c in corners], roads)
        if speeds is not None:
            speeds = _Joined([(lead_in.rates or {})[c] for c in corners], speeds)
    names = list(model.response_names())
    wanted = names if responses is None else list(dict.fromkeys(responses))
    unknown = [name for name in wanted if name not in names]
    if unknown:
        raise InputError(f"no response {unknown[0]!r} of this car (responses: "
                         f"{', '.join(names)})", "responses")  # fmt: skip
    rows = [names.index(name) for name in wanted]
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    n = roads.shape[0]
    table = working_arrays.table_for(n - skip, len(wanted))
    out = {name: np.asarray(table[:, k]) for k, name in enumerate(wanted)}  # (not memmaps)
    inputs = _road_inputs(roads, speeds, 1.0 / fs)
    for start, y in outputs_in_blocks(phi, gam0, gam1, c[rows], d[rows], inputs, n,
                                      np.zeros(a.shape[0])):  # fmt: skip
        kept = max(skip - start, 0)
        if kept < y.shape[0]:
            table[start + kept - skip : start + y.shape[0] - skip] = y[kept:]
            working_arrays.release(table, *read)
    return out


@dataclass(frozen=True)
class LeadIn:
    """What :func:`simulate_vehicle` drives before the excitations: corner -> its
    samples (m), their rates (m/s; where the excitations' are given) and the offset (m)
    taken from its excitation (so that the two join).

    Parameters
    ----------
    roads : mapping
        Corner -> the lead-in's samples, from rest.
    rates : mapping or None
        Corner -> their rates.
    offsets : mapping
        Corner -> what is subtracted from its excitation.
    """

    roads: Mapping[str, np.ndarray]
    rates: Mapping[str, np.ndarray] | None
    offsets: Mapping[str, float]


class _Joined:
    """Rows ``[a, b)`` of per-corner lead-in samples followed by a table of the corners'
    columns, as the joined table's would be, without making it (what
    :func:`_road_inputs` reads)."""

    def __init__(self, lead: Sequence[np.ndarray], table: np.ndarray) -> None:
        self.lead, self.table = np.column_stack(lead), table
        self.shape = (self.lead.shape[0] + table.shape[0], table.shape[1])

    def __getitem__(self, rows: slice) -> np.ndarray:
        a, b, _ = rows.indices(self.shape[0])
        m = self.lead.shape[0]
        parts = [self.lead[min(a, m) : min(b, m)], self.table[max(a - m, 0) : max(b - m, 0)]]
        return np.concatenate(parts) if parts[0].size else np.asarray(parts[1])


def _road_inputs(roads: np.ndarray, speeds: np.ndarray | None, dt: float):
    """``inputs(first, stop)``: the rows ``[h, h']`` of the roads (N, corners), h' given
    or by ``np.gradient``'s central differences (edge order 2), a block at a time with a
    sample either side: the whole record's numbers."""
    n = roads.shape[0]

    def inputs(first: int, stop: int) -> np.ndarray:
        if speeds is not None:
            return np.hstack([roads[first:stop], speeds[first:stop]])
        # a sample either side (three at least): the window's own edges are not used
        lo, hi = max(0, min(first - 1, n - 3)), min(n, max(stop + 1, 3))
        h = np.asarray(roads[lo:hi], dtype=float)
        rate = np.gradient(h, dt, axis=0, edge_order=2)
        part = slice(first - lo, first - lo + (stop - first))
        return np.hstack([h[part], rate[part]])

    return inputs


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
    n = u.shape[0]
    out = np.empty((n, c.shape[0]))
    for start, y in outputs_in_blocks(phi, gam0, gam1, c, d, lambda a, b: u[a:b], n, state):
        out[start : start + y.shape[0]] = y
    return out


def outputs_in_blocks(phi, gam0, gam1, c, d, inputs, n: int, state: np.ndarray,
                      block: int = _BLOCK) -> Iterator[tuple[int, np.ndarray]]:  # fmt: skip
    """:func:`propagate_outputs` a block at a time: ``(first sample, outputs)``, the
    inputs read as they are needed (a long record's from working files).

    Parameters
    ----------
    phi, gam0, gam1, c, d : ndarray
        As for :func:`propagate_outputs`.
    inputs : callable
        ``inputs(a, b)``: rows ``[a, b)`` of the inputs (b - a, inputs).
    n : int
        The samples.
    state : ndarray
        The state at the first sample (updated as the blocks go).
    block : int
        Samples per block.
    """
    from equiroad.models.kernels import propagate_foh_outputs

    hold = gam1.shape[0] > 0
    for start in range(0, n, block):
        stop = min(n, start + block)
        rows = inputs(start, min(n, stop + 1) if hold else stop)
        out = np.empty((stop - start, c.shape[0]))
        propagate_foh_outputs(phi, gam0, gam1, c, d, np.ascontiguousarray(rows), state, out)
        yield start, out


def simulate_vehicle_in_blocks(
    roads: np.ndarray, fs: float, model: Any, block: int = _BLOCK
) -> Iterator[tuple[int, np.ndarray]]:
    """:func:`simulate_vehicle`'s responses a block at a time, for a record too long to
    hold them: ``(first sample, responses)``, the responses as columns in
    :meth:`~equiroad.models.vehicle.FullCar.response_names` order, the same numbers
    (h' by the same central differences, a block at a time with one sample either side).

    Parameters
    ----------
    roads : ndarray, shape (N, corners)
        The corners' roads (m) in :attr:`corner_names` order (a mapped table is read a
        block at a time).
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The vehicle.
    block : int
        Samples per block.
    """
    from equiroad.models.discretize import foh

    n, dt = roads.shape[0], 1.0 / fs
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, dt)
    inputs = _road_inputs(roads, None, dt)
    yield from outputs_in_blocks(phi, gam0, gam1, c, d, inputs, n, np.zeros(a.shape[0]), block)
