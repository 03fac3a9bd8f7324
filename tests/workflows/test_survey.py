"""The survey of a drive at a varying speed with a stop, against the true profile's
IRI and class per 100 m; the CLI's table, JSON, report and errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.road.drive import drive_profile
from equiroad.road.envelope import envelope_moving_average
from equiroad.road.iso8608 import gd_of_class, road_profile
from equiroad.road.segments import segment_table
from equiroad.road.speed import RoadProfile
from equiroad.workflows.survey import survey

FS = 1000.0
#: Not Table 1: an SUV-like car.
CAR = equiroad.QuarterCar(45.0, 550.0, 2.1e5, 150.0, 3.3e4, 3100.0)


@pytest.fixture(scope="module")
def drive():
    """2 km of class C, enveloped over 0.2 m, driven 10 -> 30 -> 0 (4 s stop) -> 20 ->
    30 m/s: the wheel acceleration at 1 kHz, the speed, and the true segments."""
    x, z = road_profile(2000.0, 0.05, gd_of_class("C"), seed=4)
    t = np.arange(0.0, 140.0, 0.1)
    v = np.interp(t, [0, 20, 30, 40, 44, 50, 80, 140], [10, 10, 30, 0, 0, 20, 30, 30])
    driven = drive_profile(x, z, FS, (t, v), envelope_m=0.2)
    accel = equiroad.simulate(driven.excitation, FS, CAR,
                              excitation_rate=driven.excitation_rate).accel_unsprung  # fmt: skip
    enveloped = envelope_moving_average(z - z[0], 0.05, 0.2)
    truth = segment_table(RoadProfile(x - x[0], enveloped, 0.05), 100.0)
    surface = segment_table(RoadProfile(x - x[0], z - z[0], 0.05), 100.0)
    time = np.arange(accel.size) / FS
    return time, accel, np.interp(time, t, v), truth, surface


def _write(tmp_path, time, accel, speed, name="drive.csv"):
    distance = np.cumsum(speed) / FS
    return write_csv(tmp_path / name, {"time": time, "accel_unsprung": accel, "v": speed,
                                       "lat": 48.1 + 9e-6 * distance,
                                       "lon": 11.5 + 6e-6 * distance})  # fmt: skip


@pytest.mark.parametrize(("noise", "bound_pct"), [(0.0, 3.0), (0.02, 8.0)])
def test_iri_and_class_per_100_m(tmp_path, drive, noise, bound_pct):
    """Measured (the default: mid-drive, the inverse, the true car): noise-free the IRI
    of every segment within 1.38 % (the stop's segment; the others 0.1-0.23 %), with 2 %
    noise within 1.81 %; every class right (C). The table is in docs/guide/roads.md."""
    time, accel, speed, truth, _ = drive
    noisy = accel + noise * np.std(accel) * np.random.default_rng(1).standard_normal(accel.size)
    result = survey(_write(tmp_path, time, noisy, speed), speed_channel="v",
                    models={"default": CAR})  # fmt: skip
    assert len(result.segments) == len(truth) == 20
    for got, true in zip(result.segments, truth, strict=True):
        assert got["start_m"] == true["start_m"]
        assert got["iri"] == pytest.approx(true["iri"], rel=bound_pct / 100)
        assert got["iso_class"] == true["iso_class"] == "C"
    stops = [row["start_m"] for row in result.segments if row["standstill"]]
    assert stops == [500.0]
    assert result.segments[0]["speed_m_s"] == pytest.approx(10.0, rel=1e-6)
    assert result.segments[-1]["speed_m_s"] == pytest.approx(30.0, rel=1e-6)


def test_the_command_writes_the_table_the_json_and_the_report(tmp_path, drive, capsys):
    time, accel, speed, _, _ = drive
    source = _write(tmp_path, time, accel, speed)
    out, report = tmp_path / "segments.csv", tmp_path / "report"
    args = ["survey", str(source), "-o", str(out), "--speed-channel", "v", "--lat", "lat",
            "--lon", "lon", "--report", str(report), "--json"]  # fmt: skip
    assert main(args) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert "no profile there" in captured.err
    assert summary["output"] == str(out) and summary["total_iri"] > 0
    first = summary["segments"][0]
    for key in ("start_m", "end_m", "iri", "iso_class", "gd_n0", "speed_m_s", "lat_start"):
        assert key in first
    lines = out.read_text().splitlines()
    assert lines[0].split(",")[:7] == ["start_m", "end_m", "iri_m_km", "gd_n0_m3", "iso_class",
                                        "speed_m_s", "standstill"]  # fmt: skip
    assert len(lines) == 21 and lines[1].split(",")[4] in "ABCDEFGH"
    assert {p.name for p in report.iterdir()} >= {
        "index.html",
        "survey_accel_unsprung.png",
        "route.png",
    }


@pytest.mark.parametrize(
    ("flags", "message"),
    [(["--speed-channel", "speed"], "speed"),
     (["--speed-channel", "v", "--lat", "lat"], "give both --lat and --lon"),
     ([], "give one speed"),
     (["--speed-channel", "v", "--segment", "0"], "segment: must be a positive length")],
)  # fmt: skip
def test_bad_survey_input_is_one_line_and_writes_nothing(tmp_path, drive, capsys, flags,
                                                         message):  # fmt: skip
    time, accel, speed, _, _ = drive
    n = 20000
    source = _write(tmp_path, time[:n], accel[:n], speed[:n])
    out = tmp_path / "segments.csv"
    assert main(["survey", str(source), "-o", str(out), *flags]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_four_wheels_and_the_mean_roughness(tmp_path, drive):
    """--all surveys every wheel (never the speed or GPS channels); the route's IRI is
    the mean of the wheels' (the Mean Roughness Index of left and right tracks)."""
    time, accel, speed, _, _ = drive
    n = 40000
    distance = np.cumsum(speed[:n]) / FS
    source = write_csv(tmp_path / "car.csv", {
        "time": time[:n], "FL": accel[:n], "FR": 0.5 * accel[:n], "v": speed[:n],
        "lat": 48.1 + 9e-6 * distance, "lon": 11.5 + 6e-6 * distance,
    })  # fmt: skip
    result = survey(source, speed_channel="v", all_channels=True, latitude="lat",
                    longitude="lon", models={"default": CAR})  # fmt: skip
    assert [c.channel for c in result.channels] == ["FL", "FR"]
    fl, fr = (c.total_iri for c in result.channels)
    assert fr == pytest.approx(0.5 * fl, rel=0.02)  # a linear chain: half the road
    assert result.total_iri == pytest.approx(0.5 * (fl + fr))
    from equiroad.workflows.survey import write_segments

    out = write_segments(tmp_path / "s.csv", result)
    lines = out.read_text().splitlines()
    assert lines[0].startswith("channel,start_m") and lines[1].startswith("FL,")
    assert sum(line.startswith("FR,") for line in lines) == len(result.channels[1].segments)


def test_deenveloped_against_the_surface(tmp_path, drive):
    """The enveloped profile's IRI reads 1.40 % below the surface's on average (2.69 %
    at most); with the 0.2 m average inverted, -0.18 % (1.62 % at most, the stop's two
    segments; 1.27 % with the low band cut in time only, which loses the long waves
    there: tests/road/test_drive.py), measured."""
    time, accel, speed, _, surface = drive
    source = _write(tmp_path, time, accel, speed)
    errors = {}
    for deenvelope in (None, 0.2):
        result = survey(source, speed_channel="v", models={"default": CAR},
                        deenvelope_m=deenvelope)  # fmt: skip
        errors[deenvelope] = np.array([got["iri"] / true["iri"] - 1 for got, true
                                       in zip(result.segments, surface, strict=True)])  # fmt: skip
    assert np.mean(errors[None]) < -0.01
    assert abs(np.mean(errors[0.2])) < 0.004 and np.max(np.abs(errors[0.2])) < 0.02


def test_a_drive_as_a_logger_writes_it(tmp_path, drive, capsys):
    """The drive cut 15 s in (mid-drive) and ending abruptly 3.3 s early, 1 g of gravity
    and a 0.05 m/s² offset on it, in g, 2 % noise, speed in km/h, exported with
    semicolons and decimal commas under a German time header; surveyed with the car's
    model file. Measured: every whole segment's IRI within 1.15 % of the true profile's
    (the stop's), the record's last, a 50 m stub cut off mid-wave, +9.7 %; every class
    C. The speed and the acceleration are told apart without --column."""
    time, accel, speed, _, _ = drive
    from equiroad.road.iso8608 import gd_of_class, road_profile

    start, stop = 15000, accel.size - 3333
    a = accel[start:stop]
    rng = np.random.default_rng(3)
    in_g = (a + 9.80665 + 0.05 + 0.02 * np.std(a) * rng.standard_normal(a.size)) / 9.80665
    rows = [f"{t:.6f};{g:.8f};{v:.4f}".replace(".", ",") for t, g, v in
            zip(time[: a.size], in_g, 3.6 * speed[start:stop], strict=True)]  # fmt: skip
    source = tmp_path / "logger.csv"
    source.write_text("Zeit [s];Rad VL [g];v_kmh\n" + "\n".join(rows) + "\n")
    model = tmp_path / "car.toml"
    keys = ("unsprung_mass", "sprung_mass", "tyre_stiffness", "tyre_damping",
            "suspension_stiffness", "suspension_damping")  # fmt: skip
    model.write_text("[quarter_car]\n" + "".join(f"{k} = {float(getattr(CAR, k))}\n" for k in keys))
    out = tmp_path / "segments.csv"
    assert main(["survey", str(source), "-o", str(out), "--speed-channel", "v_kmh",
                 "--time-column", "Zeit", "--model", str(model), "--json"]) == 0  # fmt: skip
    rows_out = json.loads(capsys.readouterr().out)["segments"]
    x, z = road_profile(2000.0, 0.05, gd_of_class("C"), seed=4)
    keep = x >= 150.0  # 15 s at 10 m/s
    truth = segment_table(RoadProfile(x[keep] - 150.0, envelope_moving_average(
        z[keep] - z[keep][0], 0.05, 0.2), 0.05), 100.0)  # fmt: skip
    errors = [got["iri"] / true["iri"] - 1 for got, true in zip(rows_out, truth, strict=False)]
    assert all(abs(e) < 0.02 for e in errors[:-1])
    assert abs(errors[-1]) < 0.15
    assert {row["iso_class"] for row in rows_out} == {"C"}


def test_a_dropout_is_said_with_its_segment_and_marks_it(tmp_path, drive, capsys):
    """Half a second of zeros at 100 s (the logger dropped out): the warning names its
    times, its distance and the segment it lies in; the JSON marks that segment and no
    other; --bad-samples refuse writes nothing, exit 2."""
    time, accel, speed, _, _ = drive
    dropped = accel.copy()
    at = int(100.0 * FS)
    dropped[at : at + 500] = 0.0
    source = _write(tmp_path, time, dropped, speed)
    out = tmp_path / "segments.csv"
    assert main(["survey", str(source), "-o", str(out), "--speed-channel", "v",
                 "--json"]) == 0  # fmt: skip
    captured = capsys.readouterr()
    rows = json.loads(captured.out)["segments"]
    distance = np.cumsum(speed) / FS
    d0, d1 = distance[at], distance[at + 499]
    marked = [r for r in rows if r["bad_samples"]]
    assert marked and all(r["start_m"] <= d1 and r["end_m"] >= d0 for r in marked)
    assert len(marked) <= 2
    assert "zeros samples at 100-100.499 s" in captured.err
    assert f"{marked[0]['start_m']:.6g}-{marked[0]['end_m']:.6g} m" in captured.err
    refused = tmp_path / "refused.csv"
    assert main(["survey", str(source), "-o", str(refused), "--speed-channel", "v",
                 "--bad-samples", "refuse"]) == 2  # fmt: skip
    assert "refused (--bad-samples refuse)" in capsys.readouterr().err
    assert not refused.exists()


def test_the_clock_is_np_interp_of_the_distance_and_the_sample_times():
    """The survey's clock holds the distance only; its times and distances are the
    np.interp of the sample times it used to hold, standstills and the ends included."""
    from types import SimpleNamespace

    from equiroad.road.speed import distance_travelled, speed_at_samples
    from equiroad.workflows.survey import _clock

    fs, n = 100.0, 5000
    t = np.arange(n) / fs
    track = (t, np.clip(12 * np.sin(2 * np.pi * t / 20), 0, None))  # stops every 20 s
    at_samples = speed_at_samples(track, fs, n)
    time_at_distance, distance_at_time = _clock(SimpleNamespace(time=t), at_samples, fs)
    distance = distance_travelled(at_samples, fs)
    along = distance + 1e-12 * np.arange(n)
    for d in np.linspace(-5, distance[-1] + 5, 801):
        assert abs(time_at_distance(d) - np.interp(d, along, t)) < 1e-12
    for s in np.linspace(-1, t[-1] + 1, 801):
        assert abs(distance_at_time(s) - np.interp(s, t, distance)) < 1e-11
