"""The whole car's roads over distance: every corner's profile with its low band applied
over distance, the rear tracks checked against the front ones, and the flags' refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from equiroad.analysis.metrics import band_filter
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.model_file import vehicle_model_text
from equiroad.methods.conditioning.steps import zero_phase_highpass
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road
from tests.models.test_vehicle import _full

FS = 500.0
SPEED = 18.0  # the wheelbase (2.7 m) is 75 samples


def _drive(car, seconds=60.0, seed=3):
    """Mid-drive on a class C road, each rear wheel on its front wheel's track a wheelbase
    later; the wheels' accelerations in g with gravity and 1 % noise."""
    lag = round(car.wheelbase / SPEED * FS)
    n = round(seconds * FS)
    roads = {}
    for k, side in enumerate("LR"):
        track = gaussian_road(SPEED, (n + lag) / FS, FS, gd_of_class("C"), 2.0, seed + k)
        roads[f"F{side}"], roads[f"R{side}"] = track[lag:], track[:n]
    responses = simulate_vehicle(roads, FS, car)
    rng = np.random.default_rng(1)
    wheels = {}
    for c in car.corner_names:
        clean = responses[f"accel_unsprung_{c}"]
        noisy = clean + 0.01 * np.std(clean) * rng.standard_normal(n)
        wheels[f"accel_unsprung_{c}"] = noisy / 9.80665 + 1.0
    return roads, wheels


def test_every_corner_over_distance_and_the_rear_tracks_against_the_front(tmp_path, capsys):
    """At 18 m/s, mid-drive, the wheels in g with gravity: each corner's profile against
    its true road over distance, high-passed alike at the profile's low band (0.2 Hz /
    18 m/s = 0.011 cycles/m), in 0.05-2 cycles/m, leaving out 40 m at each end.
    Measured: 1.7-2.2 % of the road's RMS (at the cut-off itself, 0.011-2 cycles/m, 9 %:
    the time record's own drift); each rear track repeats its front one a wheelbase
    later (correlation above 0.999)."""
    car = _full(bars=(8000.0, 3000.0))
    roads, wheels = _drive(car)
    model = tmp_path / "car.toml"
    model.write_text(vehicle_model_text(car))
    t = np.arange(roads["FL"].size) / FS
    write_csv(tmp_path / "drive.csv", {"time": t} | wheels)
    profile = tmp_path / "profile.csv"
    code = main(["reconstruct", str(tmp_path / "drive.csv"), "-o", str(tmp_path / "roads.csv"),
                 "--model", str(model), "--units", "g", "--profile-out", str(profile),
                 "--speed", str(SPEED),
                 "--wheelbase", str(car.wheelbase), "--spacing", "0.1", "--json"])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    summary = json.loads(out)
    assert summary["profile"]["low_band_per_m"] == pytest.approx(0.2 / SPEED, rel=1e-6)
    for side in ("left", "right"):
        assert summary["profile"]["axles"][side]["correlation"] > 0.999, summary["profile"]
        assert summary["profile"]["axles"][side]["best_shift_m"] == pytest.approx(
            car.wheelbase, abs=0.2
        )
    written = read_csv(profile)
    x = written.columns["distance"]
    keep = (x > 40.0) & (x < x[-1] - 40.0)
    for corner, road in roads.items():
        truth = np.interp(x, t * SPEED, road)
        truth = zero_phase_highpass(truth, 10.0, summary["profile"]["low_band_per_m"])
        error = written.columns[f"elevation_{corner}"] - truth
        band = (0.05, 2.0)
        spacing_fs = 1.0 / 0.1
        share = np.std(band_filter(error, spacing_fs, band)[keep]) / np.std(
            band_filter(truth, spacing_fs, band)[keep]
        )
        assert share < 0.03, (corner, share)


def test_the_whole_cars_profile_flags_are_checked_before_any_work(tmp_path, capsys):
    car = _full()
    roads, wheels = _drive(car, seconds=20.0)
    model = tmp_path / "car.toml"
    model.write_text(vehicle_model_text(car))
    write_csv(tmp_path / "drive.csv", {"time": np.arange(roads["FL"].size) / FS} | wheels)
    base = ["reconstruct", str(tmp_path / "drive.csv"), "-o", str(tmp_path / "r.csv"), "--model",
            str(model)]  # fmt: skip
    cases = [
        (["--profile-out", str(tmp_path / "p.csv")], "needs one speed"),
        (["--profile-out", str(tmp_path / "p.txt"), "--speed", "18"], "a profile is written as"),
        (["--wheelbase", "2.7"], "--wheelbase: is --profile-out's"),
        (["--profile-out", str(tmp_path / "p.csv"), "--speed-channel", "v"],
         "--speed-channel: not for a whole car yet"),
    ]  # fmt: skip
    for flags, message in cases:
        code = main(base + flags)
        err = capsys.readouterr().err
        assert code == 2 and message in err, (flags, err)
        assert not (tmp_path / "r.csv").exists() and not (tmp_path / "p.csv").exists()
