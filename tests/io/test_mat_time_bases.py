"""MAT files as MATLAB users write them (issue 29): the time vector by its name in any
case (t, time, timestamps, Time), a matrix of channels whose first column is the time,
a clock's rounded stamps; the refusal names what a time base may be."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import io

from equiroad.errors import InputError, InputWarning
from equiroad.io.mat import read_mat

FS = 200.0


@pytest.mark.parametrize("name", ["t", "Time", "timestamps", "TIME"])
def test_the_time_vector_goes_by_its_name_in_any_case(tmp_path, name):
    t = 1.5 + np.arange(400) / FS
    path = tmp_path / "log.mat"
    io.savemat(path, {name: t, "acc_z": np.sin(t)})
    (channel,) = read_mat(path).channels
    assert channel.name == "acc_z" and channel.fs == pytest.approx(FS)
    assert channel.start_s == pytest.approx(1.5) and channel.values[0] == pytest.approx(np.sin(1.5))


def test_a_matrix_whose_first_column_is_the_time(tmp_path):
    t = np.arange(400) / FS
    path = tmp_path / "matrix.mat"
    io.savemat(path, {"data": np.column_stack([t, 2 * t, 3 * t])})
    channels = read_mat(path).channels
    assert [c.name for c in channels] == ["data_2", "data_3"]
    assert channels[1].fs == pytest.approx(FS) and channels[1].values[10] == pytest.approx(
        3 * t[10]
    )


def test_rounded_stamps_and_the_refusal(tmp_path):
    true_t = np.arange(2000) / 104.7
    path = tmp_path / "rounded.mat"
    io.savemat(path, {"timestamps": np.round(true_t, 3), "x": np.cos(true_t)})
    with pytest.warns(InputWarning, match="uniform 104.7 Hz clock"):
        (channel,) = read_mat(path).channels
    assert channel.fs == pytest.approx(104.7, rel=1e-5)
    io.savemat(path, {"x": np.cos(true_t), "y": np.sin(true_t)})
    with pytest.raises(InputError, match=r"needs a time vector \(a variable named time, t, "):
        read_mat(path)
