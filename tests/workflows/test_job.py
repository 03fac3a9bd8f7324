"""One job description (issue 32): a reconstruction's keys from keywords, from a job file
and from the command line give one job and one result; batch runs the same job."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.cli.app import main
from equiroad.errors import ConfigError, InputError
from equiroad.io.csv import write_csv
from equiroad.io.formats import read_recording
from equiroad.workflows.job import ReconstructionJob

FS = 500.0
KEYS = {"columns": ["FL"], "units": "g", "method": "kalman", "level": "prior",
        "record": "from-rest", "low_band_hz": 0.5, "validate": ["accel_sprung"],
        "damage_slope": 4.0}  # fmt: skip
TOML = ('[reconstruct]\ncolumns = ["FL"]\nunits = "g"\nmethod = "kalman"\nlevel = "prior"\n'
        'record = "from-rest"\nlow_band_hz = 0.5\nvalidate = ["accel_sprung"]\n'
        'damage_slope = 4.0\n')  # fmt: skip


@pytest.fixture
def drive(tmp_path):
    """A wheel's acceleration in g with an offset, and the body's acceleration beside it."""
    rng = np.random.default_rng(5)
    t = np.arange(6000) / FS
    road = np.convolve(rng.standard_normal(t.size), np.ones(40) / 40, "same") * 0.01
    sim = equiroad.simulate(road, FS)
    return write_csv(tmp_path / "drive.csv", {
        "time": t, "FL": sim.accel_unsprung / 9.80665 + 0.01, "accel_sprung": sim.accel_sprung,
    })  # fmt: skip


def test_keywords_a_job_file_and_the_command_line_are_one_job(tmp_path, drive):
    """The same typed job, the same excitation and held-out figures, whichever way the
    keys come in; the command line's written file holds the same numbers."""
    job_file = tmp_path / "job.toml"
    job_file.write_text(TOML)
    by_keys, by_file = ReconstructionJob.of(**KEYS), ReconstructionJob.from_file(job_file)
    assert by_keys == by_file
    assert by_keys.method_options.level == "prior"
    assert by_keys.conditioning.record == "from-rest" and by_keys.held_out == {
        "accel_sprung": "accel_sprung"}  # fmt: skip
    a, b = by_keys.run(drive), by_file.run(drive)
    (ca,), (cb,) = a.channels, b.channels
    assert np.array_equal(ca.reconstruction.excitation, cb.reconstruction.excitation)
    assert ca.validation == cb.validation and set(ca.validation) == {"accel_sprung"}
    out = tmp_path / "road.csv"
    assert main(["reconstruct", str(drive), "-o", str(out), "--config", str(job_file)]) == 0
    written = read_recording(out).channels[0].values
    assert_allclose(written, ca.reconstruction.excitation, rtol=1e-6, atol=1e-9)


def test_batch_runs_the_same_job(tmp_path, drive):
    job_file = tmp_path / "job.toml"
    job_file.write_text(TOML)
    out = tmp_path / "batch"
    assert main(["batch", str(drive), "--out", str(out), "--config", str(job_file)]) == 0
    (written,) = [p for p in out.glob("*.csv") if p.name != "summary.csv"]
    expected = ReconstructionJob.from_file(job_file).run(drive).channels[0].reconstruction
    assert_allclose(read_recording(written).channels[0].values, expected.excitation,
                    rtol=1e-6, atol=1e-9)  # fmt: skip


@pytest.mark.parametrize(("keys", "message"), [
    ({"colums": ["FL"]}, r"job: unknown key 'colums' for method '\w+' \(allowed: method, "
     r"columns, all"),
    ({"method": "kalman", "levle": "prior"}, r"unknown key 'levle' for method 'kalman' "
     r"\(allowed: .*level"),
    ({"low_band_hz": -1.0}, r"job: .*low_band_hz.*-1"),
    ({"method": "kalman", "level": "sideways"}, r"job: .*level.*sideways"),
    ({"model": "no_such_car.toml"}, r"job: model file 'no_such_car.toml' not found"),
    ({"validate": ["wheel_speed"]}, r"job: validate: unknown response 'wheel_speed'"),
])  # fmt: skip
def test_a_bad_key_is_refused_naming_the_valid_ones(keys, message):
    with pytest.raises(ConfigError, match=message):
        ReconstructionJob.of(**keys)


def test_a_job_that_refuses_bad_samples_refuses_a_dropout(tmp_path):
    """``bad_samples = "refuse"``: a stretch of zeros (a dropout) stops the job."""
    t = np.arange(6000) / FS
    accel = np.sin(2 * np.pi * 3.0 * t)
    accel[2000:2500] = 0.0
    path = write_csv(tmp_path / "dropout.csv", {"time": t, "FL": accel})
    assert ReconstructionJob.of(columns=["FL"]).run(path).channels[0].bad_samples
    with pytest.raises(InputError, match="refused \\(bad_samples = refuse\\)"):
        ReconstructionJob.of(columns=["FL"], bad_samples="refuse").run(path)


