"""Non-finite samples, one policy for every format (issue 29): refused in one line by
every command that computes with a channel, listed by info (its statistics of the finite
samples, said), kept by convert; and convert's --column and --rename."""

from __future__ import annotations

import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording


def _with_inf(tmp_path, suffix, other="speed"):
    values = np.linspace(0.0039, 1.0, 1000)
    values[100:150] = -np.inf
    path = tmp_path / f"rig{suffix}"
    ok = np.sin(np.arange(1000) / 10)
    write_recording(path, Recording([Channel("load", values, 200.0, "kN"),
                                     Channel(other, ok, 200.0, "m/s")]))  # fmt: skip
    return path


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_info_counts_them_and_every_other_reader_refuses_them(tmp_path, capsys, suffix):
    if suffix == ".h5":
        pytest.importorskip("h5py", reason="needs the hdf5 extra")
    path = _with_inf(tmp_path, suffix)
    assert main(["info", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    load = next(c for c in json.loads(captured.out)["channels"] if c["name"] == "load")
    assert load["non_finite"] == 50 and load["min"] == pytest.approx(0.0039)
    assert "channel 'load': 50 of 1000 samples are not finite" in captured.err
    with pytest.raises(InputError, match=r"(channel 'load': 50 of 1000 samples are not finite "
                                         r"\(-inf\), the first at t = 0.5 s)|(line 102, column "
                                         r"'load': value -inf is not finite)"):  # fmt: skip
        read_recording(path)


def test_convert_keeps_them_and_takes_columns_and_new_names(tmp_path, capsys):
    pytest.importorskip("h5py", reason="needs the hdf5 extra")
    source = _with_inf(tmp_path, ".csv", "GNSS/speed")
    target = tmp_path / "out.h5"
    # HDF5 names hold no '/': renamed on the way, and only the channels asked for
    assert main(["convert", str(source), str(target), "--column", "GNSS/speed", "--column",
                 "load", "--rename", "GNSS/speed=speed"]) == 0  # fmt: skip
    captured = capsys.readouterr()
    assert "wrote" in captured.out and "50 non-finite samples kept" in captured.err
    got = read_recording(target, non_finite="keep")
    assert sorted(got.names()) == ["load", "speed"]  # HDF5 keeps them by name
    assert np.count_nonzero(np.isinf(got.channel("load").values)) == 50
    assert main(["convert", str(source), str(tmp_path / "x.h5"), "--column", "nope"]) == 2
    assert "--column nope: " in capsys.readouterr().err and not (tmp_path / "x.h5").exists()
