"""The estimator registry: one module per estimator, one line per module here.

An estimator is an :class:`Estimator`: its name, a one-line summary, its options (a
frozen dataclass whose fields carry defaults, units and help), which vehicle models and
which measured targets it accepts, and the function that runs it. A module holding an
estimator defines it as a module-level ``ESTIMATOR``; the built-in modules are named in
:data:`BUILTIN_MODULES`, and any other estimator is added at run time with
:func:`register_estimator`. :func:`equiroad.reconstruct` looks the method up here and
refuses an option that the method does not take.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from equiroad._registry import Registry
from equiroad.errors import InputError
from equiroad.options import check_options, describe_option, option

__all__ = [
    "BUILTIN_MODULES",
    "BUILTIN_SUMMARIES",
    "Estimator",
    "ProgressCallback",
    "UnknownOption",
    "describe_estimators",
    "estimator",
    "estimator_names",
    "estimators",
    "option",
    "register_estimator",
    "unregister_estimator",
]

#: Modules holding the built-in estimators (each with an ``ESTIMATOR``), in help order.
#: Adding a built-in estimator: its module, and one line here.
BUILTIN_MODULES: tuple[str, ...] = (
    "equiroad.methods.vrpc.loop",
    "equiroad.methods.inverse.causal",
    "equiroad.methods.rpc.iterative",
    "equiroad.methods.kalman.smoother",
)
#: The built-in estimators' one-line summaries, known without importing them (a command's
#: help; each module is imported when its method runs). A test holds them to the modules'.
BUILTIN_SUMMARIES: dict[str, str] = {
    "vrpc": "the paper's Virtual RPC: a quarter car in closed loop with a PID controller",
    "inverse": "the linear model inverted exactly, in one causal pass in time (or spectral)",
    "rpc": "iterative offline RPC against the model, as rigs do it",
    "kalman": "a Kalman filter and RTS smoother on the quarter car with a road model (offline)",
}


class UnknownOption(InputError):
    """An option that the chosen estimator does not take.

    Attributes
    ----------
    method : str
        The estimator.
    option : str
        The option given.
    valid : tuple of str
        The estimator's options.
    """

    def __init__(self, method: str, option: str, valid: tuple[str, ...]):
        self.method, self.option, self.valid = method, option, valid
        super().__init__(
            f"method {method!r} takes no option {option!r}; its options: "
            f"{', '.join(valid) or 'none'}",
            parameter=option,
        )


#: ``progress(samples_done, samples_total)``, called while a long estimator runs.
ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True)
class Estimator:
    """One estimator of the excitation.

    Attributes
    ----------
    name : str
        The ``method=`` / ``--method`` name (lower case).
    summary : str
        One line for help texts.
    options : type
        A frozen dataclass of the estimator's options, every field with a default
        (declared with :func:`option`).
    run : callable
        ``run(accel, fs, model, options, progress) -> Reconstruction``: ``accel`` the
        measured target (m/s^2) sampled at ``fs`` (Hz), ``model`` a vehicle model or
        None for the default, ``options`` an instance of :attr:`options`, ``progress``
        a :data:`ProgressCallback` or None.
    accepts_model : callable
        ``accepts_model(model) -> bool`` for a model that is not None.
    models : str
        The models it accepts, in words (for errors and help).
    targets : tuple of str
        The measured responses it can reconstruct from.
    multi_target : bool
        It takes several targets at once (``run(..., target=names)`` with one column of
        ``accel`` per name); otherwise one, passed as ``target=`` when it is not the
        wheel acceleration.
    in_loop : bool
        Its ``accel_simulated`` comes from inside a closed loop (an in-loop figure, not
        a re-simulation of the estimate).
    run_many : callable, optional
        ``run_many(accels, fs, models, options, progress) -> list of Reconstruction`` or
        None: the wheel channels of one record (one rate, one length) estimated
        together, each as ``run`` would (to rounding); None where it cannot (then each
        channel runs alone).
    run_unsimulated : callable, optional
        ``run`` without the re-simulation of the estimate (``accel_simulated`` NaN, the
        causal path of the wheel's target), for a caller that re-simulates the estimate
        it conditions (:func:`equiroad.reconstruct`); None where ``run`` serves.
    """

    name: str
    summary: str
    options: type
    run: Callable[..., Any]
    accepts_model: Callable[[Any], bool] = lambda model: True
    models: str = "any vehicle model"
    targets: tuple[str, ...] = ("accel_unsprung",)
    multi_target: bool = False
    in_loop: bool = False
    run_many: Callable[..., Any] | None = None
    run_unsimulated: Callable[..., Any] | None = None

    def option_names(self) -> tuple[str, ...]:
        """Names of the options, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(self.options))

    def defaults(self) -> dict[str, Any]:
        """Option name -> default value."""
        return {f.name: f.default for f in dataclasses.fields(self.options)}

    def make_options(self, given: Mapping[str, Any] | None = None) -> Any:
        """The options instance for ``given`` values (the rest at their defaults).

        Parameters
        ----------
        given : mapping, optional
            Option name -> value.

        Raises
        ------
        InputError
            For an option this estimator does not take; the message names the method
            and lists its options. ``parameter`` is the option's name.
        """
        given = dict(given or {})
        valid = self.option_names()
        for name in given:
            if name not in valid:
                raise UnknownOption(self.name, name, valid)
        return self.options(**check_options(self.options, given))

    def check_model(self, model: Any) -> None:
        """Refuse a model this estimator cannot use, naming the methods that can.

        Parameters
        ----------
        model : object
            A vehicle model, or None (the default model, always accepted).
        """
        if model is None or self.accepts_model(model):
            return
        usable = [e.name for e in estimators() if e.accepts_model(model)]
        raise InputError(
            f"method {self.name!r} needs {self.models}; for this model use: "
            f"{', '.join(usable) or 'none'} (it is a {type(model).__name__})",
            parameter="model",
        )

    def describe(self) -> dict[str, Any]:
        """The estimator as plain data: name, summary, models, targets and options."""
        return {
            "name": self.name,
            "summary": self.summary,
            "models": self.models,
            "targets": list(self.targets),
            "options": [describe_option(f) for f in dataclasses.fields(self.options)],
        }


