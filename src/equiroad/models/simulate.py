"""Forward simulation of the linear quarter car driven by a kinematic excitation."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from equiroad.errors import InputError
from equiroad.models.discretize import foh
from equiroad.models.kernels import propagate_foh
from equiroad.models.nonlinear import NonlinearQuarterCar, nonlinear_simulate
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar

__all__ = [
    "NONLINEAR_STEP_S",
    "Responses",
    "discrete_frequency_response",
    "simulate",
    "simulate_accel_unsprung",
    "simulate_in_blocks",
]

#: Largest internal step of the nonlinear model's forward simulation (s).
NONLINEAR_STEP_S = 1e-5
#: Samples per block of the linear forward simulation.
_BLOCK = 1 << 16


@dataclass(frozen=True)
class Responses:
    """Responses of a quarter car at the excitation's sample times.

    Attributes
    ----------
    time : ndarray
        Sample times (s), starting at 0.
    excitation, excitation_rate : ndarray
        The input h (m) and h' (m/s).
    accel_unsprung, accel_sprung : ndarray
        Wheel and body vertical accelerations (m/s^2).
    suspension_deflection : ndarray
        z_M - z_m (m).
    tyre_force : ndarray
        Dynamic tyre load (N), positive in compression.
    """

    time: np.ndarray
    excitation: np.ndarray
    excitation_rate: np.ndarray
    accel_unsprung: np.ndarray
    accel_sprung: np.ndarray
    suspension_deflection: np.ndarray
    tyre_force: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the stable surface: ``time`` and the four responses."""
        return {"time": self.time, **{name: getattr(self, name) for name in RESPONSE_NAMES}}


def simulate(
    excitation: np.ndarray,
    fs: float,
    model: QuarterCar | NonlinearQuarterCar | None = None,
    excitation_rate: np.ndarray | None = None,
) -> Responses:
    """Simulate the quarter car from rest for a sampled excitation.

    Parameters
    ----------
    excitation : array_like, shape (N,)
        Kinematic excitation h (m) at uniform samples, starting at t = 0.
    fs : float
        Sample rate (Hz).
    model : QuarterCar or NonlinearQuarterCar, optional
        Vehicle model; the paper's Table 1 by default. A nonlinear model is integrated
        (semi-implicit Euler) at an internal step of at most 1e-5 s.
    excitation_rate : array_like, shape (N,), optional
        h' (m/s), which the tyre damper needs. When omitted it is estimated from
        ``excitation`` by second-order central differences (``numpy.gradient``).

    Returns
    -------
    Responses

    Notes
    -----
    h and h' are taken as linear between samples and the model is discretised exactly
    for such inputs (first-order hold), so the result equals the continuous solution
    for that interpolated input; the model starts at rest in static equilibrium.
    """
    model, h, hd = _inputs(excitation, fs, model, excitation_rate)
    time = np.arange(h.size) / fs
    y = _outputs(h, hd, fs, model, [0, 1, 2, 3])
    return Responses(time, h, hd, *(np.ascontiguousarray(y[:, i]) for i in range(4)))


def simulate_accel_unsprung(
    excitation: np.ndarray,
    fs: float,
    model: QuarterCar | NonlinearQuarterCar | None = None,
    excitation_rate: np.ndarray | None = None,
) -> np.ndarray:
    """Only the wheel acceleration (m/s^2) of :func:`simulate`, with less memory.

    What a check of a long reconstruction needs: a third of the memory of the full
    :class:`Responses` for the linear model (no four-column output, no copies).

    Parameters
    ----------
    excitation : ndarray
        Excitation h (m), sampled at ``fs``.
    fs : float
        Sample rate (Hz).
    model : QuarterCar | NonlinearQuarterCar, optional
        The vehicle model.
    excitation_rate : ndarray, optional
        Its rate h' (m/s); by central differences when None.
    """
    model, h, hd = _inputs(excitation, fs, model, excitation_rate)
    return np.ascontiguousarray(_outputs(h, hd, fs, model, [0])[:, 0])


