import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import fade_ends, sine
from equiroad.errors import ConfigError, InputError
from equiroad.methods.rpc.iterative import iterative_rpc
from equiroad.studies.sampling import sampled_measurement

pytest.importorskip("fmpy", reason="needs the fmu extra (equiroad[fmu])")
if shutil.which("gcc") is None:  # pragma: no cover
    pytest.skip("building the test FMU needs gcc", allow_module_level=True)

from equiroad.models.fmu import FmuModel, build_quarter_car_fmu
from tests.conftest import OTHER_VEHICLES, paper_reconstruct


def _faded(signal):
    """(t, h, h') of a signal faded in and out over 1 s (h' of the faded h)."""
    t, h, _ = signal
    faded = fade_ends(t, h, 1.0)
    return t, faded, np.gradient(faded, t)


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def fmu_path(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(f"fmu{request.param}")
    return build_quarter_car_fmu(folder, OTHER_VEHICLES["suv"], fmi_version=request.param)


def test_vrpc_through_the_fmu_agrees_with_the_built_in_model(fmu_path):
    vehicle = OTHER_VEHICLES["suv"]
    fs = 1000.0
    t = np.arange(800) / fs
    measured = equiroad.simulate(0.003 * np.sin(2 * np.pi * 6 * t), fs, vehicle).accel_unsprung
    built_in = paper_reconstruct(measured, fs, vehicle, dt=1e-4)
    model = FmuModel(fmu_path)
    assert model.fmi_version == int(fmu_path.stem[-1])
    through_fmu = paper_reconstruct(measured, fs, model, dt=1e-4)
    # the FMU integrates with RK4 in 1e-5 s sub-steps, the kernel exactly
    assert_allclose(through_fmu.excitation, built_in.excitation, rtol=0, atol=1e-9)
    numerical = paper_reconstruct(measured, fs, FmuModel(fmu_path, wheel_outputs=None), dt=1e-4)
    assert numerical.parameters["error_integral"] == "numerical"
    assert np.max(np.abs(numerical.excitation - built_in.excitation)) < 0.02 * 0.003


def test_rpc_through_the_fmu(fmu_path):
    fs = 1000.0
    # measured as a sensor samples the continuous car, the sine faded in from rest (an
    # abrupt start leaves a velocity error from any simulator's first steps, a ramp that
    # no response shows and so no iteration removes)
    t, h, measured = sampled_measurement(lambda rate: _faded(sine(0.003, 5.0, 19.999, rate)),
                                         fs, OTHER_VEHICLES["suv"])  # fmt: skip
    rec = iterative_rpc(measured, fs, FmuModel(fmu_path), max_iterations=6)
    window = (t > 6) & (t < 14)
    assert np.max(np.abs(rec.excitation - h)[window]) < 0.02 * 0.003


def test_state_save_and_restore(fmu_path):
    model = FmuModel(fmu_path)
    model.step(0.01, 0.0, 1e-3)
    saved = model.get_state()
    before = model.accel_unsprung(0.01, 0.0)
    model.step(0.01, 0.0, 1e-2)
    model.set_state(saved)
    assert model.accel_unsprung(0.01, 0.0) == pytest.approx(before)


def test_bad_fmu_input(fmu_path, tmp_path):
    with pytest.raises(ConfigError, match="no variable 'wheel_accel'"):
        FmuModel(fmu_path, output="wheel_accel")
    with pytest.raises(InputError, match="no such FMU"):
        FmuModel(tmp_path / "none.fmu")
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    with pytest.raises(InputError, match="not a readable FMU"):
        FmuModel(bad)
