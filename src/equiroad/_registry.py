"""What the estimator and format registries share: built-ins loaded on first use, names
checked, items added and removed at run time."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping
from typing import Any, Generic, TypeVar

from equiroad.errors import InputError

__all__ = [
    "Registry",
    "T",
]

T = TypeVar("T")


class Registry(Generic[T]):
    """Named items; the built-in ones come from modules imported on first use.

    Parameters
    ----------
    kind : str
        What the items are ("format", "estimator"), for messages.
    modules : tuple of str
        Modules holding the built-in items.
    items_of : callable
        ``items_of(module) -> iterable of items`` (the module's declaration).
    name_of : callable
        ``name_of(item) -> str``.
    module_of : mapping, optional
        A built-in item's name -> its module, so that :meth:`get` imports that module
        alone (the others, with their compiled kernels and libraries, when listed).
    """

    def __init__(
        self,
        kind: str,
        modules: tuple[str, ...],
        items_of: Callable[[Any], Iterable[T]],
        name_of: Callable[[T], str],
        module_of: Mapping[str, str] | None = None,
    ):
        self.kind, self.modules = kind, modules
        self._items_of, self._name_of = items_of, name_of
        self._module_of = dict(module_of or {})
        self._items: dict[str, T] = {}
        self._loaded = False
        self._imported: set[str] = set()

    def _load(self) -> None:
        if self._loaded:
            return
        self._loaded = True
        # in declaration order: a built-in's place is its module's, however loaded before
        earlier = dict(self._items)
        self._items.clear()
        for module in self.modules:
            for item in self._items_of(importlib.import_module(module)):
                self._items.setdefault(self._name_of(item), item)
        for name, item in earlier.items():
            self._items.setdefault(name, item)

    def _load_one(self, key: str) -> None:
        """Import the one built-in module that holds ``key``, where it is known."""
        module = self._module_of.get(key)
        if self._loaded or module is None or module in self._imported:
            return
        self._imported.add(module)
        for item in self._items_of(importlib.import_module(module)):
            self._items.setdefault(self._name_of(item), item)

    def add(self, item: T, replace: bool = False) -> T:
        """Add ``item``; its name must be a new lower-case identifier unless ``replace``.

        Parameters
        ----------
        item : T
            The item to add.
        replace : bool
            Replace an item of the same name.
        """
        self._load()
        name = self._name_of(item)
        if name != name.lower() or not name.replace("-", "_").isidentifier():
            raise InputError(f"must be a lower-case identifier, got {name!r}", "name")
        if name in self._items and not replace:
            raise InputError(f"{self.kind} {name!r} is already registered", "name")
        self._items[name] = item
        return item

    def remove(self, name: str) -> None:
        """Remove the item called ``name`` (nothing happens for an unknown name).

        Parameters
        ----------
        name : str
            The item's name.
        """
        self._load()
        self._items.pop(name, None)

    def all(self) -> tuple[T, ...]:
        """Every item, built-in ones first."""
        self._load()
        return tuple(self._items.values())

    def get(self, name: str, parameter: str, available: str = "use one of") -> T:
        """The item called ``name`` (case-insensitive), or an InputError listing them.

        Parameters
        ----------
        name : str
            The item's name (case-insensitive).
        parameter : str
            The parameter named in the error.
        available : str
            The words before the list of names in the error.
        """
        key = str(name).strip().lower()
        self._load_one(key)
        if key not in self._items:
            self._load()
        if key not in self._items:
            raise InputError(
                f"unknown {self.kind} {name!r}; {available} {', '.join(self._items)}", parameter
            )
        return self._items[key]
