"""Public names of a package imported on first use (PEP 562), so importing a package is
cheap and ``--help`` does not pay for numerics it does not run."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from collections.abc import Callable
from typing import Any

__all__ = [
    "lazy_exports",
    "moved_modules",
    "moved_names",
    "resolve",
]


def resolve(qualified: str) -> Any:
    """The object ``"package.module:name"`` names, its module imported now: a lower layer
    calls into a higher one (the result into the report's figures) by name, when asked,
    so that the import graph keeps pointing down.

    Parameters
    ----------
    qualified : str
        ``"module:attribute"``.
    """
    module, _, name = qualified.partition(":")
    return getattr(importlib.import_module(module), name)


def lazy_exports(
    package: str, table: dict[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for a package whose names live in its modules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    table : dict
        Public name -> the module that defines it.

    Returns
    -------
    getattr, dir : callable
        To assign to the package's ``__getattr__`` and ``__dir__``.
    """
    namespace = importlib.import_module(package).__dict__

    def __getattr__(name: str) -> Any:
        if name in table:
            value = getattr(importlib.import_module(table[name]), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(table))

    return __getattr__, __dir__


def moved_names(module: str, new_module: str, moved: Callable[[str], bool]) -> Callable[[str], Any]:
    """``__getattr__`` for a module some of whose names moved to ``new_module``: an old
    spelling resolves there on first use, with a DeprecationWarning.

    Parameters
    ----------
    module : str
        The old module's ``__name__``.
    new_module : str
        Where the names live now.
    moved : callable
        Whether a name is one of those that moved.
    """

    def __getattr__(name: str) -> Any:
        if moved(name):
            warnings.warn(f"{module}.{name} moved to {new_module}: import it from there "
                          f"(the old name goes in a later release)",
                          DeprecationWarning, stacklevel=2)  # fmt: skip
            return getattr(importlib.import_module(new_module), name)
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Old module names that import their new modules, with a DeprecationWarning."""

    def __init__(self, table: dict[str, str]) -> None:
        self.table = table

    def find_spec(self, fullname, path=None, target=None):
        if fullname not in self.table:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        new = self.table[spec.name]
        warnings.warn(f"{spec.name} moved to {new}: import it from there (the old name goes "
                      f"in a later release)", DeprecationWarning, stacklevel=2)  # fmt: skip
        return importlib.import_module(new)

    def exec_module(self, module) -> None:
        """The new module is imported already."""


def moved_modules(package: str, table: dict[str, str]) -> None:
    """Let ``package.old`` import ``package.new`` (with a DeprecationWarning) for each
    ``old -> new`` of ``table``, so that code written against a module's old place keeps
    working after it moved.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    table : dict
        Old module name -> new one, both relative to ``package``.
    """
    full = {f"{package}.{old}": f"{package}.{new}" for old, new in table.items()}
    if not any(isinstance(f, _MovedModules) and f.table == full for f in sys.meta_path):
        sys.meta_path.append(_MovedModules(full))
