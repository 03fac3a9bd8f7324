"""What a quarter car's parameters are known to: the fitted ones' covariance and the
assumed ones' physical range.

``identify`` fits some of the normalised parameters (k1, k2, c, u, ct per unit sprung
mass) and takes the others from a prior (the Golden Car): a band that treats the assumed
ones as exact is a band of the noise only. :class:`ModelUncertainty` carries both parts:

- the fitted parameters' covariance, of their natural logarithms (the fit is made in log
  space, so a draw is positive), from the fit's Jacobian and residual;
- each assumed parameter's range over the cars a quarter-car model is used for,
  passenger car to light truck (:data:`ASSUMED_RANGES`), drawn uniformly.

A model file holds it in an ``[uncertainty]`` table (:mod:`equiroad.io.model_file`).
:meth:`ModelUncertainty.draws` gives the models :mod:`equiroad.methods.evidence.model_band`
propagates into a reconstruction's band.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from equiroad.errors import ConfigError
from equiroad.models.quarter_car import NORMALISED_KEYS, QuarterCar

__all__ = [
    "ASSUMED_RANGES",
    "ModelUncertainty",
    "check_log_covariance",
    "drawn_values",
    "ranges_for",
    "read_uncertainty_table",
    "uncertainty_mapping",
]

#: Each normalised parameter's range, passenger car to light truck (per unit sprung
#: mass): the span of Table 1's car (k1 346, k2 48, c 6.3, u 0.125, ct 0.55), a 42/395.5
#: kg passenger car (607, 71, 7.1, 0.106, 0.38), a 45/550 kg SUV (382, 60, 5.6, 0.082,
#: 0.27), a 100/1000 kg light truck (600, 100, 8, 0.1, 0.5) and the Golden Car (653,
#: 63.3, 6, 0.15, 0), widened by a quarter for cars beyond these. Without the widening
#: a car at the far end from the Golden-Car prior (Table 1's, k1 346 against 653) was
#: covered 75 % of the time by its +-2 sigma band; with it 94.7 % (docs/guide/commands.md).
ASSUMED_RANGES: dict[str, tuple[float, float]] = {
    "k1": (250.0, 820.0),
    "k2": (35.0, 125.0),
    "c": (4.0, 10.0),
    "u": (0.06, 0.19),
    "ct": (0.0, 0.7),
}


@dataclass(frozen=True)
class ModelUncertainty:
    """The uncertainty of a normalised quarter car's parameters (module notes).

    Attributes
    ----------
    fitted : tuple of str
        The parameters whose log covariance is given, in its order.
    log_covariance : ndarray, shape (len(fitted), len(fitted))
        Covariance of their natural logarithms.
    assumed : dict
        Parameter -> (low, high): the range an assumed one may take.
    """

    fitted: tuple[str, ...]
    log_covariance: np.ndarray = field(repr=False)
    assumed: dict[str, tuple[float, float]] = field(default_factory=dict)

    @classmethod
    def from_mapping(cls, table: Mapping[str, object], source: str) -> ModelUncertainty:
        """From a model file's ``[uncertainty]`` table; every fault one line naming it.

        Parameters
        ----------
        table : mapping
            ``parameters`` (list of names), ``log_covariance`` (list of rows) and
            optionally ``assumed`` (a table of name -> [low, high]).
        source : str
            The file and table, for messages.

        Raises
        ------
        ConfigError
            For an unknown key or parameter, a covariance that does not match its
            parameters or is not symmetric positive semi-definite, or a bad range.
        """

        def check_names(names: list[str]) -> None:
            bad = [n for n in names if n not in NORMALISED_KEYS]
            if bad or len(set(names)) != len(names):
                raise ConfigError(f"{source}: parameters: "
                                  f"{bad[0] if bad else 'a repeated name'!r} (choose from "
                                  f"{', '.join(NORMALISED_KEYS)}, each once)")  # fmt: skip

        def check_assumed(key: str, names: list[str]) -> None:
            if key not in NORMALISED_KEYS or key in names:
                why = "is also fitted" if key in names else "is no parameter"
                raise ConfigError(f"{source}: assumed: {key!r} {why}")

        return cls(*read_uncertainty_table(table, source, check_names, check_assumed))

    def as_mapping(self) -> dict[str, object]:
        """The ``[uncertainty]`` table's content (:meth:`from_mapping` reads it back)."""
        return uncertainty_mapping(self.fitted, self.log_covariance, self.assumed)

    def draws(self, model: QuarterCar, count: int, seed: int = 0) -> list[QuarterCar]:
        """``count`` models drawn about ``model``: the fitted parameters from their log
        covariance, the assumed ones uniformly over their range; the sprung mass kept.

        Parameters
        ----------
        model : QuarterCar
            The identified car (its parameters are the draws' centre).
        count : int
            How many.
        seed : int
            Random seed.
        """
        rng = np.random.default_rng(seed)
        centre = model.normalised()
        mass = model.sprung_mass
        out = []
        for _ in range(count):
            values = centre | drawn_values(rng, centre, self.fitted, self.log_covariance,
                                           self.assumed)  # fmt: skip
            out.append(QuarterCar.from_normalised(**values, sprung_mass=mass))
        return out