def _inputs(excitation, fs, model, excitation_rate):
    """The model (Table 1 by default), h and h' as float arrays, checked."""
    model = QuarterCar.paper() if model is None else model
    h = np.asarray(excitation, dtype=float)
    if h.ndim != 1 or h.size < 2:
        raise InputError(
            f"must be a 1-D array of at least 2 samples, got shape {h.shape}", "excitation"
        )
    if excitation_rate is None:
        hd = np.gradient(h, 1.0 / fs, edge_order=2) if h.size > 2 else np.gradient(h, 1.0 / fs)
    else:
        hd = np.asarray(excitation_rate, dtype=float)
        if hd.shape != h.shape:
            raise InputError(
                f"must have the shape of excitation {h.shape}, got {hd.shape}", "excitation_rate"
            )
    return model, h, hd


def _outputs(h, hd, fs, model, rows: list[int]) -> np.ndarray:
    """The responses of ``RESPONSE_NAMES[rows]`` as columns, shape (N, len(rows))."""
    if isinstance(model, NonlinearQuarterCar):
        arrays = model.arrays
        assert arrays is not None  # made on construction
        n_sub = max(1, math.ceil(1.0 / (fs * NONLINEAR_STEP_S) - 1e-9))
        out = np.empty((h.size, 4))
        nonlinear_simulate(
            arrays["params"], arrays["spring_x"], arrays["spring_f"], arrays["poly"],
            arrays["damper_v"], arrays["damper_f"], h, hd, 1.0 / fs, n_sub, out, np.zeros(4),
        )  # fmt: skip
        return out[:, rows]
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    mapped = getattr(model, "responses", None)
    if mapped is not None:  # a model from data: its order, and NaN for what it does not map
        from equiroad.models.vehicle_simulate import propagate_outputs

        u = np.ascontiguousarray(np.column_stack([h, hd]))
        out = propagate_outputs(phi, gam0, gam1, np.ascontiguousarray(c[rows]),
                                np.ascontiguousarray(d[rows]), u, np.zeros(a.shape[0]))  # fmt: skip
        for k, i in enumerate(rows):
            if RESPONSE_NAMES[i] not in mapped:
                out[:, k] = np.nan
        return out
    n = h.size
    out = np.empty((n, len(rows)))
    for start, y in _linear_blocks(model, fs, rows, n, lambda a, b: h[a:b], lambda a, b: hd[a:b]):
        out[start : start + y.shape[0]] = y
    return out


def _linear_blocks(model, fs, rows, n, h_of, hd_of):
    """``(first sample, responses)`` of a linear quarter car (``RESPONSE_NAMES[rows]`` as
    columns) a block of :data:`_BLOCK` samples at a time; ``h_of(a, b)`` and
    ``hd_of(a, b)`` give samples ``[a, b)`` of h and h'."""
    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    # contiguous copies: a matmul on the transposed view was 6.8x slower (issue 30)
    c_rows, d_rows = np.ascontiguousarray(c[rows].T), np.ascontiguousarray(d[rows].T)
    # in blocks that overlap by one sample, carrying the state: the same recurrence as
    # one pass, without an (N, 4) state history (an hour at 1 kHz: 115 MB per copy)
    states = np.empty((_BLOCK + 1, 4))
    x0 = np.zeros(4)
    for start in range(0, n, _BLOCK):
        stop = min(n, start + _BLOCK)
        end = min(n, stop + 1)
        u = np.column_stack([h_of(start, end), hd_of(start, end)])
        x = states[: end - start]
        propagate_foh(phi, gam0, gam1, u, x0, x)
        m = stop - start
        yield start, x[:m] @ c_rows + u[:m] @ d_rows
        x0 = x[end - start - 1].copy()


