"""The library functions behind verify, tune and study noise, and the results' summary
and save (one definition for the terminal, --json, batch and reports)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.errors import InputError
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.formats import read_recording
from equiroad.workflows import noise_study_to, reconstruct_recording, tune_to, verify_to


def test_verify_to_writes_figures_and_json(tmp_path):
    summary = verify_to(fs=2000.0, dt=5e-5, out=tmp_path / "v")
    assert (
        json.loads((tmp_path / "v" / "verification.json").read_text())["sines"] == summary["sines"]
    )
    assert sorted(p.rsplit("/", 1)[-1] for p in summary["figures"]) == [
        "chirp_transfer.png", "sines_12_25hz.png", "sines_1_5hz.png",
    ]  # fmt: skip
    with pytest.raises(InputError, match="add_noise_pct: must be a non-negative"):
        verify_to(add_noise_pct=-1.0)


def test_tune_to_writes_gains_that_reconstruct_reads(tmp_path):
    ranges = {"kp_range": "10:40:3", "ki_range": "0:0:1", "kd_range": "0:0.1:3"}
    summary = tune_to(
        analytic=True, duration_s=4.0, out=tmp_path / "t", gains_file=tmp_path / "g.json", **ranges
    )
    gains = json.loads((tmp_path / "g.json").read_text())
    assert gains["kp"] == summary["best"]["kp"] and gains["loop"] == "explicit"
    assert {p.rsplit("/", 1)[-1] for p in summary["files"]} >= {"errors.npz", "errors.csv"}


def test_noise_study_to_one_method(tmp_path):
    from equiroad.studies.noise_study import estimators_of

    result = noise_study_to(duration_s=6.0, estimators=estimators_of(["inverse"]),
                            out=tmp_path / "n")  # fmt: skip
    assert {r["estimator"] for r in result["summary"]} == {"inverse"}
    header = (tmp_path / "n" / "noise_cases.csv").read_text().splitlines()[0]
    assert header.startswith("iso_class,speed_m_s,noise_pct")


@pytest.fixture
def two_wheels(tmp_path):
    fs = 1000.0
    t = 2.5 + np.arange(3000) / fs  # the file starts at 2.5 s, as a logger's might
    cols = {"time": t}
    for name, f in (("FL", 3.0), ("FR", 4.0)):
        cols[name] = equiroad.simulate(
            0.002 * np.sin(2 * np.pi * f * (t - t[0])), fs
        ).accel_unsprung
    return write_csv(tmp_path / "car.csv", cols)


def test_recording_reconstruction_summary_and_save(two_wheels, tmp_path):
    result = reconstruct_recording(two_wheels, all_channels=True, method="inverse")
    summary = result.summary()
    assert [c["channel"] for c in summary["channels"]] == ["FL", "FR"]
    first = result.channels[0].reconstruction
    assert summary["rms_excitation_m"] == pytest.approx(np.std(first.excitation), rel=1e-12)
    assert summary["kp"] is None and summary["method"] == "inverse"  # no gains for inverse
    path = result.save(tmp_path / "h.csv")
    table = read_csv(path)
    assert table.column("time")[0] == pytest.approx(2.5)  # the recording's own start
    assert_allclose(table.column("excitation_FR"), result.channels[1].reconstruction.excitation)
    drive = read_recording(result.save(tmp_path / "d.drv"))
    assert drive.names() == ["FL", "FR"] and drive.metadata["TIME_TYPE"] == "DRIVE"
    with pytest.raises(InputError, match="takes no option 'kp'"):
        reconstruct_recording(two_wheels, method="inverse", kp=3.0)


def test_reconstruction_save_in_any_format(tmp_path):
    fs = 500.0
    accel = equiroad.simulate(0.002 * np.sin(np.arange(1500) / 20.0), fs).accel_unsprung
    rec = equiroad.reconstruct(accel, fs)
    mat = read_recording(rec.save(tmp_path / "r.mat"))
    assert mat.names() == ["excitation", "accel_simulated", "accel_measured"]
    assert mat.channel("excitation").unit == "m" and mat.channel("accel_measured").unit == "m/s2"
    assert_allclose(mat.channel("excitation").values, rec.excitation, rtol=1e-12)
    also = read_recording(rec.save(tmp_path / "r.dat", format="csv"), "csv")
    assert_allclose(also.channel("excitation").values, rec.excitation, rtol=1e-10, atol=1e-15)
    summary = rec.summary()
    assert summary["samples"] == 1500 and summary["fs_hz"] == pytest.approx(fs)
    assert summary["parameters"]["form"] == "causal" and json.dumps(summary)
    assert summary["conditioning"]["record"] == "mid-drive"


def test_the_quality_figure_is_the_resimulated_error(two_wheels, capsys):
    """Kalman fits its own measurement (errors of 1e-14 m/s^2); the error of the model
    driven open loop by its estimate is what tells the truth (issue 13), and it is what
    the summary shows for every method but vrpc, whose in-loop error is labelled."""
    from equiroad.cli.app import main
    from equiroad.methods.evidence.assessment import resimulate
    from equiroad.workflows.reconstruction import resimulation_judged_from

    result = reconstruct_recording(two_wheels, all_channels=True, method="kalman")
    channel = result.summary()["channels"][0]
    rec = result.channels[0].reconstruction
    # a mid-drive record is judged after its first 2 s (the re-simulation's lead-in)
    start = resimulation_judged_from(rec)
    assert start == min(round(2.0 * rec.fs), rec.accel_measured.size // 4)
    expected = np.sqrt(np.mean((rec.accel_measured - resimulate(rec))[start:] ** 2))
    assert channel["resimulated_accel_error_m_s2"] == pytest.approx(expected, rel=1e-12)
    assert channel["resimulated_accel_error_pct"] == pytest.approx(
        100 * expected / channel["rms_accel_measured_m_s2"], rel=1e-12
    )
    # the result's own figure stays over the whole record
    whole = np.sqrt(np.mean((rec.accel_measured - resimulate(rec)) ** 2))
    assert channel["rms_accel_error_m_s2"] == pytest.approx(whole, rel=1e-9)
    assert expected > 1e-6
    assert channel["excitation_ptp_m"] == pytest.approx(np.ptp(rec.excitation))
    out = two_wheels.with_name("h.csv")
    assert main(["reconstruct", str(two_wheels), "-o", str(out), "--all"]) == 0
    text = capsys.readouterr().out
    assert "re-simulated acceleration error" in text and "in-loop" not in text
    args = ["reconstruct", str(two_wheels), "-o", str(out), "--force", "--all", "--method", "vrpc"]
    assert main(args) == 0
    assert "in-loop error" in capsys.readouterr().out


def test_no_resimulated_error_for_a_protocol_model(two_wheels):
    from equiroad.models.protocol import LinearQuarterCarModel

    models = {"default": LinearQuarterCarModel(equiroad.QuarterCar.paper())}
    result = reconstruct_recording(two_wheels, ["FL"], models=models, dt=1e-4)
    channel = result.summary()["channels"][0]
    assert channel["resimulated_accel_error_m_s2"] is None
    assert channel["resimulated_accel_error_pct"] is None
