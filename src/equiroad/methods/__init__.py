"""Estimators of the kinematic excitation, behind one registry.

:func:`reconstruct` runs any registered estimator by name; :mod:`.registry` lists them,
with their options, units, and the models and targets they accept.
"""

from equiroad.methods.reconstruct import reconstruct
from equiroad.methods.registry import (
    Estimator,
    describe_estimators,
    estimator,
    estimator_names,
    register_estimator,
)
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc import PAPER_DT, PAPER_GAINS, virtual_rpc

__all__ = [
    "PAPER_DT",
    "PAPER_GAINS",
    "Estimator",
    "Reconstruction",
    "describe_estimators",
    "estimator",
    "estimator_names",
    "reconstruct",
    "register_estimator",
    "virtual_rpc",
]
