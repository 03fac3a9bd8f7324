"""Optional packages, imported where they are used, with the extra that installs them."""

from __future__ import annotations

import importlib
from types import ModuleType

from equiroad.errors import MissingDependency

__all__ = ["optional_import"]


def optional_import(
    package: str, extra: str, feature: str, display: str | None = None
) -> ModuleType:
    """Import an optional package, or raise :class:`MissingDependency` with the pip line.

    Parameters
    ----------
    package : str
        Import name (``"h5py"``).
    extra : str
        The equiroad extra that installs it (``"hdf5"``).
    feature : str
        What needs it (``"HDF5 files"``), said first in the message.
    display : str, optional
        The package's name as people know it (``"Dask"`` for ``distributed``).

    Returns
    -------
    module
        The imported package.
    """
    try:
        return importlib.import_module(package)
    except ImportError:
        raise MissingDependency(package, extra, feature, display) from None