def read_uncertainty_table(
    table: Mapping[str, object],
    source: str,
    check_names: Callable[[list[str]], None],
    check_assumed: Callable[[str, list[str]], None],
) -> tuple[tuple[str, ...], np.ndarray, dict[str, tuple[float, float]]]:
    """An ``[uncertainty]`` table's fitted names, log covariance and assumed ranges, each
    fault one line naming ``source``: what a quarter car's and a whole car's share.

    Parameters
    ----------
    table : mapping
        ``parameters``, ``log_covariance`` and optionally ``assumed``.
    source : str
        The file and table, for messages.
    check_names : callable
        ``check_names(names)`` refuses fitted names that are not the model's.
    check_assumed : callable
        ``check_assumed(key, names)`` refuses an assumed name that is not the model's, or
        is fitted too.

    Raises
    ------
    ConfigError
    """
    unknown = [k for k in table if k not in ("parameters", "log_covariance", "assumed")]
    if unknown:
        raise ConfigError(f"{source}: unknown key {unknown[0]!r} (expected parameters, "
                          f"log_covariance, assumed)")  # fmt: skip
    names = table.get("parameters", [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ConfigError(f"{source}: parameters: must be a list of parameter names")
    check_names(names)
    rows = table.get("log_covariance", [])
    try:
        covariance = np.array(rows, dtype=float).reshape(len(names), len(names))
    except (TypeError, ValueError):
        shape = np.shape(rows) if isinstance(rows, list) else type(rows).__name__
        raise ConfigError(f"{source}: log_covariance: must be a {len(names)} x "
                          f"{len(names)} table of numbers for parameters "
                          f"{names}, got {shape}") from None  # fmt: skip
    check_log_covariance(covariance, source)
    assumed_table = table.get("assumed", {})
    if not isinstance(assumed_table, Mapping):
        raise ConfigError(f"{source}: assumed: must be a table of name = [low, high]")
    assumed: dict[str, tuple[float, float]] = {}
    for key, pair in assumed_table.items():
        check_assumed(key, names)
        try:
            low, high = (float(v) for v in pair)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise ConfigError(f"{source}: assumed: {key}: must be [low, high], got "
                              f"{pair!r}") from None  # fmt: skip
        if not (np.isfinite(low) and np.isfinite(high) and 0 <= low <= high):
            raise ConfigError(f"{source}: assumed: {key}: [{low:g}, {high:g}] is no range "
                              f"(0 <= low <= high)")  # fmt: skip
        assumed[key] = (low, high)
    return tuple(names), covariance, assumed


def uncertainty_mapping(
    fitted: Sequence[str], log_covariance: np.ndarray, assumed: Mapping[str, tuple[float, float]]
) -> dict[str, object]:
    """An ``[uncertainty]`` table's content (:func:`read_uncertainty_table` reads it back).

    Parameters
    ----------
    fitted, log_covariance, assumed
        The fitted names, their log covariance and the assumed ranges.
    """
    return {
        "parameters": list(fitted),
        "log_covariance": [[float(v) for v in row] for row in log_covariance],
        "assumed": {k: [float(lo), float(hi)] for k, (lo, hi) in assumed.items()},
    }


def drawn_values(
    rng: np.random.Generator,
    centre: Mapping[str, float],
    fitted: Sequence[str],
    log_covariance: np.ndarray,
    assumed: Mapping[str, tuple[float, float]],
) -> dict[str, float]:
    """One draw: the fitted parameters about ``centre`` from their log covariance, the
    assumed ones uniformly over their range.

    Parameters
    ----------
    rng : Generator
        The random source.
    centre : mapping
        The fitted parameters' values at the centre.
    fitted, log_covariance, assumed
        As for :func:`uncertainty_mapping`.
    """
    values: dict[str, float] = {}
    if fitted:
        shift = rng.multivariate_normal(np.zeros(len(fitted)), log_covariance, method="eigh")
        for name, step in zip(fitted, shift, strict=True):
            values[name] = centre[name] * float(np.exp(step))
    for name, (low, high) in assumed.items():
        values[name] = float(rng.uniform(low, high))
    return values


def check_log_covariance(covariance: np.ndarray, source: str) -> None:
    """Refuse, in one line naming ``source``, a covariance that is not finite, symmetric
    and positive semi-definite.

    Parameters
    ----------
    covariance : ndarray
        A square matrix.
    source : str
        The file and table, for messages.

    Raises
    ------
    ConfigError
    """
    if not np.all(np.isfinite(covariance)):
        raise ConfigError(f"{source}: log_covariance: not every entry is a finite number")
    if covariance.size == 0:
        return
    scale = float(np.max(np.abs(covariance))) or 1.0
    if not np.allclose(covariance, covariance.T, rtol=0, atol=1e-9 * scale):
        i, j = np.unravel_index(np.argmax(np.abs(covariance - covariance.T)), covariance.shape)
        raise ConfigError(f"{source}: log_covariance: not symmetric (row {i + 1}, column "
                          f"{j + 1}: {covariance[i, j]:.6g} against "
                          f"{covariance[j, i]:.6g})")  # fmt: skip
    lowest = float(np.min(np.linalg.eigvalsh(covariance)))
    if lowest < -1e-9 * scale:
        raise ConfigError(f"{source}: log_covariance: not positive semi-definite (an "
                          f"eigenvalue of {lowest:.3g})")  # fmt: skip


def ranges_for(names: Sequence[str]) -> dict[str, tuple[float, float]]:
    """:data:`ASSUMED_RANGES` of ``names``.

    Parameters
    ----------
    names : sequence of str
        Normalised parameters.
    """
    return {n: ASSUMED_RANGES[n] for n in names}
