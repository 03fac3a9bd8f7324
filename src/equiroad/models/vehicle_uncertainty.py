"""What a half or full car's parameters are known to: the whole car's form of
:mod:`equiroad.models.uncertainty`.

``identify`` on a four-poster run fits every corner and the body's inertias and bars;
without the roads it fits the suspension, inertias and bars and keeps the prior's tyres
and wheel masses. :class:`VehicleUncertainty` carries

- the fitted parameters' covariance, of the natural logarithms of their values per unit
  sprung mass (the fit's own variables; the roads depend on the car's parameters per
  unit mass only, so the sprung mass itself is no part of it);
- each assumed corner parameter's range in SI: the quarter car's
  :data:`~equiroad.models.uncertainty.ASSUMED_RANGES` (passenger car to light truck, per
  unit sprung mass) times the mass the corner carries.

Names are those of :class:`~equiroad.methods.identification.vehicle.VehicleIdentified`:
``F.tyre_stiffness`` (an axle, or ``FL.tyre_stiffness`` a corner), ``pitch_inertia``,
``roll_inertia``, ``antiroll_front``, ``antiroll_rear``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from equiroad.errors import ConfigError
from equiroad.models.uncertainty import (
    ASSUMED_RANGES,
    drawn_values,
    read_uncertainty_table,
    uncertainty_mapping,
)
from equiroad.models.vehicle import CORNER_KEYS, Corner

__all__ = ["VehicleUncertainty", "assumed_corner_ranges", "corner_loads", "parameter_value"]

#: A corner key -> the quarter car's normalised parameter it is per unit sprung mass.
_NORMALISED_OF = {
    "tyre_stiffness": "k1",
    "suspension_stiffness": "k2",
    "suspension_damping": "c",
    "unsprung_mass": "u",
    "tyre_damping": "ct",
}
_BODY_KEYS = ("pitch_inertia", "roll_inertia", "antiroll_front", "antiroll_rear")


def corner_loads(car: Any) -> dict[str, float]:
    """The sprung mass (kg) each corner carries at rest: the axle load M b / L or M a / L,
    halved on a full car's two sides.

    Parameters
    ----------
    car : HalfCar or FullCar
    """
    a = car.cg_to_front_axle
    b = car.wheelbase - a
    sides = 2.0 if hasattr(car, "roll_inertia") else 1.0
    axle = {"F": car.sprung_mass * b / car.wheelbase, "R": car.sprung_mass * a / car.wheelbase}
    return {c: axle[c[0]] / sides for c in car.corner_names}


def _members(car: Any, group: str) -> list[str]:
    """The corners a name's group stands for: the corner itself, or an axle's."""
    if group in car.corner_names:
        return [group]
    return [c for c in car.corner_names if c[0] == group]


def parameter_value(car: Any, name: str) -> float:
    """A named parameter's value in SI (an axle's: its first corner's).

    Parameters
    ----------
    car : HalfCar or FullCar
    name : str
        ``G.key`` or a body key.
    """
    group, dot, key = name.rpartition(".")
    if not dot:
        return float(getattr(car, key))
    return float(getattr(car.corners[_members(car, group)[0]], key))


def _check_name(car: Any, name: str, source: str) -> None:
    group, dot, key = name.rpartition(".")
    if dot and key in CORNER_KEYS and _members(car, group):
        return
    if not dot and key in _BODY_KEYS and hasattr(car, key):
        return
    body = ", ".join(k for k in _BODY_KEYS if hasattr(car, k))
    raise ConfigError(f"{source}: {name!r} is no parameter of this car (an axle or corner "
                      f"of {', '.join(car.corner_names)} and one of {', '.join(CORNER_KEYS)}, "
                      f"or a body key: {body})")  # fmt: skip


def _with_values(car: Any, values: Mapping[str, float]) -> Any:
    """``car`` with the named parameters set (SI)."""
    corners = {c: dict(vars(p)) for c, p in car.corners.items()}
    body = {}
    for name, value in values.items():
        group, dot, key = name.rpartition(".")
        if dot:
            for corner in _members(car, group):
                corners[corner][key] = float(value)
        else:
            body[key] = float(value)
    return replace(car, corners={c: Corner(**v) for c, v in corners.items()}, **body)


def assumed_corner_ranges(car: Any, names: Sequence[str]) -> dict[str, tuple[float, float]]:
    """The SI range each assumed corner parameter may take: the quarter car's range per
    unit sprung mass (:data:`~equiroad.models.uncertainty.ASSUMED_RANGES`) times the
    corner's load (:func:`corner_loads`; an axle's, its first corner's).

    Parameters
    ----------
    car : HalfCar or FullCar
    names : sequence of str
        ``G.key`` names of corner keys; others are left out.
    """
    loads = corner_loads(car)
    out = {}
    for name in names:
        group, dot, key = name.rpartition(".")
        if not dot or key not in _NORMALISED_OF or not _members(car, group):
            continue
        low, high = ASSUMED_RANGES[_NORMALISED_OF[key]]
        load = loads[_members(car, group)[0]]
        out[name] = (low * load, high * load)
    return out


@dataclass(frozen=True)
class VehicleUncertainty:
    """The uncertainty of a half or full car's parameters (module notes).

    Attributes
    ----------
    fitted : tuple of str
        The parameters whose log covariance is given, in its order.
    log_covariance : ndarray, shape (len(fitted), len(fitted))
        Covariance of the logarithms of their values per unit sprung mass.
    assumed : dict
        Parameter -> (low, high) in SI: the range an assumed one may take.
    """

    fitted: tuple[str, ...]
    log_covariance: np.ndarray = field(repr=False)
    assumed: dict[str, tuple[float, float]] = field(default_factory=dict)

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str, car: Any) -> VehicleUncertainty:
        """From a model file's ``[uncertainty]`` table; every fault one line naming it.

        Parameters
        ----------
        table : mapping
            ``parameters`` (list of names), ``log_covariance`` (list of rows) and
            optionally ``assumed`` (a table of name -> [low, high] in SI).
        source : str
            The file and table, for messages.
        car : HalfCar or FullCar
            The file's car, whose parameters the names must be.

        Raises
        ------
        ConfigError
            For an unknown key or parameter, a covariance that does not match its
            parameters or is not symmetric positive semi-definite, or a bad range.
        """

        def check_names(names: list[str]) -> None:
            if len(set(names)) != len(names):
                raise ConfigError(f"{source}: parameters: a name is repeated")
            for name in names:
                _check_name(car, name, f"{source}: parameters")

        def check_assumed(key: str, names: list[str]) -> None:
            _check_name(car, key, f"{source}: assumed")
            if key in names:
                raise ConfigError(f"{source}: assumed: {key!r} is also fitted")

        fitted, covariance, assumed = read_uncertainty_table(table, source, check_names,
                                                             check_assumed)  # fmt: skip
        for key, (low, high) in assumed.items():
            if low == 0 and not key.endswith("damping"):
                raise ConfigError(f"{source}: assumed: {key}: [{low:g}, {high:g}] reaches 0; "
                                  f"only a damping may")  # fmt: skip
        return cls(fitted, covariance, assumed)

    def as_mapping(self) -> dict[str, object]:
        """The ``[uncertainty]`` table's content (:meth:`from_mapping` reads it back)."""
        return uncertainty_mapping(self.fitted, self.log_covariance, self.assumed)

    def draws(self, car: Any, count: int, seed: int = 0) -> list[Any]:
        """``count`` cars drawn about ``car``: the fitted parameters from their log
        covariance (the sprung mass kept, so per unit mass too), the assumed ones
        uniformly over their range.

        Parameters
        ----------
        car : HalfCar or FullCar
            The identified car (the draws' centre).
        count : int
            How many.
        seed : int
            Random seed.
        """
        rng = np.random.default_rng(seed)
        centre = {name: parameter_value(car, name) for name in self.fitted}
        return [_with_values(car, drawn_values(rng, centre, self.fitted, self.log_covariance,
                                               self.assumed)) for _ in range(count)]  # fmt: skip
