"""``equiroad simulate`` with a half or a full car from a model file: a road per corner
in, every corner's and accelerometer's response out; the model file's errors; and
``reconstruct`` of a whole car: the inverse, Virtual RPC and the Kalman smoother, its
targets and held-out checks, and what it refuses."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.io.csv import read_csv
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.model_file import load_vehicle
from equiroad.io.recording import Channel, Recording
from equiroad.models.vehicle import FullCar, HalfCar
from equiroad.models.vehicle_simulate import simulate_vehicle

FULL_CAR = """
[full_car]
sprung_mass = 1500.0
pitch_inertia = 2400.0
roll_inertia = 550.0
wheelbase = 2.70
cg_to_front_axle = 1.20
track_front = 1.55
track_rear = 1.55
antiroll_front = 8000.0
unsprung_mass = 40.0
tyre_stiffness = 250000.0
tyre_damping = 200.0
suspension_stiffness = 30000.0
suspension_damping = 3000.0
[full_car.RL]
suspension_stiffness = 26000.0
[full_car.RR]
suspension_stiffness = 26000.0
[[full_car.accelerometer]]
name = "body_FL"
x = 1.0
y = 0.6
"""

HALF_CAR = """
[half_car]
sprung_mass = 750.0
pitch_inertia = 1200.0
wheelbase = 2.70
cg_to_front_axle = 1.20
unsprung_mass = 40.0
tyre_stiffness = 250000.0
tyre_damping = 200.0
suspension_stiffness = 30000.0
suspension_damping = 3000.0
[half_car.R]
unsprung_mass = 45.0
[[half_car.accelerometer]]
name = "dash"
x = 0.8
"""


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _roads(path, corners, fs=500.0, n=4000, unit="m"):
    rng = np.random.default_rng(2)
    scale = 1e3 if unit == "mm" else 1.0
    channels = [Channel(f"excitation_{c}", np.cumsum(rng.normal(size=n)) * 1e-4 * scale, fs, unit)
                for c in corners]  # fmt: skip
    return write_recording(path, Recording(channels))


@pytest.mark.parametrize(("text", "corners", "kind"),
                         [(FULL_CAR, ("FL", "FR", "RL", "RR"), FullCar),
                          (HALF_CAR, ("F", "R"), HalfCar)], ids=["full", "half"])  # fmt: skip
def test_simulate_a_whole_car_from_its_model_file(capsys, tmp_path, text, corners, kind):
    model_file = tmp_path / "car.toml"
    model_file.write_text(text)
    car = load_vehicle(model_file)
    assert isinstance(car, kind)
    roads = _roads(tmp_path / "roads.rsp", corners, unit="mm")
    out = tmp_path / "responses.csv"
    code, stdout, err = run(capsys, "simulate", str(roads), "-o", str(out), "--model",
                            str(model_file), "--json")  # fmt: skip
    assert code == 0, err
    assert json.loads(stdout)["model"] == kind.__name__
    table = read_csv(out)
    assert list(table.columns) == ["time", *car.response_names()]
    recording = read_recording(roads)
    expected = simulate_vehicle(
        {c: recording.channel(f"excitation_{c}").values / 1e3 for c in corners}, 500.0, car
    )
    for name, values in expected.items():  # the CSV's twelve digits
        assert_allclose(table.column(name), values, rtol=0, atol=1e-9 * np.max(np.abs(values)))


def test_the_responses_carry_their_units_in_a_recording(capsys, tmp_path):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    roads = _roads(tmp_path / "roads.csv", ("FL", "FR", "RL", "RR"))
    out = tmp_path / "responses.mat"
    code, _, err = run(capsys, "simulate", str(roads), "-o", str(out), "--model", str(model_file))
    assert code == 0, err
    units = {c.name: c.unit for c in read_recording(out).channels}
    assert units["accel_unsprung_FL"] == "m/s2" and units["tyre_force_RR"] == "N"
    assert units["suspension_deflection_RL"] == "m" and units["body_FL"] == "m/s2"


def test_a_missing_corner_is_one_line_naming_the_file_and_channel(capsys, tmp_path):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    roads = _roads(tmp_path / "roads.csv", ("FL", "FR", "RL"))
    code, _, err = run(capsys, "simulate", str(roads), "-o", str(tmp_path / "o.csv"), "--model",
                       str(model_file))  # fmt: skip
    assert code == 2
    assert "no channel 'excitation_RR'" in err and str(roads) in err
    assert "Traceback" not in err and not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [(FULL_CAR + "\n[quarter_car]\nsprung_mass = 1.0\n", "give one of them"),
     (FULL_CAR.replace("roll_inertia = 550.0\n", ""), "[full_car]: missing key 'roll_inertia'"),
     (FULL_CAR + "\n[nonlinear]\ntyre_lift_off = true\n", "a full_car is linear"),
     (HALF_CAR.replace("x = 0.8", "x = 0.8\ny = 0.3"), "unknown key 'y'")],
)  # fmt: skip
def test_a_bad_whole_car_file_names_the_file_and_key(capsys, tmp_path, text, message):
    model_file = tmp_path / "car.toml"
    model_file.write_text(text)
    roads = _roads(tmp_path / "roads.csv", ("FL", "FR", "RL", "RR"))
    code, _, err = run(capsys, "simulate", str(roads), "-o", str(tmp_path / "o.csv"), "--model",
                       str(model_file))  # fmt: skip
    assert code == 2
    assert str(model_file) in err and message in err


def _mid_drive_record(path, car, seconds=60.0, fs=1000.0):
    """The car's wheels and its body accelerometer as a logger writes them: cut from a
    longer drive, the wheels in g with gravity, the body in m/s^2 with gravity."""
    from scipy import signal

    n, cut = int(seconds * fs), 10_000
    rng = np.random.default_rng(5)
    sos = signal.butter(2, 0.3, "highpass", fs=fs, output="sos")
    roads = {c: signal.sosfiltfilt(sos, np.cumsum(rng.normal(size=n + cut)) * 2e-5)
             for c in car.corner_names}  # fmt: skip
    responses = simulate_vehicle(roads, fs, car)
    channels = [Channel(f"accel_unsprung_{c}", responses[f"accel_unsprung_{c}"][cut:] / 9.80665
                        + 1.0, fs, "g") for c in car.corner_names]  # fmt: skip
    channels.append(Channel("body_FL", responses["body_FL"][cut:] + 9.80665, fs, "m/s2"))
    write_recording(path, Recording(channels))
    return {c: h[cut:] for c, h in roads.items()}


def test_reconstruct_a_full_car_into_a_four_poster_drive_file(capsys, tmp_path):
    """Every corner together, from a mid-drive record in g: a drive file of four
    channels FL..RR, each road within 0.5 % of the truth in 0.5-25 Hz (measured:
    0.12-0.13 %), and the body accelerometer re-simulated against its measurement."""
    from equiroad.analysis.metrics import band_rms

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    car = load_vehicle(model_file)
    truth = _mid_drive_record(tmp_path / "drive.rsp", car)
    out = tmp_path / "four_poster.drv"
    code, stdout, err = run(capsys, "reconstruct", str(tmp_path / "drive.rsp"), "-o", str(out),
                            "--model", str(model_file), "--all", "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["model"] == "FullCar" and [c["channel"] for c in summary["channels"]] == [
        "FL", "FR", "RL", "RR"]  # fmt: skip
    assert summary["body"][0]["accelerometer"] == "body_FL"
    assert summary["body"][0]["resimulated_error_pct"] < 2.0  # measured 0.44 %
    drive = read_recording(out)
    assert drive.metadata["TIME_TYPE"] == "DRIVE" and drive.names() == ["FL", "FR", "RL", "RR"]
    for channel in drive.channels:
        error = band_rms(channel.values - truth[channel.name], 1000.0, (0.5, 25.0), settle_s=2.0)
        assert error < 5e-3 * band_rms(truth[channel.name], 1000.0, (0.5, 25.0), settle_s=2.0)


@pytest.mark.parametrize("flag", [["--taper", "1"], ["--column", "FL"], ["--lowpass", "20"],
                                  ["--noise", "1%", "--method", "inverse"]])  # fmt: skip
def test_what_a_whole_car_does_not_take_yet_is_one_line(capsys, tmp_path, flag):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    roads = _roads(tmp_path / "roads.csv", ("FL", "FR", "RL", "RR"))
    code, _, err = run(capsys, "reconstruct", str(roads), "-o", str(tmp_path / "d.drv"),
                       "--model", str(model_file), *flag)  # fmt: skip
    assert code == 2
    assert flag[0] in err and "Traceback" not in err
    assert not (tmp_path / "d.drv").exists()


def test_a_full_car_by_virtual_rpc_with_a_loop_per_wheel(capsys, tmp_path):
    """--kd chooses Virtual RPC, as for a quarter car. On a mid-drive record of the
    coupled car each road is within 3 % in 0.5-25 Hz (measured 1.5-2.2 %; the inverse
    0.11-0.22 %), where the front-left wheel's own quarter car, run alone on its channel
    with the same loop, reads 8.2 %: the coupling is what the quarter car misses."""
    from equiroad.analysis.metrics import band_rms
    from equiroad.models.quarter_car import QuarterCar
    from equiroad.workflows.reconstruction import reconstruct_recording

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    car = load_vehicle(model_file)
    record = tmp_path / "drive.rsp"
    truth = _mid_drive_record(record, car, seconds=30.0)
    out = tmp_path / "four_poster.csv"
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(out),
                            "--model", str(model_file), "--kd", "0.1", "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "vrpc"
    assert all(entry["rms_accel_error_m_s2"] >= 0 for entry in summary["channels"])
    table = read_csv(out)

    def in_band(estimate, road):
        band = (0.5, 25.0)
        return band_rms(estimate - road, 1000.0, band, settle_s=2.0) / band_rms(
            road, 1000.0, band, settle_s=2.0)  # fmt: skip

    errors = {c: in_band(table.column(f"excitation_{c}"), road) for c, road in truth.items()}
    assert max(errors.values()) < 0.03, errors
    length, a = car.wheelbase, car.cg_to_front_axle
    quarter = QuarterCar(sprung_mass=car.sprung_mass * (length - a) / length / 2,
                         **vars(car.corners["FL"]))  # fmt: skip
    alone = reconstruct_recording(record, columns=["accel_unsprung_FL"], method="vrpc",
                                  models={"default": quarter}, kd=0.1)  # fmt: skip
    assert in_band(alone.channels[0].reconstruction.excitation, truth["FL"]) > 2 * errors["FL"]


def test_a_loop_gain_with_the_inverse_is_one_line(capsys, tmp_path):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    roads = _roads(tmp_path / "roads.csv", ("FL", "FR", "RL", "RR"))
    code, _, err = run(capsys, "reconstruct", str(roads), "-o", str(tmp_path / "d.drv"),
                       "--model", str(model_file), "--method", "inverse", "--kp", "10")  # fmt: skip
    assert code == 2 and "--kp: Virtual RPC's" in err


def _record_with_more(path, car, seconds=30.0, noise=0.01):
    """A mid-drive record of every wheel (g), the body accelerometer and the front left
    suspension's travel in mm, each with white noise of ``noise`` times its RMS."""
    from scipy import signal

    fs, cut = 1000.0, 5000
    n = round(seconds * fs)
    rng = np.random.default_rng(7)
    sos = signal.butter(2, 0.3, "highpass", fs=fs, output="sos")
    roads = {c: signal.sosfiltfilt(sos, np.cumsum(rng.normal(size=n + cut)) * 2e-5)
             for c in car.corner_names}  # fmt: skip
    responses = simulate_vehicle(roads, fs, car)

    def noisy(x):
        return x + noise * np.std(x) * rng.normal(size=x.size)

    channels = [Channel(f"accel_unsprung_{c}", noisy(responses[f"accel_unsprung_{c}"][cut:])
                        / 9.80665 + 1.0, fs, "g") for c in car.corner_names]  # fmt: skip
    channels.append(Channel("body_FL", noisy(responses["body_FL"][cut:]) + 9.80665, fs, "m/s2"))
    travel = noisy(responses["suspension_deflection_FL"][cut:]) * 1e3 + 12.0  # static, mm
    channels.append(Channel("suspension_deflection_FL", travel, fs, "mm"))
    write_recording(path, Recording(channels))
    return {c: h[cut:] for c, h in roads.items()}


