"""Virtual RPC on the channels of one record at once: the wheels of ``--all`` step
together in one compiled kernel, one lane per channel with its own model and gains.

A linear model's loop is linear in its state and in each sample's input (the
measurement, its slope to the next sample, the first guess and its rate), so the
``n_sub`` internal steps of one sample are one affine map, the same at every sample.
The default kernel (:func:`~equiroad.methods.vrpc.kernels.vrpc_lanes_mapped`) applies that map
once per sample, read off the stepping kernel on a basis (:func:`sample_maps`); the
stepping kernel (:func:`~equiroad.methods.vrpc.kernels.vrpc_lanes`, ``kernel="steps"``) takes
every internal step. Both equal the per-channel loop (:func:`equiroad.methods.vrpc.loop.
virtual_rpc`, the reference they are tested against) to rounding. Measured,
``benchmarks/bench_lanes.py``, 10 min x 4 channels at dt = 1e-5 s: one by one 5.13 s,
every internal step 2.07 s, the map 0.22 s (23x the reference).
"""

from __future__ import annotations

import threading
from collections.abc import Sequence

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.executors import default_workers
from equiroad.methods.registry import ProgressCallback
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc.common import (
    check_gains,
    check_loop,
    divergence_limit,
    internal_steps_per_sample,
    loop_parameters,
    preliminary_excitation,
)
from equiroad.methods.vrpc.kernels import (
    LANE_C,
    LANE_D,
    LANE_GAINS,
    LANE_GAM,
    LANE_PARAMS,
    LANE_PHI,
    LANE_SCALE,
    MAP_MM,
    MAP_MN,
    MAP_OC,
    MAP_OD,
    MAP_PARAMS,
    VRPC_STATE_SIZE,
    vrpc_lanes,
    vrpc_lanes_mapped,
)
from equiroad.models.discretize import zoh
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "KERNELS",
    "LaneStepper",
    "sample_maps",
    "virtual_rpc_lanes",
]

#: How the lanes step: ``"mapped"`` (default) each sample's internal steps composed into
#: one linear map (:func:`sample_maps`), ``"steps"`` every internal step.
KERNELS = ("mapped", "steps")

#: Internal steps per lane between progress reports (and the size of the blocks the
#: channels are interleaved in: a few hundred kB, whatever the record's length).
_STEPS_PER_BLOCK = 2_500_000


