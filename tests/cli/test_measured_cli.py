"""``reconstruct`` on a record as a logger writes it: in g, mid-drive, with an offset and
gravity; the plausibility refusal, the gravity line, --paper, --taper (issue 13)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.cli.app import main
from equiroad.constants import STANDARD_GRAVITY_M_S2 as G
from equiroad.io.csv import read_csv, write_csv
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


@pytest.fixture(scope="module")
def logger_file(tmp_path_factory):
    """20 s of class C at 20 m/s, the first 5 s cut, 0.5 % noise, 0.1 m/s^2 offset and
    +1 g, written in g; and the true excitation under the record."""
    t, h = road_excitation(20.0, 25.0, FS, gd_of_class("C"), seed=5)
    h = fade_ends(t, h)
    accel = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    cut = round(5 * FS)
    accel, h = accel[cut:], h[cut:]
    accel = accel + 0.005 * np.std(accel) * np.random.default_rng(2).standard_normal(accel.size)
    folder = tmp_path_factory.mktemp("logger")
    path = write_csv(
        folder / "drive.csv",
        {"time": np.arange(accel.size) / FS, "accel_unsprung": (accel + 0.1 + G) / G},
    )
    return path, h


def _run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_default_is_right_on_a_logger_file(capsys, tmp_path, logger_file):
    path, h = logger_file
    out = tmp_path / "h.rsp"
    code, stdout, err = _run(capsys, "reconstruct", str(path), "-o", str(out), "--units", "g",
                             "--json")  # fmt: skip
    assert code == 0, err
    assert err.count("\n") == 1 and "is gravity: removed" in err  # one line says so
    summary = json.loads(stdout)
    assert summary["method"] == "inverse" and not summary["drift"]
    channel = summary["channels"][0]
    assert channel["conditioning"]["gravity"] and channel["implausible"] == []
    assert channel["resimulated_accel_error_pct"] < 5
    estimate = equiroad.read_recording(out).channel("excitation").values
    # 20 s only: the first two seconds, where the body's unknown initial state fades,
    # weigh a tenth (measured: 16 % in band there, 0.4-1 % after, 5.1 % over the whole)
    assert float(band_rms(estimate - h, FS)) < 0.06 * float(band_rms(h, FS))
    after = slice(round(2 * FS), None)
    assert float(band_rms((estimate - h)[after], FS)) < 0.015 * float(band_rms(h[after], FS))
    assert np.ptp(estimate) < 1.3 * np.ptp(h)


def test_as_it_is_the_record_is_refused_before_writing(capsys, tmp_path, logger_file):
    """--paper takes the record as it is: gravity integrates to kilometres; the file is
    not written, exit 1, one warning naming the rule; --allow-implausible writes it."""
    path, _ = logger_file
    out = tmp_path / "h.rsp"
    code, _, err = _run(capsys, "reconstruct", str(path), "-o", str(out), "--units", "g",
                        "--paper")  # fmt: skip
    assert code == 1 and not out.exists()
    assert "no road has this excitation: peak to peak" in err and "> 0.5 m" in err
    assert "--allow-implausible writes it" in err
    code, _, err = _run(capsys, "reconstruct", str(path), "-o", str(out), "--units", "g",
                        "--paper", "--allow-implausible")  # fmt: skip
    assert code == 0 and out.exists() and "written anyway" in err


def test_paper_is_vrpc_with_the_paper_gains_on_the_record_as_it_is(capsys, tmp_path):
    t = np.arange(3000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3 * t)
    accel = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    src = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel})
    code, stdout, err = _run(capsys, "reconstruct", str(src), "-o", str(tmp_path / "h.csv"),
                             "--paper", "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "vrpc" and summary["kp"] == 25.0
    assert summary["channels"][0]["conditioning"]["record"] == "from-rest"
    expected = equiroad.reconstruct(
        read_csv(src).column("accel_unsprung"), FS, method="vrpc",
        conditioning=equiroad.Conditioning.as_measured(),
    ).excitation  # fmt: skip
    assert_allclose(read_csv(tmp_path / "h.csv").column("excitation"), expected, atol=1e-12)
    code, _, err = _run(capsys, "reconstruct", str(src), "-o", str(tmp_path / "x.csv"),
                        "--paper", "--method", "kalman")  # fmt: skip
    assert code == 2 and "--paper: is method vrpc" in err


def test_taper_fades_only_the_written_drive(capsys, tmp_path, logger_file):
    path, _ = logger_file
    plain, tapered = tmp_path / "plain.csv", tmp_path / "tapered.csv"
    for out, extra in ((plain, []), (tapered, ["--taper", "1"])):
        code, _, err = _run(capsys, "reconstruct", str(path), "-o", str(out), "--units", "g",
                            *extra)  # fmt: skip
        assert code == 0, err
    a = read_csv(plain).column("excitation")
    b = read_csv(tapered).column("excitation")
    assert b[0] == 0.0 and b[-1] == 0.0
    middle = slice(round(FS), -round(FS))
    assert_allclose(b[middle], a[middle], rtol=1e-9, atol=1e-12)
    code, _, err = _run(capsys, "reconstruct", str(path), "-o", str(tmp_path / "x.csv"),
                        "--units", "g", "--taper", "30")  # fmt: skip
    assert code == 2 and "--taper: tapers of 30 s at both ends do not fit" in err


def test_info_shows_the_offset_and_gravity(capsys, logger_file):
    path, _ = logger_file
    code, stdout, err = _run(capsys, "info", str(path), "--json")
    assert code == 0, err
    channel = json.loads(stdout)["channels"][0]
    mean = channel.get("mean", channel.get("mean_value"))
    assert mean == pytest.approx(1.0 + 0.1 / G, abs=5e-3)  # in the file's unit, g


@pytest.mark.parametrize("method", ["inverse", "vrpc", "rpc", "kalman"])
def test_the_plausibility_rule_judges_every_method(capsys, tmp_path, logger_file, method):
    """The record taken as it is (from rest, its mean kept): 1 g integrates to a parabola
    and every method's estimate is refused, exit 1, nothing written."""
    path, _ = logger_file
    out = tmp_path / f"{method}.csv"
    code, stdout, err = _run(
        capsys, "reconstruct", str(path), "-o", str(out), "--units", "g", "--method", method,
        "--record", "from-rest", "--keep-mean", "--json",
    )  # fmt: skip
    assert code == 1 and not out.exists() and stdout == ""
    assert "no road has this excitation" in err


def test_a_short_record_taken_as_mid_drive_is_warned_about(capsys, tmp_path):
    t = np.arange(2000) / FS
    h = 0.003 * np.sin(2 * np.pi * 7 * t)
    accel = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    src = write_csv(tmp_path / "short.csv", {"time": t, "accel_unsprung": accel})
    code, _, err = _run(capsys, "reconstruct", str(src), "-o", str(tmp_path / "h.csv"))
    assert code == 0 and "a 2 s record taken as mid-drive" in err and "--record event" in err
    code, _, err = _run(capsys, "reconstruct", str(src), "-o", str(tmp_path / "r.csv"),
                        "--record", "from-rest")  # fmt: skip
    assert code == 0 and err == ""
