"""``compare --frf``: the measured frequency responses beside the passive fit, a model
from data and a model file; each model's error in the coherent band, which a wrong model
fails."""

from __future__ import annotations

import json

import numpy as np

from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.io.model_file import golden_car_text
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road
from tests.methods.identification.test_black_box import FS, _noisy, respond


def _rig(tmp_path, responses, h):
    t = np.arange(h.size) / FS
    rig = write_csv(tmp_path / "rig.csv", {"time": t, **responses})
    road = write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    return rig, road


def test_the_active_car_beside_the_golden_car_and_its_model_from_data(tmp_path, capsys):
    """The skyhook car of tests/methods/identification/test_black_box.py (120 s, body at 500 Hz, 1 %
    noise): the passive fit fails (said), the Golden Car it leaves is 114 % off and the
    model from data 0.42 %, measured."""
    h = gaussian_road(15.0, 120.0, FS, gd_of_class("C"), 2.0, 11)
    body = _noisy({"accel_sprung": respond(h)["accel_sprung"]}, 0.01, 1)
    rig, road = _rig(tmp_path, body, h)
    report = tmp_path / "report"
    assert main(["compare", "--frf", str(rig), "--excitation", str(road), "--json",
                 "--report", str(report)]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    assert "ended on its bound" in summary["not_fitted"]["passive fit"]
    got = summary["responses"]["accel_sprung"]["models"]
    assert got["model from data"]["relative_error_pct"] < 1.0
    assert got["Golden Car (prior)"]["relative_error_pct"] > 50.0
    assert summary["best"]["accel_sprung"] == "model from data"
    assert (report / "frf_accel_sprung.png").stat().st_size > 10_000
    assert "largest error (dB)" in (report / "index.html").read_text()


def test_a_passive_car_fits_both_ways_and_a_wrong_model_file_fails(tmp_path, capsys):
    """Table 1's car, wheel and body with 1 % noise, 120 s: measured, the passive fit
    0.53 % (wheel) and 0.75 % (body), the model from data 0.24 % and 0.42 % in each
    coherent band (0.5-30 Hz); the Golden Car given as a model file 92 % and 89 %, so
    the figure can fail."""
    car = QuarterCar.paper()
    h = gaussian_road(15.0, 120.0, FS, gd_of_class("C"), 2.0, 5)
    sim = simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS))
    responses = _noisy({n: getattr(sim, n) for n in ("accel_unsprung", "accel_sprung")}, 0.01, 2)
    rig, road = _rig(tmp_path, responses, h)
    wrong = tmp_path / "golden.toml"
    wrong.write_text(golden_car_text({"k1": 653.0, "k2": 63.3, "c": 6.0, "u": 0.15, "ct": 0.0}))
    assert main(["compare", "--frf", str(rig), "--excitation", str(road), "--model",
                 str(wrong)]) == 0  # fmt: skip
    stdout = capsys.readouterr().out
    assert "accel_unsprung (" in stdout and "golden.toml:" in stdout
    assert main(["compare", "--frf", str(rig), "--excitation", str(road), "--model", str(wrong),
                 "--json"]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    for name in ("accel_unsprung", "accel_sprung"):
        got = summary["responses"][name]["models"]
        assert got["passive fit"]["relative_error_pct"] < 1.0, (name, got)
        assert got["model from data"]["relative_error_pct"] < 1.0, (name, got)
        assert got["golden.toml"]["relative_error_pct"] > 20.0, (name, got)
    assert summary["not_fitted"] == {}


def test_frf_needs_its_excitation(tmp_path, capsys):
    assert main(["compare", "--frf", str(tmp_path / "rig.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--frf and --excitation: give both" in err
