"""``equiroad.methods`` as one package per estimator family (issue 32, item 2): the old
flat modules' names still import, with a DeprecationWarning, and give the same objects;
the families' packages give the names of the modules they replaced; the tests mirror
the packages."""

from __future__ import annotations

import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import equiroad.methods as methods

FAMILIES = ("conditioning", "evidence", "identification", "inverse", "kalman", "rpc", "vrpc")


def test_the_families_are_the_subpackages():
    found = sorted(m.name for m in pkgutil.iter_modules(methods.__path__) if m.ispkg)
    assert found == sorted(FAMILIES)


def test_an_old_module_name_imports_its_new_module_with_a_warning():
    """In a fresh interpreter, so that no name is imported already: every moved name."""
    code = (
        "import importlib, warnings\n"
        "from equiroad.methods import MOVED\n"
        "for old, new in MOVED.items():\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        warnings.simplefilter('always')\n"
        "        module = importlib.import_module('equiroad.methods.' + old)\n"
        "    assert module is importlib.import_module('equiroad.methods.' + new), old\n"
        "    said = [str(w.message) for w in caught if w.category is DeprecationWarning]\n"
        "    assert any('moved to equiroad.methods.' + new in s for s in said), (old, said)\n"
        "print(len(MOVED))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert int(done.stdout) == len(methods.MOVED) >= 20


@pytest.mark.parametrize("family", FAMILIES)
def test_a_family_gives_the_names_of_the_module_it_replaced(family):
    package = importlib.import_module(f"equiroad.methods.{family}")
    assert package.__all__, family
    for name in package.__all__:
        value = getattr(package, name)
        source = importlib.import_module(package._EXPORTS[name])
        assert value is getattr(source, name), (family, name)


def test_a_name_no_module_has_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        _ = methods.kalman.not_a_name
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("equiroad.methods.not_a_module")


def test_the_tests_mirror_the_families():
    """Each family's package has its tests' folder, holding tests."""
    here = Path(__file__).parent
    for family in FAMILIES:
        folder = here / family
        assert (folder / "__init__.py").is_file(), folder
        assert any(folder.glob("test_*.py")), folder
