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