_REGISTRY: Registry[Estimator] = Registry(
    "method",
    BUILTIN_MODULES,
    lambda module: (module.ESTIMATOR,),
    lambda spec: spec.name,
    {module.rsplit(".", 1)[1]: module for module in BUILTIN_MODULES},  # a module per name
)


def register_estimator(spec: Estimator, replace: bool = False) -> Estimator:
    """Add an estimator to the registry; ``spec`` is returned.

    Parameters
    ----------
    spec : Estimator
        The estimator; its name must be new unless ``replace``.
    replace : bool
        Replace an estimator of the same name.
    """
    if not (dataclasses.is_dataclass(spec.options) and isinstance(spec.options, type)):
        raise InputError("must be a dataclass type", parameter="options")
    missing = [
        f.name
        for f in dataclasses.fields(spec.options)
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    if missing:
        raise InputError(f"every option needs a default; {missing[0]!r} has none", "options")
    return _REGISTRY.add(spec, replace)


def unregister_estimator(name: str) -> None:
    """Remove an estimator registered at run time (for tests and plug-ins).

    Parameters
    ----------
    name : str
        The method's name.
    """
    _REGISTRY.remove(name)


def estimators() -> tuple[Estimator, ...]:
    """Every registered estimator, built-in ones first."""
    return _REGISTRY.all()


def estimator_names() -> tuple[str, ...]:
    """Names of every registered estimator."""
    return tuple(e.name for e in estimators())


def estimator(name: str) -> Estimator:
    """The estimator called ``name`` (case-insensitive).

    Parameters
    ----------
    name : str
        A method name.

    Raises
    ------
    InputError
        For an unknown name (``parameter`` is ``"method"``), listing the registered ones.
    """
    return _REGISTRY.get(name, "method", "available:")


def describe_estimators() -> list[dict[str, Any]]:
    """Every estimator as plain data (for ``equiroad methods`` and docs/guide/python.md)."""
    return [e.describe() for e in estimators()]
