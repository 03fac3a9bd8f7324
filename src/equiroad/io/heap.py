"""The C heap of a process that holds long records: freed arrays given back to the
system (glibc's ``malloc_trim`` and ``mallopt``; no-ops elsewhere). No numpy here, so
the command line sets it up before anything is imported."""

from __future__ import annotations

import contextlib
from typing import Any

__all__ = ["LARGE_ARRAY_BYTES", "map_large_arrays", "trim_heap"]


def trim_heap() -> None:
    """Give the C heap's free memory back to the system (glibc's ``malloc_trim``; a no-op
    elsewhere). Arrays of a few MB to 32 MB are carved from the heap, and what they
    leave when freed stays resident unless trimmed."""
    global _MALLOC_TRIM
    if _MALLOC_TRIM is None:
        _MALLOC_TRIM = False
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            _MALLOC_TRIM = ctypes.CDLL("libc.so.6").malloc_trim
    if _MALLOC_TRIM:
        _MALLOC_TRIM(0)


_MALLOC_TRIM: Any = None

#: Allocations from this size on are mapped, not carved from the heap (16 MB: an hour
#: of one channel at 1 kHz is 29 MB; a block of a streamed record is 2 MB).
LARGE_ARRAY_BYTES = 16 * 2**20
#: mallopt's parameter of the size from which allocations are mapped.
_M_MMAP_THRESHOLD = -3


def map_large_arrays(threshold_bytes: int = LARGE_ARRAY_BYTES) -> None:
    """Have glibc serve allocations of ``threshold_bytes`` or more by ``mmap``, so that a
    freed record-length array goes back to the system at once (a no-op elsewhere).

    By default glibc raises that threshold to the size of the first such block freed
    (up to 32 MB), after which record-length arrays come from the heap, and what they
    leave when freed among live ones stays resident: with four wheels of an hour run one
    after another, 100 MB (kalman 679 MB at its peak, 578 MB with this).

    Parameters
    ----------
    threshold_bytes : int
        The size (bytes) from which allocations are mapped.
    """
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        ctypes.CDLL("libc.so.6").mallopt(_M_MMAP_THRESHOLD, int(threshold_bytes))
