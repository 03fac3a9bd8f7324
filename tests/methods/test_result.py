import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.io.csv import read_csv


@pytest.fixture
def rec():
    fs = 500.0
    t = np.arange(1000) / fs
    measured = equiroad.simulate(0.002 * np.sin(2 * np.pi * 2 * t), fs).accel_unsprung
    return equiroad.reconstruct(measured, fs)


def test_save_writes_the_stable_columns(rec, tmp_path):
    path = rec.save(tmp_path / "r.csv")
    table = read_csv(path)
    assert list(table.columns) == ["time", "excitation", "accel_simulated", "accel_measured"]
    assert_allclose(table.column("excitation"), rec.excitation, rtol=1e-10, atol=1e-15)
    assert table.sample_rate() == pytest.approx(rec.fs)


def test_plot_writes_a_png(rec, tmp_path):
    rec.plot(tmp_path / "r.png")
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_rms_accel_error_definition(rec):
    expected = np.sqrt(np.mean((rec.accel_measured - rec.accel_simulated) ** 2))
    assert rec.rms_accel_error == pytest.approx(expected)
