"""The compiled "%.12g" (io.csv_format): Python's bytes for any double."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from equiroad.io.csv_format import format_rows


def _python(block: np.ndarray) -> str:
    # the oracle is printf's own %.12g, as np.savetxt applies it
    return "".join(",".join("%.12g" % v for v in row) + "\n" for row in block.tolist())  # noqa: UP031


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=1,
                max_size=40), st.integers(1, 4))  # fmt: skip
def test_any_double_is_pythons_bytes(values, columns):
    values = values + [0.5] * (-len(values) % columns)
    block = np.array(values).reshape(-1, columns)
    assert format_rows(block).decode() == _python(block)


@settings(max_examples=200, deadline=None)
@given(st.integers(10**11, 10**12 - 1), st.integers(-30, 30), st.integers(-3, 3))
def test_the_roundings_at_a_half_and_the_carries(digits, exponent, ulps):
    """d.ddddddddddd5 x 10^k and its neighbours: the ties Python rounds from the exact
    binary value, and 9.99...95 carrying into the next power."""
    value = (digits + 0.5) * 10.0 ** (exponent - 11)
    for _ in range(abs(ulps)):
        value = math.nextafter(value, math.inf if ulps > 0 else -math.inf)
    block = np.array([[value, -value, (10**12 - 0.5) * 10.0**exponent]])
    assert format_rows(block).decode() == _python(block)


def test_an_hour_of_a_channel_reads_back_the_same():
    rng = np.random.default_rng(1)
    block = np.column_stack([np.arange(200_000) / 1000.0, rng.standard_normal(200_000) * 1e-3])
    text = format_rows(block).decode()
    assert text == _python(block)
    back = np.loadtxt(text.splitlines(), delimiter=",")
    assert np.allclose(back, block, rtol=5e-12, atol=0)
