"""Open a report in a real headless Chromium (Debian's package) through Playwright.

The browser is started as the machine allows it (root, no GPU, closed network):
--headless --no-sandbox --disable-gpu with background networking, component updates,
sync and QUIC off, and a fresh profile. Every request that leaves the report's own
folder is aborted and recorded: a self-contained report makes none.
"""

from __future__ import annotations

import io
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--no-first-run",
]


def _skip_or_fail(reason: str) -> None:
    """Skip with ``reason``; under CI (EQUIROAD_REQUIRE_BROWSER=1) fail instead."""
    if os.environ.get("EQUIROAD_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{reason}, but EQUIROAD_REQUIRE_BROWSER=1 asks for the browser tests")
    pytest.skip(reason)


def chromium_path() -> str:
    """Debian's Chromium, or skip the test with the reason."""
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        _skip_or_fail("Chromium is not installed (Debian: apt-get install chromium; .ci/run does)")
    return path


def sync_playwright():
    try:
        from playwright.sync_api import sync_playwright as factory
    except ImportError:
        _skip_or_fail("playwright is not installed (pip install 'equiroad[browser]')")
    return factory


@dataclass
class PageCheck:
    """What the browser saw when it loaded one page."""

    url: str
    console_errors: list[str] = field(default_factory=list)
    page_errors: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)
    foreign_requests: list[str] = field(default_factory=list)
    images: list[tuple[int, int]] = field(default_factory=list)
    displayed_widths: list[float] = field(default_factory=list)
    image_count_in_html: int = 0
    screenshot: np.ndarray | None = None
    links: list[str] = field(default_factory=list)

    def assert_clean(self) -> None:
        """No console errors, no failed or outside requests, every image decoded."""
        assert self.console_errors == [], self.console_errors
        assert self.page_errors == [], self.page_errors
        assert self.failed_requests == [], self.failed_requests
        assert self.foreign_requests == [], self.foreign_requests
        assert self.image_count_in_html > 0
        assert len(self.images) == self.image_count_in_html
        assert all(w > 100 and h > 100 for w, h in self.images), self.images
        # drawn at their own size in a 1200 px window: 100 % zoom shows every pixel
        natural = [w for w, _ in self.images]
        assert all(d >= w - 0.5 for d, w in zip(self.displayed_widths, natural, strict=True))

    def assert_not_blank(self) -> None:
        """The screenshot shows something: many colours and real contrast."""
        pixels = self.screenshot.reshape(-1, self.screenshot.shape[-1])[:, :3]
        assert np.unique(pixels, axis=0).shape[0] > 50
        assert float(np.std(pixels)) > 10.0


_DECODE_IMAGES = """
() => Promise.all(Array.from(document.images).map(
    img => img.decode().then(
        () => [img.naturalWidth, img.naturalHeight, img.getBoundingClientRect().width],
        () => [0, 0, 0])))
"""


def open_pages(pages: list[Path], follow_links: bool = False) -> list[PageCheck]:
    """Load each page (and, with ``follow_links``, the local pages it links to)."""
    executable = chromium_path()
    factory = sync_playwright()
    results: list[PageCheck] = []
    with tempfile.TemporaryDirectory() as profile, factory() as pw:
        context = pw.chromium.launch_persistent_context(
            profile, executable_path=executable, headless=True, args=CHROMIUM_FLAGS,
            chromium_sandbox=False, viewport={"width": 1200, "height": 900},
        )  # fmt: skip
        try:
            todo = [Path(p).resolve() for p in pages]
            seen = set()
            while todo:
                path = todo.pop(0)
                if path in seen:
                    continue
                seen.add(path)
                check = _load(context, path)
                results.append(check)
                if follow_links:
                    for href in check.links:
                        target = (path.parent / href).resolve()
                        assert target.is_file(), f"{path}: link {href} points to nothing"
                        todo.append(target)
        finally:
            context.close()
    return results


def _load(context, path: Path) -> PageCheck:
    from PIL import Image

    root = path.parent.as_uri()
    check = PageCheck(path.as_uri())
    page = context.new_page()

    def route(r):
        url = r.request.url
        if url.startswith(root) or url.startswith("data:"):
            r.continue_()
        else:
            check.foreign_requests.append(url)
            r.abort()

    page.route("**/*", route)
    page.on("console", lambda m: m.type == "error" and check.console_errors.append(m.text))
    page.on("pageerror", lambda e: check.page_errors.append(str(e)))
    page.on("requestfailed", lambda r: check.failed_requests.append(f"{r.url} {r.failure}"))
    response = page.goto(check.url, wait_until="load")
    assert response is None or response.ok
    check.image_count_in_html = page.evaluate("document.images.length")
    decoded = page.evaluate(_DECODE_IMAGES)
    check.images = [(w, h) for w, h, _ in decoded]
    check.displayed_widths = [d for _, _, d in decoded]
    check.links = page.evaluate(
        "Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'))"
        ".filter(h => !h.startsWith('#'))"
    )
    png = page.screenshot(full_page=False)
    check.screenshot = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    page.close()
    return check
