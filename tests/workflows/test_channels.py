"""Which channels a command takes and which model each gets: aliases, patterns, --all
taking accelerations only, model tables in any case, a table that matches nothing."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.errors import InputError, InputWarning
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.recording import Channel, Recording
from equiroad.workflows.channels import model_for, select_channels

FS = 1000.0


def _recording():
    t = np.arange(2000)
    return Recording([Channel("WheelFL_acc", t * 1.0, FS, "m/s2"),
                      Channel("WheelFR_acc", t * 2.0, FS, "g"),
                      Channel("accel_sprung", t * 3.0, FS, "m/s2"),
                      Channel("Travel_FL", t * 4.0, FS, "mm")])  # fmt: skip


def test_aliases_patterns_and_names():
    rec = _recording()
    (one,) = select_channels(rec, ["FR=WheelFR_acc"], False)
    assert one.name == "FR" and one.unit == "g" and one.values[1] == 2.0
    assert [c.name for c in select_channels(rec, ["Wheel*"], False)] == ["WheelFL_acc",
                                                                         "WheelFR_acc"]  # fmt: skip
    with pytest.raises(InputError, match=r"no channel matches 'Rad\*'"):
        select_channels(rec, ["Rad*"], False)
    with pytest.raises(InputError, match="'WheelFL_acc' is taken twice"):
        select_channels(rec, ["Wheel*", "WheelFL_acc"], False)


def test_all_takes_the_wheel_accelerations_and_says_what_it_skipped():
    with pytest.warns(InputWarning, match=r"skipped accel_sprung \(another response than a "
                                          r"wheel's acceleration\), Travel_FL \(mm\)"):  # fmt: skip
        taken = select_channels(_recording(), None, True)
    assert [c.name for c in taken] == ["WheelFL_acc", "WheelFR_acc"]


def test_model_tables_in_any_case():
    models = {"default": "shared", "rl": "rear left"}
    assert model_for(models, "RL") == ("rear left", "rl")
    assert model_for(models, "FL") == ("shared", "default")


def test_the_command_line_records_each_channel_s_model(tmp_path, capsys):
    """A table in lower case matches its channel; one that matches no channel is said;
    --json names every channel's model and table."""
    t = np.arange(3000) / FS
    h = np.clip(t / 0.5, 0, 1) * 0.003 * np.sin(2 * np.pi * 3 * t)
    accel = equiroad.simulate(h, FS).accel_unsprung
    source = write_csv(tmp_path / "car.csv", {"time": t, "FL": accel, "RL": accel})
    model = tmp_path / "car.toml"
    model.write_text(
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
        "[quarter_car.rl]\nsprung_mass = 300.0\n[quarter_car.RRR]\nsprung_mass = 310.0\n"
    )
    out = tmp_path / "h.csv"
    assert main(["reconstruct", str(source), "-o", str(out), "--all", "--model", str(model),
                 "--json"]) == 0  # fmt: skip
    captured = capsys.readouterr()
    assert "model table [quarter_car.RRR] matches no channel taken (FL, RL)" in captured.err
    channels = {c["channel"]: c["model"] for c in json.loads(captured.out)["channels"]}
    assert channels["FL"]["table"] == "default" and channels["FL"]["sprung_mass"] == 400.0
    assert channels["RL"]["table"] == "rl" and channels["RL"]["sprung_mass"] == 300.0
    assert main(["reconstruct", str(source), "-o", str(tmp_path / "h2.csv"), "--column",
                 "front=FL", "--model", str(model)]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "model: QuarterCar, the shared one" in text
    assert list(read_csv(tmp_path / "h2.csv").columns)[1] == "excitation"


def test_convert_gives_units(tmp_path, capsys):
    t = np.arange(300) / FS
    source = write_csv(tmp_path / "a.csv", {"time": t, "FL": np.ones(t.size)})
    out = tmp_path / "b.csv"
    assert main(["convert", str(source), str(out), "--units", "FL=g"]) == 0
    assert read_csv(out).units == {"FL": "g"}
    assert main(["convert", str(source), str(tmp_path / "c.csv"), "--units", "XX=g"]) == 2
    assert "has no channel 'XX'" in capsys.readouterr().err
