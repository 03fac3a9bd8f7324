import json
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.io.atomic import OUT_MARKER
from equiroad.io.csv import read_csv, write_csv
from equiroad.models.simulate import simulate

FS = 1000.0


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def excitation_csv(tmp_path):
    t = np.arange(3000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3 * t) + 0.001 * np.sin(2 * np.pi * 11 * t)
    return write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})


@pytest.fixture
def measured_csv(tmp_path):
    t = np.arange(3000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3 * t)
    a = simulate(h, FS).accel_unsprung
    return write_csv(
        tmp_path / "measured.csv", {"time": t, "accel_unsprung": a, "g_col": a / 9.80665}
    )


def test_simulate_writes_the_responses(capsys, excitation_csv, tmp_path):
    out = tmp_path / "resp.csv"
    code, stdout, err = run(capsys, "simulate", str(excitation_csv), "-o", str(out), "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["output"] == str(out) and summary["samples"] == 3000
    table = read_csv(out)
    assert list(table.columns) == [
        "time", "accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force",
    ]  # fmt: skip
    expected = simulate(read_csv(excitation_csv).column("excitation"), FS).accel_unsprung
    assert_allclose(table.column("accel_unsprung"), expected, rtol=1e-9, atol=1e-9)


def test_reconstruct_roundtrip_and_json(capsys, measured_csv, tmp_path):
    out = tmp_path / "exc.csv"
    code, stdout, err = run(
        capsys, "reconstruct", str(measured_csv), "-o", str(out), "--json", "--paper"
    )
    assert code == 0, err
    assert err == ""  # no progress bar when stderr is not a terminal
    summary = json.loads(stdout)
    for key in ("output", "rms_accel_error", "kp", "ki", "kd", "dt"):
        assert key in summary
    assert (summary["kp"], summary["ki"], summary["kd"], summary["dt"]) == (25.0, 0.0, 0.194, 1e-5)
    table = read_csv(out)
    assert list(table.columns) == ["time", "excitation", "accel_simulated", "accel_measured"]
    t = table.column("time")
    h = 0.003 * np.sin(2 * np.pi * 3 * t)
    steady = t > 1.0
    # 3 Hz: the oracle's error is about 1.5 % of the amplitude
    assert np.max(np.abs(table.column("excitation")[steady] - h[steady])) < 0.03 * 0.003
    assert summary["rms_accel_error"] < 0.05 * np.std(table.column("accel_measured"))


def test_reconstruct_units_and_column(capsys, measured_csv, tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run(capsys, "reconstruct", str(measured_csv), "-o", str(a))[0] == 0
    code, _, err = run(
        capsys, "reconstruct", str(measured_csv), "-o", str(b), "--column", "g_col", "--units", "g"
    )
    assert code == 0, err
    assert_allclose(
        read_csv(b).column("excitation"), read_csv(a).column("excitation"), rtol=1e-9, atol=1e-12
    )


def test_verify_json_and_figures(capsys, tmp_path):
    out = tmp_path / "verify"
    code, stdout, err = run(capsys, "verify", "--json", "--out", str(out))
    assert code == 0, err
    summary = json.loads(stdout)
    assert [c["frequency_hz"] for c in summary["sines"]] == [1.0, 5.0, 12.0, 25.0]
    assert set(summary["chirp"]) >= {
        "max_magnitude_error_pct",
        "at_frequency_hz",
        "phase_deg_at_30hz",
    }
    assert summary["paper"]["sines"][1]["max_error_pct"] is None
    assert summary["paper"]["chirp"]["max_magnitude_error_pct"] == 6.1
    for sine in summary["sines"]:
        assert sine["max_error_pct"] == pytest.approx(sine["oracle_error_pct"], abs=0.25)
    assert sorted(p.name for p in out.iterdir() if p.name != OUT_MARKER) == [
        "chirp_transfer.png", "sines_12_25hz.png", "sines_1_5hz.png", "verification.json",
    ]  # fmt: skip


def test_demo_prints_table(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, err = run(capsys, "demo")
    assert code == 0, err
    assert "ours vs the paper" in stdout and "25 Hz" in stdout
    assert (tmp_path / "equiroad-demo" / "verification.json").exists()
    assert (tmp_path / "equiroad-demo" / "report" / "index.html").exists()
    assert "report: equiroad-demo/report/index.html" in stdout
    assert "(inverse)" in stdout and "recommended: equiroad's default" in stdout
    # a second demo replaces its own earlier report
    code, stdout, err = run(capsys, "demo")
    assert code == 0, err


def _bad_files(tmp_path):
    t = np.arange(100) / FS
    ok = "time,accel_unsprung\n" + "".join(f"{x},{np.sin(x)}\n" for x in t)
    rows = ok.splitlines(keepends=True)
    return {
        "missing file": (None, "no such file"),
        # one channel of another name is taken (issue 16); two leave the choice open
        "missing column": (
            "time,other,more\n" + "".join(r.split(",", 1)[0] + ",1,2\n" for r in rows[1:]),
            "no channel 'accel_unsprung' (channels: other, more)",
        ),
        "non-numeric": (
            "".join(rows[:5]) + "0.004,abc\n" + "".join(rows[6:]),
            "line 6, column 'accel_unsprung': non-numeric value 'abc'",
        ),
        "non-monotonic time": (
            "".join(rows[:5]) + rows[3] + "".join(rows[6:]),
            "not increasing at line 6",
        ),
        "non-uniform time": (
            "".join(rows[:5]) + "0.0045,1\n" + "".join(rows[6:]),
            "not uniformly sampled",
        ),
        "nan": ("".join(rows[:5]) + "0.004,nan\n" + "".join(rows[6:]), "value nan is not finite"),
        "too few samples": ("".join(rows[:5]), "4 rows, at least 8"),
        "low rate": (
            "time,accel_unsprung\n" + "".join(f"{i / 20},{i}\n" for i in range(50)),
            "20 Hz is too low",
        ),
    }


@pytest.mark.parametrize(
    "case",
    [
        "missing file",
        "missing column",
        "non-numeric",
        "non-monotonic time",
        "non-uniform time",
        "nan",
        "too few samples",
        "low rate",
    ],
)
def test_bad_input_files(capsys, tmp_path, case):
    text, message = _bad_files(tmp_path)[case]
    source = tmp_path / "in.csv"
    if text is not None:
        source.write_text(text)
    out = tmp_path / "out.csv"
    code, stdout, err = run(capsys, "reconstruct", str(source), "-o", str(out))
    assert code == 2
    assert message in err and str(source) in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert stdout == ""
    assert not out.exists()


def test_bad_outputs_and_options(capsys, measured_csv, tmp_path):
    before = measured_csv.read_bytes()
    cases = [
        (["-o", str(tmp_path / "no" / "x.csv")], "output folder"),
        (["-o", str(measured_csv), "--force"], "refusing to overwrite the input"),
        (["-o", str(measured_csv)], "refusing to overwrite the input"),
        (["-o", str(tmp_path / "x.csv"), "--units", "furlong"], "--units: unknown unit 'furlong'"),
        (
            ["-o", str(tmp_path / "x.csv"), "--model", str(tmp_path / "car.toml")],
            "no such model file",
        ),
        (
            ["-o", str(tmp_path / "x.csv"), "--dt", "-1", "--method", "vrpc"],
            "--dt: must be a number above 0, got -1.0",
        ),
        (
            ["-o", str(tmp_path / "x.csv"), "--dt", "1e-4", "--method", "inverse"],
            "--dt: does not apply to method 'inverse'",
        ),
        (["-o", str(tmp_path / "x.csv"), "--record", "sideways"], "--record: must be mid-drive"),
        (["-o", str(tmp_path / "x.csv"), "--low-band", "-1"], "--low-band: must be a positive"),
        (["-o", str(tmp_path / "x.csv"), "--paper", "--keep-mean"], "does not go with --paper"),
        (["-o", str(tmp_path / "x.csv"), "--taper", "0"], "--taper: must be a positive"),
        (["-o", str(tmp_path / "x.csv"), "--kp", "abc"], "--kp"),
        ([], "Missing option '-o'"),
    ]
    for extra, message in cases:
        code, _, err = run(capsys, "reconstruct", str(measured_csv), *extra)
        assert code == 2, (extra, err)
        assert message in err, (extra, err)
        assert err.count("\n") == 1
    assert measured_csv.read_bytes() == before
    assert not (tmp_path / "x.csv").exists()


def test_existing_output_replaced_only_with_force(capsys, measured_csv, tmp_path):
    out = tmp_path / "exc.csv"
    out.write_text("keep me\n")
    code, _, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(out))
    assert code == 2 and "output file exists" in err and out.read_text() == "keep me\n"
    assert run(capsys, "reconstruct", str(measured_csv), "-o", str(out), "--force")[0] == 0
    assert read_csv(out).columns["excitation"].size == 3000


def test_bad_model_file_names_key(capsys, measured_csv, tmp_path):
    model = tmp_path / "car.toml"
    model.write_text("[quarter_car]\nunsprung_mass = 50\n")
    code, _, err = run(
        capsys,
        "reconstruct",
        str(measured_csv),
        "-o",
        str(tmp_path / "x.csv"),
        "--model",
        str(model),
    )
    assert code == 2
    assert "car.toml: [quarter_car]: missing key 'sprung_mass'" in err


def test_model_option_changes_the_result(capsys, measured_csv, tmp_path):
    model = tmp_path / "car.toml"
    model.write_text(
        "[quarter_car]\nunsprung_mass = 40\nsprung_mass = 400\ntyre_stiffness = 150000\n"
        "tyre_damping = 100\nsuspension_stiffness = 20000\nsuspension_damping = 2000\n"
    )
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run(capsys, "reconstruct", str(measured_csv), "-o", str(a))[0] == 0
    assert (
        run(capsys, "reconstruct", str(measured_csv), "-o", str(b), "--model", str(model))[0] == 0
    )
    assert not np.allclose(read_csv(a).column("excitation"), read_csv(b).column("excitation"))


def test_divergence_is_exit_1_without_output(capsys, measured_csv, tmp_path):
    out = tmp_path / "x.csv"
    code, _, err = run(
        capsys, "reconstruct", str(measured_csv), "-o", str(out), "--kd", "0.5", "--method", "vrpc"
    )
    assert code == 1
    assert "diverged at t =" in err and "kd=0.5" in err and err.count("\n") == 1
    assert not out.exists()


def test_debug_shows_the_traceback(tmp_path):
    args = ["reconstruct", str(tmp_path / "none.csv"), "-o", str(tmp_path / "o.csv")]
    command = [sys.executable, "-m", "equiroad.cli.app"]
    plain = subprocess.run([*command, *args], capture_output=True, text=True, check=False)
    assert plain.returncode == 2 and "Traceback" not in plain.stderr
    debug = subprocess.run(
        [*command, "--debug", *args], capture_output=True, text=True, check=False
    )
    assert debug.returncode != 0 and "Traceback" in debug.stderr


def test_verify_out_must_be_a_folder(capsys, tmp_path):
    target = tmp_path / "file.txt"
    target.write_text("x")
    code, _, err = run(capsys, "verify", "--out", str(target))
    assert code == 2 and "--out must be a folder" in err


def test_simulate_missing_excitation_column(capsys, measured_csv, tmp_path):
    code, _, err = run(capsys, "simulate", str(measured_csv), "-o", str(tmp_path / "r.csv"))
    assert code == 2 and "no channel 'excitation' (channels: accel_unsprung" in err


@pytest.mark.parametrize("method", ["inverse", "rpc", "kalman"])
def test_reconstruct_other_methods(capsys, measured_csv, tmp_path, method):
    out = tmp_path / f"{method}.csv"
    code, stdout, err = run(
        capsys, "reconstruct", str(measured_csv), "-o", str(out), "--method", method, "--json"
    )
    summary = json.loads(stdout)
    assert summary["method"] == method
    if method == "rpc":
        assert "history" in summary["details"]
        # converged: exit 0; not: it says so with its iterations and exits 1 (issue 13)
        assert code == (0 if summary["details"]["converged"] else 1), err
        assert out.exists()
        return
    assert code == 0, err
    if method == "kalman":
        assert summary["noise_rms"] >= 0
    assert list(read_csv(out).columns) == [
        "time",
        "excitation",
        "accel_simulated",
        "accel_measured",
    ]


def test_rpc_that_does_not_converge_exits_1_with_its_iterations(
    capsys, measured_csv, tmp_path, monkeypatch
):
    import equiroad.methods.rpc.iterative as rpc

    full = rpc.iterative_rpc

    def one_iteration(*args, **kwargs):
        stuck = {"max_iterations": 1, "tolerance_pct": 1e-9, "update": "frf"}
        return full(*args, **(kwargs | stuck))

    monkeypatch.setattr(rpc, "iterative_rpc", one_iteration)
    out = tmp_path / "rpc.csv"
    code, _, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(out), "--method", "rpc")
    assert code == 1 and out.exists()
    assert "rpc did not converge in 1 iterations" in err and "iteration   1: RMS error" in err