def test_a_tab_delimiter_is_named_as_the_command_line_names_it(tmp_path):
    """``delimiter = "tab"`` in a job, as ``--delimiter tab``: the tab-separated file is
    read (the batch once passed the word on to the reader, which refused it)."""
    t = np.arange(3000) / FS
    accel = equiroad.simulate(0.002 * np.sin(2 * np.pi * 4.0 * t), FS).accel_unsprung
    path = tmp_path / "drive.tsv"
    rows = (f"{a:.6f}\t{b:.9g}" for a, b in zip(t, accel, strict=True))
    path.write_text("time\tFL\n" + "\n".join(rows))
    job = ReconstructionJob.of(columns=["FL"], delimiter="tab", input_format="csv")
    assert job.run(path).channels[0].name == "FL"


TARGETS_TOML = ('[reconstruct]\ntargets = ["accel_unsprung=FL", "accel_sprung"]\nunits = "g"\n'
                'method = "kalman"\nvalidate = "none"\n')  # fmt: skip


def test_targets_are_a_jobs_keys_as_the_command_lines_flags(tmp_path, drive):
    """``targets = ["accel_unsprung=FL", "accel_sprung"]``: one result from both, the
    same from keywords, from a job file, from ``--target``/``--column`` and from batch
    (they were run-time arguments beside the job)."""
    job_file = tmp_path / "job.toml"
    job_file.write_text(TARGETS_TOML)
    by_keys = ReconstructionJob.of(targets=["accel_unsprung=FL", "accel_sprung"], units="g",
                                   method="kalman", validate="none")  # fmt: skip
    assert by_keys == ReconstructionJob.from_file(job_file)
    assert by_keys.targets == {"accel_unsprung": "FL", "accel_sprung": "accel_sprung"}
    (channel,) = by_keys.run(drive).channels
    direct = equiroad.workflows.reconstruction.reconstruct_recording(
        drive, units="g", method="kalman", targets=("accel_unsprung", "accel_sprung"),
        target_columns={"accel_unsprung": "FL"}, validate_channels=None,
    ).channels[0]  # fmt: skip
    assert_allclose(channel.reconstruction.excitation, direct.reconstruction.excitation,
                    rtol=0, atol=0)  # fmt: skip
    # one wheel alone is another estimate: the body's channel did count
    alone = ReconstructionJob.of(columns=["FL"], units="g", method="kalman", validate="none")
    assert not np.allclose(alone.run(drive).channels[0].reconstruction.excitation,
                           channel.reconstruction.excitation, rtol=0, atol=1e-7)  # fmt: skip
    written = []
    for args in (["--config", str(job_file)],
                 ["--target", "accel_unsprung", "--target", "accel_sprung", "--column",
                  "accel_unsprung=FL", "--units", "g", "--method", "kalman", "--validate",
                  "none"]):  # fmt: skip
        out = tmp_path / f"road{len(written)}.csv"
        assert main(["reconstruct", str(drive), "-o", str(out), *args]) == 0
        written.append(read_recording(out).channels[0].values)
    assert_allclose(written[0], written[1], rtol=0, atol=0)
    assert_allclose(written[0], channel.reconstruction.excitation, rtol=1e-6, atol=1e-9)
    folder = tmp_path / "batch"
    assert main(["batch", str(drive), "--out", str(folder), "--config", str(job_file)]) == 0
    (batched,) = [p for p in folder.glob("*.csv") if p.name != "summary.csv"]
    assert_allclose(read_recording(batched).channels[0].values, written[0], rtol=0, atol=0)


@pytest.mark.parametrize(("keys", "message"), [
    ({"targets": ["wheel_speed"]}, r"job: targets: unknown response 'wheel_speed' \(choose"),
    ({"targets": ["accel_sprung"], "all": True}, r"job: all: .* not with targets"),
    ({"targets": ["accel_sprung"], "columns": ["FL"]}, r"job: columns: with targets, name "
     r"each target's channel as name=column"),
])  # fmt: skip
def test_bad_targets_are_refused_in_one_line(keys, message):
    with pytest.raises(ConfigError, match=message):
        ReconstructionJob.of(**keys)


def _drive_with_speed(path, seconds=12.0):
    t = np.arange(int(seconds * FS)) / FS
    road = 0.004 * np.sin(2 * np.pi * 1.7 * t) + 0.001 * np.sin(2 * np.pi * 9.0 * t)
    sim = equiroad.simulate(road, FS)
    return write_csv(path, {"time": t, "FL": sim.accel_unsprung,
                            "speed [km/h]": np.full(t.size, 72.0)})  # fmt: skip


