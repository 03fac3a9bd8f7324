"""The library functions behind simulate, road, classify, iri and convert."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.errors import InputError
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.formats import read_recording
from equiroad.workflows import (
    classify_file,
    convert_recording,
    iri_file,
    read_excitation,
    simulate_file,
    synthesise_road,
)

FS = 500.0


@pytest.fixture
def road_csv(tmp_path):
    t = np.arange(2000) / FS
    return write_csv(tmp_path / "road.csv", {"time": t, "excitation": 0.002 * np.sin(9 * t)})


def test_simulate_file_matches_simulate_in_every_format(road_csv, tmp_path):
    h = read_csv(road_csv).column("excitation")
    expected = equiroad.simulate(h, FS).accel_unsprung
    for name in ("r.csv", "r.rsp", "r.mat"):
        summary = simulate_file(road_csv, tmp_path / name)
        assert summary["samples"] == h.size and summary["fs"] == pytest.approx(FS)
        got = read_recording(tmp_path / name).channel("accel_unsprung")
        # RPC III stores int16 counts: its quantisation is the tolerance
        atol = 1e-3 * np.max(np.abs(expected)) if name.endswith(".rsp") else 1e-9
        assert_allclose(got.values, expected, atol=atol)
    assert_allclose(summary["rms_accel_unsprung"], np.sqrt(np.mean(expected**2)), rtol=1e-9)
    with pytest.raises(InputError, match="output file exists"):
        simulate_file(road_csv, tmp_path / "r.csv")


def test_read_excitation_converts_mm(tmp_path):
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    rec = Recording([Channel("excitation", np.arange(50.0), 100.0, "mm")])
    path = write_recording(tmp_path / "e.mat", rec)
    _, h, rate, fs = read_excitation(path)
    assert_allclose(h, np.arange(50.0) * 1e-3) and rate is None and fs == 100.0


def test_synthesise_road_profile_and_excitation(tmp_path):
    profile = synthesise_road(tmp_path / "p.csv", iso_class="C", length_m=200.0, spacing_m=0.1)
    assert profile["class"] == "C" and profile["samples"] == 2001
    table = read_csv(tmp_path / "p.csv")
    assert list(table.columns) == ["distance", "elevation"]
    assert_allclose(profile["rms_m"], np.std(table.column("elevation")), rtol=1e-9)
    exc = synthesise_road(tmp_path / "e.rsp", gd_n0=2.56e-4, speed_m_s=20, duration_s=5, fs=200)
    assert exc["samples"] == read_recording(tmp_path / "e.rsp").channel("excitation").values.size
    with pytest.raises(InputError, match="give exactly one of --iso-class and --gd"):
        synthesise_road(tmp_path / "x.csv", length_m=10.0, spacing_m=0.1)
    with pytest.raises(InputError, match=r"is written as \.csv"):
        synthesise_road(tmp_path / "x.rsp", iso_class="C", length_m=10.0, spacing_m=0.1)


def test_classify_and_iri_files(reference_data, tmp_path):
    synthesise_road(tmp_path / "p.csv", iso_class="D", length_m=2000.0, spacing_m=0.1, seed=3)
    summary = classify_file(tmp_path / "p.csv", figure=tmp_path / "psd.png")
    assert summary["class"] == "D" and (tmp_path / "psd.png").read_bytes()[:4] == b"\x89PNG"
    bump = reference_data / "wtp46-iri-bump-test" / "bump_profile_dx0.25m.csv"
    result, warnings = iri_file(bump)
    assert result["iri"] > 0 and warnings == []
    with pytest.raises(InputError, match="needs --speed"):
        t = np.arange(1000) / 100.0
        classify_file(write_csv(tmp_path / "e.csv", {"time": t, "excitation": np.sin(t)}))


def test_convert_recording_round_trip(road_csv, tmp_path):
    rec = convert_recording(road_csv, tmp_path / "e.mat")
    back = read_recording(tmp_path / "e.mat").channel("excitation")
    assert_allclose(back.values, rec.channel("excitation").values, rtol=1e-12)
    with pytest.raises(InputError, match="refusing to overwrite the input"):
        convert_recording(road_csv, road_csv, overwrite=True)


def test_info_shows_an_offset_as_the_mean(tmp_path, capsys):
    """1 g of gravity left in an accelerometer shows as its mean (issue 13)."""
    import json

    from equiroad.cli.app import main
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    t = np.arange(4000) / 1000.0
    values = 1.0 + 0.2 * np.sin(2 * np.pi * 3 * t)  # in g
    path = write_recording(tmp_path / "g.mat", Recording([Channel("FL", values, 1000.0, "g")]))
    summary = read_recording(path).summary()["channels"][0]
    assert_allclose(summary["mean"], np.mean(values), rtol=1e-12)
    assert_allclose(summary["rms"], np.sqrt(np.mean(values**2)), rtol=1e-12)
    assert (summary["min"], summary["max"]) == (np.min(values), np.max(values))
    assert main(["info", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["channels"][0]["mean"] == pytest.approx(
        1.0, abs=1e-3
    )
    assert main(["info", str(path)]) == 0
    header, row = capsys.readouterr().out.splitlines()
    assert header.split()[-4:] == ["mean", "RMS", "min", "max"] and row.split()[-4] == "1"
