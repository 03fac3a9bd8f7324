"""The held-out check: channels that were not targets, re-simulated from the estimate."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.evidence.validation import validate
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


@pytest.fixture(scope="module")
def drive():
    t, h = road_excitation(20.0, 30.0, FS, gd_of_class("C"), seed=8)
    h = fade_ends(t, h)
    return t, h, equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS))


def test_a_right_estimate_predicts_the_other_channels(drive):
    """From the wheel acceleration, from rest: the body, the travel and the tyre force
    re-simulated agree with their measurements (with offsets added: a static load and
    gravity are not what the estimate predicts). Measured: correlations above 0.99999,
    in-band errors 0.024-0.047 %, damage ratios 0.9975-0.9989."""
    _, _, r = drive
    rec = equiroad.reconstruct(r.accel_unsprung, FS, conditioning=Conditioning("from-rest"))
    held = {"accel_sprung": r.accel_sprung + 9.81, "suspension_deflection":
            r.suspension_deflection - 0.05, "tyre_force": r.tyre_force + 4000.0}  # fmt: skip
    checked = validate(rec, held)
    for name, v in checked.items():
        assert v["correlation"] > 0.9999, name
        assert v["in_band_error_pct"] < 0.5, name
        assert v["damage_ratio"] == pytest.approx(1.0, abs=0.01), name


def test_a_wrong_model_shows(drive):
    """The same measurement inverted with a softer suspension: the body it predicts is
    off, which is how a user sees a wrong model without a true road (measured: 15.4 % in
    band, damage ratio 0.75, correlation 0.991)."""
    _, _, r = drive
    paper = equiroad.QuarterCar.paper()
    soft = equiroad.QuarterCar(**(paper.to_dict() | {"suspension_stiffness": 12000.0}))
    rec = equiroad.reconstruct(r.accel_unsprung, FS, soft, conditioning=Conditioning("from-rest"))
    checked = validate(rec, {"accel_sprung": r.accel_sprung})["accel_sprung"]
    assert checked["in_band_error_pct"] > 10.0


def test_bad_held_out_channels(drive):
    _, _, r = drive
    rec = equiroad.reconstruct(r.accel_unsprung, FS)
    with pytest.raises(InputError, match="is a target"):
        validate(rec, {"accel_unsprung": r.accel_unsprung})
    with pytest.raises(InputError, match="unknown response 'body'"):
        validate(rec, {"body": r.accel_sprung})
    with pytest.raises(InputError, match="samples, the estimate"):
        validate(rec, {"accel_sprung": r.accel_sprung[:-5]})
    with pytest.raises(InputError, match="damage_slope"):
        validate(rec, {"accel_sprung": r.accel_sprung}, damage_slope=0.0)


def test_the_cli_validates(tmp_path, capsys, drive):
    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    t, _, r = drive
    src = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": r.accel_unsprung,
                                         "body": r.accel_sprung})  # fmt: skip
    out = tmp_path / "h.csv"
    args = ["reconstruct", str(src), "-o", str(out), "--record", "from-rest", "--validate",
            "accel_sprung=body", "--damage-slope", "3", "--json"]  # fmt: skip
    assert main(args) == 0
    checked = json.loads(capsys.readouterr().out)["channels"][0]["validation"]["accel_sprung"]
    assert set(checked) >= {"rms_error", "correlation", "in_band_error_pct", "damage_ratio"}
    assert checked["judged_from_s"] == 0.0  # from rest: the whole record
    assert checked["correlation"] > 0.9999
    bad = ["reconstruct", str(src), "-o", str(tmp_path / "x.csv"), "--validate", "body"]
    assert main(bad) == 2 and "--validate: unknown response 'body'" in capsys.readouterr().err


def test_a_mid_drive_check_leaves_out_the_re_simulation_s_start(drive):
    """Taken as mid-drive, the re-simulation starts on a lead-in, not in the car's state:
    the first 2 s are left out. Measured in band: 0.036 % (0.065 % with them). On a
    record of `equiroad road` (not faded in, so its own start is a step the body rings
    from), 0.038 % against 6.6 %."""
    _, _, r = drive
    rec = equiroad.reconstruct(r.accel_unsprung, FS)
    checked = validate(rec, {"accel_sprung": r.accel_sprung})["accel_sprung"]
    assert checked["judged_from_s"] == 2.0
    assert checked["in_band_error_pct"] < 0.5


def test_the_report_shows_the_check(tmp_path, capsys, drive):
    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    t, _, r = drive
    src = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": r.accel_unsprung,
                                         "accel_sprung": r.accel_sprung})  # fmt: skip
    report = tmp_path / "report"
    assert main(["reconstruct", str(src), "-o", str(tmp_path / "h.csv"), "--validate",
                 "accel_sprung", "--report", str(report)]) == 0  # fmt: skip
    page = (report / "index.html").read_text()
    assert "Held-out check: accel_unsprung" in page and "pseudo-damage ratio" in page
    assert (report / "held_out_accel_sprung.png").stat().st_size > 10_000
