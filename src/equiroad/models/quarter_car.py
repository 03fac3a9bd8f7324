"""The linear two-degree-of-freedom quarter car (paper Table 1).

Coordinates are up-positive and measured from static equilibrium::

    M z_M'' = -k_M (z_M - z_m) - c_M (z_M' - z_m')
    m z_m'' =  k_M (z_M - z_m) + c_M (z_M' - z_m') - k_m (z_m - h) - c_m (z_m' - h')

with m the unsprung mass (wheel), M the sprung mass (body), k_m, c_m the tyre and
k_M, c_M the suspension. The tyre damper needs the excitation rate h' as well as h.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

import numpy as np

from equiroad.errors import ConfigError, InputError

__all__ = [
    "GOLDEN_CAR",
    "NORMALISED_KEYS",
    "RESPONSE_NAMES",
    "RESPONSE_UNITS",
    "QuarterCar",
    "response_names",
]

#: Names of the model's responses, in the order of :meth:`QuarterCar.state_space` outputs.
RESPONSE_NAMES = ("accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force")
#: SI unit of each response.
RESPONSE_UNITS = {
    "accel_unsprung": "m/s2", "accel_sprung": "m/s2", "suspension_deflection": "m",
    "tyre_force": "N",
}  # fmt: skip

_POSITIVE = ("unsprung_mass", "sprung_mass", "tyre_stiffness", "suspension_stiffness")


def response_names(names, parameter: str = "target") -> tuple[str, ...]:
    """``names`` (one name or several) checked against :data:`RESPONSE_NAMES`.

    Parameters
    ----------
    names : str or iterable of str
        Response names.
    parameter : str
        The argument they came from, named in the error.

    Raises
    ------
    InputError
        For none, an unknown one or one given twice.
    """
    out = (names,) if isinstance(names, str) else tuple(names)
    if not out:
        raise InputError("give at least one measured response", parameter)
    for name in out:
        if name not in RESPONSE_NAMES:
            raise InputError(
                f"unknown response {name!r}; choose from: {', '.join(RESPONSE_NAMES)}", parameter
            )
    if len(set(out)) != len(out):
        raise InputError(f"a response is given twice: {', '.join(out)}", parameter)
    return out


#: The normalised (per unit sprung mass) parameters: k1 = k_m/M (1/s^2), k2 = k_M/M
#: (1/s^2), c = c_M/M (1/s), u = m/M (-), ct = c_m/M (1/s).
NORMALISED_KEYS = ("k1", "k2", "c", "u", "ct")
#: The Golden Car of the IRI (Sayers, Gillespie and Queiroz 1986, World Bank Technical
#: Paper 45; ASTM E1926): k1 = 653, k2 = 63.3, c = 6, u = 0.15, no tyre damping.
GOLDEN_CAR = {"k1": 653.0, "k2": 63.3, "c": 6.0, "u": 0.15, "ct": 0.0}
_NORMALISED_POSITIVE = ("k1", "k2", "u")


@dataclass(frozen=True)
class QuarterCar:
    """Linear quarter-car model.

    Parameters
    ----------
    unsprung_mass : float
        Wheel mass m (kg), > 0.
    sprung_mass : float
        Body mass M carried by this wheel (kg), > 0.
    tyre_stiffness : float
        Tyre vertical stiffness k_m (N/m), > 0.
    tyre_damping : float
        Tyre damping c_m (N s/m), >= 0.
    suspension_stiffness : float
        Suspension spring rate k_M (N/m), > 0.
    suspension_damping : float
        Suspension damping c_M (N s/m), >= 0.

    Notes
    -----
    Responses: ``accel_unsprung`` = z_m'' and ``accel_sprung`` = z_M'' (m/s^2),
    ``suspension_deflection`` = z_M - z_m (m, positive in rebound/extension) and
    ``tyre_force`` = k_m (h - z_m) + c_m (h' - z_m') (N, the dynamic tyre load,
    positive in compression).
    """

    unsprung_mass: float
    sprung_mass: float
    tyre_stiffness: float
    tyre_damping: float
    suspension_stiffness: float
    suspension_damping: float

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _checked(f.name, getattr(self, f.name), "quarter car"))
        _check_physical(asdict(self), "quarter car")

    @classmethod
    def paper(cls) -> QuarterCar:
        """Return the model of the paper's Table 1 (a C-segment passenger car)."""
        return cls(
            unsprung_mass=50.0,
            sprung_mass=400.0,
            tyre_stiffness=138200.0,
            tyre_damping=220.0,
            suspension_stiffness=19300.0,
            suspension_damping=2500.0,
        )

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str = "quarter_car") -> QuarterCar:
        """Build a model from a mapping holding exactly the six parameter keys.

        Parameters
        ----------
        table : mapping
            Keys ``unsprung_mass``, ``sprung_mass``, ``tyre_stiffness``, ``tyre_damping``,
            ``suspension_stiffness``, ``suspension_damping`` (SI units).
        source : str
            Where the table came from (file and table name), used in error messages.

        Raises
        ------
        ConfigError
            On a missing or unknown key, a non-number, a non-positive mass or stiffness or
            a negative damping; the message names ``source`` and the key.
        """
        names = [f.name for f in fields(cls)]
        unknown = [k for k in table if k not in names]
        if unknown:
            raise ConfigError(
                f"{source}: unknown key {unknown[0]!r} (expected exactly: {', '.join(names)})"
            )
        missing = [k for k in names if k not in table]
        if missing:
            raise ConfigError(f"{source}: missing key {missing[0]!r}")
        values = {key: _checked(key, table[key], source) for key in names}
        _check_physical(values, source)
        return cls(**values)

    def to_dict(self) -> dict[str, float]:
        """Return the six parameters as a plain dict (SI units)."""
        return asdict(self)

    @classmethod
    def from_normalised(
        cls, k1: float, k2: float, c: float, u: float, ct: float = 0.0, sprung_mass: float = 1.0
    ) -> QuarterCar:
        """Build a model from the parameters per unit sprung mass (the Golden-Car form).

        Kinematic signals (accelerations, travel, the road) fix only these ratios; a
        sprung mass (kg) makes the model SI, which only a force channel can tell.

        Parameters
        ----------
        k1 : float
            Tyre stiffness over the sprung mass, k_m / M (1/s^2), > 0.
        k2 : float
            Suspension stiffness over the sprung mass, k_M / M (1/s^2), > 0.
        c : float
            Suspension damping over the sprung mass, c_M / M (1/s), >= 0.
        u : float
            Unsprung over sprung mass, m / M, > 0.
        ct : float
            Tyre damping over the sprung mass, c_m / M (1/s), >= 0.
        sprung_mass : float
            M (kg); 1 gives the normalised model itself.
        """
        values = {"k1": k1, "k2": k2, "c": c, "u": u, "ct": ct, "sprung_mass": sprung_mass}
        for key, value in values.items():
            values[key] = _checked_normalised(key, value, "golden car")
        big_m = values["sprung_mass"]
        return cls(
            unsprung_mass=values["u"] * big_m, sprung_mass=big_m,
            tyre_stiffness=values["k1"] * big_m, tyre_damping=values["ct"] * big_m,
            suspension_stiffness=values["k2"] * big_m, suspension_damping=values["c"] * big_m,
        )  # fmt: skip

    @classmethod
    def golden_car(cls, sprung_mass: float = 1.0) -> QuarterCar:
        """The IRI's reference quarter car (:data:`GOLDEN_CAR`), per unit sprung mass.

        Parameters
        ----------
        sprung_mass : float
            M (kg); 1 by default (the normalised car).
        """
        return cls.from_normalised(**GOLDEN_CAR, sprung_mass=sprung_mass)

    @classmethod
    def from_golden_car_mapping(
        cls, table: Mapping[str, object], source: str = "golden_car"
    ) -> QuarterCar:
        """Build a model from a ``[golden_car]`` table.

        Parameters
        ----------
        table : mapping
            Keys ``k1``, ``k2``, ``c``, ``u`` and optionally ``ct`` (0) and
            ``sprung_mass`` (kg, 1): see :meth:`from_normalised`.
        source : str
            Where the table came from, for error messages.

        Raises
        ------
        ConfigError
            On a missing or unknown key or a bad value, naming ``source`` and the key.
        """
        allowed = (*NORMALISED_KEYS, "sprung_mass")
        unknown = [k for k in table if k not in allowed]
        if unknown:
            raise ConfigError(
                f"{source}: unknown key {unknown[0]!r} (expected k1, k2, c, u and optionally "
                "ct, sprung_mass)"
            )
        missing = [k for k in ("k1", "k2", "c", "u") if k not in table]
        if missing:
            raise ConfigError(f"{source}: missing key {missing[0]!r}")
        values = {k: _checked_normalised(k, v, source) for k, v in table.items()}
        return cls.from_normalised(**values)

    def normalised(self) -> dict[str, float]:
        """The parameters per unit sprung mass: ``k1``, ``k2``, ``c``, ``u``, ``ct``."""
        big_m = self.sprung_mass
        return {
            "k1": self.tyre_stiffness / big_m, "k2": self.suspension_stiffness / big_m,
            "c": self.suspension_damping / big_m, "u": self.unsprung_mass / big_m,
            "ct": self.tyre_damping / big_m,
        }  # fmt: skip

    # ------------------------------------------------------------------ linear algebra
    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Continuous state-space matrices ``(A, B, C, D)``.

        State ``[z_M, z_M', z_m, z_m']`` (m, m/s), input ``[h, h']`` (m, m/s), outputs
        in the order of :data:`RESPONSE_NAMES`.
        """
        m, M = self.unsprung_mass, self.sprung_mass
        km, cm = self.tyre_stiffness, self.tyre_damping
        kM, cM = self.suspension_stiffness, self.suspension_damping
        a = np.array(
            [
                [0.0, 1.0, 0.0, 0.0],
                [-kM / M, -cM / M, kM / M, cM / M],
                [0.0, 0.0, 0.0, 1.0],
                [kM / m, cM / m, -(kM + km) / m, -(cM + cm) / m],
            ]
        )
        b = np.zeros((4, 2))
        b[3] = [km / m, cm / m]
        c = np.array(
            [
                a[3],
                a[1],
                [1.0, 0.0, -1.0, 0.0],
                [0.0, 0.0, -km, -cm],
            ]
        )
        d = np.array([b[3], [0.0, 0.0], [0.0, 0.0], [km, cm]])
        return a, b, c, d

    def frequency_response(self, frequency_hz: np.ndarray | float) -> dict[str, np.ndarray]:
        """Complex frequency responses from the excitation h to every response.

        Computed from the closed-form Laplace solution of the two equations of motion
        (independent of :meth:`state_space`), with h' = s h.

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies (Hz).

        Returns
        -------
        dict
            ``unsprung_displacement`` (z_m/h, 1), ``sprung_displacement`` (z_M/h) and
            every name of :data:`RESPONSE_NAMES` (per metre of excitation).
        """
        s = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
        m, M = self.unsprung_mass, self.sprung_mass
        km, cm = self.tyre_stiffness, self.tyre_damping
        kM, cM = self.suspension_stiffness, self.suspension_damping
        body = M * s**2 + cM * s + kM
        coupling = cM * s + kM
        tyre = cm * s + km
        wheel = tyre * body / (body * (m * s**2 + (cM + cm) * s + kM + km) - coupling**2)
        sprung = coupling / body * wheel
        return {
            "unsprung_displacement": wheel,
            "sprung_displacement": sprung,
            "accel_unsprung": s**2 * wheel,
            "accel_sprung": s**2 * sprung,
            "suspension_deflection": sprung - wheel,
            "tyre_force": tyre * (1.0 - wheel),
        }

    def natural_frequencies_hz(self) -> tuple[float, float]:
        """Damped natural frequencies (Hz) of the body and wheel-hop modes, ascending."""
        a = self.state_space()[0]
        eig = np.linalg.eigvals(a)
        freqs = sorted({round(abs(e.imag) / (2 * np.pi), 9) for e in eig if abs(e.imag) > 0})
        if len(freqs) < 2:  # an overdamped mode: fall back to undamped estimates
            m, M = self.unsprung_mass, self.sprung_mass
            km, kM = self.tyre_stiffness, self.suspension_stiffness
            return (
                math.sqrt(kM * km / (kM + km) / M) / (2 * math.pi),
                math.sqrt((kM + km) / m) / (2 * math.pi),
            )
        return freqs[0], freqs[-1]


#: The undamped wheel-hop and body frequencies (Hz) a vehicle's quarter car has between:
#: outside, a mass or a stiffness is off by orders of magnitude (a simulation with an
#: unsprung mass of 1e-300 kg gave NaN), whatever the vehicle.
NATURAL_HZ_RANGE = (1e-3, 1e4)


def _check_physical(values: Mapping[str, float], source: str) -> None:
    """Refuse parameters whose natural frequencies no vehicle has, naming the mass."""
    low, high = NATURAL_HZ_RANGE
    km, kM = values["tyre_stiffness"], values["suspension_stiffness"]
    for mass_key, stiffness, mode in (("unsprung_mass", km + kM, "wheel-hop"),
                                      ("sprung_mass", kM * km / (kM + km), "body")):  # fmt: skip
        mass = values[mass_key]
        with np.errstate(all="ignore"):
            hz = math.sqrt(stiffness / mass) / (2 * math.pi) if mass > 0 else math.inf
        if not (low <= hz <= high):
            raise ConfigError(f"{source}: key {mass_key!r} = {mass!r} kg makes the {mode} "
                              f"frequency {hz:.3g} Hz, no vehicle's ({low:g}-{high:g} Hz): "
                              f"check its unit and value")  # fmt: skip


def _checked_normalised(key: str, value: object, source: str) -> float:
    """Validate one normalised parameter (or the sprung mass) and return it as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(f"{source}: key {key!r} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(f"{source}: key {key!r} must be finite, got {value!r}")
    if key in (*_NORMALISED_POSITIVE, "sprung_mass") and number <= 0:
        raise ConfigError(f"{source}: key {key!r} must be positive, got {value!r}")
    if number < 0:
        raise ConfigError(f"{source}: key {key!r} must not be negative, got {value!r}")
    return number


def _checked(key: str, value: object, source: str) -> float:
    """Validate one model parameter and return it as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(f"{source}: key {key!r} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(f"{source}: key {key!r} must be finite, got {value!r}")
    if key in _POSITIVE and number <= 0:
        raise ConfigError(f"{source}: key {key!r} must be positive, got {value!r}")
    if key not in _POSITIVE and number < 0:
        raise ConfigError(f"{source}: key {key!r} must not be negative, got {value!r}")
    return number
