"""Pseudo-damage of a load history: rainflow cycles (ASTM E1049-85) and a Basquin slope.

The pseudo-damage D = sum_i n_i S_i^k of the rainflow ranges S_i (counts n_i, half cycles
0.5) with the Basquin (S-N) slope k is what rig software compares between a drive's
response and the measured one: the ratio of two such sums is independent of the S-N
curve's level. Counting follows ASTM E1049-85, section 5.4.4, as the maintained
``rainflow`` package implements it (its reversals, its stack of the three latest points,
a range containing the start counted as a half cycle), compiled here with the damage
summed as the cycles are found (:func:`_rainflow_damage`): on 3.6 M points the package's
``count_cycles`` and a Python sum took 3.8 s (issue 30). ``tests/analysis/test_fatigue.py``
holds it to the package's count on random and edge-case histories.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["DEFAULT_DAMAGE_SLOPE", "damage_ratio", "pseudo_damage"]

#: Basquin slope k of the pseudo-damage (a common choice for steel components).
DEFAULT_DAMAGE_SLOPE = 5.0


def pseudo_damage(x: np.ndarray, slope: float = DEFAULT_DAMAGE_SLOPE) -> float:
    """sum_i n_i S_i^slope over the rainflow ranges S_i of ``x`` (its unit^slope).

    Parameters
    ----------
    x : array_like
        A load or response history.
    slope : float
        Basquin slope k (> 0).
    """
    values = np.ascontiguousarray(np.asarray(x, dtype=float).ravel())
    if values.size < 2:
        return 0.0
    return float(_rainflow_damage(values, float(slope), np.empty(values.size)))


@njit(cache=True)
def _rainflow_damage(x, slope, work):  # pragma: no cover - compiled
    """Sum of count * range^slope of the rainflow cycles of ``x`` (module notes); ``work``
    holds the reversals, then serves as the stack (its front moves as half cycles go)."""
    n = x.shape[0]
    # reversals: the first point, every change of the derivative's sign, the last point
    work[0] = x[0]
    m = 1
    prev = x[1]
    d_last = x[1] - x[0]
    for i in range(2, n):
        nxt = x[i]
        if nxt == prev:
            continue
        d_next = nxt - prev
        if d_last * d_next < 0:
            work[m] = prev
            m += 1
        prev = nxt
        d_last = d_next
    work[m] = x[n - 1]
    m += 1
    # the stack, in place: the reversals [0, m) are read as they are pushed onto [base, top)
    damage = 0.0
    base = 0
    top = 0
    for k in range(m):
        work[top] = work[k]
        top += 1
        while top - base >= 3:
            big = abs(work[top - 1] - work[top - 2])
            small = abs(work[top - 2] - work[top - 3])
            if big < small:
                break
            if top - base == 3:
                damage += 0.5 * small**slope  # the range holding the start: a half cycle
                base += 1
            else:
                damage += small**slope
                work[top - 3] = work[top - 1]
                top -= 2
    for k in range(base, top - 1):
        damage += 0.5 * abs(work[k] - work[k + 1]) ** slope
    return damage


def damage_ratio(
    simulated: np.ndarray, measured: np.ndarray, slope: float = DEFAULT_DAMAGE_SLOPE
) -> float:
    """Pseudo-damage of ``simulated`` over that of ``measured`` (1 is a perfect drive).

    Parameters
    ----------
    simulated, measured : array_like
        The re-simulated and the measured history of one channel.
    slope : float
        Basquin slope k.
    """
    reference = pseudo_damage(measured, slope)
    return pseudo_damage(simulated, slope) / reference if reference > 0 else float("nan")
