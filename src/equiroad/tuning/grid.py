"""The paper's brute-force gain grid (Section 3), simulated fast and in parallel.

Error of a gain set (the paper's "cumulative error", made precise): the RMS, over the
record after ``settle_s`` seconds, of the estimated minus the true excitation after a
zero-phase Butterworth band-pass (order 4, forwards and backwards) to the 0.5-25 Hz band,
in metres (see :func:`equiroad.analysis.metrics.band_rms`). ``error_pct`` divides it by
the band RMS of the true excitation. A set whose loop diverges is marked unstable (NaN
error, the time it diverged) and the run goes on.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Callable
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.metrics import band_rms
from equiroad.constants import SETTLE_S
from equiroad.methods.vrpc.loop import (
    PAPER_DT,
    Loop,
    check_loop,
    internal_steps_per_sample,
    virtual_rpc_batch,
)
from equiroad.models.quarter_car import QuarterCar
from equiroad.tuning.ranges import PAPER_RANGES, GainRange, parse_ranges
from equiroad.tuning.training import TrainingCase

__all__ = [
    "GridResult",
    "grid_tune",
    "on_border",
    "simulate_block",
]

#: Gain sets per job at most; and samples x sets per job at most (memory of a job).
_MAX_SETS_PER_JOB = 250
_MAX_VALUES_PER_JOB = 25_000_000
#: Seconds at the start of the training record left out of the error (loop start-up).


def on_border(best: dict, kp: np.ndarray, ki: np.ndarray, kd: np.ndarray) -> list[dict]:
    """The best gains that sit on an end of their range: the optimum may lie outside.

    Parameters
    ----------
    best : dict
        ``kp``, ``ki``, ``kd`` of the optimum (None when every set diverged).
    kp, ki, kd : ndarray
        The values searched for each gain; a range of one value has no border.

    Returns
    -------
    list of dict
        ``{"gain", "end" ("low" or "high"), "value"}`` per gain on the border.
    """
    out = []
    for name, values in (("kp", kp), ("ki", ki), ("kd", kd)):
        value = best.get(name)
        low, high = float(np.min(values)), float(np.max(values))
        if value is None or high <= low:
            continue
        tol = 1e-9 * (high - low)
        if abs(value - low) <= tol:
            out.append({"gain": name, "end": "low", "value": low})
        elif abs(value - high) <= tol:
            out.append({"gain": name, "end": "high", "value": high})
    return out


@dataclass(frozen=True)
class GridResult:
    """Errors of every gain combination of a grid.

    Attributes
    ----------
    kp, ki, kd : ndarray
        Grid values of each gain.
    errors : ndarray, shape (len(kp), len(ki), len(kd))
        Band RMS excitation error (m); NaN where the loop diverged.
    diverged_at_s : ndarray, same shape
        Time (s) at which a set diverged; NaN for stable sets.
    reference_rms : float
        Band RMS of the true excitation (m), the base of ``error_pct``.
    loop : str
        Loop variant.
    dt : float
        Internal step (s).
    source : str
        What the training case was.
    wall_s : float
        Wall time (s) of the grid.
    method : str
        ``"grid"`` or ``"analytic"``.
    extra : dict
        Further plain data for the summary.
    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    errors: np.ndarray
    diverged_at_s: np.ndarray
    reference_rms: float
    loop: str
    dt: float
    source: str
    wall_s: float
    method: str = "grid"
    extra: dict = field(default_factory=dict)

    @property
    def unstable(self) -> np.ndarray:
        """Boolean matrix of the diverged combinations."""
        return ~np.isfinite(self.errors)

    def unstable_list(self) -> list[dict]:
        """The diverged combinations with the time they diverged."""
        return [
            {
                "kp": float(self.kp[i]),
                "ki": float(self.ki[j]),
                "kd": float(self.kd[k]),
                "diverged_at_s": float(self.diverged_at_s[i, j, k]),
            }
            for i, j, k in np.argwhere(self.unstable)
        ]

    def best(self) -> dict:
        """The stable combination with the smallest error."""
        if np.all(self.unstable):
            return {
                "kp": None, "ki": None, "kd": None, "error_m": None, "error": None,
                "error_pct": None,
            }  # fmt: skip
        i, j, k = np.unravel_index(np.nanargmin(self.errors), self.errors.shape)
        error = float(self.errors[i, j, k])
        return {
            "kp": float(self.kp[i]),
            "ki": float(self.ki[j]),
            "kd": float(self.kd[k]),
            "error_m": error,
            "error": error,  # the older key, without its unit
            "error_pct": 100 * error / self.reference_rms,
        }

    def summary(self) -> dict:
        """Plain data: ``best``, ``on_border``, ``grid_shape``, ``unstable_count``, ..."""
        best = self.best()
        return {
            "method": self.method,
            "best": best,
            "on_border": on_border(best, self.kp, self.ki, self.kd),
            "grid_shape": list(self.errors.shape),
            "unstable_count": int(np.sum(self.unstable)),
            "unstable": self.unstable_list(),
            "wall_s": self.wall_s,
            "loop": self.loop,
            "dt": self.dt,
            "training": self.source,
            "error_definition": (
                f"RMS of (estimate - truth) band-passed {USEFUL_BAND_HZ[0]:g}-"
                f"{USEFUL_BAND_HZ[1]:g} Hz (Butterworth order 4, zero phase), after "
                f"{SETTLE_S:g} s, in m; error_pct relative to the band RMS of the truth"
            ),
            **self.extra,
        }

    def save(self, directory: str | Path) -> list[Path]:
        """Write ``errors.npz`` and ``errors.csv`` (long format) into ``directory``.

        Parameters
        ----------
        directory : str or Path
            Existing folder.
        """
        from equiroad.io.atomic import atomic_write

        out = Path(directory)
        npz = out / "errors.npz"
        with atomic_write(npz, "wb") as handle:
            np.savez(
                handle,
                kp=self.kp,
                ki=self.ki,
                kd=self.kd,
                errors=self.errors,
                unstable=self.unstable,
                diverged_at_s=self.diverged_at_s,
                reference_rms=self.reference_rms,
                summary=json.dumps(self.summary()),
            )
        csv = out / "errors.csv"
        with atomic_write(csv) as handle:
            handle.write("kp,ki,kd,error_m,error_pct,stable,diverged_at_s\n")
            for i, j, k in np.ndindex(self.errors.shape):
                err = self.errors[i, j, k]
                stable = bool(np.isfinite(err))
                handle.write(
                    f"{self.kp[i]:.12g},{self.ki[j]:.12g},{self.kd[k]:.12g},"
                    f"{err:.9g},{100 * err / self.reference_rms:.9g},{int(stable)},"
                    f"{'' if stable else f'{self.diverged_at_s[i, j, k]:.9g}'}\n"
                )
        return [npz, csv]