def test_a_full_car_by_its_kalman_smoother_with_a_held_out_travel(capsys, tmp_path):
    """--noise chooses the Kalman smoother; its targets are the wheels and the body
    accelerometer the record holds; the front left travel, held out in mm with a
    static offset, is re-simulated against its measurement."""
    from equiroad.analysis.metrics import band_rms

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    car = load_vehicle(model_file)
    record = tmp_path / "drive.rsp"
    truth = _record_with_more(record, car)
    out = tmp_path / "roads.csv"
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(out), "--model",
                            str(model_file), "--noise", "1%", "--validate",
                            "suspension_deflection_FL", "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "kalman"
    assert summary["targets"] == ["accel_unsprung_FL", "accel_unsprung_FR", "accel_unsprung_RL",
                                  "accel_unsprung_RR", "body_FL"]  # fmt: skip
    roles = {r["response"]: r for r in summary["responses"]}
    travel = roles["suspension_deflection_FL"]
    assert travel["role"] == "held-out" and travel["unit"] == "m"
    assert travel["resimulated_error_pct"] < 15.0  # measured 7.2 %
    # the re-simulation takes the smoother's own road rates, not differences of the
    # roads: each wheel then within 1 % (measured 0.18-0.51 %; by differences 17-20 %)
    for corner in ("FL", "FR", "RL", "RR"):
        assert roles[f"accel_unsprung_{corner}"]["resimulated_error_pct"] < 1.0, corner
    assert roles["body_FL"]["role"] == "target" and summary["parameters"]["q"] > 0
    table = read_csv(out)
    errors = {}
    for corner, road in truth.items():
        error = band_rms(table.column(f"excitation_{corner}") - road, 1000.0, (0.5, 25.0),
                         settle_s=2.0)  # fmt: skip
        errors[corner] = error / band_rms(road, 1000.0, (0.5, 25.0), settle_s=2.0)
    assert max(errors.values()) < 0.05, errors  # measured 1.7-3.5 %


