"""Pseudo-damage from rainflow cycles (ASTM E1049-85) and a Basquin slope."""

from __future__ import annotations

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
