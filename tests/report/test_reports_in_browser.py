"""Every command's ``--report`` opened in a real headless Chromium.

Checked per page: it loads with no console error and no failed or outside request,
every image decodes, the screenshot is not blank; the batch summary's links lead to
pages that pass the same checks.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class, road_excitation
from tests.report.browser import open_pages

pytestmark = pytest.mark.browser

FS = 1000.0


def _road_recording(path, seed=0, duration=12.0):
    t, h = road_excitation(15.0, duration, FS, gd_of_class("B"), seed=seed)
    fade = np.clip(np.minimum(t, t[-1] - t), 0.0, 1.0)
    h = h * (0.5 - 0.5 * np.cos(np.pi * fade))
    a = simulate(h, FS).accel_unsprung
    return write_csv(path, {"time": t, "accel_unsprung": a})


def _check(index, images_at_least, follow_links=False):
    checks = open_pages([index], follow_links=follow_links)
    for check in checks:
        check.assert_clean()
        check.assert_not_blank()
    assert checks[0].image_count_in_html >= images_at_least
    return checks


def _run(capsys, *args, code=0):
    got = main(list(args))
    out, err = capsys.readouterr()
    assert got == code, err
    return json.loads(out)


def test_reconstruct_report(capsys, tmp_path):
    measured = _road_recording(tmp_path / "drive.csv")
    summary = _run(
        capsys, "reconstruct", str(measured), "-o", str(tmp_path / "h.csv"),
        "--report", str(tmp_path / "report"), "--speed", "15", "--json",
    )  # fmt: skip
    assert summary["report"] == str(tmp_path / "report" / "index.html")
    _check(tmp_path / "report" / "index.html", images_at_least=3)


def test_tune_report(capsys, tmp_path):
    summary = _run(
        capsys, "tune", "--kp-range", "10:40:2", "--ki-range", "0:0:1", "--kd-range",
        "0:0.1:2", "--duration", "4", "--out", str(tmp_path / "tune"),
        "--report", str(tmp_path / "report"), "--json",
    )  # fmt: skip
    # 2 heat maps and the best set's acceleration, excitation, PSD and transfer function
    _check(summary["report"], images_at_least=6)


@pytest.mark.slow
def test_verify_report(capsys, tmp_path):
    summary = _run(capsys, "verify", "--report", str(tmp_path / "report"), "--json")
    # Figures 3-5 and the chirp's four
    _check(summary["report"], images_at_least=7)


def test_compare_report(capsys, tmp_path, monkeypatch):
    import equiroad.studies.compare as compare

    full = compare.run_comparison

    def small(model=None, progress=None, examples=None):  # two estimators, one road seed
        chosen = {k: compare.ESTIMATORS[k] for k in ("vrpc", "inverse")}
        return full(model, chosen, seeds=(0,), progress=progress, examples=examples,
                    whole_car_s=20.0)  # fmt: skip

    monkeypatch.setattr(compare, "run_comparison", small)
    summary = _run(capsys, "compare", "--report", str(tmp_path / "report"), "--json")
    assert [r["method"] for r in summary["estimators"]] == ["vrpc", "inverse"]
    assert summary["whole_car"]["ratios"]["kalman_road_error_over_independent"] > 0
    # road PSD + transfer, 4 per estimator on the road, the chirp's transfer
    _check(summary["report"], images_at_least=2 + 2 * 4 + 1)


def test_batch_report_links_every_recording(capsys, tmp_path):
    files = [_road_recording(tmp_path / f"run{k}.csv", seed=k, duration=6.0) for k in range(2)]
    bad = tmp_path / "broken.csv"
    bad.write_text("time,accel_unsprung\n0,1\n")
    summary = _run(
        capsys, "batch", *map(str, files), str(bad), "-o", str(tmp_path / "out"),
        "--report", str(tmp_path / "report"), "--json", code=1,
    )  # fmt: skip
    assert summary["failed"] == 1
    checks = _check(summary["report"], images_at_least=1, follow_links=True)
    assert sorted(checks[0].links) == ["run0/index.html", "run1/index.html"]
    assert len(checks) == 3  # the summary and both recordings' pages


def test_survey_report(capsys, tmp_path):
    """A drive with a speed channel and GPS: the road along the route and the route."""
    t, h = road_excitation(15.0, 20.0, FS, gd_of_class("C"), seed=2)
    a = simulate(h, FS).accel_unsprung
    distance = 15.0 * t
    measured = write_csv(tmp_path / "drive.csv", {
        "time": t, "accel_unsprung": a, "speed_kmh": np.full(t.size, 54.0),
        "lat": 48.1 + 9e-6 * distance, "lon": 11.5 + 6e-6 * distance,
    })  # fmt: skip
    summary = _run(
        capsys, "survey", str(measured), "-o", str(tmp_path / "segments.csv"),
        "--speed-channel", "speed_kmh", "--lat", "lat", "--lon", "lon",
        "--report", str(tmp_path / "report"), "--json",
    )  # fmt: skip
    assert len(summary["segments"]) == 3
    _check(tmp_path / "report" / "index.html", images_at_least=2)


def test_whole_car_report(capsys, tmp_path):
    from equiroad.io.model_file import load_vehicle
    from tests.cli.test_vehicle_cli import FULL_CAR, _record_with_more

    model_file = tmp_path / "car.toml"
    model_file.write_text(FULL_CAR)
    record = tmp_path / "drive.rsp"
    _record_with_more(record, load_vehicle(model_file), seconds=8.0)
    summary = _run(
        capsys, "reconstruct", str(record), "-o", str(tmp_path / "drive.drv"), "--model",
        str(model_file), "--noise", "1%", "--validate", "suspension_deflection_FL", "--report",
        str(tmp_path / "report"), "--speed", "20", "--json",
    )  # fmt: skip
    # the roads and their PSD, then the four wheels, the body point and the travel
    _check(summary["report"], images_at_least=2 + 6)
