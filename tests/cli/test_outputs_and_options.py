"""Every command's outputs as its help says them and its reader options (issue 29): a
model file is TOML, a survey table CSV or JSON (a wrong extension refused), a drive file
keeps its channels' names, every output gets a "wrote" line, info opens a .crg, survey
takes --units."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.io.formats import read_recording
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road

FS = 500.0


@pytest.fixture(scope="module")
def wheel():
    h = gaussian_road(15.0, 40.0, FS, gd_of_class("C"), 2.0, 3)
    return equiroad.simulate(h, FS).accel_unsprung


def test_a_wrong_output_extension_is_refused_before_any_work(tmp_path, wheel, capsys):
    columns = {"time": np.arange(wheel.size) / FS, "accel_unsprung": wheel}
    source = write_csv(tmp_path / "drive.csv", columns)
    for argv, said in (
        (["identify", str(source), "-o", str(tmp_path / "car.rsp")], "a model file is TOML"),
        (["survey", str(source), "-o", str(tmp_path / "seg.rsp"), "--speed", "15"],
         "the segment table is written as .csv or .json"),
    ):  # fmt: skip
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert said in err and err.count("\n") == 1, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["drive.csv"]  # nothing written


def test_survey_takes_units_and_writes_json(tmp_path, wheel, capsys):
    in_g = wheel / 9.80665
    source = write_csv(tmp_path / "drive.csv", {"time": np.arange(wheel.size) / FS,
                                                "accel_unsprung": in_g})  # fmt: skip
    out = tmp_path / "seg.json"
    assert main(["survey", str(source), "-o", str(out), "--speed", "15", "--units", "g"]) == 0
    rows = json.loads(out.read_text())["segments"]
    assert len(rows) >= 5 and all(row["iso_class"] in "BCD" for row in rows)
    assert f"wrote {out}" in capsys.readouterr().out


def test_a_drive_file_keeps_its_channel_names_and_reconstruct_says_what_it_wrote(
    tmp_path, wheel, capsys
):
    t = np.arange(wheel.size) / FS
    for columns, expected in (({"FL": wheel}, ["FL"]), ({"accel_unsprung": wheel},
                                                        ["excitation"])):  # fmt: skip
        source = write_csv(tmp_path / "drive.csv", {"time": t, **columns}, overwrite=True)
        out = tmp_path / "drive.rsp"
        assert main(["reconstruct", str(source), "-o", str(out), "--force"]) == 0
        assert f"wrote {out}" in capsys.readouterr().out
        assert read_recording(out).names() == expected


def test_info_opens_an_opencrg_surface(capsys):
    pytest.importorskip("pyopencrg", reason="needs the opencrg extra")
    from equiroad.io.opencrg import belgian_block_path

    assert main(["info", str(belgian_block_path()), "--json"]) == 0
    road = json.loads(capsys.readouterr().out)
    assert road["length_m"] == pytest.approx(10.0) and road["width_m"] == pytest.approx(3.4)
    assert road["points"] == [1001, 341]


def test_simulate_reads_a_csv_as_every_command_does(tmp_path, capsys):
    """An excitation in mm under a German header: its unit counts (the CSV path used to
    take the column as metres whatever its header said) and the reader options read it."""
    t = np.arange(2000) / FS
    h_mm = 3.0 * np.sin(2 * np.pi * 2.0 * t)
    rows = [f"{a:.4f};{b:.6f}".replace(".", ",") for a, b in zip(t, h_mm, strict=True)]
    source = tmp_path / "weg.csv"
    source.write_text("Zeit;excitation [mm]\n" + "\n".join(rows) + "\n")
    out = tmp_path / "responses.csv"
    assert main(["simulate", str(source), "-o", str(out), "--time-column", "Zeit",
                 "--delimiter", ";", "--decimal", ","]) == 0  # fmt: skip
    capsys.readouterr()
    expected = equiroad.simulate(h_mm / 1000.0, FS).accel_unsprung
    got = read_recording(out).channel("accel_unsprung").values
    # within the file's 6 decimals of a mm; in metres it would be 1000 times off
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-5 * np.max(np.abs(expected)))


def test_units_per_channel(tmp_path, wheel, capsys):
    """--units FL=g: that channel in g, the other in the file's unit (m/s2)."""
    t = np.arange(wheel.size) / FS
    source = write_csv(tmp_path / "two.csv", {"time": t, "FL": wheel / 9.80665, "FR": wheel})
    out = tmp_path / "roads.csv"
    assert main(["reconstruct", str(source), "-o", str(out), "--all", "--units", "FL=g",
                 "--json"]) == 0  # fmt: skip
    channels = {c["channel"]: c for c in json.loads(capsys.readouterr().out)["channels"]}
    assert channels["FL"]["rms_excitation_m"] == pytest.approx(
        channels["FR"]["rms_excitation_m"], rel=1e-6)  # fmt: skip
    assert main(["reconstruct", str(source), "-o", str(out), "--all", "--units", "FL=furlong",
                 "--force"]) == 2  # fmt: skip
    assert "unknown unit 'FL=furlong'" in capsys.readouterr().err


def test_bad_samples_can_be_refused(tmp_path, wheel, capsys):
    """A 0.5 s dropout of zeros: warned and written by default; refused with
    --bad-samples refuse (exit 2, nothing written), and in a batch with bad_samples."""
    dropped = wheel.copy()
    dropped[5000:5250] = 0.0
    source = write_csv(tmp_path / "drop.csv", {"time": np.arange(wheel.size) / FS,
                                               "accel_unsprung": dropped})  # fmt: skip
    out = tmp_path / "h.csv"
    assert main(["reconstruct", str(source), "-o", str(out), "--bad-samples", "refuse"]) == 2
    err = capsys.readouterr().err
    assert "refused (--bad-samples refuse); nothing written" in err and "10-10.498 s" in err
    assert not out.exists()
    assert main(["reconstruct", str(source), "-o", str(out)]) == 0
    assert "held at 0 (a dropout)" in capsys.readouterr().err and out.exists()
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\nbad_samples = "refuse"\n')
    assert main(["batch", str(source), "-o", str(tmp_path / "b"), "--config", str(config),
                 "--json"]) == 1  # fmt: skip
    (row,) = json.loads(capsys.readouterr().out)["files"]
    assert row["status"].startswith("error:") and "refused (bad_samples = refuse)" in row["status"]
