"""simulate and road read and write every recording format, not only CSV."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording

FS = 500.0


@pytest.fixture
def excitation():
    t = np.arange(2000) / FS
    return t, 0.004 * np.sin(2 * np.pi * 2.5 * t) * np.clip(t, 0, 1)


def test_simulate_from_mat_in_mm_equals_csv_in_m_and_writes_rpc3(capsys, tmp_path, excitation):
    t, h = excitation
    write_csv(tmp_path / "h.csv", {"time": t, "excitation": h})
    write_recording(tmp_path / "h.mat", Recording([Channel("excitation", h * 1e3, FS, "mm")]))
    assert main(["simulate", str(tmp_path / "h.csv"), "-o", str(tmp_path / "a.csv")]) == 0
    assert main(["simulate", str(tmp_path / "h.mat"), "-o", str(tmp_path / "b.mat")]) == 0
    assert main(["simulate", str(tmp_path / "h.mat"), "-o", str(tmp_path / "c.rsp")]) == 0
    capsys.readouterr()
    expected = read_csv(tmp_path / "a.csv")
    got = read_recording(tmp_path / "b.mat")
    assert got.names() == ["accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force"]
    assert got.channel("tyre_force").unit == "N" and got.channel("accel_sprung").fs == FS
    rpc = read_recording(tmp_path / "c.rsp")
    for name in got.names():
        # the CSV holds 12 significant digits
        scale = np.max(np.abs(expected.column(name)))
        assert_allclose(got.channel(name).values, expected.column(name), atol=1e-9 * scale)
        # RPC III stores 16-bit integers with a scale per channel
        assert_allclose(rpc.channel(name).values, expected.column(name), atol=1e-4 * scale)


def test_simulate_takes_the_rate_channel_and_refuses_a_wrong_unit(capsys, tmp_path, excitation):
    t, h = excitation
    hd = np.gradient(h, 1 / FS)
    write_csv(tmp_path / "h.csv", {"time": t, "excitation": h, "excitation_rate": hd})
    rec = Recording([Channel("excitation", h, FS, "m"), Channel("excitation_rate", hd, FS, "m/s")])
    write_recording(tmp_path / "h.mat", rec)
    assert main(["simulate", str(tmp_path / "h.csv"), "-o", str(tmp_path / "a.csv")]) == 0
    assert main(["simulate", str(tmp_path / "h.mat"), "-o", str(tmp_path / "b.csv")]) == 0
    a, b = read_csv(tmp_path / "a.csv"), read_csv(tmp_path / "b.csv")
    assert_allclose(b.column("accel_unsprung"), a.column("accel_unsprung"), rtol=1e-9, atol=1e-9)
    capsys.readouterr()
    bad = Recording([Channel("excitation", h, FS, "m/s2")])
    write_recording(tmp_path / "bad.mat", bad)
    assert main(["simulate", str(tmp_path / "bad.mat"), "-o", str(tmp_path / "c.csv")]) == 2
    err = capsys.readouterr().err
    assert "bad.mat" in err and "'excitation'" in err and "m/s2" in err
    assert not (tmp_path / "c.csv").exists()


def test_road_writes_an_excitation_in_any_format_and_a_profile_as_csv(capsys, tmp_path):
    base = ["road", "--iso-class", "B", "--speed", "20", "--duration", "5", "--fs", "200"]
    assert main([*base, "-o", str(tmp_path / "r.csv")]) == 0
    assert main([*base, "-o", str(tmp_path / "r.mat")]) == 0
    csv = read_csv(tmp_path / "r.csv")
    mat = read_recording(tmp_path / "r.mat").channel("excitation")
    assert mat.unit == "m" and mat.fs == 200.0
    assert_allclose(mat.values, csv.column("excitation"), rtol=1e-9, atol=1e-15)
    capsys.readouterr()
    profile = ["road", "--iso-class", "B", "--length", "100", "--spacing", "0.1"]
    assert main([*profile, "-o", str(tmp_path / "p.mat")]) == 2
    assert "is written as .csv" in capsys.readouterr().err


def test_a_long_simulation_to_csv_is_written_block_by_block_with_the_whole_ones_bytes(tmp_path):
    """Three blocks of 65 536 rows and a part: the CSV is the one write_responses gives
    for the whole simulation, byte for byte, its time starting off zero (a record cut
    from a drive)."""
    from equiroad.models.simulate import simulate
    from equiroad.workflows.simulation import write_responses

    n = 3 * (1 << 16) + 123
    t = 12.5 + np.arange(n) / FS
    h = np.cumsum(np.random.default_rng(5).standard_normal(n)) * 1e-5
    write_csv(tmp_path / "h.csv", {"time": t, "excitation": h})
    assert main(["simulate", str(tmp_path / "h.csv"), "-o", str(tmp_path / "y.csv")]) == 0
    h_read = read_csv(tmp_path / "h.csv").column("excitation")
    columns = simulate(h_read, FS).columns()
    columns["time"] = 12.5 + np.arange(n) / FS
    write_responses(tmp_path / "whole.csv", columns, FS)
    assert (tmp_path / "y.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
