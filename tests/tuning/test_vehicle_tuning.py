"""Analytic tuning of the whole car's loops: the coupled loop's response matrix against
a simulation of the loop, the predicted errors against a simulated drive, and the
search's result."""

from __future__ import annotations

import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.methods.vrpc.vehicle import vehicle_vrpc
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.tuning.vehicle_tuning import (
    coupled_loop_response,
    road_cross_spectrum,
    tune_vehicle_loops,
    vehicle_loop_errors,
)
from tests.cli.test_vehicle_cli import HALF_CAR
from tests.models.test_vehicle import _full, _half

FS = 1000.0


@pytest.mark.parametrize("freq", [2.0, 11.0])
def test_the_response_matrix_is_what_the_loop_does_to_a_sine(freq):
    """A sine on the front left road alone: every corner's estimate, in steady state,
    against T[:, i, FL] (amplitude and phase as one complex number), within 0.5 % of
    the front left's own response."""
    car = _full(bars=(8000.0, 3000.0))
    gains = (40.0, 5.0, 0.15)
    t = np.arange(round(12 * FS)) / FS
    ramp = np.clip(t / 3.0, 0.0, 1.0)
    ramp = ramp * ramp * (3 - 2 * ramp)
    road = 2e-3 * np.sin(2 * np.pi * freq * t) * ramp
    roads = {c: (road if c == "FL" else np.zeros_like(t)) for c in car.corner_names}
    responses = simulate_vehicle(roads, FS, car)
    out = vehicle_vrpc({c: responses[f"accel_unsprung_{c}"] for c in car.corner_names}, FS, car,
                       *gains)  # fmt: skip
    late = t > 7.0
    basis = np.column_stack([np.sin(2 * np.pi * freq * t[late]),
                             np.cos(2 * np.pi * freq * t[late])])  # fmt: skip
    expected = coupled_loop_response(car, gains, FS, 1e-5, "explicit", np.array([freq]))[0]
    for i, corner in enumerate(car.corner_names):
        s, c = np.linalg.lstsq(basis, out[f"excitation_{corner}"][late], rcond=None)[0]
        measured = (s + 1j * c) / 2e-3  # sin -> 1, so the complex gain is s + j c
        assert abs(measured - expected[i, 0]) < 5e-3 * abs(expected[0, 0]), corner


def test_the_road_model_is_hermitian_and_delays_the_rear():
    car = _full()
    f = np.array([1.0, 5.0])
    s = road_cross_spectrum(car, f, 20.0, 64e-6)
    np.testing.assert_allclose(s, np.conj(np.transpose(s, (0, 2, 1))), rtol=1e-12)
    tau = car.wheelbase / 20.0
    np.testing.assert_allclose(s[:, 0, 2] / s[:, 0, 0], np.exp(2j * np.pi * f * tau), rtol=1e-12)
    assert np.all(np.abs(s[:, 0, 1]) < s[:, 0, 0].real)  # left and right partly coherent


def test_the_tuned_loops_predict_their_simulated_error():
    """On the half car: the tuned gains beat the paper's in the prediction (measured
    0.42-0.46 % against 1.3-1.4 %), and one simulated drive agrees with the prediction
    within a quarter (measured 0.44-0.52 %)."""
    car = _half()
    result = tune_vehicle_loops(car, check_s=30.0)
    assert result.spectral_radius < 1.0
    for corner, row in result.per_wheel.items():
        assert row["error_pct"] < 0.5 * result.paper_error_pct[corner], corner
        simulated = result.simulated_error_pct[corner]
        assert abs(simulated - row["error_pct"]) < 0.25 * row["error_pct"], corner
    kp, _, kd = result.gains()
    assert all(d <= 0.2 + 1e-12 for d in kd) and all(p <= 91.0 + 1e-9 for p in kp)
    errors = vehicle_loop_errors(car, result.gains(), FS)
    np.testing.assert_allclose(100 * errors, [r["error_pct"] for r in result.per_wheel.values()],
                               rtol=1e-9)  # fmt: skip


def test_tune_a_half_car_from_the_command_line(capsys, tmp_path):
    """tune -o writes a gains file of a set per wheel, which reconstruct --gains runs."""
    from equiroad.io.csv import write_csv

    model_file = tmp_path / "half.toml"
    model_file.write_text(HALF_CAR)
    gains = tmp_path / "gains.json"
    code = main(["tune", "--model", str(model_file), "--analytic", "-o", str(gains), "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    summary = json.loads(out)
    assert set(summary["per_wheel"]) == {"F", "R"} and summary["spectral_radius"] < 1.0
    written = json.loads(gains.read_text())
    assert written["per_wheel"]["R"]["kd"] == summary["per_wheel"]["R"]["kd"]
    car = _half()
    t = np.arange(3000) / FS
    roads = {c: 1e-3 * np.sin(2 * np.pi * 3.0 * t) * np.minimum(t, 1.0) for c in car.corner_names}
    responses = simulate_vehicle(roads, FS, car)
    write_csv(tmp_path / "drive.csv", {"time": t} | {f"accel_unsprung_{c}":
                                                     responses[f"accel_unsprung_{c}"]
                                                     for c in car.corner_names})  # fmt: skip
    code = main(["reconstruct", str(tmp_path / "drive.csv"), "-o", str(tmp_path / "h.csv"),
                 "--model", str(model_file), "--gains", str(gains), "--json"])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    assert json.loads(out)["method"] == "vrpc"
    code = main(
        [
            "reconstruct",
            str(tmp_path / "drive.csv"),
            "-o",
            str(tmp_path / "i.csv"),
            "--model",
            str(model_file),
            "--gains",
            str(gains),
            "--method",
            "inverse",
        ]
    )
    _, err = capsys.readouterr()
    assert code == 2 and "--gains: Virtual RPC's" in err
    code = main(["tune", "--model", str(model_file)])
    _, err = capsys.readouterr()
    assert code == 2 and "tuned analytically (--analytic)" in err
