"""Pseudo-damage from rainflow cycles (ASTM E1049-85) and a Basquin slope."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equiroad.analysis.fatigue import damage_ratio, pseudo_damage

#: ASTM E1049-85's rainflow example (its Fig. 6): the load history and, from its Table,
#: the ranges counted: 3 (half), 4 (one and a half), 6 (half), 8 (one), 9 (half).
ASTM_HISTORY = np.array([-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0])
ASTM_CYCLES = [(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]


@pytest.mark.parametrize("slope", [1.0, 3.0, 5.0])
def test_the_astm_example(slope):
    expected = sum(n * s**slope for s, n in ASTM_CYCLES)
    assert pseudo_damage(ASTM_HISTORY, slope) == pytest.approx(expected, rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(scale=st.floats(0.1, 10.0), seed=st.integers(0, 2**16))
def test_the_ratio_scales_as_the_slope(scale, seed):
    x = np.random.default_rng(seed).standard_normal(300)
    assert damage_ratio(scale * x, x, 5.0) == pytest.approx(scale**5, rel=1e-9)
    assert damage_ratio(x + 3.0, x) == pytest.approx(1.0, rel=1e-12)  # a mean changes nothing


def _package_damage(x, slope):
    """The maintained rainflow package's count, summed: the oracle of the compiled one."""
    import rainflow

    return sum(count * float(rng) ** slope for rng, count in rainflow.count_cycles(x))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(2, 400), levels=st.integers(0, 6),
       slope=st.sampled_from([1.0, 3.0, 5.0]))  # fmt: skip
def test_the_compiled_count_is_the_packages(seed, n, levels, slope):
    """Random histories, some on a few levels (plateaus and repeated values, where
    reversals are easy to get wrong), from 2 points up."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    if levels:
        x = np.round(x * levels) / levels
    expected = _package_damage(x, slope)
    assert pseudo_damage(x, slope) == pytest.approx(expected, rel=1e-9, abs=1e-12)


def test_edge_histories_and_a_long_one():
    for x in ([1.0, 1.0], [0.0, 2.0], [1.0, 1.0, 1.0, 3.0, 3.0], [0.0, 1.0, 0.0, 1.0, 0.0]):
        assert pseudo_damage(np.array(x)) == pytest.approx(_package_damage(x, 5.0), abs=1e-12)
    assert pseudo_damage(np.array([2.0])) == 0.0
    long = np.cumsum(np.random.default_rng(1).standard_normal(200_000))
    assert pseudo_damage(long, 3.0) == pytest.approx(_package_damage(long, 3.0), rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**16), n=st.integers(0, 600), levels=st.integers(0, 4),
       cuts=st.lists(st.integers(0, 600), max_size=8))  # fmt: skip
def test_a_history_in_any_blocks_counts_as_whole(seed, n, levels, cuts):
    """The same reversals pushed in the same order: the same sum to the last bit, and a
    total asked for midway changes nothing after it."""
    from equiroad.analysis.fatigue import RainflowDamage

    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    if levels:
        x = np.round(x * levels) / levels
    count = RainflowDamage(3.0)
    edges = [0, *sorted(c for c in cuts if c <= n), n]
    for a, b in itertools.pairwise(edges):
        count.add(x[a:b])
        count.total()
    assert count.total() == pseudo_damage(x, 3.0)
    if n >= 2:
        assert count.total() == pytest.approx(_package_damage(x, 3.0), rel=1e-9, abs=1e-12)


def test_an_hour_of_a_road_response_holds_a_short_stack():
    """3.6 M samples of a random response in blocks of 65 536: the stack (the residue)
    stays a few dozen reversals, so the count's memory does not grow with the record."""
    from equiroad.analysis.fatigue import RainflowDamage

    rng = np.random.default_rng(4)
    x = np.convolve(rng.standard_normal(3_600_000), np.hanning(40), mode="same")
    count = RainflowDamage(5.0)
    largest = 0
    for a in range(0, x.size, 65_536):
        count.add(x[a : a + 65_536])
        largest = max(largest, int(count._state[5] - count._state[4]))
    assert largest < 100
    assert count.total() == pytest.approx(pseudo_damage(x, 5.0), rel=1e-12)
