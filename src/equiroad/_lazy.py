"""Public names of a package imported on first use (PEP 562), so importing a package is
cheap and ``--help`` does not pay for numerics it does not run."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

__all__ = [
    "lazy_exports",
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
