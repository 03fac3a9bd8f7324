import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.csv import write_csv
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.workflows.reconstruction import common_time_base, reconstruct_recording

WHEELS = ("FL", "FR", "RL", "RR")
MODEL = """[quarter_car]
unsprung_mass = 50
sprung_mass = 400
tyre_stiffness = 138200
tyre_damping = 220
suspension_stiffness = 19300
suspension_damping = 2500
[quarter_car.FL]
unsprung_mass = 45
sprung_mass = 480
"""


@pytest.fixture
def four_wheels(tmp_path):
    fs = 1000.0
    t = np.arange(4000) / fs
    columns = {"time": t}
    for i, name in enumerate(WHEELS):
        h = 0.003 * np.sin(2 * np.pi * (2 + i) * t)
        columns[name] = equiroad.simulate(h, fs).accel_unsprung
    return write_csv(tmp_path / "car.csv", columns)


def test_four_channels_with_a_model_per_channel(capsys, four_wheels, tmp_path):
    model = tmp_path / "car.toml"
    model.write_text(MODEL)
    out = tmp_path / "road.csv"
    code = main(
        ["reconstruct", str(four_wheels), "-o", str(out), "--all", "--model", str(model), "--json"]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    summary = json.loads(captured.out)
    assert [c["channel"] for c in summary["channels"]] == list(WHEELS)
    table = read_recording(out)
    assert "excitation_FL" in table.names() and "accel_measured_RR" in table.names()
    # FR used the shared model, FL its own: the same data would give different roads
    results = reconstruct_recording(
        four_wheels, ["FL", "FR"], models={"default": equiroad.QuarterCar.paper()}
    ).channels
    assert_allclose(
        table.channel("excitation_FR").values,
        results[1].reconstruction.excitation,
        rtol=1e-9,
        atol=1e-12,
    )
    assert not np.allclose(
        table.channel("excitation_FL").values, results[0].reconstruction.excitation
    )


def test_drive_file_with_four_channels(capsys, four_wheels, tmp_path):
    out = tmp_path / "drive.rsp"
    args = ["reconstruct", str(four_wheels), "-o", str(out)]
    for name in WHEELS:
        args += ["--column", name]
    assert main(args) == 0, capsys.readouterr().err
    drive = read_recording(out)
    assert drive.names() == list(WHEELS) and drive.metadata["TIME_TYPE"] == "DRIVE"
    assert all(ch.unit == "m" for ch in drive.channels)


def test_units_from_the_file_and_override(capsys, tmp_path):
    fs = 1000.0
    t = np.arange(3000) / fs
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 4 * t), fs).accel_unsprung
    in_g = write_recording(
        tmp_path / "g.rsp",
        Recording([Channel("accel_unsprung", accel / 9.80665, fs, "g")]),
        data_type="FLOATING_POINT",
    )
    (result,) = reconstruct_recording(in_g).channels
    reference = equiroad.reconstruct(accel, fs)
    # float32 samples in the file, integrated twice: agreement to 1e-6 m
    assert_allclose(result.reconstruction.excitation, reference.excitation, atol=1e-6)
    in_m = write_recording(
        tmp_path / "m.rsp", Recording([Channel("accel_unsprung", accel, fs, "m")])
    )
    code = main(["reconstruct", str(in_m), "-o", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "unit 'm' does not fit an acceleration" in err
    assert main(["reconstruct", str(in_m), "-o", str(tmp_path / "x.csv"), "--units", "m/s2"]) == 0


def test_mixed_rates_need_resample():
    a = Channel("FL", np.zeros(1000), 1000.0)
    b = Channel("FR", np.zeros(500), 500.0)
    with pytest.raises(
        InputError,
        match="channels on different rates \\(FL 1000 Hz, FR 500 Hz\\); give --resample HZ",
    ):
        common_time_base([a, b], None, "car.mat")
    same = common_time_base([a, b], 500.0, "car.mat")
    assert {ch.fs for ch in same} == {500.0} and {ch.values.size for ch in same} == {500}


def test_unknown_channel_names_the_channels(capsys, four_wheels, tmp_path):
    code = main(["reconstruct", str(four_wheels), "-o", str(tmp_path / "x.csv"), "--column", "XX"])
    err = capsys.readouterr().err
    assert code == 2 and "no channel 'XX' (channels: FL, FR, RL, RR)" in err
