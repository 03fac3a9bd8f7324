"""``survey --config job.toml``: a ``[survey]`` table as one job, in the batch config's
words where the two describe the same thing, its keys the flags' where no flag is given
(issue 32: one job description)."""

from __future__ import annotations

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import write_csv

FS = 500.0


@pytest.fixture
def drive(tmp_path):
    """A wheel's acceleration in g beside a speed channel that slows from 15 to 10 m/s."""
    rng = np.random.default_rng(8)
    t = np.arange(15_000) / FS
    road = np.convolve(rng.standard_normal(t.size), np.ones(40) / 40, "same") * 0.01
    accel = equiroad.simulate(road, FS).accel_unsprung
    return write_csv(tmp_path / "drive.csv", {
        "time": t, "FL": accel / 9.80665, "speed": 15.0 - 5.0 * t / t[-1],
    })  # fmt: skip


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def _job(tmp_path, text, name="job.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_survey_job_is_the_same_run_as_its_flags(tmp_path, drive, capsys):
    """Reader, channel, speed, segments, spacing, conditioning: the same segment table
    byte for byte as the same survey given by flags."""
    job = _job(tmp_path, '[survey]\ncolumns = ["FL"]\nunits = "g"\nspeed_channel = "speed"\n'
               'segment_m = 25.0\nspacing_m = 0.1\nrecord = "from-rest"\n'
               'low_band_hz = 0.5\n')  # fmt: skip
    by_file, by_flags = tmp_path / "a.csv", tmp_path / "b.csv"
    code, _, err = _run(capsys, "survey", drive, "-o", by_file, "--config", job)
    assert code == 0, err
    code, _, err = _run(capsys, "survey", drive, "-o", by_flags, "--column", "FL", "--units", "g",
                        "--speed-channel", "speed", "--segment", 25, "--spacing", 0.1,
                        "--record", "from-rest", "--low-band", 0.5)  # fmt: skip
    assert code == 0, err
    assert by_file.read_bytes() == by_flags.read_bytes()
    assert by_file.read_text().count("\n") > 5  # 25 m segments of some 190 m


def test_a_flag_given_wins_over_its_key(tmp_path, drive, capsys):
    job = _job(tmp_path, '[survey]\ncolumns = ["FL"]\nspeed_channel = "speed"\nsegment_m = 25.0\n')
    wide, narrow = tmp_path / "wide.csv", tmp_path / "narrow.csv"
    assert _run(capsys, "survey", drive, "-o", wide, "--config", job, "--segment", 50)[0] == 0
    assert _run(capsys, "survey", drive, "-o", narrow, "--config", job)[0] == 0
    assert wide.read_text().count("\n") < narrow.read_text().count("\n")


def test_a_speed_file_is_found_beside_the_job_file(tmp_path, drive, capsys):
    folder = tmp_path / "jobs"
    folder.mkdir()
    t = np.arange(0.0, 31.0, 0.5)
    write_csv(folder / "speed.csv", {"time": t, "speed": np.full(t.size, 12.0)})
    job = _job(folder, '[survey]\ncolumns = ["FL"]\nspeed_file = "speed.csv"\n')
    code, _, err = _run(capsys, "survey", drive, "-o", tmp_path / "s.csv", "--config", job)
    assert code == 0, err


@pytest.mark.parametrize(("text", "message"), [
    ("[survey]\nsegmnet_m = 20.0\n", r"\[survey\]: unknown key 'segmnet_m' \(allowed: "
     r"speed_channel, speed_m_s, .*segment_m"),
    ("[survey]\nsegment_m = -5.0\n", r"\[survey\]: .*segment_m.*-5"),
    ("[survey]\nrecord = \"parked\"\n", r"\[survey\]: .*record.*parked"),
    ("[reconstruct]\ncolumns = [\"FL\"]\n", r"a survey's job is a \[survey\] table \(found "
     r"\[reconstruct\]\)"),
    ("[survey]\nmodel = \"car.toml\"\n", r"\[survey\]: model 'car.toml' not found"),
    ("[survey\n", r"job\.toml"),
])  # fmt: skip
def test_a_bad_job_file_is_one_line_naming_it(tmp_path, drive, capsys, text, message):
    import re

    job = _job(tmp_path, text)
    out_file = tmp_path / "s.csv"
    code, _, err = _run(capsys, "survey", drive, "-o", out_file, "--speed", 15, "--config", job)
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert str(job) in err and re.search(message, err), err
    assert not out_file.exists()
