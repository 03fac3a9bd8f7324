"""The browser check itself: it must fail on a page that is not self-contained."""

from __future__ import annotations

import base64

import pytest

from tests.report.browser import open_pages

pytestmark = pytest.mark.browser


def test_checker_sees_outside_requests_console_errors_and_broken_images(tmp_path):
    broken = base64.b64encode(b"\x89PNG\r\n\x1a\nnot really").decode()
    (tmp_path / "index.html").write_text(
        "<!DOCTYPE html><html><head><meta charset='utf-8'><link rel='icon' href='data:,'>"
        "</head><body><h1>bad page</h1>"
        "<img src='https://example.invalid/figure.png'>"
        f"<img src='data:image/png;base64,{broken}'>"
        "<script>console.error('boom')</script></body></html>"
    )
    (check,) = open_pages([tmp_path / "index.html"])
    assert any("example.invalid" in url for url in check.foreign_requests)
    assert check.console_errors
    assert check.images == [(0, 0), (0, 0)]
    with pytest.raises(AssertionError):
        check.assert_clean()


def test_checker_sees_a_blank_page(tmp_path):
    (tmp_path / "index.html").write_text(
        "<!DOCTYPE html><html><head><link rel='icon' href='data:,'></head><body></body></html>"
    )
    (check,) = open_pages([tmp_path / "index.html"])
    with pytest.raises(AssertionError):
        check.assert_not_blank()


def test_checker_follows_links_and_finds_dead_ones(tmp_path):
    (tmp_path / "index.html").write_text(
        "<!DOCTYPE html><html><head><link rel='icon' href='data:,'></head>"
        "<body><a href='missing/index.html'>gone</a></body></html>"
    )
    with pytest.raises(AssertionError, match="points to nothing"):
        open_pages([tmp_path / "index.html"], follow_links=True)
