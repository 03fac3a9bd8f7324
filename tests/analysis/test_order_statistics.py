"""The k-th smallest value of a long series in bounded memory: numpy's selection's number,
exactly, whatever the values (signs, zeros, ties, infinities, a value alone in its
bucket or all values in one)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from equiroad import working_arrays
from equiroad.analysis import order_statistics
from equiroad.analysis.order_statistics import kth_smallest
from equiroad.errors import InputError

_FLOATS = st.floats(allow_nan=False, width=64)


@settings(max_examples=60, deadline=None)
@given(x=arrays(float, st.integers(1, 400), elements=_FLOATS), data=st.data(),
       whole_below=st.integers(1, 50), block=st.integers(1, 97))  # fmt: skip
def test_the_kth_smallest_is_numpys(x, data, whole_below, block):
    """Gathered from a few values on (most cases take the passes), read in blocks of
    any size: ``np.partition(x, k)[k]``."""
    k = data.draw(st.integers(0, x.size - 1))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(order_statistics, "SELECTED_WHOLE_BELOW", whole_below)
        patch.setattr(order_statistics, "BLOCK_ROWS", block)
        assert kth_smallest(x, k) == np.partition(x, k)[k]


@pytest.mark.parametrize(
    "x",
    [np.full(3000, 2.5), np.r_[np.zeros(2000), -np.ones(10), np.full(5, np.inf)],
     np.abs(np.random.default_rng(0).standard_normal(5000)) ** 8 * 1e-12,
     np.random.default_rng(1).integers(0, 3, 4000) * 1e-9],
)  # fmt: skip
def test_ties_and_narrow_values_take_every_pass(monkeypatch, x):
    monkeypatch.setattr(order_statistics, "SELECTED_WHOLE_BELOW", 8)
    for k in (0, 1, x.size // 2, x.size - 1):
        assert kth_smallest(x, k) == np.partition(x, k)[k]


def test_a_mapped_series_median_without_a_copy(monkeypatch):
    """A working file's series: the median's middle value, the file read block by block."""
    monkeypatch.setattr(order_statistics, "SELECTED_WHOLE_BELOW", 1000)
    monkeypatch.setattr(order_statistics, "BLOCK_ROWS", 4096)
    x = working_arrays.working_table(100_001, 1)[:, 0]
    x[:] = np.random.default_rng(2).standard_normal(x.size) ** 2
    assert kth_smallest(x, 50_000) == np.median(x)


@pytest.mark.parametrize("k", [-1, 5])
def test_a_rank_outside_the_series_is_refused(k):
    with pytest.raises(InputError, match="out of 5"):
        kth_smallest(np.arange(5.0), k)
