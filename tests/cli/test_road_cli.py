import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.io.csv import read_csv


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_road_excitation_and_profile(capsys, tmp_path):
    exc = tmp_path / "road.csv"
    code, out, err = run(
        capsys, "road", "--iso-class", "C", "--speed", "20", "--duration", "30", "--fs", "1000",
        "--seed", "1", "-o", str(exc), "--json",
    )  # fmt: skip
    assert code == 0, err
    assert json.loads(out)["class"] == "C"
    table = read_csv(exc)
    assert list(table.columns) == ["time", "excitation"] and table.sample_rate() == 1000.0
    prof = tmp_path / "profile.csv"
    code, _, err = run(
        capsys, "road", "--iso-class", "C", "--length", "1000", "--spacing", "0.05",
        "-o", str(prof), "--envelope", "0.25",
    )  # fmt: skip
    assert code == 0, err
    assert list(read_csv(prof).columns) == ["distance", "elevation"]
    code, out, err = run(
        capsys, "classify", str(prof), "--json", "--figure", str(tmp_path / "c.png")
    )
    assert code == 0, err
    summary = json.loads(out)
    assert summary["class"] == "C"
    assert {"n_low", "n_high", "gd_n0", "class"} <= set(summary["bands"][0])
    assert (tmp_path / "c.png").exists()
    code, out, err = run(capsys, "classify", str(exc), "--speed", "20", "--json")
    assert code == 0 and json.loads(out)["class"] == "C"


def test_road_explicit_gd(capsys, tmp_path):
    out = tmp_path / "r.csv"
    code, stdout, _ = run(
        capsys, "road", "--gd", "1e-3", "--length", "200", "--spacing", "0.1", "-o", str(out),
        "--json",
    )  # fmt: skip
    assert code == 0 and json.loads(stdout)["class"] == "D"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--iso-class", "C"], "give --speed, --duration and --fs"),
        (
            ["--iso-class", "C", "--speed", "20", "--length", "10"],
            "give --speed, --duration and --fs",
        ),
        (["--length", "10", "--spacing", "0.1"], "give exactly one of --iso-class and --gd"),
        (["--iso-class", "Q", "--length", "10", "--spacing", "0.1"], "unknown class 'Q'"),
        (["--gd", "-1", "--length", "10", "--spacing", "0.1"], "--gd: must be a positive"),
    ],
)
def test_road_bad_input(capsys, tmp_path, args, message):
    code, _, err = run(capsys, "road", *args, "-o", str(tmp_path / "x.csv"))
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "x.csv").exists()


def test_classify_excitation_needs_speed(capsys, tmp_path):
    exc = tmp_path / "road.csv"
    run(
        capsys,
        "road",
        "--iso-class",
        "B",
        "--speed",
        "10",
        "--duration",
        "20",
        "--fs",
        "500",
        "-o",
        str(exc),
    )
    code, _, err = run(capsys, "classify", str(exc))
    assert code == 2 and "needs --speed" in err


def test_iri_command(capsys, reference_data, tmp_path):
    bump = reference_data / "wtp46-iri-bump-test" / "bump_profile_dx0.25m.csv"
    code, out, err = run(capsys, "iri", str(bump), "--segment", "10", "--json")
    assert code == 0, err
    summary = json.loads(out)
    assert summary["iri"] == pytest.approx(2.04955, abs=1e-4)
    assert len(summary["segments"]) == 3
    irregular = reference_data / "sroubek-iri-profiles" / "profile_2.txt"
    code, out, err = run(capsys, "iri", str(irregular))
    assert code == 0 and "warning" in err and "resampled" in err
    bad = tmp_path / "nan.csv"
    x = np.arange(0, 30, 0.25)
    bad.write_text(
        "distance,elevation\n" + "".join(f"{v},{'nan' if i == 7 else 0}\n" for i, v in enumerate(x))
    )
    code, _, err = run(capsys, "iri", str(bad))
    assert code == 2 and "elevation is nan at point 7 (distance 1.75 m)" in err


def test_study_noise_json(capsys, tmp_path):
    code, out, err = run(
        capsys, "study", "noise", "--json", "--duration", "6", "--out", str(tmp_path / "n"),
        "--estimators", "vrpc paper,inverse",
    )  # fmt: skip
    assert code == 0, err
    summary = json.loads(out)
    # per recording: vrpc off/0.1/0.3, inverse 0.1/0.3
    # 4 classes x (3 constant speeds and the varying drive) x 5 scenarios x (vrpc's 3
    # high-passes and the inverse's none)
    assert len(summary["cases"]) == 4 * 4 * 5 * (3 + 1)
    assert {c["speed_profile"] for c in summary["cases"]} == {"constant", "5-30-0"}
    first = summary["summary"][0]
    assert {"noise_pct", "estimator", "highpass_hz", "mean_error_pct", "mean_correlation"} <= set(
        first
    )
    assert (tmp_path / "n" / "noise_cases.csv").exists()


def test_study_noise_unknown_estimator(capsys):
    code, _, err = run(capsys, "study", "noise", "--estimators", "magic")
    assert code == 2 and "--estimators: unknown 'magic'" in err


def test_a_synthesised_profile_as_opencrg_and_adams_gives_the_csvs_iri(tmp_path, capsys):
    """``road -o`` writes a profile as .csv, .crg or .rdf; ``iri`` and ``classify`` read
    all three, and the three IRIs agree (each format keeps full precision)."""
    pytest.importorskip(
        "pyopencrg", reason="needs the opencrg extra (pip install equiroad[opencrg])"
    )
    common = ["road", "--iso-class", "C", "--length", "200", "--spacing", "0.05", "--seed", "3"]
    iri = {}
    for suffix in (".csv", ".crg", ".rdf"):
        path = tmp_path / f"r{suffix}"
        assert main([*common, "-o", str(path)]) == 0
        capsys.readouterr()
        assert main(["iri", str(path), "--json"]) == 0
        iri[suffix] = json.loads(capsys.readouterr().out)["iri"]
        assert main(["classify", str(path), "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["class"] == "C"
    assert iri[".crg"] == pytest.approx(iri[".csv"], rel=1e-9)
    assert iri[".rdf"] == pytest.approx(iri[".csv"], rel=1e-6)  # text in 8 digits
