import importlib.util
import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.io.atomic import OUT_MARKER
from equiroad.io.csv import write_csv
from equiroad.tuning import default_training_case


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


SMALL = [
    "--kp-range",
    "10:50:3",
    "--ki-range",
    "0:10:2",
    "--kd-range",
    "0:0.2:2",
    "--duration",
    "3",
]


def test_tune_json_files_and_gains(capsys, tmp_path):
    gains = tmp_path / "gains.json"
    out = tmp_path / "tune"
    code, stdout, err = run(capsys, "tune", *SMALL, "-o", str(gains), "--out", str(out), "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert set(summary["best"]) >= {"kp", "ki", "kd", "error"}
    assert summary["grid_shape"] == [3, 2, 2] and summary["unstable_count"] == 0
    assert summary["wall_s"] > 0
    assert sorted(p.name for p in out.iterdir() if p.name != OUT_MARKER) == [
        "errors.csv", "errors.npz", "tune_kd_00.png", "tune_kd_01.png",
    ]  # fmt: skip
    saved = json.loads(gains.read_text())
    assert saved["kp"] == summary["best"]["kp"] and saved["loop"] == "explicit"
    # the gains file drives reconstruct and verify
    t = np.arange(2000) / 1000.0
    case = default_training_case(duration_s=1.999)
    measured = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": case.accel})
    code, stdout, err = run(
        capsys, "reconstruct", str(measured), "-o", str(tmp_path / "e.csv"),
        "--gains", str(gains), "--json",
    )  # fmt: skip
    assert code == 0, err
    rec = json.loads(stdout)
    assert (rec["kp"], rec["ki"], rec["kd"]) == (saved["kp"], saved["ki"], saved["kd"])
    code, stdout, _ = run(
        capsys, "reconstruct", str(measured), "-o", str(tmp_path / "f.csv"),
        "--gains", str(gains), "--kp", "7", "--loop", "implicit", "--json",
    )  # fmt: skip
    override = json.loads(stdout)
    assert (
        override["kp"] == 7.0 and override["kd"] == saved["kd"] and override["loop"] == "implicit"
    )


def test_tune_analytic(capsys, tmp_path):
    code, stdout, err = run(
        capsys, "tune", "--analytic", *SMALL, "--out", str(tmp_path / "a"), "--json"
    )
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["method"] == "analytic"
    assert summary["margins"]["stable"] is True
    assert summary["best"]["error"] <= summary["grid_best"]["error"] * (1 + 1e-12)


def test_verify_with_loop_noise_and_gains_file(capsys, tmp_path):
    gains = tmp_path / "g.json"
    gains.write_text(json.dumps({"kp": 91, "ki": 0, "kd": 0.2, "loop": "implicit"}))
    code, stdout, err = run(capsys, "verify", "--json", "--gains", str(gains), "--noise", "1")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["loop"] == "implicit" and summary["kp"] == 91 and summary["noise_pct"] == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--kp-range", "91:1:10"], "--kp-range: inverted range"),
        (["--ki-range", "0:100:0"], "--ki-range: count must be at least 1"),
        (["--kd-range", "0:0.2"], "--kd-range: expected low:high:count"),
        (["--loop", "sideways"], "unknown loop 'sideways'"),
        (["--excitation", "x.csv"], "--excitation and --measured go together"),
        (
            ["--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "2", "--duration", "2"],
            "cannot connect within 2 s",
        ),
    ],
)
def test_tune_bad_input(capsys, tmp_path, args, message):
    if "--scheduler" in args and importlib.util.find_spec("distributed") is None:
        message = "Dask is not installed"  # the [dask] extra is absent: also a clear error
    code, stdout, err = run(capsys, "tune", *args, "--out", str(tmp_path / "t"))
    assert code == 2, err
    assert message in err and err.count("\n") == 1 and stdout == ""


def test_tune_training_pair_mismatch(capsys, tmp_path):
    t = np.arange(500) / 1000.0
    exc = write_csv(tmp_path / "true.csv", {"time": t, "excitation": np.sin(t)})
    meas = write_csv(tmp_path / "meas.csv", {"time": t[:400], "accel_unsprung": np.sin(t[:400])})
    code, _, err = run(capsys, "tune", "--excitation", str(exc), "--measured", str(meas))
    assert code == 2 and "excitation has 500 samples at 1000 Hz, the measurement 400" in err


def test_bad_gains_file(capsys, tmp_path):
    gains = tmp_path / "g.json"
    gains.write_text('{"kp": 1, "ki": "x", "kd": 0}')
    code, _, err = run(capsys, "verify", "--gains", str(gains))
    assert code == 2 and "g.json: key 'ki' must be a number" in err


def test_tune_analytic_searches_its_own_default_box(capsys, tmp_path):
    """Without ranges --analytic searches kp 0-5000, ki 0-1000, kd 0-50 (the paper's box
    gave 9.8 % at 25 Hz there, this one 0.19 %); the optimum is on the box's border and
    the summary says so (issue 13)."""
    code, stdout, err = run(
        capsys, "tune", "--analytic", "--duration", "3", "--out", str(tmp_path / "a"), "--json"
    )
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["grid_shape"] == [11, 3, 11]
    assert summary["best"]["kp"] > 1000
    assert any(b["gain"] == "kp" and b["end"] == "high" for b in summary["on_border"])
