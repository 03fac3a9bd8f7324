"""Pseudo-damage of a load history: rainflow cycles (ASTM E1049-85) and a Basquin slope.

The pseudo-damage D = sum_i n_i S_i^k of the rainflow ranges S_i (counts n_i, half cycles
0.5) with the Basquin (S-N) slope k is what rig software compares between a drive's
response and the measured one: the ratio of two such sums is independent of the S-N
curve's level. Counting is done by the maintained ``rainflow`` package (its
``count_cycles`` implements ASTM E1049-85, section 5.4.4).
"""

from __future__ import annotations

import numpy as np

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
    import rainflow

    cycles = rainflow.count_cycles(np.asarray(x, dtype=float))
    return float(sum(count * float(rng) ** slope for rng, count in cycles))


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
