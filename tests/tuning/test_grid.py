from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.metrics import band_rms
from equiroad.constants import SETTLE_S
from equiroad.errors import InputError
from equiroad.io.csv import write_csv
from equiroad.methods.vrpc.loop import virtual_rpc, virtual_rpc_batch
from equiroad.tuning import default_training_case, grid_tune, training_case_from_files


@pytest.fixture(scope="module")
def case():
    return default_training_case(duration_s=4.0, seed=3)


@pytest.fixture(scope="module")
def pool():
    with ProcessPoolExecutor(max_workers=2) as executor:
        yield executor


@pytest.mark.parametrize("loop", ["explicit", "implicit"])
def test_batch_kernel_equals_single_runs(case, loop):
    gains = np.array([[25.0, 0.0, 0.194], [10.0, 30.0, 0.05], [300.0, 5.0, 1.0]])
    if loop == "explicit":
        gains = gains[:2]
    out, diverged = virtual_rpc_batch(case.accel, case.fs, gains, loop=loop)
    assert np.all(diverged == -1)
    for row, (kp, ki, kd) in zip(out, gains, strict=True):
        single = virtual_rpc(case.accel, case.fs, kp=kp, ki=ki, kd=kd, loop=loop).excitation
        assert_allclose(row, single, rtol=0, atol=1e-11 * np.max(np.abs(single)))


def test_grid_errors_equal_one_by_one_runs(case, pool):
    result = grid_tune(
        case, kp_range="5:45:3", ki_range="0:20:2", kd_range="0:0.2:2", executor=pool
    )
    assert result.errors.shape == (3, 2, 2)
    for i, j, k in [(0, 0, 0), (2, 1, 1), (1, 0, 1)]:
        rec = virtual_rpc(case.accel, case.fs, kp=result.kp[i], ki=result.ki[j], kd=result.kd[k])
        expected = band_rms(rec.excitation - case.excitation, case.fs, settle_s=SETTLE_S)
        assert_allclose(result.errors[i, j, k], expected, rtol=1e-9)
    best = result.best()
    assert best["error"] == pytest.approx(np.nanmin(result.errors))
    # the proportional gain reduces the error (oracle: 1 - T = (1 - G)/(1 + C G))
    assert best["kp"] == 45.0


def test_unstable_sets_are_marked_and_do_not_stop_the_run(case, pool, tmp_path):
    bound = equiroad.QuarterCar.paper().unsprung_mass / equiroad.QuarterCar.paper().tyre_damping
    result = grid_tune(
        case, kp_range="25:25:1", ki_range="0:0:1", kd_range="0:0.3:4", executor=pool
    )
    unstable = result.unstable[0, 0]
    assert 0.2 < bound < 0.3
    assert list(unstable) == [False, False, False, True]  # kd = 0.3 > m/c_m diverges
    assert np.all(np.isfinite(result.errors[0, 0, :3]))
    listed = result.unstable_list()
    assert len(listed) == 1 and listed[0]["kd"] == pytest.approx(0.3)
    assert 0 <= listed[0]["diverged_at_s"] < case.accel.size / case.fs
    summary = result.summary()
    assert summary["unstable_count"] == 1 and summary["grid_shape"] == [1, 1, 4]
    npz, csv = result.save(tmp_path)
    data = np.load(npz)
    assert data["unstable"].sum() == 1 and np.isnan(data["errors"][0, 0, 3])
    lines = csv.read_text().splitlines()
    assert lines[0] == "kp,ki,kd,error_m,error_pct,stable,diverged_at_s"
    assert len(lines) == 5 and lines[-1].split(",")[5] == "0"


def test_default_training_case_is_road_like():
    case = default_training_case(duration_s=10.0, seed=1)
    assert np.max(np.abs(case.excitation)) == pytest.approx(0.01)
    assert case.excitation[0] == 0.0  # faded in: the car starts at rest
    again = default_training_case(duration_s=10.0, seed=1)
    assert np.array_equal(case.accel, again.accel)


def test_training_pair_from_files(tmp_path, case):
    t = np.arange(case.accel.size) / case.fs
    exc = write_csv(tmp_path / "true.csv", {"time": t, "excitation": case.excitation})
    meas = write_csv(tmp_path / "meas.csv", {"time": t, "accel_unsprung": case.accel})
    loaded = training_case_from_files(exc, meas)
    assert_allclose(loaded.accel, case.accel, rtol=1e-11)
    short = write_csv(tmp_path / "short.csv", {"time": t[:-5], "accel_unsprung": case.accel[:-5]})
    with pytest.raises(InputError, match="samples but"):
        training_case_from_files(exc, short)
    slow = write_csv(tmp_path / "slow.csv", {"time": t * 2, "accel_unsprung": case.accel})
    with pytest.raises(InputError, match="sample rate 500 Hz but"):
        training_case_from_files(exc, slow)


def test_an_optimum_on_the_border_of_the_box_is_said():
    from equiroad.tuning.grid import on_border

    kp, ki, kd = np.linspace(1, 91, 10), np.linspace(0, 100, 10), np.array([0.194])
    best = {"kp": 91.0, "ki": 0.0, "kd": 0.194}
    assert on_border(best, kp, ki, kd) == [
        {"gain": "kp", "end": "high", "value": 91.0},
        {"gain": "ki", "end": "low", "value": 0.0},
    ]  # kd: a range of one value has no border
    assert on_border({"kp": 46.0, "ki": 50.0, "kd": 0.194}, kp, ki, kd) == []
    assert on_border({"kp": None, "ki": None, "kd": None}, kp, ki, kd) == []


def test_tune_says_when_the_optimum_is_on_the_border(capsys, tmp_path):
    from equiroad.cli.app import main

    box = ["--kp-range", "1:10:4", "--ki-range", "0:0:1", "--kd-range", "0:0.1:3"]
    code = main(["tune", "--analytic", *box, "--duration", "3", "--out", str(tmp_path / "t")])
    out = capsys.readouterr().out
    assert code == 0
    assert "best kp is on the high end of its range (10)" in out and "widen --kp-range" in out
