"""Issue 32: command modules a newcomer can read: none over 250 lines, no function over
80 in the command line's package."""

from __future__ import annotations

import ast
from pathlib import Path

import equiroad.cli

CLI = Path(equiroad.cli.__file__).parent
#: Longest command module, and longest function of the command line (lines).
MODULE_LINES, FUNCTION_LINES = 250, 80


def _modules():
    return sorted(CLI.glob("*.py"))


def test_no_command_module_is_over_250_lines():
    """Every module of the package but the dispatcher (``app``: the command table and
    the error mapping) and the flags every command shares (``common``)."""
    long = {p.name: p.read_text().count("\n") for p in _modules()
            if p.name not in ("app.py", "common.py")}  # fmt: skip
    assert len(long) >= 15  # the check sees the commands and their parts
    assert {name: n for name, n in long.items() if n > MODULE_LINES} == {}


def test_no_function_of_the_command_line_is_over_80_lines():
    found = {}
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found[f"{path.name}:{node.name}"] = node.end_lineno - node.lineno + 1
    assert len(found) > 50
    assert {k: n for k, n in found.items() if n > FUNCTION_LINES} == {}
