"""Vehicle model files (TOML) with a ``[quarter_car]`` table (SI) or a ``[golden_car]``
table (the parameters per unit sprung mass, optionally with ``sprung_mass``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import ConfigError
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.uncertainty import ModelUncertainty

__all__ = [
    "VEHICLE_TABLES",
    "golden_car_text",
    "load_model",
    "load_model_or_default",
    "load_model_uncertainty",
    "load_models",
    "load_models_or_default",
    "load_vehicle",
    "load_vehicle_or_default",
    "load_vehicle_uncertainty",
    "state_space_of",
    "state_space_text",
    "vehicle_model_text",
]

#: The tables that each hold a vehicle (a file holds one).
VEHICLE_TABLES = ("quarter_car", "golden_car", "half_car", "full_car", "state_space")


def load_models(path: str | Path) -> dict:
    """All models of a file: ``{"default": model, "<channel>": model, ...}``.

    Channel tables ``[quarter_car.FL]`` beside the shared ``[quarter_car]`` keys override
    any of those keys for that channel (e.g. a heavier front corner).

    Parameters
    ----------
    path : str or Path
        The model file (TOML).
    """
    p = Path(path)
    doc = _document(p)
    if "half_car" in doc or "full_car" in doc:
        kind = "half_car" if "half_car" in doc else "full_car"
        raise ConfigError(f"{p}: a [{kind}] is taken by simulate, reconstruct, tune "
                          f"--analytic and identify --prior; this command runs quarter cars: "
                          f"give a [quarter_car] per corner ([quarter_car.FL]...)")  # fmt: skip
    shared, per_channel = _split(p, doc)
    default = _build(p, doc, shared, "[quarter_car]")
    models = {"default": default}
    for name, table in per_channel.items():
        models[name] = _build(p, doc, shared | table, f"[quarter_car.{name}]")
    return models


def _split(p: Path, doc: dict) -> tuple[dict, dict]:
    if "state_space" in doc:
        return doc["state_space"], {}
    table = doc["quarter_car"] if "quarter_car" in doc else doc["golden_car"]
    shared = {k: v for k, v in table.items() if not isinstance(v, dict)}
    per_channel = {k: v for k, v in table.items() if isinstance(v, dict)}
    return shared, per_channel


def _build(p: Path, doc: dict, table: dict, label: str):
    if "state_space" in doc:
        return state_space_of(p, table)
    if "golden_car" in doc:
        label = label.replace("quarter_car", "golden_car")
        base = QuarterCar.from_golden_car_mapping(table, source=f"{p}: {label}")
    else:
        base = QuarterCar.from_mapping(table, source=f"{p}: {label}")
    if "nonlinear" not in doc:
        return base
    if not isinstance(doc["nonlinear"], dict):
        raise ConfigError(f"{p}: 'nonlinear' must be a table")
    return NonlinearQuarterCar.from_mapping(base, doc["nonlinear"], source=f"{p}: [nonlinear]")


def _document(p: Path) -> dict:
    from equiroad.io.documents import read_toml

    doc = read_toml(p, "model file")
    tables = [k for k in VEHICLE_TABLES if k in doc]
    if len(tables) > 1:
        raise ConfigError(f"{p}: both [{tables[0]}] and [{tables[1]}]; give one of them")
    if not tables or not isinstance(doc[tables[0]], dict):
        raise ConfigError(f"{p}: missing [quarter_car] (or [golden_car], [half_car], "
                          f"[full_car]) table")  # fmt: skip
    known = (*VEHICLE_TABLES, "nonlinear", "reconstruct", "uncertainty")
    others = [k for k in doc if k not in known]
    if others:
        raise ConfigError(
            f"{p}: unknown table or key {others[0]!r} "
            "(expected [quarter_car], [golden_car], [half_car] or [full_car], [nonlinear], "
            "[uncertainty], [reconstruct])"
        )
    if tables[0] == "state_space" and "nonlinear" in doc:
        raise ConfigError(f"{p}: [nonlinear] is a quarter car's; a [state_space] is linear")
    if tables[0] in ("half_car", "full_car") and "nonlinear" in doc:
        raise ConfigError(f"{p}: [nonlinear] is a quarter car's; a {tables[0]} is linear")
    if "uncertainty" in doc:
        if tables[0] not in ("golden_car", "half_car", "full_car") or not isinstance(
            doc["uncertainty"], dict
        ):
            raise ConfigError(f"{p}: [uncertainty] is a table of a [golden_car]'s, "
                              f"[half_car]'s or [full_car]'s parameters")  # fmt: skip
        if tables[0] == "golden_car":
            ModelUncertainty.from_mapping(doc["uncertainty"], f"{p}: [uncertainty]")
    return doc


#: The keys of a ``[state_space]`` table, and those it may leave out.
STATE_SPACE_KEYS = ("A", "B", "C", "D", "E", "responses", "band_hz", "error_pct")
_STATE_SPACE_OPTIONAL = ("E", "error_pct")


def state_space_of(p: Path, table: dict) -> Any:
    """A ``[state_space]`` table as a :class:`~equiroad.models.state_space.StateSpaceModel`,
    every fault one line naming the file and the key.

    Parameters
    ----------
    p : Path
        The file, for messages.
    table : dict
        The table.
    """
    from equiroad.errors import InputError
    from equiroad.models.state_space import StateSpaceModel

    unknown = [k for k in table if k not in STATE_SPACE_KEYS]
    missing = [k for k in STATE_SPACE_KEYS if k not in table and k not in _STATE_SPACE_OPTIONAL]
    if unknown or missing:
        what = f"unknown key {unknown[0]!r}" if unknown else f"missing key {missing[0]!r}"
        raise ConfigError(f"{p}: [state_space]: {what} (keys: {', '.join(STATE_SPACE_KEYS)})")
    try:
        arrays = {k: np.asarray(table[k], dtype=float) for k in ("A", "B", "C", "D")}
        rate = np.asarray(table["E"], dtype=float) if "E" in table else None
        band = tuple(float(v) for v in table["band_hz"])
        errors = {str(k): float(v) for k, v in dict(table.get("error_pct", {})).items()}
        responses = tuple(str(r) for r in table["responses"])
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{p}: [state_space]: not numbers of the right shape ({exc})") from None
    if len(band) != 2:
        raise ConfigError(f"{p}: [state_space]: band_hz must be [LO, HI] in Hz")
    try:
        return StateSpaceModel(arrays["A"], arrays["B"], arrays["C"], arrays["D"], responses,
                               band, errors, e=rate)  # fmt: skip
    except InputError as exc:
        raise ConfigError(f"{p}: [state_space] {exc}") from None


def state_space_text(model: Any, comments: list[str] | None = None) -> str:
    """A model file's text with a ``[state_space]`` table: the model from data.

    Parameters
    ----------
    model : StateSpaceModel
        The model.
    comments : list of str, optional
        Lines of provenance, written as TOML comments.
    """
    import json

    def row(values) -> str:
        return "[" + ", ".join(repr(float(v)) for v in values) + "]"

    table = model.to_dict()
    lines = [f"# {c}" for c in comments or []]
    lines.append("# x' = A x + B h, y = C x + D h + E h' (SI; rows in the order of responses);")
    lines.append("# valid in band_hz; error_pct: each response's held-out in-band error (%)")
    lines.append("[state_space]")
    lines.append("responses = " + json.dumps(table["responses"]))
    lines.append("band_hz = " + row(table["band_hz"]))
    for key in ("A", "C"):
        lines.append(f"{key} = [")
        lines += [f"    {row(r)}," for r in table[key]]
        lines.append("]")
    for key in ("B", "D", "E"):
        lines.append(f"{key} = {row(table[key])}")
    errors = ", ".join(f"{json.dumps(k)} = {float(v)!r}" for k, v in table["error_pct"].items())
    lines.append("error_pct = {" + errors + "}")
    return "\n".join(lines) + "\n"


def load_model_uncertainty(path: str | Path) -> ModelUncertainty | None:
    """The ``[uncertainty]`` table of a model file, or None where it has none.

    Parameters
    ----------
    path : str or Path
        The model file.

    Returns
    -------
    ModelUncertainty or None
        :class:`~equiroad.models.uncertainty.ModelUncertainty`.
    """
    p = Path(path)
    doc = _document(p)
    if "uncertainty" not in doc:
        return None
    return ModelUncertainty.from_mapping(doc["uncertainty"], f"{p}: [uncertainty]")


def load_vehicle_uncertainty(path: str | Path) -> Any:
    """The ``[uncertainty]`` table of a half or full car's model file, or None where it
    has none.

    Parameters
    ----------
    path : str or Path
        The model file.

    Returns
    -------
    VehicleUncertainty or None
        :class:`~equiroad.models.vehicle_uncertainty.VehicleUncertainty`.

    Raises
    ------
    ConfigError
        One line naming the file for a bad table, or a name that is no parameter of its
        car.
    """
    from equiroad.models.vehicle_uncertainty import VehicleUncertainty

    p = Path(path)
    doc = _document(p)
    if "uncertainty" not in doc:
        return None
    car = load_vehicle(p)
    return VehicleUncertainty.from_mapping(doc["uncertainty"], f"{p}: [uncertainty]", car)


def load_model(path: str | Path) -> QuarterCar | NonlinearQuarterCar:
    """Load a vehicle model from a TOML file.

    The file holds one ``[quarter_car]`` table with exactly the keys ``unsprung_mass``,
    ``sprung_mass`` (kg), ``tyre_stiffness``, ``suspension_stiffness`` (N/m),
    ``tyre_damping``, ``suspension_damping`` (N s/m), and optionally a ``[nonlinear]``
    table (keys in :data:`equiroad.models.nonlinear.NONLINEAR_KEYS`) that makes it a
    :class:`~equiroad.models.nonlinear.NonlinearQuarterCar`. Channel tables
    (``[quarter_car.FL]``) are checked as :func:`load_models` checks them, and a warning
    says they are not used: a one-model command takes ``[quarter_car]``.

    Parameters
    ----------
    path : str or Path
        The model file (TOML).

    Raises
    ------
    ConfigError
        Naming the file and key for a missing file, a TOML syntax error, a missing
        table, or any bad key (see :meth:`QuarterCar.from_mapping`), in any table.
    """
    models = load_models(path)
    extra = [name for name in models if name != "default"]
    if extra:
        import warnings

        from equiroad.errors import InputWarning

        warnings.warn(
            f"{path}: one model is used, [quarter_car]; the channel tables "
            f"({', '.join(extra)}) are for per-channel commands (reconstruct, batch)",
            InputWarning, stacklevel=2,
        )  # fmt: skip
    return models["default"]


def load_vehicle(path: str | Path) -> Any:
    """The vehicle of a model file: a quarter car (as :func:`load_model`), or a
    :class:`~equiroad.models.vehicle.HalfCar` or :class:`~equiroad.models.vehicle.FullCar`
    from a ``[half_car]`` or ``[full_car]`` table.

    Parameters
    ----------
    path : str or Path
        The model file (TOML).
    """
    from equiroad.models.vehicle import FullCar, HalfCar

    p = Path(path)
    doc = _document(p)
    if "full_car" not in doc and "half_car" not in doc:
        return load_model(p)
    car = (FullCar.from_mapping(doc["full_car"], str(p)) if "full_car" in doc
           else HalfCar.from_mapping(doc["half_car"], str(p)))  # fmt: skip
    if "uncertainty" in doc:  # checked against the car it describes
        from equiroad.models.vehicle_uncertainty import VehicleUncertainty

        VehicleUncertainty.from_mapping(doc["uncertainty"], f"{p}: [uncertainty]", car)
    return car


def load_vehicle_or_default(path: str | Path | None) -> Any:
    """:func:`load_vehicle`, or the paper's car (Table 1) when ``path`` is None.

    Parameters
    ----------
    path : str or Path or None
        The file.
    """
    return QuarterCar.paper() if path is None else load_vehicle(path)


def load_model_or_default(path: str | Path | None) -> QuarterCar | NonlinearQuarterCar:
    """The model of a model file, or the paper's car (Table 1) when ``path`` is None.

    Parameters
    ----------
    path : str or Path or None
        The file.
    """
    return QuarterCar.paper() if path is None else load_model(path)


def load_models_or_default(path: str | Path | None) -> dict:
    """Every model of a model file by channel name, or ``{"default": paper's car}``.

    Parameters
    ----------
    path : str or Path or None
        The file.
    """
    return {"default": QuarterCar.paper()} if path is None else load_models(path)


def golden_car_text(
    parameters: dict[str, float], comments: list[str] | None = None, uncertainty: Any = None
) -> str:
    """A model file's text with a ``[golden_car]`` table (``k1``, ``k2``, ``c``, ``u``,
    ``ct`` and, when given, ``sprung_mass``), ``#`` comment lines first, and an
    ``[uncertainty]`` table when given.

    Parameters
    ----------
    parameters : dict
        The normalised parameters, and optionally ``sprung_mass`` (kg).
    comments : list of str, optional
        Lines for the file's head (what was fitted, from what).
    uncertainty : ModelUncertainty, optional
        The fitted parameters' log covariance and the assumed ones' ranges.
    """
    lines = [f"# {c}" for c in comments or []]
    lines.append("[golden_car]")
    for key in ("k1", "k2", "c", "u", "ct", "sprung_mass"):
        if key in parameters:
            lines.append(f"{key} = {float(parameters[key])!r}")
    if uncertainty is not None:
        lines += _uncertainty_lines(uncertainty, "(passenger car to light truck)")
    return "\n".join(lines) + "\n"


def _uncertainty_lines(uncertainty: Any, ranges: str) -> list[str]:
    """An ``[uncertainty]`` table's lines (its names quoted: a car's hold dots)."""
    import json

    table = uncertainty.as_mapping()
    lines = ["", "# the fitted parameters' covariance, of their natural logarithms, and",
             f"# the range each assumed one may take {ranges}",
             "[uncertainty]",
             "parameters = [" + ", ".join(json.dumps(n) for n in table["parameters"]) + "]",
             "log_covariance = ["]  # fmt: skip
    lines += ["    [" + ", ".join(f"{v!r}" for v in row) + "]," for row in table["log_covariance"]]
    lines.append("]")
    if table["assumed"]:
        lines.append("[uncertainty.assumed]")
        lines += [f"{json.dumps(k)} = [{lo!r}, {hi!r}]" for k, (lo, hi) in table["assumed"].items()]
    return lines


def vehicle_model_text(car: Any, comments: list[str] | None = None, uncertainty: Any = None) -> str:
    """A model file's text with a ``[half_car]`` or ``[full_car]`` table: the body's
    keys, each corner's own table, the accelerometers; ``#`` comment lines first, and an
    ``[uncertainty]`` table when given.

    Parameters
    ----------
    car : HalfCar or FullCar
        The car.
    comments : list of str, optional
        Lines for the file's head.
    uncertainty : VehicleUncertainty, optional
        The fitted parameters' log covariance (per unit sprung mass) and the assumed
        ones' ranges (SI).
    """
    import json
    from dataclasses import fields

    from equiroad.models.vehicle import FullCar

    label = "full_car" if isinstance(car, FullCar) else "half_car"
    lines = [f"# {c}" for c in comments or []]
    lines.append(f"[{label}]")
    for f in fields(car):
        value = getattr(car, f.name)
        if isinstance(value, float):
            lines.append(f"{f.name} = {value!r}")
    for corner, parts in car.corners.items():
        lines.append(f"[{label}.{corner}]")
        lines += [f"{key} = {float(value)!r}" for key, value in vars(parts).items()]
    for point in car.accelerometers:
        lines += [f"[[{label}.accelerometer]]", f"name = {json.dumps(point.name)}",
                  f"x = {point.x!r}"]  # fmt: skip
        if label == "full_car":
            lines.append(f"y = {point.y!r}")
    if uncertainty is not None:
        lines += _uncertainty_lines(
            uncertainty,
            "(SI: a passenger car's to a light truck's per unit mass, times the corner's load)",
        )
    return "\n".join(lines) + "\n"