def simulate_in_blocks(
    excitation: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    excitation_rate: np.ndarray | None = None,
) -> Iterator[tuple[int, np.ndarray]]:
    """:func:`simulate`'s responses a block of samples at a time, for a record too long
    to hold them all: ``(first sample, responses)``, the responses as columns in the
    order of :data:`~equiroad.models.quarter_car.RESPONSE_NAMES`, the same numbers as
    :func:`simulate` gives (h' by the same central differences, taken a block at a
    time with one sample either side).

    Parameters
    ----------
    excitation, fs, excitation_rate
        As for :func:`simulate` (a mapped excitation is read a block at a time).
    model : QuarterCar or StateSpaceModel, optional
        A linear quarter car (the paper's by default) or a model from data; any other
        model is simulated whole and given as one block.
    """
    vehicle = QuarterCar.paper() if model is None else model
    h = np.asarray(excitation, dtype=float)
    mapped = getattr(vehicle, "responses", None)
    if ((not isinstance(vehicle, QuarterCar) and mapped is None) or h.ndim != 1
            or h.size <= 2):  # fmt: skip
        vehicle, whole_h, whole_hd = _inputs(excitation, fs, vehicle, excitation_rate)
        yield 0, _outputs(whole_h, whole_hd, fs, vehicle, [0, 1, 2, 3])
        return
    n, dt = h.size, 1.0 / fs
    if excitation_rate is not None:
        hd = np.asarray(excitation_rate, dtype=float)
        if hd.shape != h.shape:
            raise InputError(f"must have the shape of excitation {h.shape}, got {hd.shape}",
                             "excitation_rate")  # fmt: skip

        def hd_of(a: int, b: int) -> np.ndarray:
            return hd[a:b]
    else:

        def hd_of(a: int, b: int) -> np.ndarray:
            # np.gradient's numbers: its central differences inside, its second-order
            # one-sided ones at the record's two ends only
            lo, hi = max(0, a - 1), min(n, b + 1)
            g = np.gradient(h[lo:hi], dt, edge_order=2)
            return g[a - lo : a - lo + (b - a)]

    if mapped is not None:  # a model from data: its order, NaN for what it does not map
        yield from _mapped_blocks(vehicle, fs, n, lambda a, b: h[a:b], hd_of)
        return
    yield from _linear_blocks(vehicle, fs, [0, 1, 2, 3], n, lambda a, b: h[a:b], hd_of)


def _mapped_blocks(model, fs, n, h_of, hd_of):
    """``(first sample, responses)`` of a model from data, every response a column (NaN
    for those it does not map), a block at a time: :func:`_outputs`' numbers."""
    from equiroad.models.vehicle_simulate import outputs_in_blocks

    a, b, c, d = model.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    unmapped = [k for k, name in enumerate(RESPONSE_NAMES) if name not in model.responses]
    for start, y in outputs_in_blocks(phi, gam0, gam1, np.ascontiguousarray(c),
                                      np.ascontiguousarray(d),
                                      lambda lo, hi: np.column_stack([h_of(lo, hi), hd_of(lo, hi)]),
                                      n, np.zeros(a.shape[0])):  # fmt: skip
        y[:, unmapped] = np.nan
        yield start, y


def discrete_frequency_response(
    model: QuarterCar, fs: float, frequency_hz: np.ndarray
) -> dict[str, np.ndarray]:
    """The exact frequency responses of :func:`simulate` at ``fs``, excitation to output.

    :func:`simulate` is a linear time-invariant discrete system away from the record's
    two end samples: h' by central differences, (h'_(k+1) - h'_(k-1)) / (2 dt), and the
    first-order-hold step x_(k+1) = phi x_k + gam0 u_k + gam1 u_(k+1). Its response at
    z = exp(j w dt) is therefore ``C (z I - phi)^-1 (gam0 + z gam1) U + D U`` with
    U = (1, (z - 1/z) / (2 dt)). It tends to :meth:`QuarterCar.frequency_response` as
    f dt -> 0 and differs from it near the Nyquist frequency (by 34 % in magnitude for
    the tyre force at fs / 4 for Table 1's car): what an iteration that corrects a
    simulated response must invert to stay stable there.

    Parameters
    ----------
    model : QuarterCar
        The linear quarter car.
    fs : float
        Sample rate (Hz).
    frequency_hz : array_like
        Frequencies (Hz), up to fs / 2.

    Returns
    -------
    dict
        Every name of :data:`RESPONSE_NAMES`: complex response per metre of excitation.
    """
    a, b, c, d = model.state_space()
    dt = 1.0 / fs
    phi, gam0, gam1 = foh(a, b, dt)
    z = np.exp(2j * np.pi * np.asarray(frequency_hz, dtype=float) * dt)
    u = np.stack([np.ones_like(z), (z - 1.0 / z) / (2 * dt)], axis=-1)  # (F, 2)
    drive = np.einsum("ij,fj->fi", gam0, u) + z[:, None] * np.einsum("ij,fj->fi", gam1, u)
    system = z[:, None, None] * np.eye(a.shape[0]) - phi
    x = np.linalg.solve(system, drive[..., None])[..., 0]
    y = np.einsum("ri,fi->fr", c, x) + np.einsum("rj,fj->fr", d, u)
    return {name: y[:, k] for k, name in enumerate(RESPONSE_NAMES)}
