import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.integration import double_integrate
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.methods.vrpc.loop import preliminary_excitation
from equiroad.tuning import default_training_case
from tests.conftest import paper_reconstruct


@pytest.fixture(scope="module")
def case():
    return default_training_case(duration_s=40.0, seed=8)


def test_without_highpass_it_is_the_plain_double_integral(case):
    a, z, v = preliminary_excitation(case.accel, case.fs)
    assert a is case.accel
    z_ref, v_ref = double_integrate(case.accel, case.fs)
    assert np.array_equal(z, z_ref) and np.array_equal(v, v_ref)


def test_highpass_bounds_offset_and_drift_and_stays_consistent(case):
    t = np.arange(case.accel.size) / case.fs
    disturbed = case.accel + 0.05 + 0.002 * t
    raw_z, _ = double_integrate(disturbed, case.fs)
    a, z, v = preliminary_excitation(disturbed, case.fs, 0.3)
    assert np.max(np.abs(raw_z)) > 30.0  # 0.5 * 0.05 * 40^2 = 40 m of parabola
    assert np.max(np.abs(z)) < 0.05
    assert z[0] == 0.0 and v[0] == 0.0  # starts at rest, like the model
    # a, z', z are derivatives of each other up to the sampling of the 1 s fade-in
    # (second order in 1/fs): the velocity mismatch it leaves is a few 1e-6 m/s
    z_check, v_check = double_integrate(a, case.fs)
    assert np.max(np.abs(v_check - v)) < 5e-6
    assert_allclose(z_check, z, atol=0.01 * np.max(np.abs(z)))


def test_highpass_reconstruction_is_close_in_band(case):
    rec = paper_reconstruct(case.accel, case.fs, highpass_hz=0.1)
    err = band_rms(rec.excitation - case.excitation, case.fs, settle_s=2.0)
    ref = band_rms(case.excitation, case.fs, settle_s=2.0)
    plain = paper_reconstruct(case.accel, case.fs)
    err_plain = band_rms(plain.excitation - case.excitation, case.fs, settle_s=2.0)
    assert err / ref < 0.05 and err < 3 * err_plain
    assert rec.parameters["highpass_hz"] == 0.1


@pytest.mark.parametrize("cutoff", [0.0, -1.0, 600.0, float("nan")])
def test_bad_cutoff(case, cutoff):
    with pytest.raises(InputError, match="highpass_hz: cut-off must be between"):
        preliminary_excitation(case.accel, case.fs, cutoff)
