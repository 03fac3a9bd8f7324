"""Pseudo-damage of a load history: rainflow cycles (ASTM E1049-85) and a Basquin slope.

The pseudo-damage D = sum_i n_i S_i^k of the rainflow ranges S_i (counts n_i, half cycles
0.5) with the Basquin (S-N) slope k is what rig software compares between a drive's
response and the measured one: the ratio of two such sums is independent of the S-N
curve's level. Counting follows ASTM E1049-85, section 5.4.4, as the maintained
``rainflow`` package implements it (its reversals, its stack of the three latest points,
a range containing the start counted as a half cycle), compiled here with the damage
summed as the cycles are found, a block of the history at a time (:class:`RainflowDamage`):
on 3.6 M points the package's ``count_cycles`` and a Python sum took 3.8 s (issue 30).
``tests/analysis/test_fatigue.py`` holds it to the package's count on random and
edge-case histories, in any blocks.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["DEFAULT_DAMAGE_SLOPE", "RainflowDamage", "damage_ratio", "pseudo_damage"]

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
    count = RainflowDamage(slope)
    count.add(np.asarray(x, dtype=float).ravel())
    return count.total()


class RainflowDamage:
    """:func:`pseudo_damage` of a history given a block at a time, in order: the
    reversals found as the samples come (the last sample and its slope carried over a
    block's edge), each pushed onto the stack and counted at once, as the whole
    history's count does in the same order (so the same sum). What is held is the
    stack, the ranges not yet closed (the residue: a few dozen reversals for a road
    response of hours), not the history.

    Parameters
    ----------
    slope : float
        Basquin slope k (> 0).
    """

    def __init__(self, slope: float = DEFAULT_DAMAGE_SLOPE) -> None:
        self.slope = float(slope)
        # [damage, samples seen, last sample, its slope, stack base, stack top]
        self._state = np.zeros(6)
        self._stack = np.empty(64)

    def add(self, block: np.ndarray) -> None:
        """Count the next samples.

        Parameters
        ----------
        block : ndarray
            The history's next samples.
        """
        x = np.ascontiguousarray(block, dtype=float)
        base, top = int(self._state[4]), int(self._state[5])
        held = top - base
        if self._stack.size < held + x.size + 2:  # room for every sample a reversal
            grown = np.empty(max(2 * self._stack.size, held + x.size + 2))
            grown[:held] = self._stack[base:top]
            self._stack = grown
        else:
            self._stack[:held] = self._stack[base:top]
        self._state[4], self._state[5] = 0.0, float(held)
        _rainflow_feed(x, self.slope, self._state, self._stack)

    def total(self) -> float:
        """The pseudo-damage of the samples added: the last one pushed as the history's
        last reversal, and the residue counted as half cycles (the stack is left as it
        was: more samples may follow)."""
        if self._state[1] < 2:
            return 0.0
        stack = self._stack[: int(self._state[5]) + 1].copy()
        state = self._state.copy()
        return float(_rainflow_close(self.slope, state, stack))


@njit(cache=True)
def _push(value, slope, state, stack):  # pragma: no cover - compiled
    """A reversal onto the stack ``[base, top)`` of ``state``, counting what it closes
    (ASTM E1049-85 5.4.4: the range it ends against the one before; a range holding the
    start is a half cycle)."""
    base, top = int(state[4]), int(state[5])
    stack[top] = value
    top += 1
    damage = state[0]
    while top - base >= 3:
        big = abs(stack[top - 1] - stack[top - 2])
        small = abs(stack[top - 2] - stack[top - 3])
        if big < small:
            break
        if top - base == 3:
            damage += 0.5 * small**slope
            base += 1
        else:
            damage += small**slope
            stack[top - 3] = stack[top - 1]
            top -= 2
    state[0], state[4], state[5] = damage, base, top


@njit(cache=True)
def _rainflow_feed(x, slope, state, stack):  # pragma: no cover - compiled
    """The reversals of the samples ``x`` (the history's first sample, then every change
    of the slope's sign, the last sample held back) pushed as they are found."""
    seen = int(state[1])
    prev, d_last = state[2], state[3]
    for i in range(x.shape[0]):
        nxt = x[i]
        if seen == 0:
            _push(nxt, slope, state, stack)  # the first point is a reversal
            prev = nxt
        elif seen == 1:
            d_last = nxt - prev
            prev = nxt
        elif nxt != prev:
            d_next = nxt - prev
            if d_last * d_next < 0:
                _push(prev, slope, state, stack)
            prev = nxt
            d_last = d_next
        seen += 1
    state[1], state[2], state[3] = seen, prev, d_last


@njit(cache=True)
def _rainflow_close(slope, state, stack):  # pragma: no cover - compiled
    """The damage once the last sample (``state``'s) is pushed and the residue's ranges
    are counted as half cycles."""
    _push(state[2], slope, state, stack)
    damage = state[0]
    for k in range(int(state[4]), int(state[5]) - 1):
        damage += 0.5 * abs(stack[k] - stack[k + 1]) ** slope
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
