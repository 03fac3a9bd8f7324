"""``Recording.summary`` (``equiroad info``): its statistics summed a block at a time."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equiroad.io.recording import Channel, Recording


@settings(max_examples=40, deadline=None)
@given(n=st.integers(0, 3000), bad=st.integers(0, 50), block=st.integers(1, 700),
       seed=st.integers(0, 2**16))  # fmt: skip
def test_the_statistics_in_blocks_are_numpys_of_the_finite_samples(n, bad, block, seed):
    """Mean, RMS, extremes of the finite samples and the count of the others, in any
    blocks: numpy's over the whole channel to 1e-12 (an offset of 9.8 kept: gravity)."""
    from equiroad import working_arrays

    rng = np.random.default_rng(seed)
    x = 9.8 + rng.standard_normal(n)
    if n:
        x[rng.integers(0, n, min(bad, n))] = rng.choice([np.nan, np.inf, -np.inf])
    saved = working_arrays.BLOCK_ROWS
    working_arrays.BLOCK_ROWS = block
    try:
        (row,) = Recording([Channel("a", x, 100.0, "m/s2")]).summary()["channels"]
    finally:
        working_arrays.BLOCK_ROWS = saved
    finite = x[np.isfinite(x)]
    assert row["non_finite"] == x.size - finite.size
    if finite.size == 0:
        assert row["mean"] is row["rms"] is row["min"] is row["max"] is None
        return
    assert row["mean"] == pytest.approx(np.mean(finite), rel=1e-12)
    assert row["rms"] == pytest.approx(np.sqrt(np.mean(finite**2)), rel=1e-12)
    assert (row["min"], row["max"]) == (np.min(finite), np.max(finite))
