"""Gain ranges written ``low:high:count`` (count evenly spaced values, borders included)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from equiroad.errors import InputError

__all__ = [
    "PAPER_RANGES",
    "GainRange",
    "parse_range",
    "parse_ranges",
]

#: The paper's admissible intervals, 10 values each (Section 3).
PAPER_RANGES = {"kp": "1:91:10", "ki": "0:100:10", "kd": "0:0.2:10"}


@dataclass(frozen=True)
class GainRange:
    """``count`` evenly spaced values from ``low`` to ``high``, both included.

    Attributes
    ----------
    low, high : float
        First and last value.
    count : int
        Number of values.
    """

    low: float
    high: float
    count: int

    def values(self) -> np.ndarray:
        """The grid values."""
        return np.linspace(self.low, self.high, self.count)

    def __str__(self) -> str:
        return f"{self.low:g}:{self.high:g}:{self.count}"


def parse_range(text: str, name: str = "range") -> GainRange:
    """Parse ``low:high:count``.

    Parameters
    ----------
    text : str
        ``low:high:count``.
    name : str
        The option's name, for the message.

    Raises
    ------
    InputError
        For a malformed text, non-finite bounds, ``low > high``, a count below 1, or a
        count of 1 with ``low != high``; the message names the option and the value.
    """
    parts = str(text).split(":")
    if len(parts) != 3:
        raise InputError(f"{name}: expected low:high:count, got {text!r}")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"{name}: bounds must be numbers, got {text!r}") from None
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"{name}: count must be a whole number, got {parts[2]!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise InputError(f"{name}: bounds must be finite, got {text!r}")
    if low > high:
        raise InputError(f"{name}: inverted range {text!r} (low {low:g} > high {high:g})")
    if count < 1:
        raise InputError(f"{name}: count must be at least 1, got {count}")
    if count == 1 and low != high:
        raise InputError(f"{name}: a count of 1 needs low == high, got {text!r}")
    return GainRange(low, high, count)


#: The largest gain grid (gain sets): the paper's is 1000; 1e5 takes about an hour here.
MAX_GAIN_SETS = 100_000


def parse_ranges(kp, ki, kd) -> list[GainRange]:
    """The three gain ranges, each a :class:`GainRange` or ``low:high:count`` text.

    Parameters
    ----------
    kp : object
        Range of kp.
    ki : object
        Range of ki.
    kd : object
        Range of kd.
    """
    ranges = [
        r if isinstance(r, GainRange) else parse_range(r, f"--{name}-range")
        for name, r in (("kp", kp), ("ki", ki), ("kd", kd))
    ]
    total = 1
    for r in ranges:
        total *= len(r.values())
    if total > MAX_GAIN_SETS:
        raise InputError(f"a grid of {total:.3g} gain sets is more than {MAX_GAIN_SETS:g} "
                         f"(days of work); fewer values per range, or --analytic")  # fmt: skip
    return ranges