def virtual_rpc_lanes(
    accels: Sequence[np.ndarray],
    fs: float,
    models: Sequence[QuarterCar],
    gains: Sequence[tuple[float, float, float]],
    dt: float,
    loop: str = "explicit",
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
    threads: int | None = None,
    kernel: str = "mapped",
) -> list[Reconstruction]:
    """Virtual RPC on L wheel accelerations of one record, stepped together.

    Parameters
    ----------
    accels : sequence of array_like, each shape (N,)
        Measured wheel accelerations (m/s^2), one per channel, all N samples at ``fs``.
    fs : float
        Sample rate (Hz).
    models : sequence of QuarterCar
        Each channel's linear model.
    gains : sequence of (kp, ki, kd)
        Each channel's PID gains.
    dt : float
        Largest internal step (s), as for :func:`~equiroad.methods.vrpc.loop.virtual_rpc`.
    loop : {"explicit", "implicit"}
        The loop variant.
    highpass_hz : float, optional
        Drift-removal cut-off (Hz) of the preliminary excitation.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` over all the lanes' samples.
    threads : int, optional
        How many groups of lanes run side by side (one per core by default).
    kernel : {"mapped", "steps"}
        ``"mapped"``: each sample's internal steps as one linear map
        (:func:`sample_maps`; the same result to rounding, in a fraction of the time);
        ``"steps"``: every internal step, as the per-channel loop takes them.

    Returns
    -------
    list of Reconstruction
        One per channel, as :func:`~equiroad.methods.vrpc.loop.virtual_rpc` returns it.

    Raises
    ------
    ReconstructionDiverged
        For the first channel whose loop became unstable, as the per-channel loop
        raises it.
    """
    lanes = len(accels)
    if not (lanes == len(models) == len(gains)) or lanes == 0:
        raise InputError(f"{lanes} channels, {len(models)} models and {len(gains)} gain sets")
    prepared = [preliminary_excitation(check_signal(a, fs, "measured acceleration"), fs,
                                       highpass_hz) for a in accels]  # fmt: skip
    n = prepared[0][0].size
    if any(p[0].size != n for p in prepared):
        raise InputError("the channels have different lengths", "measured")
    checked = [check_gains(*g) for g in gains]
    implicit = check_loop(loop) == "implicit"
    n_sub = internal_steps_per_sample(fs, dt)
    step = 1.0 / (fs * n_sub)
    params = _lane_params(models, checked, step, fs, implicit)
    if kernel not in KERNELS:
        raise InputError(f"unknown kernel {kernel!r}; use one of: {', '.join(KERNELS)}", "kernel")
    maps = sample_maps(params, 1.0 / fs, n_sub, implicit) if kernel == "mapped" else None
    limits = np.array([divergence_limit(p[0]) for p in prepared])
    out_h = [np.empty(n) for _ in range(lanes)]
    out_a = [np.empty(n) for _ in range(lanes)]
    diverged = np.full(lanes, -1, dtype=np.int64)
    groups = np.array_split(np.arange(lanes), min(lanes, threads or default_workers()))
    done = np.zeros(len(groups), dtype=np.int64)
    block = max(1, _STEPS_PER_BLOCK // (n_sub if maps is None else 100))

    def run_group(index: int, lanes_of: np.ndarray) -> None:
        """One core's lanes, block by block (the kernel releases the GIL)."""
        group = [prepared[g] for g in lanes_of]
        state = np.zeros((lanes_of.size, VRPC_STATE_SIZE))
        stuck = np.full(lanes_of.size, -1, dtype=np.int64)
        mine = np.ascontiguousarray((params if maps is None else maps)[lanes_of])
        for start in range(0, n, block):
            stop = min(n, start + block)
            a_blk, z_blk, v_blk = (np.stack([p[i][start:stop] for p in group], axis=1)
                                   for i in range(3))  # fmt: skip
            after = np.array([p[0][stop] if stop < n else 0.0 for p in group])
            h_blk = np.empty_like(a_blk)
            s_blk = np.empty_like(a_blk)
            if maps is None:
                vrpc_lanes(mine, a_blk, z_blk, v_blk, after, stop == n, 1.0 / fs, n_sub, implicit,
                           state, h_blk, s_blk, limits[lanes_of], stuck, start)  # fmt: skip
            else:
                vrpc_lanes_mapped(mine, a_blk, z_blk, v_blk, after, stop == n, 1.0 / fs, state,
                                  h_blk, s_blk, limits[lanes_of], stuck, start)  # fmt: skip
            for column, g in enumerate(lanes_of):
                out_h[g][start:stop] = h_blk[:, column]
                out_a[g][start:stop] = s_blk[:, column]
            done[index] = stop
            if (stuck >= 0).any() or (diverged >= 0).any():
                diverged[lanes_of] = stuck
                return  # this lane's error is raised; the others need not go on

    workers = [threading.Thread(target=run_group, args=(i, g), daemon=True)
               for i, g in enumerate(groups)]  # fmt: skip
    for worker in workers:
        worker.start()
    for worker in workers:
        while worker.is_alive():
            worker.join(timeout=0.2)
            if progress is not None:
                progress(int(sum(done[i] * groups[i].size for i in range(len(groups)))),
                         n * lanes)  # fmt: skip
    _raise_diverged(diverged, checked, models, implicit, fs, step)
    time = np.arange(n) / fs  # one array for every lane (an hour at 1 kHz is 29 MB)
    return [
        Reconstruction(
            time=time,
            excitation=out_h[g],
            accel_simulated=out_a[g],
            accel_measured=prepared[g][0],
            preliminary_excitation=prepared[g][1],
            method="vrpc",
            parameters=_parameters(checked[g], step, n_sub, loop, highpass_hz, lanes, kernel),
            model=models[g],
        )
        for g in range(lanes)
    ]


def sample_maps(params: np.ndarray, sample_dt: float, n_sub: int, implicit: bool) -> np.ndarray:
    """Each lane's loop over one sample as a linear map (rows of
    :func:`~equiroad.methods.vrpc.kernels.vrpc_lanes_mapped`).

    The map is read off the stepping kernel itself (:func:`~equiroad.methods.vrpc.kernels.
    vrpc_lanes`), one sample from each of the eleven unit vectors of (state, input): the
    loop of a linear model is linear, so these columns are the map, to rounding.

    Parameters
    ----------
    params : ndarray, shape (L, LANE_PARAMS)
        The lanes' rows for :func:`~equiroad.methods.vrpc.kernels.vrpc_lanes`.
    sample_dt : float
        Sample interval (s).
    n_sub : int
        Internal steps per sample.
    implicit : bool
        The implicit loop.

    Returns
    -------
    ndarray, shape (L, MAP_PARAMS)
    """
    n_state, n_in = VRPC_STATE_SIZE, 4
    basis = n_state + n_in
    maps = np.empty((params.shape[0], MAP_PARAMS))
    for g in range(params.shape[0]):
        rows = np.repeat(params[g : g + 1], basis, axis=0)
        state = np.zeros((basis, n_state))
        state[:n_state, :n_state] = np.eye(n_state)
        accel, z_pre, v_pre, after = (np.zeros((1, basis)) for _ in range(4))
        # the inputs (a, a', z, z') one at a time: a' through the next sample's value
        accel[0, n_state] = after[0, n_state] = 1.0
        after[0, n_state + 1] = sample_dt
        z_pre[0, n_state + 2] = 1.0
        v_pre[0, n_state + 3] = 1.0
        h, a = np.empty((1, basis)), np.empty((1, basis))
        vrpc_lanes(rows, accel, z_pre, v_pre, after[0], False, sample_dt, n_sub, implicit,
                   state, h, a, np.full(basis, np.inf), np.full(basis, -1, dtype=np.int64),
                   0)  # fmt: skip
        maps[g, MAP_MM:MAP_MN] = state[:n_state].T.ravel()
        maps[g, MAP_MN:MAP_OC] = state[n_state:].T.ravel()
        maps[g, MAP_OC:MAP_OD] = np.concatenate([h[0, :n_state], a[0, :n_state]])
        maps[g, MAP_OD:] = np.concatenate([h[0, n_state:], a[0, n_state:]])
    return maps


def _lane_params(models, gains, step: float, fs: float, implicit: bool) -> np.ndarray:
    """The lanes' rows for :func:`~equiroad.methods.vrpc.kernels.vrpc_lanes` (internal step
    ``step`` s): each model's ZOH matrices and acceleration output, its gains and the
    implicit loop's scale."""
    params = np.empty((len(models), LANE_PARAMS))
    for g, (model, (kp, ki, kd)) in enumerate(zip(models, gains, strict=True)):
        a, b, c, d = model.state_space()
        phi, gam = zoh(a, b, step)
        params[g, LANE_PHI : LANE_PHI + 16] = phi.ravel()
        params[g, LANE_GAM : LANE_GAM + 8] = gam.ravel()
        params[g, LANE_C : LANE_C + 4] = c[0]
        params[g, LANE_D : LANE_D + 2] = d[0]
        params[g, LANE_GAINS : LANE_GAINS + 3] = kp, ki, kd
        params[g, LANE_SCALE] = 1.0 / (1.0 + kd * d[0][1]) if implicit else 1.0
    return params


def _parameters(gains, step, n_sub, loop, highpass_hz, lanes, kernel) -> dict:
    """A lane's ``Reconstruction.parameters``."""
    return loop_parameters(gains, step, n_sub, loop, highpass_hz, lanes=lanes, kernel=kernel)


def _raise_diverged(diverged, gains, models, implicit, fs, step) -> None:
    """ReconstructionDiverged for the first lane that diverged, if any did."""
    from equiroad.methods.vrpc.response import stability_hint

    if (diverged >= 0).any():
        g = int(np.flatnonzero(diverged >= 0)[0])
        kp, ki, kd = gains[g]
        hint = stability_hint(models[g], kd, implicit)
        raise ReconstructionDiverged(kp, ki, kd, diverged[g] / fs, step, hint=hint)


class LaneStepper:
    """The lanes' loop (the mapped kernel) over a record given block by block, its state
    carried: what :func:`virtual_rpc_lanes` computes, for a record read in blocks.

    Parameters
    ----------
    models : sequence of QuarterCar
        Each lane's linear model.
    gains : sequence of (kp, ki, kd)
        Each lane's PID gains.
    fs : float
        Sample rate (Hz).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
        The loop variant.
    limits : sequence of float
        Each lane's divergence limit (m/s^2,
        :func:`~equiroad.methods.vrpc.common.divergence_limit` of its whole measurement).
    """

    def __init__(self, models: Sequence[QuarterCar], gains, fs: float, dt: float,
                 loop: str, limits) -> None:  # fmt: skip
        self.models = list(models)
        self.gains = [check_gains(*g) for g in gains]
        self.implicit = check_loop(loop) == "implicit"
        self.loop = check_loop(loop)
        self.fs = fs
        self.n_sub = internal_steps_per_sample(fs, dt)
        self.step_s = 1.0 / (fs * self.n_sub)
        params = _lane_params(self.models, self.gains, self.step_s, fs, self.implicit)
        self._maps = sample_maps(params, 1.0 / fs, self.n_sub, self.implicit)
        lanes = len(self.models)
        self._state = np.zeros((lanes, VRPC_STATE_SIZE))
        self._stuck = np.full(lanes, -1, dtype=np.int64)
        self._limits = np.asarray(limits, dtype=float)
        self.done = 0

    def parameters(self, lane: int) -> dict:
        """A lane's ``Reconstruction.parameters``.

        Parameters
        ----------
        lane : int
            The lane.
        """
        return _parameters(self.gains[lane], self.step_s, self.n_sub, self.loop, None,
                           len(self.models), "mapped")  # fmt: skip

    def step(self, accel, z_pre, v_pre, after, ends: bool) -> tuple[np.ndarray, np.ndarray]:
        """The excitation and the in-loop acceleration of the block's samples, (M, L)
        each.

        Parameters
        ----------
        accel : ndarray, shape (M, L)
            The block's measurement (m/s^2).
        z_pre, v_pre : ndarray, shape (M, L)
            The first guess (m) and its rate (m/s).
        after : ndarray, shape (L,)
            The measurement at the next sample (unused when the block ends the record).
        ends : bool
            The block ends the record.

        Raises
        ------
        ReconstructionDiverged
            When a lane's loop became unstable.
        """
        h, sim = np.empty_like(accel), np.empty_like(accel)
        vrpc_lanes_mapped(self._maps, np.ascontiguousarray(accel), np.ascontiguousarray(z_pre),
                          np.ascontiguousarray(v_pre), np.asarray(after, dtype=float), ends,
                          1.0 / self.fs, self._state, h, sim, self._limits, self._stuck,
                          self.done)  # fmt: skip
        self.done += accel.shape[0]
        _raise_diverged(self._stuck, self.gains, self.models, self.implicit, self.fs, self.step_s)
        return h, sim
