"""Units of measured channels, converted to SI."""

from __future__ import annotations

import numpy as np

from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.errors import InputError

__all__ = [
    "ACCELERATION",
    "FORCE",
    "LENGTH",
    "SPEED",
    "VELOCITY",
    "acceleration_to_si",
    "response_to_si",
    "to_si",
]

#: Acceleration units and their factor to m/s^2.
ACCELERATION = {
    "m/s2": 1.0, "m/s^2": 1.0, "m/s²": 1.0, "m s-2": 1.0, "m/s/s": 1.0, "m*s^-2": 1.0,
    "g": STANDARD_GRAVITY_M_S2, "G": STANDARD_GRAVITY_M_S2, "g0": STANDARD_GRAVITY_M_S2,
    "mg": 1e-3 * STANDARD_GRAVITY_M_S2, "mG": 1e-3 * STANDARD_GRAVITY_M_S2,
    "mm/s2": 1e-3, "mm/s^2": 1e-3, "mm/s²": 1e-3,
}  # fmt: skip
#: Length units and their factor to m.
LENGTH = {"m": 1.0, "mm": 1e-3}
#: Force units and their factor to N.
FORCE = {"N": 1.0, "kN": 1e3}
#: Velocity units and their factor to m/s.
VELOCITY = {"m/s": 1.0, "m s-1": 1.0, "mm/s": 1e-3}
#: Vehicle speed units (GPS, CAN) and their factor to m/s.
SPEED = {"m/s": 1.0, "m s-1": 1.0, "km/h": 1 / 3.6, "kmh": 1 / 3.6, "kph": 1 / 3.6,
         "mph": 0.44704}  # fmt: skip


def to_si(
    values: np.ndarray, unit: str, table: dict, quantity: str, source: str, hint: str = ""
) -> np.ndarray:
    """``values`` in SI by ``table`` (unit -> factor); an empty unit is taken as SI.

    ``hint`` lists the units to suggest in the error (default: every key of ``table``).

    Parameters
    ----------
    values : array_like
        Samples in ``unit``.
    unit : str
        Unit text; "" for the table's first (SI) unit.
    table : dict
        Unit -> factor to SI.
    quantity : str
        What the values are ("an acceleration"), for the message.
    source : str
        Where the values come from (file and channel), for the message.
    hint : str
        Units to suggest in the message.

    Raises
    ------
    InputError
        When the unit is not one of the table's (naming the source and the unit).
    """
    key = (unit or next(iter(table))).strip()
    if key not in table:
        raise InputError(
            f"{source}: unit {unit!r} does not fit {quantity} (use {hint or ', '.join(table)})"
        )
    factor = table[key]
    array = np.asarray(values, dtype=float)
    # SI already: the values as they are (a long file's mapped column is not copied)
    if factor == 1.0:
        return array
    return _scaled(array, factor)


def _scaled(array: np.ndarray, factor: float) -> np.ndarray:
    """``array * factor``; a long one's a block at a time into a working file (its
    product in memory was a record-length copy beside the mapped values)."""
    from equiroad import working_arrays

    if array.ndim != 1 or array.size < working_arrays.MAPPED_FROM_VALUES:
        return array * factor
    out = working_arrays.table_for(array.size, 1)[:, 0]
    for a, b in working_arrays.spans(array.size, working_arrays.BLOCK_ROWS):
        np.multiply(array[a:b], factor, out=out[a:b])
        working_arrays.release(out, array)
    return out


def acceleration_to_si(values: np.ndarray, unit: str, source: str) -> np.ndarray:
    """An acceleration channel in m/s^2; an empty unit is taken as m/s^2.

    Parameters
    ----------
    values : array_like
        Samples in ``unit``.
    unit : str
        Unit text (m/s2, g, mm/s2 and spellings of them); "" for m/s^2.
    source : str
        Where the values come from (file and channel), for the message.

    Raises
    ------
    InputError
        When the unit is not an acceleration (naming the source and the unit).
    """
    return to_si(values, unit, ACCELERATION, "an acceleration", source, "m/s2, g, mg or mm/s2")


def response_to_si(values: np.ndarray, unit: str, response: str, source: str) -> np.ndarray:
    """A measured response channel in SI, by what it is.

    Parameters
    ----------
    values : array_like
        Samples in ``unit``.
    unit : str
        Unit text; "" for the SI unit.
    response : str
        ``accel_unsprung`` or ``accel_sprung`` (m/s^2), ``suspension_deflection`` (m) or
        ``tyre_force`` (N).
    source : str
        Where the values come from (file and channel), for the message.
    """
    if response.startswith("accel"):
        return acceleration_to_si(values, unit, source)
    if response == "suspension_deflection":
        return to_si(values, unit, LENGTH, "a travel", source)
    return to_si(values, unit, FORCE, "a force", source)
