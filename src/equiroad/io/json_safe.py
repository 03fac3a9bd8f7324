"""JSON that every reader accepts: no ``NaN`` or ``Infinity`` tokens (Python writes them,
the JSON standard has none), a non-finite number written as ``null``."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "json_text"]


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (nested in dicts, lists, tuples) as None and
    numpy scalars and arrays as Python ones.

    Parameters
    ----------
    value : object
        JSON-ready data, possibly with numpy values.
    """
    if isinstance(value, dict):
        return {str(k): finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.ndarray):
        return [finite_or_none(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(payload: Any, indent: int | None = None) -> str:
    """``payload`` as standard JSON (:func:`finite_or_none` first).

    Parameters
    ----------
    payload : object
        JSON-ready data.
    indent : int, optional
        Indentation, as :func:`json.dumps` takes it.
    """
    return json.dumps(finite_or_none(payload), indent=indent, allow_nan=False)
