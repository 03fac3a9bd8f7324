"""A drive that starts standing, stops for 25 s and ends standing, logged in g with
gravity and an offset and a GPS speed that jitters while the car stands: the profile over
distance carries no spike, its peak to peak and every whole 100 m segment's IRI are the
true road's, and a profile that is no road's says where and why."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.road.iri import international_roughness_index
from equiroad.road.iso8608 import gd_of_class, road_profile
from equiroad.road.profile_checks import profile_problems
from equiroad.road.speed import to_profile

FS = 1000.0
#: (duration s, speed from, speed to m/s): stand, drive, stop 25 s, drive, stand.
LEGS = [(15, 0, 0), (10, 0, 20), (40, 20, 20), (8, 20, 0), (25, 0, 0), (10, 0, 20),
        (30, 20, 20), (8, 20, 0), (10, 0, 0)]  # fmt: skip


def _speed(t):
    v, t0 = np.zeros_like(t), 0.0
    for duration, a, b in LEGS:
        inside = (t >= t0) & (t < t0 + duration)
        v[inside] = a + (b - a) * (t[inside] - t0) / duration
        t0 += duration
    return v


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    folder = tmp_path_factory.mktemp("standing")
    t = np.arange(int(sum(leg[0] for leg in LEGS) * FS)) / FS
    v = _speed(t)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) / FS)])
    dist, elev = road_profile(x[-1] + 20, 0.01, gd_of_class("C"), seed=8)
    h = np.interp(x, dist, elev)
    wheel = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    noisy = wheel + 0.005 * np.std(wheel) * np.random.default_rng(3).standard_normal(t.size)
    measured = write_csv(folder / "drive.csv",
                         {"time": t, "accel_unsprung": noisy / 9.80665 + 1.0 + 0.007})  # fmt: skip
    ts = np.arange(0.0, t[-1], 0.1)
    gps = np.abs(np.interp(ts, t, v) + 0.15 * np.random.default_rng(5).standard_normal(ts.size))
    speed = write_csv(folder / "speed.csv", {"time": ts, "speed": gps})
    keep = dist <= x[-1]
    return folder, measured, speed, dist[keep], elev[keep] - elev[0]


def test_no_spike_and_the_true_roads_iri_in_every_segment(drive, capsys):
    folder, measured, speed, true_x, true_z = drive
    out = folder / "p.csv"
    code = main(["reconstruct", str(measured), "-o", str(folder / "h.csv"), "--units", "g",
                 "--speed-file", str(speed), "--profile-out", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0, err
    assert "a standing start: the profile is held flat" in err
    assert "a standing end" in err and "a stop: the profile is interpolated" in err
    assert "no road's" not in err
    profile = read_csv(out)
    x, z = profile.column("distance"), profile.column("elevation")
    truth = np.interp(x, true_x, true_z)
    assert np.ptp(z) <= 1.2 * np.ptp(truth)
    ours = international_roughness_index(x, z, segment_m=100.0).segments
    theirs = international_roughness_index(x, truth, segment_m=100.0).segments
    whole = [(a["iri"], b["iri"]) for a, b in zip(ours, theirs, strict=True)
             if a["end_m"] - a["start_m"] >= 100.0 - 1e-6]  # fmt: skip
    assert len(whole) >= 15
    errors = [abs(a / b - 1) for a, b in whole]
    assert max(errors) < 0.05, errors  # the first and last segments included


def test_a_standing_start_with_gps_creep_is_held_flat_not_extrapolated():
    """The GPS speed's creep put the first moving sample metres from 0; a cubic's
    extrapolation there reached 16 m."""
    fs = 100.0
    t = np.arange(6000) / fs
    v = np.clip((t - 10.0) * 2.0, 0.0, 15.0)
    v[t < 10.0] = 0.6  # a crawl below the threshold: 6 m before the car "moves"
    h = 0.005 * np.sin(2 * np.pi * 1.3 * t)
    road = to_profile(h, fs, v, spacing_m=0.05)
    first = road.standstills[0]
    assert first.kind == "start" and first.end_m > 5.0
    before = road.distance <= first.end_m
    assert np.all(np.abs(road.elevation) <= 0.0051)
    assert np.ptp(road.elevation[before]) < 1e-3  # flat
    assert road.problems == []


def test_a_spike_near_a_stop_is_named_with_its_cause():
    x = np.arange(0.0, 200.0, 0.05)
    z = 0.002 * np.sin(x)
    z[(x > 100.0) & (x < 101.0)] += 1.4
    said = profile_problems(x, z, stops=[(95.0, 99.5)])
    assert len(said) == 2
    assert "slope" in said[0] and "standstill at 95-99.5 m" in said[0]
    assert "peak to peak" in said[1]
    assert profile_problems(x, 0.002 * np.sin(x)) == []


def test_iri_names_a_spike_not_a_unit(tmp_path, capsys):
    x = np.arange(0.0, 200.0, 0.05)
    z = 0.002 * np.sin(x)
    z[x < 1.8] = np.linspace(-16.5, 0.0, int(np.count_nonzero(x < 1.8)))
    spiky = write_csv(tmp_path / "spike.csv", {"distance": x, "elevation": z})
    in_mm = write_csv(tmp_path / "mm.csv", {"distance": x, "elevation": 1000 * 0.004 * np.sin(x)})
    assert main(["iri", str(spiky)]) == 0
    err = capsys.readouterr().err
    assert "slope" in err and "in mm?" not in err
    assert main(["iri", str(in_mm)]) == 0
    assert "in mm?" in capsys.readouterr().err


def test_a_survey_names_a_segment_no_road_has_and_its_standstill(tmp_path, capsys):
    """A wheel channel in g read as m/s^2 would be mild; one whose trend is a ramp of
    metres (a spike where the car crawls) makes a segment's IRI no road's: the survey
    names the segment and the standstill beside it."""
    fs = 200.0
    t = np.arange(int(80 * fs)) / fs
    v = np.interp(t, [0, 10, 12, 40, 42, 80], [0, 0, 15, 15, 0, 0])
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) / fs)])
    dist, elev = road_profile(x[-1] + 20, 0.01, gd_of_class("C"), seed=2)
    h = np.interp(x, dist, elev)
    h[(t > 41.0) & (t < 42.0)] += np.linspace(0.0, 2.0, int(np.count_nonzero((t > 41) & (t < 42))))
    wheel = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    measured = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": wheel})
    speed = write_csv(tmp_path / "v.csv", {"time": t, "speed": v})
    code = main(["survey", str(measured), "-o", str(tmp_path / "s.csv"), "--speed-file",
                 str(speed), "--record", "from-rest"])  # fmt: skip
    err = capsys.readouterr().err
    assert code in (0, 1), err
    said = [line for line in err.splitlines() if "no road's" in line]
    assert said, err
    assert any("standstill" in line or "a standing end" in line for line in said), said
