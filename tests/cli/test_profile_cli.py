"""reconstruct --profile-out: a drive at a varying speed, with a stop, written over
distance; every bad speed a one-line error with exit 2 and nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.road.speed import distance_travelled

FS = 1000.0


def _profile(x):
    return 0.01 * np.sin(2 * np.pi * 0.1 * x) + 0.002 * np.sin(2 * np.pi * 1.3 * x)


@pytest.fixture
def drive(tmp_path):
    """40 s from rest: 20 m/s, a stop at 20-24 s, then 15 m/s; speed logged in km/h."""
    t = np.arange(40000) / FS
    v = np.interp(t, [0, 15, 20, 24, 28, 40], [20, 20, 0, 0, 15, 15])
    h = _profile(distance_travelled(v, FS))
    h *= np.clip(t / 0.5, 0, 1)  # from rest
    accel = equiroad.simulate(h, FS).accel_unsprung
    path = write_csv(tmp_path / "drive.csv", {"time": t, "FL": accel, "FR": accel,
                                              "speed_kmh": 3.6 * v})  # fmt: skip
    return path, t, v


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_profile_of_a_drive_with_a_stop(capsys, tmp_path, drive):
    path, _, _ = drive
    out, road = tmp_path / "h.csv", tmp_path / "road.csv"
    code, stdout, err = run(capsys, "reconstruct", path, "-o", out, "--column", "FL",
                            "--speed-channel", "speed_kmh", "--profile-out", road,
                            "--record", "from-rest", "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)["profile"]
    (stop,) = summary["standstills"]
    assert stop["start_m"] == pytest.approx(349.875, abs=0.05)
    assert "no profile there" in err
    columns = read_csv(road).columns
    assert list(columns) == ["distance", "elevation"]
    x, z = columns["distance"], columns["elevation"]
    np.testing.assert_allclose(np.diff(x), 0.05, rtol=1e-6)
    away = (np.abs(x - 350.0) > 5.0) & (x > 20.0) & (x < x[-1] - 10.0)
    # the reconstruction's own error (the default inverse, from rest) included: 0.2 %
    error = z[away] - _profile(x[away])
    assert np.sqrt(np.mean(error**2)) < 0.01 * np.std(_profile(x[away]))


def test_every_channel_on_one_grid_and_never_the_speed(capsys, tmp_path, drive):
    path, _, _ = drive
    road = tmp_path / "road.csv"
    code, _, err = run(capsys, "reconstruct", path, "-o", tmp_path / "h.csv", "--all",
                       "--speed-channel", "speed_kmh", "--profile-out", road)  # fmt: skip
    assert code == 0, err
    assert list(read_csv(road).columns) == ["distance", "elevation_FL", "elevation_FR"]
    assert "speed_kmh" not in read_csv(tmp_path / "h.csv").columns


def test_a_speed_file_and_a_constant(capsys, tmp_path, drive):
    path, t, v = drive
    speeds = write_csv(tmp_path / "gps.csv", {"time": t[::100], "speed": v[::100]})
    for flag in (["--speed-file", speeds], ["--speed", "20"]):
        road = tmp_path / f"road{len(flag[1].__str__())}.csv"
        code, _, err = run(capsys, "reconstruct", path, "-o", tmp_path / f"{road.stem}.h.csv",
                           "--column", "FL", *flag, "--profile-out", road)  # fmt: skip
        assert code == 0, err
        assert road.exists()


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--profile-out", "{road}"], "--profile-out: needs a speed"),
        (["--speed-channel", "FR", "--profile-out", "{road}"],
         r"drive.csv: channel 'FR': is negative .* at t = .* s: reversing"),
        (["--speed-channel", "nope", "--profile-out", "{road}"], "nope"),
        (["--speed", "20", "--speed-channel", "speed_kmh"], "--speed-channel: give one speed"),
        (["--speed-channel", "speed_kmh", "--profile-out", "{road}", "--spacing", "0"],
         "spacing: must be a positive length"),
    ],
)  # fmt: skip
def test_bad_speeds_are_one_line_errors_and_write_nothing(capsys, tmp_path, drive, flags, message):
    path, _, _ = drive
    out, road = tmp_path / "h.csv", tmp_path / "road.csv"
    flags = [f.format(road=road) for f in flags]
    code, _, err = run(capsys, "reconstruct", path, "-o", out, "--column", "FL", *flags)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    import re

    assert re.search(message, err), err
    assert not out.exists() and not road.exists()


def test_a_unit_that_is_not_a_speed(capsys, tmp_path):
    """An MDF or TDMS channel carries its unit: m/s2 is not a speed."""
    from equiroad.io.recording import Channel
    from equiroad.workflows.profiles import speed_of_channel

    with pytest.raises(equiroad.InputError, match="unit 'm/s2' does not fit a vehicle speed"):
        speed_of_channel(Channel("v", np.ones(10), 10.0, "m/s2"), "log.mf4: channel 'v'")
    _, v = speed_of_channel(Channel("v", np.full(10, 36.0), 10.0, "km/h"), "x")
    np.testing.assert_allclose(v, 10.0)
    _, v = speed_of_channel(Channel("v_mph", np.full(10, 10.0), 10.0, ""), "x")
    np.testing.assert_allclose(v, 4.4704)


def test_drive_simulate_reconstruct_profile_on_the_command_line(capsys, tmp_path):
    """The loop closed with the stable files: a profile driven at 15 m/s, simulated,
    reconstructed from its wheel acceleration and mapped back (measured: 0.3 % RMS of
    the profile, 20 m from the ends)."""
    x = np.arange(0.0, 600.0, 0.05)
    # faded in over 10 m: a record from rest starts on a flat road (a slope at t = 0 is a
    # jump of h' the causal inverse does not see from rest: 0.075 mm/s of drift)
    z = _profile(x) * np.clip(x / 10.0, 0.0, 1.0)
    profile = write_csv(tmp_path / "p.csv", {"distance": x, "elevation": z})
    driven, responses = tmp_path / "d.csv", tmp_path / "r.csv"
    code, stdout, err = run(capsys, "drive", profile, "-o", driven, "--speed", "15", "--json")
    assert code == 0, err
    assert json.loads(stdout)["distance_m"] == pytest.approx(599.95, abs=0.02)
    assert list(read_csv(driven).columns) == ["time", "excitation", "excitation_rate"]
    assert run(capsys, "simulate", driven, "-o", responses)[0] == 0
    back = tmp_path / "back.csv"
    code, _, err = run(capsys, "reconstruct", responses, "-o", tmp_path / "h.csv", "--speed",
                       "15", "--profile-out", back, "--record", "from-rest")  # fmt: skip
    assert code == 0, err
    columns = read_csv(back).columns
    inner = (columns["distance"] > 20.0) & (columns["distance"] < 580.0)
    error = columns["elevation"][inner] - np.interp(columns["distance"][inner], x, z)
    assert np.sqrt(np.mean(error**2)) < 0.01 * np.std(z)


@pytest.mark.parametrize(
    ("flags", "message"),
    [([], "give one speed: --speed or --speed-file"),
     (["--speed", "10", "--speed-file", "x.csv"], "give one speed"),
     (["--speed", "10", "--envelope", "0.2", "--envelope-form", "box"],
      "envelope: must be moving-average or lowpass")],
)  # fmt: skip
def test_drive_errors(capsys, tmp_path, flags, message):
    x = np.arange(0.0, 50.0, 0.05)
    profile = write_csv(tmp_path / "p.csv", {"distance": x, "elevation": _profile(x)})
    code, _, err = run(capsys, "drive", profile, "-o", tmp_path / "d.csv", *flags)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "d.csv").exists()


def test_deenvelope_is_stated(capsys, tmp_path, drive):
    path, _, _ = drive
    road = tmp_path / "road.csv"
    code, stdout, err = run(capsys, "reconstruct", path, "-o", tmp_path / "h.csv", "--column",
                            "FL", "--speed-channel", "speed_kmh", "--profile-out", road,
                            "--deenvelope", "0.2", "--json")  # fmt: skip
    assert code == 0, err
    profile = json.loads(stdout)["profile"]
    assert profile["deenveloped_m"] == 0.2 and "0.2 m moving average inverted" in profile["what"]
