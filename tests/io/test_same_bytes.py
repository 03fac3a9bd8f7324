"""A MATLAB or MDF4 file written twice from the same data is the same bytes (their
headers carried the moment they were written), and their readers still know them.
Every other writable format was already so (checked by writing each twice)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording


def test_the_same_data_give_the_same_mat_bytes(tmp_path):
    import time

    from scipy import io

    rec = Recording([Channel("accel_unsprung", np.sin(np.arange(500) / 7.0), 100.0, "m/s2")])
    first = write_recording(tmp_path / "a.mat", rec)
    time.sleep(1.1)  # the header's date had a resolution of a second
    second = write_recording(tmp_path / "b.mat", rec)
    assert first.read_bytes() == second.read_bytes()
    assert first.read_bytes().startswith(b"MATLAB 5.0 MAT-file")
    assert_allclose(io.loadmat(first)["accel_unsprung"].ravel(), rec.channels[0].values)
    assert_allclose(read_recording(first).channels[0].values, rec.channels[0].values)


def test_the_same_data_give_the_same_mdf_bytes(tmp_path):
    """asammdf stamps the moment it saves into the file's history (and its header's
    start): both fixed, the same data are the same bytes, and readable as before."""
    import time

    import pytest

    pytest.importorskip("asammdf", reason="needs the mdf extra")
    rec = Recording([Channel("accel_unsprung", np.sin(np.arange(500) / 7.0), 100.0, "m/s2")])
    first = write_recording(tmp_path / "a.mf4", rec)
    time.sleep(1.1)
    second = write_recording(tmp_path / "b.mf4", rec)
    assert first.read_bytes() == second.read_bytes()
    assert_allclose(read_recording(first).channels[0].values, rec.channels[0].values)
