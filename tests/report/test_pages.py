"""Report contents without a browser: figures, metrics, metadata, one-line errors."""

from __future__ import annotations

import base64
import hashlib
import html
import json
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.models.simulate import simulate

FS = 1000.0


@pytest.fixture
def two_wheels(tmp_path):
    t = np.arange(8000) / FS
    fade = np.clip(t, 0, 1)
    h_fl = fade * 0.003 * np.sin(2 * np.pi * 2.0 * t)
    h_fr = fade * 0.002 * np.sin(2 * np.pi * 7.0 * t)
    cols = {"time": t, "FL": simulate(h_fl, FS).accel_unsprung}
    cols["FR"] = simulate(h_fr, FS).accel_unsprung
    return write_csv(tmp_path / "car.csv", cols)


def _cells(page: str) -> dict[str, str]:
    """First two cells of every table row, as text."""
    rows = re.findall(r"<tr><td[^>]*>(.*?)</td><td[^>]*>(.*?)</td>", page)
    return {html.unescape(k): html.unescape(v) for k, v in rows}


def test_reconstruct_report_has_figures_metrics_and_metadata(capsys, tmp_path, two_wheels):
    out = tmp_path / "h.csv"
    report = tmp_path / "report"
    code = main(["reconstruct", str(two_wheels), "-o", str(out), "--all", "--report",
                 str(report), "--kp", "30", "--json"])  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    assert code == 0
    page = (report / "index.html").read_text()
    pngs = sorted(p.name for p in report.glob("*.png"))
    assert pngs == sorted(f"{ch}_{kind}.png" for ch in ("FL", "FR")
                          for kind in ("acceleration", "excitation", "psd"))  # fmt: skip
    embedded = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert sorted(base64.b64decode(e) for e in embedded) == sorted(
        (report / name).read_bytes() for name in pngs
    )
    cells = _cells(page)
    digest = hashlib.sha256(two_wheels.read_bytes()).hexdigest()
    assert digest in cells["input car.csv"]
    assert cells["equiroad version"] == "0.1.0" and cells["method"] == "vrpc"
    assert cells["kp"] == "30" and cells["model: unsprung_mass"] == "50 kg"
    assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d", cells["date (UTC)"])
    # the metric table shows what the JSON summary says
    rms_fl = summary["channels"][0]["rms_excitation"] * 1e3
    assert "excitation RMS" in cells
    shown = [float(v) for v in re.findall(r"excitation RMS</td><td class=\"num\">([^<]+)", page)]
    assert_allclose(shown[0], rms_fl, rtol=1e-3)  # mean-free RMS of a zero-mean sine
    assert "speed was given" in page  # the PSD's assumed speed is said


def test_verify_report_has_the_paper_figures(capsys, tmp_path):
    """Layout check with a coarse, fast run (the browser test runs the real one)."""
    report = tmp_path / "report"
    code = main(["verify", "--fs", "2000", "--dt", "5e-5", "--report", str(report), "--json"])
    assert code == 0, capsys.readouterr().err
    names = {p.name for p in report.glob("*.png")}
    assert {"sines_1_5hz.png", "sines_12_25hz.png", "chirp_transfer.png"} <= names
    page = (report / "index.html").read_text()
    assert "Figure 3" in page and "Figure 5" in page and "closed-loop oracle" in page
    assert page.count("<img ") == len(names)


def test_report_folder_errors_are_one_line_and_touch_nothing(capsys, tmp_path, two_wheels):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    out = tmp_path / "h.csv"
    code = main(["reconstruct", str(two_wheels), "-o", str(out), "--column", "FL",
                 "--report", str(mine)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and str(mine) in err
    assert not out.exists() and [p.name for p in mine.iterdir()] == ["notes.txt"]
    code = main(["reconstruct", str(two_wheels), "-o", str(out), "--column", "FL",
                 "--report", str(tmp_path / "r"), "--speed", "-3"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "--speed" in err and "-3" in err
    assert not (tmp_path / "r").exists()


def test_batch_report_survives_a_resumed_run(capsys, tmp_path, two_wheels):
    args = ["batch", str(two_wheels), "-o", str(tmp_path / "out"), "--report",
            str(tmp_path / "report"), "--json"]  # fmt: skip
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\ncolumns = ["FL"]\n')
    args += ["--config", str(config)]
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)
    page = tmp_path / "report" / "car" / "index.html"
    assert first["files"][0]["status"] == "ok" and page.is_file()
    assert main(args) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["files"][0]["status"] == "skipped (up to date)"
    summary = (tmp_path / "report" / "index.html").read_text()
    assert 'href="car/index.html"' in summary
    # a lost per-recording report is written again, not skipped
    page.unlink()
    assert main(args) == 0
    third = json.loads(capsys.readouterr().out)
    assert third["files"][0]["status"] == "ok" and page.is_file()


def test_the_figures_shade_kalman_s_uncertainty():
    """kalman with its level from the road prior gives excitation_std: the estimate's
    panel shades ±2σ (4 std wide); the inverse gives none, and nothing is shaded."""
    from matplotlib.collections import PolyCollection

    import equiroad
    from equiroad.report.figures import reconstruction_figure

    t = np.arange(6000) / FS
    h = np.clip(t, 0, 1) * 0.003 * np.sin(2 * np.pi * 2.0 * t)
    accel = simulate(h, FS).accel_unsprung
    accel = accel + 0.05 * np.random.default_rng(0).standard_normal(t.size)
    for method, shaded in (("kalman", True), ("inverse", False)):
        options = {"level": "prior", "noise": 0.05} if method == "kalman" else {}
        rec = equiroad.reconstruct(accel, FS, method=method, **options)
        fig = reconstruction_figure(rec)
        bands = [c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]
        assert bool(bands) == shaded
        if shaded:
            vertices = bands[0].get_paths()[0].vertices[:, 1]
            width = vertices.max() - vertices.min()
            assert width >= 4e3 * float(np.min(rec.details["excitation_std"]))


def test_the_report_reads_the_terminals_figures(tmp_path, capsys):
    """One value per figure: the report's re-simulated error is the one --json gives
    (judged after the lead-in of a mid-drive record), its first table the evidence, the
    trusted band a range and the conditioning stated."""
    import equiroad
    from equiroad.io.csv import write_csv
    from equiroad.road.iso8608 import gd_of_class, road_excitation

    fs = 500.0
    t, h = road_excitation(20.0, 30.0, fs, gd_of_class("C"), seed=1)
    accel = equiroad.simulate(h, fs).accel_unsprung
    measured = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel})
    report = tmp_path / "report"
    assert main(["reconstruct", str(measured), "-o", str(tmp_path / "h.csv"), "--report",
                 str(report), "--json"]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)["channels"][0]
    page = (report / "index.html").read_text()
    found = re.findall(r"re-simulated acceleration error RMS / measured RMS</td><td[^>]*>"
                       r"([0-9.e+-]+)", page)  # fmt: skip
    assert found and all(float(v) == pytest.approx(summary["resimulated_accel_error_pct"],
                                                   rel=1e-3) for v in found)  # fmt: skip
    assert f">{summary['evidence']['verdict']}<" in page
    low, high = summary["trusted_band_hz"]
    assert f"{low:.3g}-{high:.3g} Hz" in page and "2 values, last" not in page
    assert "low band cut at 0.2 Hz" in page
