"""The guide's lists of estimators and formats (docs/guide/python.md) are the
registries' (run this file to print the tables: ``python tests/test_readme.py``)."""

from __future__ import annotations

from pathlib import Path

PYTHON_GUIDE = Path(__file__).resolve().parents[1] / "docs" / "guide" / "python.md"


def estimator_table() -> str:
    """Markdown table of every registered estimator and its options."""
    from equiroad.methods.registry import describe_estimators

    lines = [
        "| method | what it is | models | options (default, unit: what it accepts) |",
        "|---|---|---|---|",
    ]
    for e in describe_estimators():
        options = "; ".join(
            f"`{o['name']}` = {o['default']!r}"
            + (f" {o['unit']}" if o["unit"] else "")
            + (f": {o['accepts']}" if o["range"] or o["choices"] else "")
            for o in e["options"]
        )
        lines.append(f"| `{e['name']}` | {e['summary']} | {e['models']} | {options} |")
    return "\n".join(lines) + "\n"


def format_table() -> str:
    """Markdown table of every registered file format."""
    from equiroad.io.registry import describe_formats

    lines = ["| format | extensions | read / write | extra | what it is |", "|---|---|---|---|---|"]
    for f in describe_formats():
        exts = ", ".join(f"`{e}`" for e in f["extensions"]) or "-"
        mode = "read, write" if f["write"] else "read"
        extra = f"`equiroad[{f['extra']}]`" if f["extra"] else "-"
        lines.append(f"| `{f['name']}` | {exts} | {mode} | {extra} | {f['description']} |")
    return "\n".join(lines) + "\n"


def test_the_guide_lists_every_estimator_as_the_registry_does():
    assert estimator_table() in PYTHON_GUIDE.read_text()


def test_the_guide_lists_every_format_as_the_registry_does():
    assert format_table() in PYTHON_GUIDE.read_text()


if __name__ == "__main__":
    print(estimator_table())
    print(format_table())
