"""Linear half- and full-vehicle models: one rigid body on two or four corners.

Coordinates are up-positive from static equilibrium, x forward and y left of the body's
centre of gravity (m). The body moves in heave z (m), pitch theta and, on the full car,
roll phi (rad), so a body point (x, y) is at::

    z_b(x, y) = z - x theta + y phi

(theta positive nose down: the front goes down as the body pitches forward under
braking; phi positive left side up). Each corner i, at (x_i, y_i), has a wheel of mass
m_i at z_i, a tyre (k_t, c_t) on its road h_i and a suspension (k_s, c_s) to the body.
With the suspension's compression d_i = z_i - z_b(x_i, y_i)::

    m_i z_i''  = -k_s d_i - c_s d_i' + k_t (h_i - z_i) + c_t (h_i' - z_i')
    M z''      = sum_i (k_s d_i + c_s d_i')
    I_p theta''= sum_i -x_i (k_s d_i + c_s d_i')
    I_r phi''  = sum_i  y_i (k_s d_i + c_s d_i')

An anti-roll bar of torsional rate k_b (N m/rad) on an axle of track t adds the force
k_b / t^2 (d_L - d_R) between its left and right corners (equal and opposite, on the
wheels and on the body): it resists a difference of the two sides' compressions, not
their mean. The half car is the full car's side view: heave and pitch, corners ``F`` and
``R`` on the centre line, no roll.

Responses, per corner (``_FL`` and so on, or ``_F``, ``_R``): ``accel_unsprung`` (m/s^2),
``suspension_deflection`` z_b - z_i (m, positive in extension, as the quarter car's),
``tyre_force`` k_t (h - z) + c_t (h' - z') (N, positive in compression); and
``accel_sprung`` at each named body point (an accelerometer) and at each corner's top
mount (``accel_sprung_FL``...).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from equiroad.errors import ConfigError, InputError

__all__ = [
    "CORNER_KEYS",
    "FULL_CAR_CORNERS",
    "HALF_CAR_CORNERS",
    "Accelerometer",
    "Corner",
    "FullCar",
    "HalfCar",
    "stacked_columns",
]

#: The corners of a full car and of a half car.
FULL_CAR_CORNERS = ("FL", "FR", "RL", "RR")
HALF_CAR_CORNERS = ("F", "R")
#: The keys of a corner: the quarter car's without the sprung mass.
CORNER_KEYS = (
    "unsprung_mass", "tyre_stiffness", "tyre_damping", "suspension_stiffness",
    "suspension_damping",
)  # fmt: skip


def _number(key: str, value: object, source: str, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{source}: key {key!r} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number) or (number <= 0 if positive else number < 0):
        what = "positive" if positive else "zero or positive"
        raise ConfigError(f"{source}: key {key!r} must be {what}, got {value!r}")
    return number


@dataclass(frozen=True)
class Corner:
    """One corner's wheel, tyre and suspension (SI units).

    Parameters
    ----------
    unsprung_mass : float
        Wheel mass (kg), > 0.
    tyre_stiffness : float
        Tyre vertical stiffness (N/m), > 0.
    tyre_damping : float
        Tyre damping (N s/m), >= 0.
    suspension_stiffness : float
        Suspension spring rate at the wheel (N/m), > 0.
    suspension_damping : float
        Suspension damping at the wheel (N s/m), >= 0.
    """

    unsprung_mass: float
    tyre_stiffness: float
    tyre_damping: float
    suspension_stiffness: float
    suspension_damping: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _number(f.name, getattr(self, f.name), "corner", "damping" not in f.name)
            object.__setattr__(self, f.name, value)

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str) -> Corner:
        """A corner from a table of exactly :data:`CORNER_KEYS`.

        Parameters
        ----------
        table : mapping
            The keys.
        source : str
            Where it came from (file and table), for messages.
        """
        unknown = [k for k in table if k not in CORNER_KEYS]
        if unknown:
            raise ConfigError(f"{source}: unknown key {unknown[0]!r} (a corner has: "
                              f"{', '.join(CORNER_KEYS)})")  # fmt: skip
        missing = [k for k in CORNER_KEYS if k not in table]
        if missing:
            raise ConfigError(f"{source}: missing key {missing[0]!r}")
        return cls(**{k: _number(k, table[k], source, "damping" not in k) for k in CORNER_KEYS})


@dataclass(frozen=True)
class Accelerometer:
    """A body accelerometer: its name and where it is mounted (m from the CG).

    Parameters
    ----------
    name : str
        The channel's name (its response is ``name`` itself).
    x : float
        Forward of the centre of gravity (m).
    y : float
        Left of the centre of gravity (m).
    """

    name: str
    x: float
    y: float = 0.0


class _RigidBodyCar(ABC):
    """What the half and full cars share: a body of ``_body_dofs`` degrees of freedom
    on corners at ``_positions``; the equations of the module notes as matrices."""

    corners: dict[str, Corner]
    accelerometers: tuple[Accelerometer, ...]
    sprung_mass: float
    wheelbase: float
    cg_to_front_axle: float

    # provided by each model
    @abstractmethod
    def _positions(self) -> list[tuple[float, float]]:
        """The corners' (x, y) from the CG (m)."""

    @abstractmethod
    def _body_inertias(self) -> list[float]:
        """The body's mass and inertias, one per body coordinate."""

    def _bars(self) -> list[tuple[int, int, float]]:
        """Anti-roll bars: (left corner, right corner, k_b / t^2 in N/m)."""
        return []

    @property
    def corner_names(self) -> tuple[str, ...]:
        """The corners, in the order of every per-corner array."""
        return tuple(self.corners)

    def _check(self, kind: str, positive: Sequence[str], nonnegative: Sequence[str],
               corners: Sequence[str]) -> None:  # fmt: skip
        """The body's numbers checked (and made floats), the CG between the axles, the
        corners the model's own."""
        for key in (*positive, *nonnegative):
            value = _number(key, getattr(self, key), kind, key in positive)
            object.__setattr__(self, key, value)
        wheelbase, front = self.wheelbase, self.cg_to_front_axle
        if front >= wheelbase:
            raise InputError(f"must be less than the wheelbase {wheelbase:g} m, got "
                             f"{front!r}", "cg_to_front_axle")  # fmt: skip
        if tuple(self.corners) != tuple(corners):
            raise InputError(f"a {kind} has corners {', '.join(corners)}, got "
                             f"{', '.join(self.corners) or 'none'}", "corners")  # fmt: skip

    @classmethod
    def _from_table(cls, table, source, label, keys, corners, roll):
        """A model from its table: the body's keys, the corners, the accelerometers; an
        error of the model's own named with the file and table."""
        body = _body_keys(table, keys, source, label)
        parsed = _corners(table, corners, source, label)
        points = _accelerometers(table, source, label, roll=roll)
        try:
            return cls(**body, corners=parsed, accelerometers=points)
        except InputError as exc:
            raise ConfigError(f"{source}: [{label}]: {exc}") from None

    def corner_columns(self, values: Mapping[str, Any], fs: float, what: str,
                       parameter: str) -> np.ndarray:  # fmt: skip
        """One column per corner, in :attr:`corner_names` order, of a signal per corner,
        each checked (:func:`~equiroad.analysis.checks.check_signal`) and all of one length.

        Parameters
        ----------
        values : mapping
            Corner -> its samples.
        fs : float
            Sample rate (Hz).
        what : str
            What they are (``road``, ``acceleration``), for messages.
        parameter : str
            The argument they came in, for messages.
        """
        from equiroad.analysis.checks import check_signal

        corners = self.corner_names
        missing = [c for c in corners if c not in values]
        unknown = [c for c in values if c not in corners]
        if missing or unknown:
            which = f"no {what} for {missing[0]!r}" if missing else f"unknown corner {unknown[0]!r}"
            raise InputError(f"{which}; the corners are {', '.join(corners)}", parameter)
        columns = [check_signal(values[c], fs, f"{what} {c}") for c in corners]
        if len({x.size for x in columns}) > 1:
            raise InputError(f"the corners' {what}s differ in length", parameter)
        return stacked_columns(columns)

    def response_columns(
        self, values: Mapping[str, Any], fs: float
    ) -> tuple[tuple[str, ...], np.ndarray]:
        """Measured responses by name as one column each, checked: known names, finite,
        all of one length.

        Parameters
        ----------
        values : mapping
            Response name (:meth:`response_names`) -> its samples (SI).
        fs : float
            Sample rate (Hz).

        Returns
        -------
        names : tuple of str
            The responses, in the order given.
        columns : ndarray, shape (N, responses)
        """
        from equiroad.analysis.checks import check_signal

        if not values:
            raise InputError("no measured channel: give the wheels' or body's responses",
                             "measured")  # fmt: skip
        known = self.response_names()
        names = tuple(values)
        for name in names:
            if name not in known:
                raise InputError(f"unknown response {name!r} (the car's: {', '.join(known)})",
                                 "targets")  # fmt: skip
        columns = [check_signal(values[name], fs, f"measured {name}") for name in names]
        if len({c.size for c in columns}) > 1:
            raise InputError("the measured channels differ in length", "measured")
        return names, stacked_columns(columns)

    def attachment(self, x: float, y: float) -> np.ndarray:
        """The body point (x, y)'s vertical displacement per body coordinate."""
        row = [1.0, -x, y]
        return np.array(row[: len(self._body_inertias())])

    def second_order(self) -> tuple[np.ndarray, ...]:
        """``(M, C, K, Bk, Bc)``: M q'' + C q' + K q = Bk h + Bc h', q the body's
        coordinates then the wheels', h the corners' roads (m)."""
        inertias = self._body_inertias()
        nb, nc = len(inertias), len(self.corners)
        corners = list(self.corners.values())
        mass = np.diag(inertias + [c.unsprung_mass for c in corners])
        # compression d = S q: the wheel less its body point
        s = np.zeros((nc, nb + nc))
        for i, (x, y) in enumerate(self._positions()):
            s[i, :nb] = -self.attachment(x, y)
            s[i, nb + i] = 1.0
        k_s = np.diag([c.suspension_stiffness for c in corners])
        c_s = np.diag([c.suspension_damping for c in corners])
        wheels = np.zeros((nc, nb + nc))
        wheels[:, nb:] = np.eye(nc)
        k_t = np.diag([c.tyre_stiffness for c in corners])
        c_t = np.diag([c.tyre_damping for c in corners])
        stiffness = s.T @ k_s @ s + wheels.T @ k_t @ wheels
        for left, right, rate in self._bars():
            side = s[left] - s[right]
            stiffness += rate * np.outer(side, side)
        damping = s.T @ c_s @ s + wheels.T @ c_t @ wheels
        return mass, damping, stiffness, wheels.T @ k_t, wheels.T @ c_t

    def response_names(self) -> tuple[str, ...]:
        """The responses, in the order of :meth:`state_space` outputs."""
        names = []
        for kind in ("accel_unsprung", "suspension_deflection", "tyre_force", "accel_sprung"):
            names += [f"{kind}_{c}" for c in self.corners]
        names += [a.name for a in self.accelerometers]
        return tuple(names)

    def input_names(self) -> tuple[str, ...]:
        """The inputs of :meth:`state_space`: every corner's road, then their rates."""
        return tuple([f"h_{c}" for c in self.corners] + [f"hd_{c}" for c in self.corners])

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Continuous ``(A, B, C, D)``: state ``[q, q']``, input ``[h, h']`` per corner
        (:meth:`input_names`), outputs :meth:`response_names`."""
        mass, damping, stiffness, bk, bc = self.second_order()
        n, nc = mass.shape[0], len(self.corners)
        inv = np.linalg.inv(mass)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -inv @ stiffness
        a[n:, n:] = -inv @ damping
        b = np.zeros((2 * n, 2 * nc))
        b[n:, :nc] = inv @ bk
        b[n:, nc:] = inv @ bc
        nb = n - nc
        rows_c, rows_d = [], []
        accel_c, accel_d = a[n:], b[n:]  # q'' from the state and the input
        for i in range(nc):  # wheel accelerations
            rows_c.append(accel_c[nb + i])
            rows_d.append(accel_d[nb + i])
        for i, (x, y) in enumerate(self._positions()):  # z_b - z_i
            row = np.zeros(2 * n)
            row[:nb] = self.attachment(x, y)
            row[nb + i] = -1.0
            rows_c.append(row)
            rows_d.append(np.zeros(2 * nc))
        for i, corner in enumerate(self.corners.values()):  # tyre forces
            row = np.zeros(2 * n)
            row[nb + i], row[n + nb + i] = -corner.tyre_stiffness, -corner.tyre_damping
            rows_c.append(row)
            drow = np.zeros(2 * nc)
            drow[i], drow[nc + i] = corner.tyre_stiffness, corner.tyre_damping
            rows_d.append(drow)
        points = [(x, y) for x, y in self._positions()]
        points += [(acc.x, acc.y) for acc in self.accelerometers]
        for x, y in points:  # body accelerations
            g = self.attachment(x, y)
            rows_c.append(g @ accel_c[:nb])
            rows_d.append(g @ accel_d[:nb])
        return a, b, np.array(rows_c), np.array(rows_d)

    def frequency_response(self, frequency_hz: np.ndarray | float) -> dict[str, np.ndarray]:
        """Complex responses to each corner's road, from the second-order equations
        (independent of :meth:`state_space`), with h' = s h.

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies (Hz).

        Returns
        -------
        dict
            Response name -> array (frequencies, corners): the response per metre of
            each corner's road alone.
        """
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        mass, damping, stiffness, bk, bc = self.second_order()
        n, nc = mass.shape[0], len(self.corners)
        nb = n - nc
        out: dict[str, np.ndarray] = {name: np.zeros((f.size, nc), complex)
                                      for name in self.response_names()}  # fmt: skip
        positions = self._positions()
        corners = list(self.corners.values())
        points = [(f"accel_sprung_{c}", *p) for c, p in zip(self.corners, positions, strict=True)]
        points += [(acc.name, acc.x, acc.y) for acc in self.accelerometers]
        for k, freq in enumerate(f):
            s = 2j * np.pi * freq
            q = np.linalg.solve(s * s * mass + s * damping + stiffness, bk + s * bc)  # (n, nc)
            for i, (name, corner) in enumerate(zip(self.corners, corners, strict=True)):
                wheel = q[nb + i]
                body = self.attachment(*positions[i]) @ q[:nb]
                road = np.eye(nc)[i]
                out[f"accel_unsprung_{name}"][k] = s * s * wheel
                out[f"suspension_deflection_{name}"][k] = body - wheel
                tyre = corner.tyre_stiffness + s * corner.tyre_damping
                out[f"tyre_force_{name}"][k] = tyre * (road - wheel)
            for name, x, y in points:
                out[name][k] = s * s * (self.attachment(x, y) @ q[:nb])
        return out

    def natural_frequencies_hz(self) -> list[float]:
        """Damped natural frequencies (Hz) of the oscillating modes, ascending."""
        eig = np.linalg.eigvals(self.state_space()[0])
        return sorted({round(abs(e.imag) / (2 * np.pi), 9) for e in eig if abs(e.imag) > 1e-9})


def _corners(table: Mapping[str, object], names: Sequence[str], source: str,
             label: str) -> dict[str, Corner]:  # fmt: skip
    """The corners of a model table: shared corner keys at its top, each corner's own in
    its sub-table (``[full_car.FL]``), which override them."""
    shared = {k: v for k, v in table.items() if k in CORNER_KEYS}
    out = {}
    for name in names:
        own = table.get(name, {})
        if not isinstance(own, Mapping):
            raise ConfigError(f"{source}: [{label}.{name}] must be a table")
        out[name] = Corner.from_mapping(shared | dict(own), f"{source}: [{label}.{name}]")
    return out


def _accelerometers(table: Mapping[str, object], source: str, label: str,
                    roll: bool) -> tuple[Accelerometer, ...]:  # fmt: skip
    rows = table.get("accelerometer", [])
    if not isinstance(rows, list):
        raise ConfigError(f"{source}: [[{label}.accelerometer]] must be an array of tables")
    out = []
    for k, row in enumerate(rows):
        where = f"{source}: [[{label}.accelerometer]] {k + 1}"
        if not isinstance(row, Mapping) or not isinstance(row.get("name"), str) or not row["name"]:
            raise ConfigError(f"{where}: needs a name")
        allowed = {"name", "x", "y"} if roll else {"name", "x"}
        unknown = [key for key in row if key not in allowed]
        if unknown:
            raise ConfigError(f"{where}: unknown key {unknown[0]!r} ({', '.join(sorted(allowed))})")
        if "x" not in row:
            raise ConfigError(f"{where}: missing key 'x'")
        coordinates = []
        for key in ("x", "y") if roll else ("x",):
            value = row.get(key, 0.0)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):  # fmt: skip
                raise ConfigError(f"{where}: key {key!r} must be a number (m), got {value!r}")
            coordinates.append(float(value))
        out.append(Accelerometer(row["name"], *coordinates))
    names = [a.name for a in out]
    if len(set(names)) != len(names):
        raise ConfigError(f"{source}: [[{label}.accelerometer]]: a name is given twice")
    return tuple(out)


def _body_keys(table, keys, source, label) -> dict[str, float]:
    known = set(keys) | set(CORNER_KEYS) | {"accelerometer"}
    for key, value in table.items():
        if key not in known and not isinstance(value, Mapping):
            raise ConfigError(f"{source}: [{label}]: unknown key {key!r} (expected: "
                              f"{', '.join(keys)}, corner keys, accelerometer)")  # fmt: skip
    out = {}
    for key, (default, positive) in keys.items():
        if key not in table:
            if default is None:
                raise ConfigError(f"{source}: [{label}]: missing key {key!r}")
            out[key] = default
            continue
        out[key] = _number(key, table[key], f"{source}: [{label}]", positive)
    return out


@dataclass(frozen=True)
class HalfCar(_RigidBodyCar):
    """The half car: body heave and pitch on a front and a rear corner (4 DOF).

    Parameters
    ----------
    sprung_mass : float
        Body mass (kg) of the half car (half the car's, for a side of it).
    pitch_inertia : float
        Body pitch inertia about the CG (kg m^2).
    wheelbase : float
        Axle to axle (m).
    cg_to_front_axle : float
        From the CG forward to the front axle (m), between 0 and the wheelbase.
    corners : dict of Corner
        ``F`` and ``R``.
    accelerometers : tuple of Accelerometer
        Body points (x only; y is ignored), each a response.

    Notes
    -----
    With pitch_inertia = M a b (dynamic index 1) the front and rear are uncoupled: the
    half car is two quarter cars carrying M b / L and M a / L
    (:meth:`quarter_cars`).
    """

    sprung_mass: float
    pitch_inertia: float
    wheelbase: float
    cg_to_front_axle: float
    corners: dict[str, Corner] = field(default_factory=dict)
    accelerometers: tuple[Accelerometer, ...] = ()

    def __post_init__(self) -> None:
        self._check("half car", ("sprung_mass", "pitch_inertia", "wheelbase",
                                 "cg_to_front_axle"), (), HALF_CAR_CORNERS)  # fmt: skip

    def _positions(self) -> list[tuple[float, float]]:
        a = self.cg_to_front_axle
        return [(a, 0.0), (a - self.wheelbase, 0.0)]

    def _body_inertias(self) -> list[float]:
        return [self.sprung_mass, self.pitch_inertia]

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str = "model") -> HalfCar:
        """A half car from a ``[half_car]`` table (module notes, and docs/guide/whole-car.md).

        Parameters
        ----------
        table : mapping
            ``sprung_mass``, ``pitch_inertia``, ``wheelbase``, ``cg_to_front_axle``;
            corner keys shared by ``F`` and ``R``, their own in sub-tables ``F`` and
            ``R``; ``accelerometer``: a list of ``{name, x}``.
        source : str
            The file, for messages.
        """
        keys = {"sprung_mass": (None, True), "pitch_inertia": (None, True),
                "wheelbase": (None, True), "cg_to_front_axle": (None, True)}  # fmt: skip
        return cls._from_table(table, source, "half_car", keys, HALF_CAR_CORNERS, roll=False)

    def quarter_cars(self) -> dict[str, object]:
        """The two quarter cars of the same corners, carrying the axle loads M b / L and
        M a / L: what the half car is when its dynamic index is 1."""
        from equiroad.models.quarter_car import QuarterCar

        a = self.cg_to_front_axle
        b = self.wheelbase - a
        loads = {"F": self.sprung_mass * b / self.wheelbase,
                 "R": self.sprung_mass * a / self.wheelbase}  # fmt: skip
        return {name: QuarterCar(sprung_mass=loads[name], **vars(corner))
                for name, corner in self.corners.items()}  # fmt: skip


@dataclass(frozen=True)
class FullCar(_RigidBodyCar):
    """The full car: body heave, pitch and roll on four corners (7 DOF), with optional
    anti-roll bars front and rear.

    Parameters
    ----------
    sprung_mass : float
        Body mass (kg).
    pitch_inertia, roll_inertia : float
        Body inertias about the CG (kg m^2).
    wheelbase : float
        Axle to axle (m).
    cg_to_front_axle : float
        From the CG forward to the front axle (m), between 0 and the wheelbase.
    track_front, track_rear : float
        Left to right wheel centre (m); the CG on the centre line.
    antiroll_front, antiroll_rear : float
        Anti-roll bar torsional rates (N m/rad), 0 for none.
    corners : dict of Corner
        ``FL``, ``FR``, ``RL``, ``RR``.
    accelerometers : tuple of Accelerometer
        Body points, each a response.
    """

    sprung_mass: float
    pitch_inertia: float
    roll_inertia: float
    wheelbase: float
    cg_to_front_axle: float
    track_front: float
    track_rear: float
    antiroll_front: float = 0.0
    antiroll_rear: float = 0.0
    corners: dict[str, Corner] = field(default_factory=dict)
    accelerometers: tuple[Accelerometer, ...] = ()

    def __post_init__(self) -> None:
        self._check("full car", ("sprung_mass", "pitch_inertia", "roll_inertia", "wheelbase",
                                 "cg_to_front_axle", "track_front", "track_rear"),
                    ("antiroll_front", "antiroll_rear"), FULL_CAR_CORNERS)  # fmt: skip

    def _positions(self) -> list[tuple[float, float]]:
        a = self.cg_to_front_axle
        r = a - self.wheelbase
        tf, tr = 0.5 * self.track_front, 0.5 * self.track_rear
        return [(a, tf), (a, -tf), (r, tr), (r, -tr)]

    def _body_inertias(self) -> list[float]:
        return [self.sprung_mass, self.pitch_inertia, self.roll_inertia]

    def _bars(self) -> list[tuple[int, int, float]]:
        return [(0, 1, self.antiroll_front / self.track_front**2),
                (2, 3, self.antiroll_rear / self.track_rear**2)]  # fmt: skip

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str = "model") -> FullCar:
        """A full car from a ``[full_car]`` table (module notes, and docs/guide/whole-car.md).

        Parameters
        ----------
        table : mapping
            The body's keys; corner keys shared by every corner, each corner's own in
            its sub-table (``FL``...); ``accelerometer``: a list of ``{name, x, y}``.
        source : str
            The file, for messages.
        """
        keys = {"sprung_mass": (None, True), "pitch_inertia": (None, True),
                "roll_inertia": (None, True), "wheelbase": (None, True),
                "cg_to_front_axle": (None, True), "track_front": (None, True),
                "track_rear": (None, True), "antiroll_front": (0.0, False),
                "antiroll_rear": (0.0, False)}  # fmt: skip
        return cls._from_table(table, source, "full_car", keys, FULL_CAR_CORNERS, roll=True)

    def half_car(self, side_mass_share: float = 0.5) -> HalfCar:
        """The side view of a car symmetric left to right: half its body (mass and pitch
        inertia) on its left corners.

        Parameters
        ----------
        side_mass_share : float
            The share of the body each side carries.
        """
        left = {"F": self.corners["FL"], "R": self.corners["RL"]}
        return HalfCar(self.sprung_mass * side_mass_share,
                       self.pitch_inertia * side_mass_share, self.wheelbase,
                       self.cg_to_front_axle, left)  # fmt: skip


def stacked_columns(columns: Sequence[np.ndarray]) -> np.ndarray:
    """``np.column_stack(columns)``, a long record's a block at a time into a working
    table (:func:`~equiroad.working_arrays.table_for`: on disk, not in memory).

    Parameters
    ----------
    columns : sequence of ndarray
        Series of one length.
    """
    from equiroad import working_arrays

    n = columns[0].size
    table = working_arrays.table_for(n, len(columns))
    for j, column in enumerate(columns):
        for a, b in working_arrays.spans(n, working_arrays.BLOCK_ROWS):
            table[a:b, j] = column[a:b]
            working_arrays.release(table, column)
    return table