def test_the_speed_and_the_outputs_are_a_jobs_keys(tmp_path):
    """``speed_channel``, ``speed_m_s`` and ``taper_s`` in a job as ``--speed-channel``,
    ``--speed`` and ``--taper``: the speed kept (72 km/h read as 20 m/s), the written
    file faded alike from the job file, from the flags and from batch."""
    drive = _drive_with_speed(tmp_path / "drive.csv")
    job_file = tmp_path / "job.toml"
    job_file.write_text('[reconstruct]\ncolumns = ["FL"]\nspeed_channel = "speed"\n'
                        'taper_s = 1.5\n')  # fmt: skip
    job = ReconstructionJob.from_file(job_file)
    assert (job.recording.speed_channel, job.recording.taper_s) == ("speed", 1.5)
    assert job == ReconstructionJob.of(columns=["FL"], speed_channel="speed", taper_s=1.5)
    done = job.run(drive)
    assert [c.name for c in done.channels] == ["FL"]  # the speed is not reconstructed
    assert_allclose(done.speed[1], 20.0, rtol=1e-12)
    written = []
    for args in (["--config", str(job_file)],
                 ["--column", "FL", "--speed-channel", "speed", "--taper", "1.5"]):  # fmt: skip
        out = tmp_path / f"road{len(written)}.csv"
        assert main(["reconstruct", str(drive), "-o", str(out), *args]) == 0
        written.append(read_recording(out).channels[0].values)
    assert_allclose(written[0], written[1], rtol=0, atol=0)
    assert written[0][0] == 0.0 and abs(written[0][int(0.75 * FS)]) > 0.0  # faded in
    assert not np.allclose(written[0][:200], done.channels[0].reconstruction.excitation[:200])
    folder = tmp_path / "batch"
    assert main(["batch", str(drive), "--out", str(folder), "--config", str(job_file)]) == 0
    (batched,) = [p for p in folder.glob("*.csv") if p.name != "summary.csv"]
    assert_allclose(read_recording(batched).channels[0].values, written[0], rtol=0, atol=0)
    # a known speed instead: the batch's reports take it (their spectra over cycles/m)
    job_file.write_text('[reconstruct]\ncolumns = ["FL"]\nspeed_m_s = 20.0\n')
    report = tmp_path / "reports"
    assert main(["batch", str(drive), "--out", str(tmp_path / "b2"), "--config", str(job_file),
                 "--report", str(report)]) == 0  # fmt: skip
    page = (report / "drive" / "index.html").read_text()
    assert "speed_m_s</td><td>20</td>" in page


@pytest.mark.parametrize(("keys", "message"), [
    ({"speed_m_s": -3.0}, r"job: .*speed_m_s.*-3"),
    ({"taper_s": 0.0}, r"job: .*taper_s.*0"),
    ({"speed_chanel": "speed"}, r"unknown key 'speed_chanel'.*speed_channel"),
    ({"speed_m_s": 20.0, "speed_channel": "speed"}, r"job: speed_channel: give one speed"),
])  # fmt: skip
def test_bad_speed_and_output_keys_are_refused_in_one_line(keys, message):
    with pytest.raises(ConfigError, match=message):
        ReconstructionJob.of(**keys)


def test_streaming_is_a_jobs_key(tmp_path, drive, capsys):
    """``stream = true`` or ``false`` in a job is ``--stream`` or ``--in-memory``: the job
    runs block by block or whole (the same numbers to rounding); from a job file on the
    command line too, where a flag given wins; a bad value is one line."""
    from equiroad.methods.result import StoredReconstruction

    long_drive = _drive_with_speed(tmp_path / "long.csv", seconds=200.0)
    runs = {flag: ReconstructionJob.of(columns=["FL"], stream=flag).run(long_drive)
            for flag in (True, False)}  # fmt: skip
    (streamed,), (whole,) = (runs[flag].channels for flag in (True, False))
    assert isinstance(streamed.reconstruction, StoredReconstruction)
    assert not isinstance(whole.reconstruction, StoredReconstruction)
    h = whole.reconstruction.excitation
    assert_allclose(streamed.reconstruction.excitation, h, rtol=0, atol=1e-9 * np.max(abs(h)))
    # 12 s are shorter than the low band's 80 s padding: a stream asked for is refused,
    # so the key did reach the run, and --in-memory wins over it
    job_file = tmp_path / "job.toml"
    job_file.write_text('[reconstruct]\ncolumns = ["FL"]\nstream = true\n')
    out = tmp_path / "road.csv"
    assert main(["reconstruct", str(drive), "-o", str(out), "--config", str(job_file)]) == 2
    assert "low band's padding" in capsys.readouterr().err and not out.exists()
    assert main(["reconstruct", str(drive), "-o", str(out), "--config", str(job_file),
                 "--in-memory"]) == 0  # fmt: skip
    with pytest.raises(ConfigError, match=r"stream.*'yes'"):
        ReconstructionJob.of(stream="yes")
