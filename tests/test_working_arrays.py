"""The working arrays' block helpers: spans and the first index a test holds."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from equiroad.working_arrays import first_where, spans


@given(st.integers(0, 500), st.integers(1, 60), st.integers(0, 40))
def test_spans_cover_the_items_once_in_order(size, block, start):
    got = list(spans(size, block, start))
    covered = [i for a, b in got for i in range(a, b)]
    assert covered == list(range(start, size))
    assert all(0 < b - a <= block for a, b in got)


@given(st.lists(st.booleans(), max_size=300), st.integers(1, 50))
def test_first_where_is_numpys_first_true(mask, block):
    """Block by block, the index np.flatnonzero finds first (None where none holds)."""
    values = np.array(mask, dtype=bool)
    found = np.flatnonzero(values)
    expected = int(found[0]) if found.size else None
    assert first_where(values.size, lambda a, b: values[a:b], block) == expected


def test_first_where_stops_at_the_block_that_holds():
    """It reads no block after the first that holds (a long record's pass ends there)."""
    read = []
    values = np.zeros(100, dtype=bool)
    values[25] = True

    def wrong(a, b):
        read.append((a, b))
        return values[a:b]

    assert first_where(values.size, wrong, 10) == 25
    assert read == [(0, 10), (10, 20), (20, 30)]
