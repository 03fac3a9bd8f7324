"""A speed channel held in stair steps at the logger's rate (issue 29): read at its real
rate, judged on its real samples; the same channel written with its plateaus' times is
the oracle."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.errors import InputError
from equiroad.road.speed import held_samples, speed_at_samples

FS = 2000.0


def _gps(seconds=20.0):
    """A 10 Hz GPS speed (15 m/s +- 3 m/s over 10 s) held at 2 kHz."""
    t = np.arange(int(seconds * FS)) / FS
    fix_t = np.arange(0.0, seconds, 0.1)
    fix_v = 15 + 3 * np.sin(2 * np.pi * 0.1 * fix_t)
    return t, fix_v[np.minimum((t * 10 + 1e-9).astype(int), fix_v.size - 1)], fix_t, fix_v


def test_a_held_channel_is_read_at_its_fixes():
    t, held, fix_t, fix_v = _gps()
    got_t, got_v = held_samples(t, held)
    np.testing.assert_allclose(got_t[:-1], fix_t, atol=1e-9)
    np.testing.assert_allclose(got_v[:-1], fix_v)
    # the speed at every sample: the fixes interpolated, as the channel at its own rate
    # gives it (within 1e-9 up to the last fix; held flat after it)
    v = speed_at_samples((t, held), FS, t.size)
    oracle = speed_at_samples((fix_t, fix_v), FS, int(19.9 * FS))
    np.testing.assert_allclose(v[: oracle.size], oracle, atol=1e-9)


def test_a_standstill_at_zero_is_no_gap_and_a_real_jump_is_still_one():
    """A stop at a light: 7 s at exactly 0 is one long plateau, read as fixes every 0.1 s
    (not a gap); a unit change mid-record is still a jump, judged on the fixes."""
    t = np.arange(int(20 * FS)) / FS
    fix_t = np.arange(0.0, 20.0, 0.1)
    fix_v = np.interp(fix_t, [0, 3, 6, 13, 16, 20], [15, 15, 0, 0, 10, 10])
    held = fix_v[np.minimum((t * 10 + 1e-9).astype(int), fix_v.size - 1)]
    v = speed_at_samples((t, held), FS, t.size)
    assert v[int(8 * FS)] == 0.0 and v[int(14.5 * FS)] == pytest.approx(5.0, abs=1e-9)
    jumped = held.copy()
    jumped[int(17 * FS) :] *= 3.6  # km/h from there on
    with pytest.raises(InputError, match=r"jumps from 10 to 36 m/s at t = 17 s"):
        speed_at_samples((t, jumped), FS, t.size)


def test_a_channel_that_is_not_held_is_left_as_it_is():
    t = np.arange(4000) / FS
    v = 15 + np.sin(t)
    got_t, got_v = held_samples(t, v)
    assert got_t is not None and got_t.size == t.size and np.array_equal(got_v, v)
