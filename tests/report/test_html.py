"""The HTML writer: escaping, embedded images, no outside resources; report folders."""

from __future__ import annotations

import base64
import re

import pytest

from equiroad.errors import InputError
from equiroad.report.html import Link, Report, format_value
from equiroad.report.pages import check_report_dir

PNG_1PX = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="
)


def test_page_is_self_contained_and_escaped(tmp_path):
    png = tmp_path / "a.png"
    png.write_bytes(PNG_1PX)
    report = Report("<title & more>", generator="equiroad 0")
    section = report.section("Numbers")
    section.table([["x <b>", 1.23456789, 3], [Link("next", "run0/index.html"), None, 0.5]],
                  header=["name", "value", "count"])  # fmt: skip
    section.figure(png, 'caption "quoted"')
    page = report.write(tmp_path).read_text()
    assert "&lt;title &amp; more&gt;" in page and "x &lt;b&gt;" in page
    assert '<td class="num">1.235</td>' in page
    assert '<a href="run0/index.html">next</a>' in page
    sources = re.findall(r'(?:src|href)="([^"]*)"', page)
    assert all(s.startswith(("data:", "#", "run0/")) for s in sources), sources
    assert base64.b64encode(PNG_1PX).decode() in page
    assert "http://" not in page and "https://" not in page
    assert '<meta name="generator" content="equiroad 0">' in page


def test_format_value():
    assert format_value(3) == "3" and format_value(2.0) == "2"
    assert format_value(1e-5) == "1e-05" and format_value(float("nan")) == "n/a"
    assert format_value(None) == "—" and format_value(True) == "True"


def test_report_folder_checks(tmp_path):
    assert check_report_dir(tmp_path / "new") == tmp_path / "new"
    assert not (tmp_path / "new").exists()  # checked, not created
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="is a file"):
        check_report_dir(tmp_path / "file")
    with pytest.raises(InputError, match="parent folder"):
        check_report_dir(tmp_path / "no" / "such")
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(InputError, match="not empty"):
        check_report_dir(foreign)
    (foreign / "index.html").write_text("<html>my own page</html>")
    with pytest.raises(InputError, match="not empty"):
        check_report_dir(foreign)
    ours = tmp_path / "ours"
    ours.mkdir()
    Report("old", generator="equiroad 0.1.0").write(ours)
    assert check_report_dir(ours) == ours


def test_a_report_an_interrupt_stopped_is_ours_and_replaced(tmp_path):
    """A report folder is marked before its first figure: stopped half-way, it is still
    known as ours (a folder of the same files without the mark is not)."""
    from equiroad.report.pages import REPORT_MARKER, make_report_dir

    half = make_report_dir(tmp_path / "half")
    (half / "acceleration.png").write_bytes(b"\x89PNG")
    assert (half / REPORT_MARKER).is_file()
    assert check_report_dir(half) == half
    alien = tmp_path / "alien"
    alien.mkdir()
    (alien / "acceleration.png").write_bytes(b"\x89PNG")
    with pytest.raises(InputError, match="holds no earlier equiroad report"):
        check_report_dir(alien)


def test_reconstruct_interrupted_while_it_writes_its_report_reruns(tmp_path):
    """SIGINT after the report's first figure (each figure slowed to a second, so the
    signal lands mid-report): one line, and the same command with --force writes the
    whole report (it was refused: 9 of 12 in the sweep)."""
    import signal
    import subprocess
    import sys
    import time

    import numpy as np

    import equiroad
    from equiroad.io.csv import write_csv

    fs = 500.0
    t = np.arange(int(30 * fs)) / fs
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 2 * t) * np.clip(t, 0, 1), fs)
    source = write_csv(tmp_path / "rec.csv", {"time": t, "accel_unsprung": accel.accel_unsprung})
    report = tmp_path / "rep"
    slow = ("import time, matplotlib.figure as f; save = f.Figure.savefig\n"
            "def slowly(*a, **k):\n    save(*a, **k); time.sleep(1.0)\n"
            "f.Figure.savefig = slowly\n"
            "from equiroad.cli.app import run; run()")  # fmt: skip
    command = [
        sys.executable,
        "-c",
        slow,
        "reconstruct",
        str(source),
        "-o",
        str(tmp_path / "out.csv"),
        "--report",
        str(report),
        "--record",
        "from-rest",
    ]
    child = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list(report.glob("*.png")):
        time.sleep(0.05)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode != 0 and "interrupted" in err, err
    assert not (report / "index.html").exists()
    again = [*command[:2], "from equiroad.cli.app import run; run()", *command[3:], "--force"]
    done = subprocess.run(again, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (report / "index.html").is_file()
