"""The conditioning of a long record a block or a window at a time
(:mod:`equiroad.methods.conditioning.windows`): the whole record's numbers to rounding,
on working files, under every conditioning; and wrong where its margin is cut."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad import working_arrays
from equiroad.analysis.metrics import band_filter
from equiroad.methods.conditioning import windows
from equiroad.methods.conditioning.steps import Conditioning
from tests.road.test_profile_in_blocks import _mapped

FS = 200.0
CONDITIONINGS = [
    Conditioning(),
    Conditioning(keep_mean=True),
    Conditioning(low_band_hz=0.5),
    Conditioning(record="from-rest"),
    Conditioning(low_band_hz="off"),
    Conditioning.as_measured(),
]


@pytest.fixture
def long(monkeypatch):
    """Long from 20 000 samples, blocks of 7001, working files from 1000 values."""
    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", 20_000)
    monkeypatch.setattr(windows, "BLOCK_ROWS", 7_001)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)


def _drive(n=60_001, seed=1):
    """A random walk with an offset and a drift: a road as an estimator gives it."""
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.standard_normal(n)) * 1e-4 + 0.03 + 2e-7 * np.arange(n)


@pytest.mark.parametrize("conditioning", CONDITIONINGS, ids=lambda c: str(c.describe()))
def test_a_long_excitation_is_conditioned_as_the_whole(long, conditioning):
    x = _drive()
    whole, part = conditioning.condition_excitation_parts(x, FS)
    got, got_part = windows.condition_excitation_parts(conditioning, x, FS)
    assert _mapped(got)
    assert_allclose(got, whole, rtol=0, atol=1e-12 * np.max(np.abs(whole)))
    assert (part is None) == (got_part is None)
    if part is not None:
        assert np.array_equal(got_part.index, part.index) and got_part.size == part.size
        assert_allclose(got_part.values, part.values, rtol=0,
                        atol=1e-12 * np.max(np.abs(part.values)))  # fmt: skip


@pytest.mark.parametrize("conditioning", CONDITIONINGS, ids=lambda c: str(c.describe()))
@pytest.mark.parametrize("offset", [0.0, 9.81])
def test_a_long_measurement_is_conditioned_as_the_whole(long, conditioning, offset):
    """Its mean (gravity too) found over blocks and taken off before its line is."""
    a = np.diff(_drive(), 2) * FS**2 + offset
    whole, removal = conditioning.condition_measurement(a, True)
    got, got_removal = windows.condition_measurement(conditioning, a, True)
    assert _mapped(got)
    assert got_removal.gravity == removal.gravity
    assert got_removal.removed_m_s2 == pytest.approx(removal.removed_m_s2, rel=1e-14, abs=1e-15)
    assert_allclose(got, whole, rtol=0, atol=1e-12 * np.max(np.abs(whole)))


def test_the_band_filter_in_blocks_is_scipys_numbers(long):
    x = _drive()
    got = windows.band_filtered(lambda a, b: x[a:b], x.size, FS, (0.3, 40.0))
    assert _mapped(got)
    np.testing.assert_array_equal(got, band_filter(x, FS, (0.3, 40.0)))


def test_a_short_series_is_the_conditionings_own(monkeypatch):
    """Below the threshold: the conditioning's own arrays, bit for bit, in memory."""
    x = _drive(5000)
    got, _ = windows.condition_excitation_parts(Conditioning(), x, FS)
    np.testing.assert_array_equal(got, Conditioning().condition_excitation(x, FS))
    assert not _mapped(got)


def test_the_low_bands_margin_is_what_makes_it_right(long, monkeypatch):
    """With a twentieth of the margin the windows' wrap reaches the output: off by far
    more than rounding, so the comparison above can fail."""
    x = _drive()
    whole = Conditioning().condition_excitation(x, FS)
    monkeypatch.setattr(windows, "HIGHPASS_MARGIN_PERIODS", windows.HIGHPASS_MARGIN_PERIODS / 20)
    got = windows.condition_excitation_parts(Conditioning(), x, FS)[0]
    assert np.max(np.abs(got - whole)) > 1e-6 * np.max(np.abs(whole))
