"""OpenCRG sections through pyopencrg (the ``opencrg`` extra), on the vendored ASAM file."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.excitations import profile_excitation
from equiroad.errors import InputError

pytest.importorskip("pyopencrg", reason="needs the opencrg extra (pip install equiroad[opencrg])")

from equiroad.io.opencrg import belgian_block_path, read_crg_profile


@pytest.fixture(scope="module")
def crg_file(reference_data):
    return reference_data / "opencrg-belgian-block" / "belgian_block.crg"


def test_the_belgian_block_centre_line(crg_file):
    """SOURCE.md: u = 730-740 m at 0.01 m, absolute elevations about 2.04-2.18 m."""
    x, z = read_crg_profile(crg_file)
    assert x.size == 1001
    assert_allclose(np.diff(x), 0.01, rtol=1e-9)
    assert x[0] == 0.0 and x[-1] == pytest.approx(10.0)
    assert 2.04 < z.min() < z.max() < 2.18
    left, right = read_crg_profile(crg_file, 0.8)[1], read_crg_profile(crg_file, -0.8)[1]
    assert not np.allclose(left, right)  # two wheel tracks differ


def test_the_shipped_copy_is_the_vendored_file(crg_file):
    digest = [hashlib.sha256(p.read_bytes()).hexdigest() for p in (crg_file, belgian_block_path())]
    assert digest[0] == digest[1]


def test_bad_files_are_one_line_errors(tmp_path):
    with pytest.raises(InputError, match="no such OpenCRG file"):
        read_crg_profile(tmp_path / "none.crg")
    bad = tmp_path / "bad.crg"
    bad.write_text("not a crg\\n")
    with pytest.raises(InputError, match=r"bad\.crg: not a readable OpenCRG file"):
        read_crg_profile(bad)


def test_driving_over_the_profile(crg_file):
    """h follows the profile at the speed; h' is the slope of the segment times the speed;
    flat (rest) before and after."""
    x, z = read_crg_profile(crg_file)
    fs, speed = 4000.0, 10.0
    t, h, rate = profile_excitation(x, z, speed, fs, 3.0, start_s=1.0)
    assert np.all(h[t < 1.0] == 0.0) and np.all(rate[t < 1.0] == 0.0)
    assert h[-1] == pytest.approx(z[-1] - z[0]) and np.all(rate[t > 2.0] == 0.0)
    inside = (t > 1.0) & (t < 2.0)
    assert_allclose(h[inside], np.interp(speed * (t[inside] - 1.0), x, z - z[0]), atol=1e-12)
    # the rate is the speed times the slope of the segment under the wheel
    along = speed * (t[inside] - 1.0)
    k = np.searchsorted(x, along, side="right") - 1
    slope = (z[k + 1] - z[k]) / (x[k + 1] - x[k])
    assert_allclose(rate[inside], speed * slope, rtol=1e-12)
