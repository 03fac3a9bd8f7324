"""The README is a landing page and the documentation site's pages are reachable: the
README within 250 lines with the two set-up commands first, every relative link of the
README and the site to a file that exists (and a heading that exists, for an anchor),
every page in the site's table of contents. (``.ci/run`` builds the site with warnings
as errors; these hold for the pages as GitHub shows them too.)"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts)
_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _links(path: Path) -> list[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(), flags=re.S | re.M)  # not in code
    return [m.group(1) for m in _LINK.finditer(text)]


def _anchors(path: Path) -> set[str]:
    """The anchors MyST and GitHub give a page's headings."""
    out = set()
    for line in path.read_text().splitlines():
        heading = re.match(r"^#{1,6} (.*)", line)
        if heading:
            slug = re.sub(r"[^\w\- ]", "", heading.group(1).strip().lower()).replace(" ", "-")
            out.add(slug)
    return out


def broken_links(path: Path) -> list[str]:
    """The relative links of a Markdown page that lead nowhere."""
    broken = []
    for link in _links(path):
        if re.match(r"^[a-z]+:", link):  # http:, mailto: ... not ours to check here
            continue
        target, _, anchor = link.partition("#")
        page = (path.parent / target).resolve() if target else path
        if not page.exists():
            broken.append(link)
        elif anchor and page.suffix == ".md" and anchor not in _anchors(page):
            broken.append(link)
    return broken


def test_the_readme_is_a_landing_page():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 250
    first_code = lines.index("```bash")
    assert lines[first_code + 1].startswith("pip install . && equiroad demo")
    assert lines[first_code + 2].startswith('pip install ".[test]" && pytest')


@pytest.mark.parametrize("path", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_every_relative_link_leads_somewhere(path):
    assert broken_links(path) == []


def test_a_broken_link_is_found(tmp_path):
    """The check itself can fail: a link to a missing page, and to a missing heading."""
    (tmp_path / "there.md").write_text("# A heading\n")
    page = tmp_path / "page.md"
    page.write_text("[a](there.md) [b](missing.md) [c](there.md#a-heading) [d](there.md#nope)\n")
    assert broken_links(page) == ["missing.md", "there.md#nope"]


def test_every_page_is_in_the_table_of_contents():
    index = (DOCS / "index.md").read_text()
    listed = set(re.findall(r"^(tutorials/[\w-]+|guide/[\w-]+|api)$", index, re.M))
    pages = {str(p.relative_to(DOCS).with_suffix("")) for p in PAGES if p.name != "index.md"}
    assert pages == listed
