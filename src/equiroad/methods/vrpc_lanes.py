"""Virtual RPC on the channels of one record at once: the wheels of ``--all`` step
together in one compiled kernel (:func:`equiroad.models.kernels.vrpc_lanes`), one lane
per channel with its own model and gains.

One channel's loop is a chain of dependent operations; lanes are independent chains a
core can overlap (measured, ``benchmarks/bench_lanes.py``: 1.5 times the per-channel
throughput on one core), and each core takes a group of lanes. The result is the
per-channel loop's (:func:`equiroad.methods.vrpc.
virtual_rpc`, the reference it is tested against) to rounding: the lanes contract
multiply-adds, as the tuning grid's kernel does.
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
from equiroad.methods.vrpc_common import (
    check_gains,
    check_loop,
    divergence_limit,
    internal_steps_per_sample,
    preliminary_excitation,
)
from equiroad.models.discretize import zoh
from equiroad.models.kernels import (
    LANE_C,
    LANE_D,
    LANE_GAINS,
    LANE_GAM,
    LANE_PARAMS,
    LANE_PHI,
    LANE_SCALE,
    VRPC_STATE_SIZE,
    vrpc_lanes,
)
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "virtual_rpc_lanes",
]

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
        Largest internal step (s), as for :func:`~equiroad.methods.vrpc.virtual_rpc`.
    loop : {"explicit", "implicit"}
        The loop variant.
    highpass_hz : float, optional
        Drift-removal cut-off (Hz) of the preliminary excitation.
    progress : callable, optional
        ``progress(samples_done, samples_total)`` over all the lanes' samples.
    threads : int, optional
        How many groups of lanes run side by side (one per core by default).

    Returns
    -------
    list of Reconstruction
        One per channel, as :func:`~equiroad.methods.vrpc.virtual_rpc` returns it.

    Raises
    ------
    ReconstructionDiverged
        For the first channel whose loop became unstable, as the per-channel loop
        raises it.
    """
    from equiroad.methods.vrpc import _stability_hint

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
    params = np.empty((lanes, LANE_PARAMS))
    for g, (model, (kp, ki, kd)) in enumerate(zip(models, checked, strict=True)):
        a, b, c, d = model.state_space()
        phi, gam = zoh(a, b, step)
        params[g, LANE_PHI : LANE_PHI + 16] = phi.ravel()
        params[g, LANE_GAM : LANE_GAM + 8] = gam.ravel()
        params[g, LANE_C : LANE_C + 4] = c[0]
        params[g, LANE_D : LANE_D + 2] = d[0]
        params[g, LANE_GAINS : LANE_GAINS + 3] = kp, ki, kd
        params[g, LANE_SCALE] = 1.0 / (1.0 + kd * d[0][1]) if implicit else 1.0
    limits = np.array([divergence_limit(p[0]) for p in prepared])
    out_h = [np.empty(n) for _ in range(lanes)]
    out_a = [np.empty(n) for _ in range(lanes)]
    diverged = np.full(lanes, -1, dtype=np.int64)
    groups = np.array_split(np.arange(lanes), min(lanes, threads or default_workers()))
    done = np.zeros(len(groups), dtype=np.int64)
    block = max(1, _STEPS_PER_BLOCK // n_sub)

    def run_group(index: int, lanes_of: np.ndarray) -> None:
        """One core's lanes, block by block (the kernel releases the GIL)."""
        group = [prepared[g] for g in lanes_of]
        state = np.zeros((lanes_of.size, VRPC_STATE_SIZE))
        stuck = np.full(lanes_of.size, -1, dtype=np.int64)
        mine = np.ascontiguousarray(params[lanes_of])
        for start in range(0, n, block):
            stop = min(n, start + block)
            a_blk, z_blk, v_blk = (np.stack([p[i][start:stop] for p in group], axis=1)
                                   for i in range(3))  # fmt: skip
            after = np.array([p[0][stop] if stop < n else 0.0 for p in group])
            h_blk = np.empty_like(a_blk)
            s_blk = np.empty_like(a_blk)
            vrpc_lanes(mine, a_blk, z_blk, v_blk, after, stop == n, 1.0 / fs, n_sub, implicit,
                       state, h_blk, s_blk, limits[lanes_of], stuck, start)  # fmt: skip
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
    if (diverged >= 0).any():
        g = int(np.flatnonzero(diverged >= 0)[0])
        kp, ki, kd = checked[g]
        hint = _stability_hint(models[g], kd, implicit)
        raise ReconstructionDiverged(kp, ki, kd, diverged[g] / fs, step, hint=hint)
    time = np.arange(n) / fs  # one array for every lane (an hour at 1 kHz is 29 MB)
    return [
        Reconstruction(
            time=time,
            excitation=out_h[g],
            accel_simulated=out_a[g],
            accel_measured=prepared[g][0],
            preliminary_excitation=prepared[g][1],
            method="vrpc",
            parameters={
                "kp": checked[g][0],
                "ki": checked[g][1],
                "kd": checked[g][2],
                "dt": step,
                "steps_per_sample": n_sub,
                "loop": check_loop(loop),
                "highpass_hz": highpass_hz,
                "lanes": lanes,
            },
            model=models[g],
        )
        for g in range(lanes)
    ]