@pytest.mark.parametrize(("flags", "message"), [
    (["--kd", "0.1", "--target", "body_FL"], "vrpc runs a loop per corner on one response"),
    (["--method", "kalman", "--form", "spectral"], "--form: the inverse's"),
    (["--method", "kalman", "--target", "accel_FL"], "unknown response 'accel_FL'"),
    (["--validate", "seat"], "unknown response 'seat'"),
    (["--method", "kalman", "--target", "body_FL", "--validate", "body_FL"], "body_FL is a target"),
    (["--wheelbase-prior"], "--wheelbase-prior: the whole car's Kalman smoother's"),
    (["--method", "kalman", "--wheelbase-prior"], "at a known --speed"),
    (["--report", "r", "--stream"], "--stream: not for a whole car yet"),
])  # fmt: skip
def test_a_whole_cars_targets_and_checks_are_refused_in_one_line(capsys, tmp_path, flags,
                                                                  message):  # fmt: skip
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    _record_with_more(record, load_vehicle(model_file), seconds=5.0)
    code, _, err = run(capsys, "reconstruct", str(record), "-o", str(tmp_path / "d.csv"),
                       "--model", str(model_file), *flags)  # fmt: skip
    assert code == 2 and message in err and "Traceback" not in err, err
    assert not (tmp_path / "d.csv").exists() and not (tmp_path / "r").exists()


