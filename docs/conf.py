"""Sphinx configuration of equiroad's documentation site.

Build it as CI does (warnings are errors; ``tests/test_docs.py`` checks its internal
links)::

    pip install ".[docs]"
    sphinx-build -W --keep-going -b html docs docs/_build/html
"""

from __future__ import annotations

import equiroad

project = "equiroad"
author = "the equiroad developers"
release = equiroad.__version__
version = release

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
templates_path = ["_templates"]

# one page per module, its public members in full (numpydoc renders their sections)
autosummary_generate = True
autosummary_ignore_module_all = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "none"  # numpydoc's Parameters say the types
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_xref_param_type = False

myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 4

html_theme = "alabaster"
html_title = "equiroad"
html_theme_options = {"description": "the equivalent road under a wheel", "page_width": "1100px"}


def _escape_bars(app, what, name, obj, options, lines) -> None:
    """The docstrings write magnitudes as |H| (plain text in a terminal): literal bars
    here, not reStructuredText's substitutions."""
    for k, line in enumerate(lines):
        body = line.lstrip()
        lead = line[: len(line) - len(body)]
        lines[k] = lead + body[:1] + body[1:].replace("|", r"\|") if body[:1] == "|" else \
            lead + body.replace("|", r"\|")  # fmt: skip


def _no_foreign_docstrings(app, what, name, obj, options, lines) -> None:
    """A module's data (a table, a Typer app) would show its type's docstring (dict's,
    Typer's): only our own words are kept."""
    if what in ("data", "attribute") and not isinstance(obj, type):
        own = getattr(type(obj), "__doc__", None)
        if isinstance(own, str) and "\n".join(lines).strip() == _cleaned(own):
            lines.clear()


def _cleaned(doc: str) -> str:
    import inspect

    return (inspect.cleandoc(doc) or "").strip()


def setup(app) -> None:
    app.connect("autodoc-process-docstring", _no_foreign_docstrings, priority=400)
    app.connect("autodoc-process-docstring", _escape_bars, priority=900)
