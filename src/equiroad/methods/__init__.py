"""Estimators of the kinematic excitation, behind one registry.

:func:`reconstruct` runs any registered estimator by name; :mod:`.registry` lists them,
with their options, units, and the models and targets they accept.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "PAPER_DT": "equiroad.methods.vrpc_common",
    "PAPER_GAINS": "equiroad.methods.vrpc_common",
    "Estimator": "equiroad.methods.registry",
    "UnknownOption": "equiroad.methods.registry",
    "describe_estimators": "equiroad.methods.registry",
    "estimator": "equiroad.methods.registry",
    "estimator_names": "equiroad.methods.registry",
    "estimators": "equiroad.methods.registry",
    "register_estimator": "equiroad.methods.registry",
    "reconstruct": "equiroad.methods.reconstruct",
    "Reconstruction": "equiroad.methods.result",
    "virtual_rpc": "equiroad.methods.vrpc",
    "model_inverse": "equiroad.methods.inverse",
    "iterative_rpc": "equiroad.methods.rpc",
    "kalman_smoother": "equiroad.methods.kalman",
    "closed_loop_response": "equiroad.methods.vrpc_response",
    "assess": "equiroad.methods.assessment",
    "causal_inverse": "equiroad.methods.inverse",
    "Conditioning": "equiroad.methods.conditioning",
    "implausibilities": "equiroad.methods.plausibility",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
