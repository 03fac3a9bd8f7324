"""One vocabulary across commands: help, numbers, case, deprecated spellings, JSON keys."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.cli.app import COMMANDS, load_command, main
from equiroad.io.csv import write_csv

FS = 1000.0


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def measured_csv(tmp_path):
    t = np.arange(3000) / FS
    a = equiroad.simulate(0.003 * np.sin(2 * np.pi * 3 * t), FS).accel_unsprung
    return write_csv(tmp_path / "measured.csv", {"time": t, "accel_unsprung": a})


@pytest.mark.parametrize("args", [[], ["study"]])
def test_bare_commands_print_their_help(capsys, args):
    code, out, err = run(capsys, *args)
    assert code == 0 and err == ""
    assert out.startswith("Usage: equiroad") and "Commands:" in out and "\n" in out.strip()


def test_root_help_lists_every_command_with_its_own_summary(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for name, entry in COMMANDS.items():
        assert f"  {name}" in out, name
        # the table's line is the command's own first paragraph (shown without loading it)
        first = " ".join((load_command(name).help or "").split("\n\n")[0].split())
        assert entry.summary == first, name


def test_a_bad_number_gets_a_one_line_message(capsys, measured_csv, tmp_path):
    code, _, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(tmp_path / "x.csv"),
                       "--kp", "abc")  # fmt: skip
    assert code == 2 and err == "equiroad: error: --kp: expected a number, got 'abc'\n"
    code, _, err = run(capsys, "road", "--iso-class", "C", "--seed", "1.5", "-o", "x.csv")
    assert code == 2 and err == "equiroad: error: --seed: expected a whole number, got '1.5'\n"


def test_names_as_values_are_case_insensitive(capsys, measured_csv, tmp_path):
    out_csv = str(tmp_path / "a.csv")
    args = ["-o", out_csv, "--loop", "Implicit", "--kd", "0.5", "--method", "VRPC", "--json"]
    code, out, err = run(capsys, "reconstruct", str(measured_csv), *args)
    assert code == 0, err
    assert json.loads(out)["loop"] == "implicit"


def test_an_option_of_another_method_is_an_error(capsys, measured_csv, tmp_path):
    code, _, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(tmp_path / "a.csv"),
                       "--noise", "3%")  # fmt: skip
    assert code == 2 and "--noise: weighs several targets (--target): not for the wheel" in err
    code, _, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(tmp_path / "a.csv"),
                       "--method", "kalman", "--gains", str(tmp_path / "g.json"))  # fmt: skip
    assert code == 2 and "--gains: does not apply to method 'kalman'" in err
    assert not (tmp_path / "a.csv").exists()


def test_json_keys_carry_units_and_keep_the_old_ones(capsys, measured_csv, tmp_path):
    code, out, err = run(capsys, "reconstruct", str(measured_csv), "-o", str(tmp_path / "a.csv"),
                         "--json")  # fmt: skip
    assert code == 0, err
    summary = json.loads(out)
    for old, new in (("fs", "fs_hz"), ("rms_accel_error", "rms_accel_error_m_s2"),
                     ("rms_excitation", "rms_excitation_m")):  # fmt: skip
        assert summary[old] == summary[new]
        assert summary["channels"][0][old] == summary["channels"][0][new]
    from equiroad.io.csv import read_csv

    h = read_csv(tmp_path / "a.csv").column("excitation")
    # the one definition of excitation RMS: about the mean (the level is unobservable)
    assert_allclose(summary["rms_excitation_m"], np.std(h), rtol=1e-9)


def test_batch_old_output_spelling_still_works_with_a_warning(capsys, measured_csv, tmp_path):
    code, _, err = run(capsys, "batch", str(measured_csv), "-o", str(tmp_path / "a"), "--json")
    assert code == 0 and "warning: batch -o DIR is deprecated; use --out DIR" in err
    code, _, err = run(capsys, "batch", str(measured_csv), "--out", str(tmp_path / "b"), "--json")
    assert code == 0 and err == ""
    assert (tmp_path / "b" / "summary.csv").is_file()
    code, _, err = run(capsys, "batch", str(measured_csv))
    assert code == 2 and "Missing option '--out'" in err


def test_verify_added_noise_and_its_old_spelling(capsys):
    fast = ["verify", "--fs", "2000", "--dt", "5e-5", "--json"]
    code, out, err = run(capsys, *fast, "--add-noise", "1%")
    assert code == 0 and err == "" and json.loads(out)["noise_pct"] == 1.0
    code, out, err = run(capsys, *fast, "--noise", "1")
    assert code == 0 and "verify --noise PCT is deprecated; use --add-noise PCT" in err
    assert json.loads(out)["noise_pct"] == 1.0
    code, _, err = run(capsys, *fast, "--add-noise", "lots")
    assert code == 2 and "--add-noise: expected a percentage like 5 or 5%, got 'lots'" in err


def test_study_noise_method_names_are_the_registry_names(capsys, tmp_path):
    code, out, err = run(capsys, "study", "noise", "--json", "--duration", "6",
                         "--method", "inverse")  # fmt: skip
    assert code == 0, err
    assert {r["estimator"] for r in json.loads(out)["summary"]} == {"inverse"}
    code, _, err = run(capsys, "study", "noise", "--method", "magic")
    assert code == 2 and "--method: unknown 'magic'; choose from:" in err


def test_registries_are_listed(capsys):
    code, out, _ = run(capsys, "methods", "--json")
    assert code == 0
    assert [m["name"] for m in json.loads(out)["methods"]] == list(
        equiroad.methods.estimator_names()
    )
    code, out, _ = run(capsys, "formats")
    assert code == 0
    for name in equiroad.io.format_names():
        assert out.count(f"{name} ") >= 1


def test_help_lists_come_from_the_registries(capsys):
    from equiroad.io.registry import format_names
    from equiroad.methods.registry import estimator_names

    _, out, _ = run(capsys, "reconstruct", "--help")
    text = " ".join(out.split())
    assert all(f"{m}:" in text for m in estimator_names())
    _, out, _ = run(capsys, "info", "--help")
    text = " ".join(out.split())
    assert all(name in text for name in format_names())


def test_tune_on_an_unstable_box_is_a_one_line_failure(capsys, tmp_path):
    code, stdout, err = run(capsys, "tune", "--analytic", "--kp-range", "1:2:2", "--ki-range",
                            "0:0:1", "--kd-range", "5:6:2", "--duration", "2", "--out",
                            str(tmp_path / "t"))  # fmt: skip
    assert code == 1 and stdout == "" and err.count("\n") == 1
    assert "every gain set of the grid is unstable" in err and "Traceback" not in err


def test_tune_and_batch_json_keys_carry_units(capsys, measured_csv, tmp_path):
    code, out, err = run(capsys, "tune", "--analytic", "--kp-range", "10:40:3", "--ki-range",
                         "0:0:1", "--kd-range", "0:0.1:3", "--duration", "3", "--out",
                         str(tmp_path / "t"), "--json")  # fmt: skip
    assert code == 0, err
    best = json.loads(out)["best"]
    assert best["error_m"] == best["error"] and 0 < best["error_m"] < 0.01
    code, out, err = run(capsys, "batch", str(measured_csv), "--out", str(tmp_path / "b"), "--json")
    row = json.loads(out)["files"][0]["channels"][0]
    assert row["rms_excitation_m"] == row["rms_excitation"]
    assert row["rms_accel_error_m_s2"] == row["rms_accel_error"]
