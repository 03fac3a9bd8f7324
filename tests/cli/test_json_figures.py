"""``--json`` holds figures, never per-sample series: those are columns of the output."""

from __future__ import annotations

import json

import numpy as np

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.road.iso8608 import gd_of_class, road_excitation


def test_an_18_minute_record_gives_a_small_json(tmp_path, capsys):
    """18 min at 100 Hz with the smoother's own band (kalman on the body): the series
    excitation_std was 4.8 MB of JSON; it is a column of the output file."""
    fs = 100.0
    t, h = road_excitation(15.0, 18 * 60.0, fs, gd_of_class("C"), seed=3)
    body = equiroad.simulate(h, fs).accel_sprung
    source = write_csv(tmp_path / "m.csv", {"time": t, "accel_sprung": body})
    out = tmp_path / "h.csv"
    code = main(["reconstruct", str(source), "-o", str(out), "--target", "accel_sprung",
                 "--json"])  # fmt: skip
    text = capsys.readouterr().out
    assert code == 0
    assert len(text.encode()) < 20_000
    doc = json.loads(text)
    details = doc["channels"][0]["details"]
    assert "excitation_std" not in details
    std = read_csv(out).column("excitation_std")
    assert std.size == t.size
    np.testing.assert_allclose(details["excitation_std_median_m"], np.median(std), rtol=1e-6)
