"""A numba cache the user can write, chosen before numba is imported.

equiroad's kernels are compiled with ``cache=True``. numba keeps the cache beside the
source (``__pycache__``) or in the user's cache folder, and with neither writable (an
install and a home both read-only: a container, a shared lab machine) it refuses to
compile at all. Then the cache goes to a private folder in the temporary directory,
unless the user chose one (``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import os
import tempfile

__all__ = ["choose_numba_cache"]


def _writable(folder: str) -> bool:
    """Whether ``folder`` (or, if missing, its nearest existing parent) takes new files."""
    while folder and not os.path.isdir(folder):
        parent = os.path.dirname(folder)
        if parent == folder:
            return False
        folder = parent
    return bool(folder) and os.access(folder, os.W_OK | os.X_OK)


def choose_numba_cache() -> str | None:
    """Set ``NUMBA_CACHE_DIR`` to a private temporary folder where numba would find no
    writable cache; the folder chosen, or None (the user's choice or numba's own kept)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    package = os.path.dirname(os.path.abspath(__file__))
    user_cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if _writable(package) or _writable(os.path.join(user_cache, "numba")):
        return None
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    folder = os.path.join(tempfile.gettempdir(), f"equiroad-numba-cache-{uid}")
    os.environ["NUMBA_CACHE_DIR"] = folder
    return folder