def test_the_inverse_checks_a_held_out_travel_too(capsys, tmp_path):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    _record_with_more(record, load_vehicle(model_file), seconds=10.0, noise=0.0)
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(tmp_path / "d.csv"),
                            "--model", str(model_file), "--validate",
                            "suspension_deflection_FL")  # fmt: skip
    assert code == 0, err
    assert "suspension_deflection_FL (held-out): re-simulated error" in stdout
    assert "body_FL (held-out)" in stdout


@pytest.mark.parametrize("targets", [[], ["--target", "body_FL", "--target",
                                          "suspension_deflection_FL", "--target",
                                          "accel_unsprung_RR", "--target", "accel_unsprung_RL",
                                          "--target", "accel_unsprung_FR"]],
                         ids=["wheels", "mixed"])  # fmt: skip
def test_a_full_car_by_mimo_rpc(capsys, tmp_path, targets):
    """--method rpc: from the wheels it corrects with the causal inverse (exact at once);
    from a mix without the front left wheel, by the rig's FRF matrix. Noise-free, each
    road within 1 % in 0.5-25 Hz past the first and before the last 3 s (measured
    0.47-0.83 %). The rig's iteration does not meet its tolerance here (19 % after 20
    iterations): 30 % of these rough roads' wheel acceleration RMS lies above the
    inverse's 100 Hz low-pass, and the message says so."""
    from equiroad.analysis.metrics import band_rms

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    truth = _record_with_more(record, load_vehicle(model_file), seconds=20.0, noise=0.0)
    out = tmp_path / "roads.csv"
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(out), "--model",
                            str(model_file), "--method", "rpc", *targets, "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "rpc"
    assert summary["parameters"]["update"] == ("frf" if targets else "model")
    assert summary["parameters"]["message"]
    table = read_csv(out)
    middle = slice(3000, -3000)
    for corner, road in truth.items():
        error = band_rms((table.column(f"excitation_{corner}") - road)[middle], 1000.0,
                         (0.5, 25.0))  # fmt: skip
        assert error < 0.01 * band_rms(road[middle], 1000.0, (0.5, 25.0)), corner


