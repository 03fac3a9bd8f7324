"""Every public function and class has a numpydoc docstring that documents its parameters.

Public: what ``equiroad``, each subpackage and each module name in ``__all__`` (the
command modules of ``equiroad.cli`` aside: their parameters are the command's options,
documented in its help), and the public methods of the classes among them. Checked with
numpydoc's validator for these codes: GL08 (no docstring), SS01 (no summary), PR01 (a
parameter not documented), PR02 (a documented parameter that does not exist).
"""

from __future__ import annotations

import importlib
import inspect

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate", reason="needs numpydoc ([test])")


SUBPACKAGES = (
    "analysis", "batch", "cli", "io", "methods", "models", "report", "road", "studies",
    "tuning", "workflows",
)  # fmt: skip
CODES = {"GL08", "SS01", "PR01", "PR02"}


def public_modules() -> list[str]:
    """The package, its subpackages and every module but the command modules."""
    import pkgutil

    import equiroad

    names = ["equiroad", *(f"equiroad.{p}" for p in SUBPACKAGES)]
    for info in pkgutil.walk_packages(equiroad.__path__, "equiroad."):
        command = info.name.startswith("equiroad.cli.") and info.name not in CLI_LIBRARY
        if not (info.ispkg or command or "fmu_source" in info.name):
            names.append(info.name)
    return names


#: Modules of equiroad.cli that are library code, not commands.
CLI_LIBRARY = ("equiroad.cli.app", "equiroad.cli.errors", "equiroad.cli.progress")


def public_objects() -> list[str]:
    """Qualified names of the public functions, classes and their public methods."""
    names = set()
    for package in public_modules():
        module = importlib.import_module(package)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            qual = f"{obj.__module__}.{obj.__qualname__}"
            names.add(qual)
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    method = inspect.isfunction(member) and member.__name__ == attr
                    if not attr.startswith("_") and method:
                        names.add(f"{qual}.{attr}")
    return sorted(names)


def test_every_module_names_its_public_api():
    for name in public_modules():
        module = importlib.import_module(name)
        defined = [
            n for n, obj in vars(module).items()
            if (inspect.isfunction(obj) or inspect.isclass(obj))
            and getattr(obj, "__module__", None) == name and not n.startswith("_")
        ]  # fmt: skip
        missing = [n for n in defined if n not in getattr(module, "__all__", ())]
        assert not missing, (name, missing)  # public names are listed, private ones _named


def test_every_subpackage_names_its_public_api():
    for package in SUBPACKAGES:
        module = importlib.import_module(f"equiroad.{package}")
        assert module.__all__, package
        for name in module.__all__:
            assert getattr(module, name) is not None, (package, name)


def documented_attributes(qualname: str) -> set[str]:
    """Names in a class docstring's Attributes section (the fields of a dataclass)."""
    from numpydoc.docscrape import ClassDoc

    module, _, name = qualname.rpartition(".")
    cls = getattr(importlib.import_module(module), name)
    doc = ClassDoc(cls, config={"show_class_members": False})
    return {n.strip() for item in doc["Attributes"] for n in item.name.split(",")}


@pytest.mark.parametrize("qualname", public_objects())
def test_numpydoc(qualname):
    result = numpydoc_validate.validate(qualname)
    errors = [(code, message) for code, message in result["errors"] if code in CODES]
    if result["type"] not in ("function", "method") and errors:
        # a class may document its fields as Attributes (dataclasses) instead of Parameters
        attributes = documented_attributes(qualname) | {"args", "kwargs"}  # protocols
        doc_params = set(result.get("parameters", ()) or ())
        errors = [
            (code, message)
            for code, message in errors
            if not (code in ("PR01", "PR02") and _names_in(message) <= attributes | doc_params)
        ]
    assert not errors, errors


def _names_in(message: str) -> set[str]:
    """The parameter names numpydoc lists in a PR01/PR02 message: ``{'a', 'b'}``."""
    inside = message[message.find("{") + 1 : message.rfind("}")]
    return {part.strip().strip("'").lstrip("*") for part in inside.split(",") if part.strip()}
