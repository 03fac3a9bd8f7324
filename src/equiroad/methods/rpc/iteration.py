"""The iteration every RPC drive update shares (the wheel's, other targets', the whole
car's): simulate, judge the error, keep the best drive, stop converged or diverged."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["DIVERGENCE_FACTOR", "IterationRecord", "iterate", "run_details"]

#: An error this many times the best so far, twice in a row, is divergence.
DIVERGENCE_FACTOR = 1.5


def iterate(
    target: np.ndarray,
    drive: np.ndarray,
    simulator: Callable[[np.ndarray], np.ndarray],
    judged: slice | np.ndarray,
    correct: Callable[[np.ndarray, np.ndarray], np.ndarray],
    max_iterations: int,
    tolerance_pct: float,
    remove_line: bool = True,
    exact: bool = False,
    exact_message: str = "exact for the linear model (its causal inverse)",
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Simulate, judge, keep the best, stop.

    The error is ``target - response`` (less its line over the ``judged`` samples with
    ``remove_line``), judged in % of the target's RMS there; ``correct(drive, error)``
    gives the next drive. It stops at ``tolerance_pct``, after the first iteration when
    that drive is ``exact``, or as diverged when the error grows past
    :data:`DIVERGENCE_FACTOR` times the best twice in a row.

    Parameters
    ----------
    target : ndarray
        What the response should be (one column per channel, or a vector).
    drive : ndarray
        The first drive.
    simulator : callable
        ``simulator(drive) -> response``, shaped as ``target``.
    judged : slice or ndarray
        The samples the error is judged on (a slice, or their indices or mask).
    correct : callable
        ``correct(drive, error) -> the next drive``.
    max_iterations : int
        Iterations at most.
    tolerance_pct : float
        The RMS error (% of the target's) that is converged.
    remove_line : bool
        Judge the error less its least-squares line over ``judged``.
    exact : bool
        The first drive is exact: one iteration.
    exact_message : str
        What an exact run says first.

    Returns
    -------
    drive, response : ndarray
        The best drive and its response.
    details : dict
        As :func:`run_details` gives them.
    """
    target_rms = _rms(target[judged])
    record = IterationRecord(drive, tolerance_pct, exact)
    response = target
    for iteration in range(1, max_iterations + 1):
        response = simulator(drive)
        error = target - response
        if remove_line:
            error = _without_line(error, judged)
        rms_pct = 100 * _rms(error[judged]) / max(target_rms, 1e-300)
        corr = _correlation(target[judged], response[judged])
        if record.stops(iteration, rms_pct, corr, drive, response):
            break
        if iteration < max_iterations:
            drive = correct(drive, error)
    return record.result(response, exact_message)


class IterationRecord:
    """What :func:`iterate` keeps of its iterations: the history, the best drive and
    its response, and the rule that stops it (converged at the tolerance or after an
    exact first drive; diverged when the error is not finite, or grows past
    :data:`DIVERGENCE_FACTOR` times the best twice in a row). A run over working arrays
    keeps its iterations in one too.

    Parameters
    ----------
    drive : object
        The first drive (kept as the best when no iteration is judged).
    tolerance_pct : float
        The RMS error (% of the target's) that is converged.
    exact : bool
        The first drive is exact: one iteration.
    """

    def __init__(self, drive: Any, tolerance_pct: float, exact: bool = False) -> None:
        self.tolerance_pct, self.exact = tolerance_pct, exact
        self.history: list[dict] = []
        self.converged = self.diverged = False
        self.best: tuple[float, Any, Any, int] = (math.inf, drive, None, 0)
        self._growing = 0

    def stops(self, iteration: int, rms_pct: float, corr: float, drive: Any,
              response: Any) -> bool:  # fmt: skip
        """Record an iteration's figures; whether the iteration stops here.

        Parameters
        ----------
        iteration : int
            Its number, from 1.
        rms_pct : float
            Its RMS error (% of the target's).
        corr : float
            The correlation of target and response.
        drive, response : object
            Its drive and response (kept if it is the best).
        """
        self.history.append({"iteration": iteration, "rms_error_pct": rms_pct,
                             "correlation": corr})  # fmt: skip
        if not math.isfinite(rms_pct):
            self.diverged = True
            return True
        if rms_pct < self.best[0]:
            self.best, self._growing = (rms_pct, drive, response, iteration), 0
        elif rms_pct > DIVERGENCE_FACTOR * self.best[0]:
            self._growing += 1
            if self._growing >= 2:
                self.diverged = True
                return True
        if rms_pct <= self.tolerance_pct or self.exact:
            self.converged = True
            return True
        return False

    def result(self, last_response: Any,
               exact_message: str = "exact for the linear model (its causal inverse)"):  # fmt: skip
        """``(best drive, its response, details)`` (:func:`run_details`); the last
        response where no iteration was the best.

        Parameters
        ----------
        last_response : object
            The last iteration's response.
        exact_message : str
            What an exact run says first.
        """
        best_pct, drive, best_response, best_iteration = self.best
        response = last_response if best_response is None else best_response
        details = run_details(self.history, self.converged, self.diverged, best_pct,
                              best_iteration, self.exact, self.tolerance_pct,
                              exact_message)  # fmt: skip
        return drive, response, details


