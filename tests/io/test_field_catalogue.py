"""The catalogue of field files (tests/data/field-files/catalogue.toml): each reads as its
own tool reads it (names, rates, samples, units, first values), with the warning that
says what was done to it; it grows with each case fixed."""

from __future__ import annotations

import tomllib
import warnings

import pytest

from equiroad.errors import InputError
from equiroad.io.formats import read_recording
from tests.conftest import VENDORED_DATA

FOLDER = VENDORED_DATA / "field-files"
CATALOGUE = tomllib.loads((FOLDER / "catalogue.toml").read_text())


@pytest.mark.parametrize("case", sorted(CATALOGUE))
def test_a_field_file_reads_as_its_tool_reads_it(case):
    entry = CATALOGUE[case]
    if "refused" in entry:  # refused in one line that names the file and the way on
        with pytest.raises(InputError) as refused:
            read_recording(FOLDER / entry["file"], **entry.get("options", {}))
        assert entry["refused"] in str(refused.value) and entry["file"] in str(refused.value)
        assert "\n" not in str(refused.value)
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec = read_recording(FOLDER / entry["file"], **entry.get("options", {}))
    said = " | ".join(str(w.message) for w in caught)
    if "warning" in entry:
        assert entry["warning"] in said, said
    assert sorted(rec.names()) == sorted(entry["channels"]), rec.names()
    for name, expected in entry["channels"].items():
        got = rec.channel(name)
        assert got.fs == pytest.approx(expected["fs"], rel=1e-5), name
        assert got.values.size == expected["samples"], name
        assert got.unit == expected["unit"], name
        assert got.values[0] == pytest.approx(expected["first"], abs=1e-9), name


def test_the_files_are_what_the_generator_writes(tmp_path, monkeypatch):
    """The committed files are the generator's output, byte for byte."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("generate", FOLDER / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(module, "HERE", tmp_path)
    module.main()
    for made in tmp_path.iterdir():
        assert made.read_bytes() == (FOLDER / made.name).read_bytes(), made.name
