"""``reconstruct --config job.toml``: a batch config's ``[reconstruct]`` table as one job,
its keys the flags' where no flag is given (issue 32: one job description)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.io.formats import read_recording

FS = 500.0


@pytest.fixture
def drive(tmp_path):
    """Two wheels' accelerations in g, with an offset, and a sprung response beside them."""
    rng = np.random.default_rng(5)
    t = np.arange(6000) / FS
    road = np.convolve(rng.standard_normal(t.size), np.ones(40) / 40, "same") * 0.01
    sim = equiroad.simulate(road, FS)
    rear = equiroad.simulate(0.8 * road, FS).accel_unsprung
    return write_csv(tmp_path / "drive.csv", {
        "time": t, "FL": sim.accel_unsprung / 9.80665 + 0.01, "FR": rear / 9.80665,
        "accel_sprung": sim.accel_sprung,
    })  # fmt: skip


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def _timeless(summary):
    """A summary without its wall times (the same run takes its own time)."""
    if isinstance(summary, dict):
        return {k: _timeless(v) for k, v in summary.items() if k != "wall_s"}
    if isinstance(summary, list):
        return [_timeless(v) for v in summary]
    return summary


def _job(tmp_path, text):
    path = tmp_path / "job.toml"
    path.write_text(text)
    return path


def test_a_job_file_is_the_same_run_as_its_flags(tmp_path, drive, capsys):
    """Every kind of key (reader, method, its options, conditioning, held-out check):
    the same written file, the same figures, as the same job given by flags."""
    job = _job(tmp_path, '[reconstruct]\ncolumns = ["FL"]\nunits = "g"\nmethod = "vrpc"\n'
               'kp = 30.0\nkd = 0.15\nrecord = "from-rest"\nlow_band_hz = 0.5\n'
               'validate = ["accel_sprung"]\ndamage_slope = 4.0\n')  # fmt: skip
    by_file, by_flags = tmp_path / "a.csv", tmp_path / "b.csv"
    code, out_file, err = _run(capsys, "reconstruct", drive, "-o", by_file, "--config", job,
                               "--json")  # fmt: skip
    assert code == 0, err
    code, out_flags, err = _run(capsys, "reconstruct", drive, "-o", by_flags, "--column", "FL",
                                "--units", "g", "--method", "vrpc", "--kp", "30", "--kd",
                                "0.15", "--record", "from-rest", "--low-band", "0.5",
                                "--validate", "accel_sprung", "--damage-slope", "4",
                                "--json")  # fmt: skip
    assert code == 0, err
    assert by_file.read_bytes() == by_flags.read_bytes()
    a, b = (_timeless(json.loads(text)) for text in (out_file, out_flags))
    a.pop("output"), b.pop("output")
    assert a == b
    (channel,) = a["channels"]
    assert channel["method"] == "vrpc" and channel["parameters"]["kp"] == 30.0
    assert "accel_sprung" in channel["validation"]


def test_a_flag_given_wins_over_its_key(tmp_path, drive, capsys):
    job = _job(tmp_path, '[reconstruct]\ncolumns = ["FL"]\nunits = "g"\nmethod = "vrpc"\n'
               "kp = 30.0\n")  # fmt: skip
    code, out, err = _run(capsys, "reconstruct", drive, "-o", tmp_path / "h.csv", "--config",
                          job, "--kp", "12", "--column", "FR", "--json")  # fmt: skip
    assert code == 0, err
    (channel,) = json.loads(out)["channels"]
    assert channel["channel"] == "FR" and channel["parameters"]["kp"] == 12.0


def test_a_method_option_without_a_flag_is_taken_from_the_job_file(tmp_path, drive, capsys):
    """kalman's level and rpc's iterations have no flag: the job file gives them, and
    they reach the method (the run differs from the default's)."""
    out = {}
    for level in ("measured", "prior"):
        job = _job(tmp_path, f'[reconstruct]\ncolumns = ["FL"]\nunits = "g"\nmethod = "kalman"\n'
                   f'level = "{level}"\n')  # fmt: skip
        code, text, err = _run(capsys, "reconstruct", drive, "-o", tmp_path / f"{level}.csv",
                               "--config", job, "--json")  # fmt: skip
        assert code == 0, err
        (channel,) = json.loads(text)["channels"]
        assert channel["parameters"]["level"] == level
        out[level] = read_recording(tmp_path / f"{level}.csv").channels[0].values
    assert not np.allclose(out["measured"], out["prior"], rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("text", "message"),
    [("[reconstruct]\ncolumn = [\"FL\"]\n", "unknown key 'column' for method 'inverse' (allowed: "),
     ("[reconstruct]\nmethod = \"vrpc\"\ndt = -1.0\n", "dt"),
     ("[reconstruct]\nmethod = \"kalman\"\nlevel = \"prior\"\n", None),
     ("[reconstruct]\noutput_format = \"rpc3\"\n", "output_format 'rpc3': -o"),
     ("[reconstruct\n", "job.toml")],
    ids=["unknown key", "bad value", "method flag elsewhere", "output format", "not TOML"],
)  # fmt: skip
def test_a_bad_job_file_is_one_line_naming_it(tmp_path, drive, capsys, text, message):
    """A bad key or value: exit 2 and one line naming the file (an unknown key lists
    the valid ones), nothing written; a key of another method than the flag's names it."""
    job = _job(tmp_path, text)
    out = tmp_path / "h.csv"
    args = ["reconstruct", drive, "-o", out, "--config", job, "--units", "g", "--column", "FL"]
    if message is None:  # the job file's option is kalman's, the flag chose vrpc
        args += ["--method", "vrpc"]
        message = "level: not an option of method 'vrpc'"
    code, _, err = _run(capsys, *args)
    assert code == 2, err
    assert err.startswith("equiroad: error: ") and err.count("\n") == 1, err
    assert str(job) in err and message in err, err
    assert "Traceback" not in err and not out.exists()


def test_the_job_file_is_a_batch_config(tmp_path, drive, capsys):
    """One vocabulary: the same file runs as a batch's config and as one job, with the
    same written excitation."""
    job = _job(tmp_path, '[reconstruct]\ncolumns = ["FL"]\nunits = "g"\ntime_column = "time"\n'
               'method = "inverse"\n')  # fmt: skip
    code, _, err = _run(capsys, "reconstruct", drive, "-o", tmp_path / "one.csv", "--config", job)
    assert code == 0, err
    code, _, err = _run(capsys, "batch", drive, "-o", tmp_path / "batch", "--config", job)
    assert code == 0, err
    (written,) = (tmp_path / "batch").glob("drive*.csv")
    ours = read_recording(tmp_path / "one.csv").channels
    theirs = read_recording(written).channels  # named for their channel: excitation_FL
    assert [f"{c.name}_FL" for c in ours] == [c.name for c in theirs]
    for x, y in zip(ours, theirs, strict=True):
        np.testing.assert_allclose(y.values, x.values, rtol=0, atol=1e-12)