def test_a_whole_cars_report_holds_every_response(capsys, tmp_path):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    _record_with_more(record, load_vehicle(model_file), seconds=8.0)
    report = tmp_path / "report"
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(tmp_path / "d.csv"),
                            "--model", str(model_file), "--validate",
                            "suspension_deflection_FL", "--report", str(report))  # fmt: skip
    assert code == 0, err
    assert f"report: {report / 'index.html'}" in stdout
    html = (report / "index.html").read_text()
    for name in ("roads.png", "roads_psd.png", "accel_unsprung_RR.png", "body_FL.png",
                 "suspension_deflection_FL.png"):  # fmt: skip
        assert (report / name).is_file(), name
    for title in ("Roads", "accel_unsprung_RR (target)", "body_FL (held-out)",
                  "suspension_deflection_FL (held-out)"):  # fmt: skip
        assert title in html, title
    assert "FullCar" in html and "corner RL" in html


def test_the_spectral_inverse_of_a_whole_car_from_the_body_and_travels(capsys, tmp_path):
    """--method inverse with targets other than the wheels is the spectral inverse:
    from three wheels, the body point and a travel, noise-free, each road within 2 % in
    0.5-25 Hz past the first and before the last 3 s (measured 0.24-1.3 % on these rough
    roads; the rig's RPC, iterating, 0.47-0.83 %)."""
    from equiroad.analysis.metrics import band_rms

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    truth = _record_with_more(record, load_vehicle(model_file), seconds=20.0, noise=0.0)
    out = tmp_path / "roads.csv"
    targets = ["body_FL", "suspension_deflection_FL", "accel_unsprung_FR", "accel_unsprung_RL",
               "accel_unsprung_RR"]  # fmt: skip
    flags = [x for name in targets for x in ("--target", name)]
    code, stdout, err = run(capsys, "reconstruct", str(record), "-o", str(out), "--model",
                            str(model_file), "--method", "inverse", *flags, "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "inverse" and summary["parameters"]["form"] == "spectral"
    table = read_csv(out)
    middle = slice(3000, -3000)
    errors = {}
    for corner, road in truth.items():
        error = band_rms((table.column(f"excitation_{corner}") - road)[middle], 1000.0,
                         (0.5, 25.0))  # fmt: skip
        errors[corner] = error / band_rms(road[middle], 1000.0, (0.5, 25.0))
    assert max(errors.values()) < 0.02, errors


@pytest.mark.parametrize("command", [["verify"], ["survey", "x.rsp", "-o", "out",
                                                  "--speed-channel", "v"]])  # fmt: skip
def test_commands_that_run_quarter_cars_say_where_a_whole_car_goes(capsys, tmp_path, command):
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    (tmp_path / "x.rsp").write_bytes(b"")
    args = [a if a != "x.rsp" else str(tmp_path / "x.rsp") for a in command]
    args = [a if a != "out" else str(tmp_path / "out") for a in args]
    code, _, err = run(capsys, *args, "--model", str(model_file))
    assert code == 2 and "Traceback" not in err
    assert "[full_car] is taken by simulate, reconstruct" in err and "quarter_car" in err


def test_a_whole_cars_dropout_is_said_and_refused_on_request(capsys, tmp_path):
    """Half a second of zeros in the rear-left wheel: said with its times (it was read
    silently for a whole car), in the JSON too; --bad-samples refuse writes nothing."""
    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    car = load_vehicle(model_file)
    _mid_drive_record(tmp_path / "drive.rsp", car, seconds=30.0)
    recording = read_recording(tmp_path / "drive.rsp")
    k = recording.names().index("accel_unsprung_RL")
    values = recording.channels[k].values.copy()
    values[10_000:10_500] = 0.0
    recording.channels[k] = dataclasses.replace(recording.channels[k], values=values)
    source = write_recording(tmp_path / "dropped.rsp", recording)
    code, stdout, err = run(capsys, "reconstruct", str(source), "-o", str(tmp_path / "d.drv"),
                            "--model", str(model_file), "--json")  # fmt: skip
    assert code == 0, err
    assert "channel 'accel_unsprung_RL': 1 stretch held at 0 (a dropout)" in err
    assert "10-10.499 s" in err
    assert json.loads(stdout)["bad_samples"] and "accel_unsprung_FL" not in err
    refused = tmp_path / "refused.drv"
    code, _, err = run(capsys, "reconstruct", str(source), "-o", str(refused), "--model",
                       str(model_file), "--bad-samples", "refuse")  # fmt: skip
    assert code == 2 and "refused (--bad-samples refuse)" in err
    assert not refused.exists()
