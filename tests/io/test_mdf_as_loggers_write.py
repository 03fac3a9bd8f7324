"""MDF4 files as loggers and tools write them (issue 29): display-name aliases, complex
channels, and CAN or GNSS channels sampled irregularly beside uniform ones."""

from __future__ import annotations

import re

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.errors import InputWarning
from equiroad.io.formats import read_recording

asammdf = pytest.importorskip("asammdf", reason="needs the mdf extra (pip install equiroad[mdf])")


def _logger(path):
    t = np.arange(1000) / 100.0
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.sin(t), t, name="ASAM.M.SCALAR.UBYTE", unit="g",
                               display_names={"Wheel FL": "display"}),
                asammdf.Signal(np.cos(t), t, name="speed", unit="m/s")])  # fmt: skip
    # a GNSS fix type when the receiver sent one: irregular
    fixes = np.cumsum(np.random.default_rng(0).uniform(0.05, 0.15, 100))
    mdf.append([asammdf.Signal(np.ones(100), fixes, name="fix_type")])
    mdf.append([asammdf.Signal(np.exp(1j * t), t, name="phasor")])
    mdf.save(str(path), overwrite=True)
    return path


def test_aliases_complex_and_irregular_channels(tmp_path, capsys):
    path = _logger(tmp_path / "can.mf4")
    with pytest.warns(InputWarning) as said:
        rec = read_recording(path)
    messages = " | ".join(str(w.message) for w in said)
    # one channel per signal, under its own name: the display name is no second channel
    assert rec.names() == ["ASAM.M.SCALAR.UBYTE", "speed", "phasor.re", "phasor.im"]
    assert "channel 'phasor' is complex: read as its parts phasor.re and phasor.im" in messages
    assert "1 irregularly sampled channel(s) left out (fix_type): --resample HZ" in messages
    np.testing.assert_allclose(rec.channel("phasor.im").values[:5], np.sin(np.arange(5) / 100))
    # asked for, the irregular channel is put onto the grid
    with pytest.warns(InputWarning, match="channel 'fix_type': irregular time stamps"):
        again = read_recording(path, resample_hz=20.0)
    assert again.channel("fix_type").fs == 20.0
    capsys.readouterr()
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "Wheel FL" not in out and out.count("ASAM.M.SCALAR.UBYTE") == 1
    assert main(["info", str(path), "--resample", "20"]) == 0  # info takes it too
    assert any(line.startswith("fix_type") and "20 Hz" in line
               for line in capsys.readouterr().out.splitlines())  # fmt: skip


def test_a_clocks_rounded_stamps_read_at_its_rate(tmp_path):
    true_t = np.arange(3000) / 104.7
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.sin(true_t), np.round(true_t, 3), name="acc")])
    mdf.save(str(tmp_path / "imu.mf4"), overwrite=True)
    with pytest.warns(InputWarning, match="uniform 104.7 Hz clock"):
        (channel,) = read_recording(tmp_path / "imu.mf4").channels
    assert channel.fs == pytest.approx(104.7, rel=1e-5)


def test_a_display_name_chooses_its_channel_and_a_shared_one_none(tmp_path, capsys):
    t = np.arange(1000) / 100.0
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.sin(t), t, name="ASAM.M.SCALAR.UBYTE", unit="m/s2",
                               display_names={"accel_unsprung": "display"}),
                asammdf.Signal(np.cos(t), t, name="ASAM.M.A", display_names={"shared": "display"}),
                asammdf.Signal(2 * np.cos(t), t, name="ASAM.M.B",
                               display_names={"shared": "display"})])  # fmt: skip
    mdf.save(str(tmp_path / "a2l.mf4"), overwrite=True)
    rec = read_recording(tmp_path / "a2l.mf4")
    assert rec.names() == ["ASAM.M.SCALAR.UBYTE", "ASAM.M.A", "ASAM.M.B"]
    np.testing.assert_array_equal(rec.channel("accel_unsprung").values, np.sin(t))
    with pytest.raises(
        Exception,
        match=re.escape(
            "'shared' is the display name of several channels: give one of ASAM.M.A, ASAM.M.B"
        ),
    ):
        rec.channel("shared")
    # the display name as --column, on a command
    out = tmp_path / "road.csv"
    code = main(["reconstruct", str(tmp_path / "a2l.mf4"), "-o", str(out), "--column",
                 "accel_unsprung", "--record", "from-rest", "--allow-implausible"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    capsys.readouterr()
    assert main(["convert", str(tmp_path / "a2l.mf4"), str(tmp_path / "a.csv"), "--column",
                 "shared"]) == 2  # fmt: skip
    assert "display name of several channels" in capsys.readouterr().err