def run_details(history: list[dict], converged: bool, diverged: bool, best_pct: float,
                best_iteration: int, exact: bool, tolerance_pct: float,
                exact_message: str = "exact for the linear model (its causal inverse)",
                ) -> dict:  # fmt: skip
    """The ``details`` of :func:`~equiroad.methods.rpc.iterative.iterative_rpc` from its iterations'
    figures (a run in memory, or a streamed one's single exact iteration summed over its
    blocks).

    Parameters
    ----------
    history : list of dict
        Per iteration: ``iteration``, ``rms_error_pct``, ``correlation``.
    converged, diverged : bool
        How it stopped.
    best_pct : float
        The best iteration's RMS error (% of the target's RMS).
    best_iteration : int
        Its number (0: none).
    exact : bool
        The first drive was exact (the linear model's causal inverse).
    tolerance_pct : float
        The tolerance it was judged against.
    exact_message : str
        What an exact run says first.
    """
    last = history[-1]
    if converged and exact:
        message = f"{exact_message}: RMS error {best_pct:.3g} %"
    elif converged:
        message = f"converged in {last['iteration']} iterations: RMS error {best_pct:.3g} %"
    elif diverged:
        message = (
            f"diverged: RMS error {history[0]['rms_error_pct']:.3g} % at iteration 1, "
            f"{last['rms_error_pct']:.3g} % at {last['iteration']}; the best "
            f"({best_pct:.3g} %, iteration {best_iteration}) is returned"
        )
    else:
        message = (
            f"did not converge in {last['iteration']} iterations: RMS error "
            f"{best_pct:.3g} % (tolerance {tolerance_pct:g} %)"
        )
    return {
        "history": history, "converged": converged, "diverged": diverged,
        "best_iteration": best_iteration, "iterations": last["iteration"], "message": message,
    }  # fmt: skip


def _rms(x: np.ndarray) -> float:
    """RMS of every value of ``x`` (a dot product: no temporary of its size)."""
    flat = np.ravel(x)
    return math.sqrt(float(np.dot(flat, flat)) / max(flat.size, 1))


def _correlation(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson's correlation of every value of ``a`` and ``b`` (0 where either is flat),
    from dot products, each about its mean: ``np.corrcoef`` stacked two copies."""
    x, y = np.ravel(a), np.ravel(b)
    n = x.size
    if n == 0:
        return 0.0
    mx, my = float(np.mean(x)), float(np.mean(y))
    sxy = float(np.dot(x, y)) / n - mx * my
    sxx = float(np.dot(x, x)) / n - mx * mx
    syy = float(np.dot(y, y)) / n - my * my
    if not (sxx > 0 and syy > 0):
        return 0.0
    return max(-1.0, min(1.0, sxy / math.sqrt(sxx * syy)))


def _without_line(error: np.ndarray, judged: slice | np.ndarray) -> np.ndarray:
    """``error`` less its least-squares line over the judged samples.

    An offset or a linear drift of the measurement is beyond any drive that the high-pass
    regularisation allows; left in, it is integrated twice into a parabola whose residue
    through the regularisation wrecked the corrections (54 % in-band error on a class C
    road with the noise study's offset and drift).
    """
    t = np.arange(error.shape[0], dtype=float)
    slope, offset = np.polyfit(t[judged], error[judged], 1)
    if error.ndim == 2:  # one line per channel
        t = t[:, None]
    return error - (offset + slope * t)
