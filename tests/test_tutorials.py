"""The tutorials of the documentation site (docs/tutorials/) run as they are written.

Each tutorial's blocks, in order, in a folder of its own: a block whose first line is
``# file: NAME`` is written to that file, a ``bash`` block runs (``bash -e``), and a
``text`` block after a command is its expected output: every line of it (spaces
collapsed) must be in what the command printed, a line cut short with ``...`` up to
there (a line of ``...`` alone elides lines). So a tutorial whose commands fail, or
whose figures are no longer what the code gives, fails here. A block whose first line
is ``# needs: MODULE`` runs only when that module imports.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"
_BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.S | re.M)


def _blocks(path: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in _BLOCK.finditer(path.read_text())]


def _collapsed(text: str) -> str:
    return " ".join(text.split())


def test_the_tutorials_are_there():
    names = sorted(p.stem for p in TUTORIALS.glob("*.md"))
    assert names == ["batch-on-dask", "identify-reconstruct-validate", "logger-to-drive-file",
                     "survey-and-opencrg", "whole-car"]  # fmt: skip


def test_the_reader_finds_a_bad_figure(tmp_path):
    """The check itself can fail: a stated output the command does not print."""
    page = tmp_path / "t.md"
    page.write_text(
        "```bash\necho in-band error 0.53 %\n```\n\n```text\nin-band error 0.54 %\n```\n"
    )
    with pytest.raises(AssertionError, match=r"0\.54"):
        _run(page, tmp_path / "work")


def _run(page: Path, work: Path) -> None:
    work.mkdir()
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    printed = None
    for kind, body in _blocks(page):
        first = body.splitlines()[0] if body.strip() else ""
        needs = re.match(r"# needs: (\S+)", first)
        if needs and importlib.util.find_spec(needs.group(1)) is None:
            printed = None
            continue
        named = re.match(r"# file: (\S+)", first)
        if named:
            (work / named.group(1)).write_text(body)
        elif kind == "bash":
            done = subprocess.run(["bash", "-e", "-c", body], cwd=work, env=env,
                                  capture_output=True, text=True, timeout=600)  # fmt: skip
            assert done.returncode == 0, f"{page.name}: {body}\n{done.stderr[-3000:]}"
            printed = _collapsed(done.stdout + done.stderr)
        elif kind == "text" and printed is not None:
            for line in body.splitlines():
                stated = _collapsed(line.split("...")[0]).rstrip(",: ")
                if stated:
                    assert stated in printed, f"{page.name}: not printed: {line}"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(p.stem for p in TUTORIALS.glob("*.md")))
def test_a_tutorial_runs_as_written(tmp_path, name):
    if name == "logger-to-drive-file" and importlib.util.find_spec("asammdf") is None:
        pytest.skip("needs equiroad[mdf] (asammdf) for its MDF4 file")
    if name == "survey-and-opencrg" and importlib.util.find_spec("pyopencrg") is None:
        pytest.skip("needs equiroad[opencrg] (pyopencrg) for its OpenCRG file")
    _run(TUTORIALS / f"{name}.md", tmp_path / "work")
