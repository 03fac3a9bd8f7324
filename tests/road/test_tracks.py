"""The rear axle against the front: a four-wheel drive over one road per side, the rear
wheels a wheelbase behind, reconstructed and mapped onto the front axle's distance."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.csv import write_csv
from equiroad.road.drive import drive_profile
from equiroad.road.iso8608 import gd_of_class, road_profile
from equiroad.road.speed import to_profile
from equiroad.road.tracks import axle_agreement

FS = 1000.0
WHEELBASE = 2.7


@pytest.fixture(scope="module")
def car_drive(tmp_path_factory):
    """600 m of class C per side at 15 -> 25 m/s; the rear axle reads each side's road
    2.7 m behind the front (the profile shifted), the paper's car at every corner."""
    t = np.arange(0.0, 35.0, 0.1)
    v = np.interp(t, [0, 35], [15, 25])
    columns = {}
    for side, seed in (("L", 1), ("R", 2)):
        x, z = road_profile(650.0, 0.05, gd_of_class("C"), seed=seed)
        front = drive_profile(x[x >= WHEELBASE] - WHEELBASE, z[x >= WHEELBASE], FS, (t, v))
        rear = drive_profile(x, z, FS, (t, v))
        n = min(front.time.size, rear.time.size)
        for axle, drive in (("F", front), ("R", rear)):
            columns[f"{axle}{side}"] = equiroad.simulate(
                drive.excitation[:n], FS, excitation_rate=drive.excitation_rate[:n]
            ).accel_unsprung
    time = np.arange(n) / FS
    path = tmp_path_factory.mktemp("car") / "car.csv"
    write_csv(path, {"time": time, **columns, "v": np.interp(time, t, v)})
    return path, time, np.interp(time, t, v)


def test_the_rear_repeats_the_front_a_wheelbase_later(car_drive, tmp_path, capsys):
    """Measured: correlation 0.9998 / 0.99998 (left / right) at 2.7 m, RMS differences
    2.0 % / 0.7 % of the front's, the best shift 2.7 m; read at 3.2 m the correlation
    drops to 0.76-0.77, so the check sees a wrong wheelbase."""
    path, _, _ = car_drive
    args = ["reconstruct", str(path), "-o", str(tmp_path / "h.csv"), "--all",
            "--speed-channel", "v", "--profile-out", str(tmp_path / "road.csv"),
            "--wheelbase", str(WHEELBASE), "--json"]  # fmt: skip
    assert main(args) == 0
    axles = json.loads(capsys.readouterr().out)["profile"]["axles"]
    for side, (front, rear) in (("left", ("FL", "RL")), ("right", ("FR", "RR"))):
        check = axles[side]
        assert (check["front"], check["rear"]) == (front, rear)
        assert check["correlation"] > 0.999 and check["relative_difference"] < 0.05
        assert check["best_shift_m"] == pytest.approx(WHEELBASE, abs=0.051)


def test_a_wrong_wheelbase_shows(car_drive):
    path, _, speed = car_drive
    from equiroad.io.csv import read_csv

    columns = read_csv(path).columns
    profiles = {name: to_profile(equiroad.reconstruct(columns[name], FS).excitation, FS, speed)
                for name in ("FL", "RL")}  # fmt: skip
    right = axle_agreement(profiles["FL"], profiles["RL"], WHEELBASE)
    wrong = axle_agreement(profiles["FL"], profiles["RL"], WHEELBASE + 0.5)
    assert wrong["correlation"] < right["correlation"] - 0.05
    assert wrong["best_shift_m"] == pytest.approx(WHEELBASE, abs=0.051)
    with pytest.raises(InputError, match="wheelbase: must be a positive length"):
        axle_agreement(profiles["FL"], profiles["RL"], 0.0)


def test_wheelbase_needs_the_corners(tmp_path, capsys):
    t = np.arange(5000) / FS
    path = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": np.sin(2 * np.pi * 3 * t)})
    args = ["reconstruct", str(path), "-o", str(tmp_path / "h.csv"), "--speed", "10",
            "--profile-out", str(tmp_path / "road.csv"), "--wheelbase", "2.7"]  # fmt: skip
    assert main(args) == 2
    assert "needs channels FL and RL or FR and RR" in capsys.readouterr().err
    assert not (tmp_path / "h.csv").exists()