def simulate_block(job: dict) -> tuple[np.ndarray, np.ndarray]:
    """Job run by a worker: errors and divergence samples of a block of gain sets.

    Parameters
    ----------
    job : dict
        The block's gains, the case and the settings.
    """
    model = QuarterCar(**job["model"])
    out, diverged_at = virtual_rpc_batch(
        job["accel"], job["fs"], job["gains"], model, dt=job["dt"], loop=job["loop"]
    )
    out -= job["truth"]
    errors = band_rms(out, job["fs"], job["band_hz"], job["settle_s"])
    errors[diverged_at >= 0] = np.nan
    return errors, diverged_at


def grid_tune(
    case: TrainingCase,
    model: QuarterCar | None = None,
    kp_range: GainRange | str = PAPER_RANGES["kp"],
    ki_range: GainRange | str = PAPER_RANGES["ki"],
    kd_range: GainRange | str = PAPER_RANGES["kd"],
    dt: float = PAPER_DT,
    loop: Loop = "explicit",
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> GridResult:
    """Simulate every gain combination of a grid and find the smallest error.

    Parameters
    ----------
    case : TrainingCase
        Known excitation and the acceleration it causes.
    model : QuarterCar, optional
    kp_range, ki_range, kd_range : GainRange or str
        ``low:high:count`` (paper: 1:91:10, 0:100:10, 0:0.2:10).
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
    executor : concurrent.futures.Executor, optional
        Where the jobs run; a local process pool (one process per core) by default.
    progress : callable, optional
        ``progress(gain_sets_done, gain_sets_total)``.

    Returns
    -------
    GridResult
    """
    from equiroad.executors import open_executor

    model = QuarterCar.paper() if model is None else model
    if not isinstance(model, QuarterCar):
        from equiroad.errors import InputError

        raise InputError(
            f"the gain grid runs the linear quarter car, not a {type(model).__name__}: tune "
            f"on its [quarter_car] table alone and check the gains with reconstruct", "model",
        )  # fmt: skip
    check_loop(loop)
    ranges = parse_ranges(kp_range, ki_range, kd_range)
    kp, ki, kd = (r.values() for r in ranges)
    grid = np.stack(np.meshgrid(kp, ki, kd, indexing="ij"), axis=-1).reshape(-1, 3)
    n = case.accel.size
    per_job = max(1, min(_MAX_SETS_PER_JOB, _MAX_VALUES_PER_JOB // n, math.ceil(len(grid) / 2)))
    base = {
        "accel": case.accel,
        "truth": case.excitation,
        "fs": case.fs,
        "model": model.to_dict(),
        "dt": dt,
        "loop": loop,
        "band_hz": USEFUL_BAND_HZ,
        "settle_s": SETTLE_S,
    }
    # compile (or load the cached kernel) here, so forked workers inherit it
    virtual_rpc_batch(case.accel[:16], case.fs, grid[:1], model, dt=dt, loop=loop)
    start = time.perf_counter()
    errors = np.empty(len(grid))
    diverged = np.empty(len(grid), dtype=np.int64)
    with contextlib.nullcontext(executor) if executor is not None else open_executor() as pool:
        futures = {
            pool.submit(simulate_block, base | {"gains": grid[lo : lo + per_job]}): lo
            for lo in range(0, len(grid), per_job)
        }
        done = 0
        for future in as_completed(futures):
            lo = futures[future]
            err, div = future.result()
            errors[lo : lo + err.size] = err
            diverged[lo : lo + err.size] = div
            done += err.size
            if progress is not None:
                progress(done, len(grid))
    wall = time.perf_counter() - start
    shape = (kp.size, ki.size, kd.size)
    diverged_s = np.where(diverged >= 0, diverged / case.fs, np.nan).reshape(shape)
    reference = float(band_rms(case.excitation, case.fs, USEFUL_BAND_HZ, SETTLE_S))
    step = 1.0 / (case.fs * internal_steps_per_sample(case.fs, dt))
    return GridResult(
        kp, ki, kd, errors.reshape(shape), diverged_s, reference, loop, step, case.source, wall
    )
