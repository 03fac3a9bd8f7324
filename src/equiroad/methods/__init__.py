"""Estimators of the kinematic excitation, behind one registry.

:func:`reconstruct` runs any registered estimator by name; :mod:`.registry` lists them,
with their options, units, and the models and targets they accept.

One package per estimator family, each with its kernels and its whole car's form:
:mod:`.inverse`, :mod:`.kalman`, :mod:`.rpc`, :mod:`.vrpc`, :mod:`.identification`;
the shared :mod:`.conditioning` and :mod:`.evidence` (with :mod:`.verdict`); the
pipeline above them (:mod:`.reconstruct`, :mod:`.vehicle_reconstruct`, :mod:`.profile`,
:mod:`.streaming`), and below them all the result and the registry.
"""

from equiroad._lazy import lazy_exports, moved_modules

_EXPORTS = {
    "PAPER_DT": "equiroad.methods.vrpc.common",
    "PAPER_GAINS": "equiroad.methods.vrpc.common",
    "Estimator": "equiroad.methods.registry",
    "UnknownOption": "equiroad.methods.registry",
    "describe_estimators": "equiroad.methods.registry",
    "estimator": "equiroad.methods.registry",
    "estimator_names": "equiroad.methods.registry",
    "estimators": "equiroad.methods.registry",
    "register_estimator": "equiroad.methods.registry",
    "reconstruct": "equiroad.methods.reconstruct",
    "Reconstruction": "equiroad.methods.result",
    "virtual_rpc": "equiroad.methods.vrpc.loop",
    "model_inverse": "equiroad.methods.inverse.causal",
    "iterative_rpc": "equiroad.methods.rpc.iterative",
    "kalman_smoother": "equiroad.methods.kalman.smoother",
    "closed_loop_response": "equiroad.methods.vrpc.response",
    "assess": "equiroad.methods.evidence.assessment",
    "causal_inverse": "equiroad.methods.inverse.causal",
    "Conditioning": "equiroad.methods.conditioning.steps",
    "implausibilities": "equiroad.methods.evidence.plausibility",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

#: Where the modules of the flat ``methods`` went when it became one package per
#: estimator family (issue 32); the old names still import, with a DeprecationWarning.
MOVED = {
    "vehicle_inverse": "inverse.vehicle",
    "vehicle_spectral": "inverse.vehicle_spectral",
    "kalman_kernels": "kalman.kernels",
    "riccati": "kalman.riccati",
    "vehicle_kalman": "kalman.vehicle",
    "rpc_targets": "rpc.targets",
    "vehicle_rpc": "rpc.vehicle",
    "vrpc_common": "vrpc.common",
    "vrpc_lanes": "vrpc.lanes",
    "vrpc_protocol": "vrpc.protocol",
    "vrpc_response": "vrpc.response",
    "vrpc_state_space": "vrpc.state_space",
    "vrpc_targets": "vrpc.targets",
    "vehicle_vrpc": "vrpc.vehicle",
    "black_box": "identification.black_box",
    "vehicle_identification": "identification.vehicle",
    "frf_comparison": "identification.frf_comparison",
    "noise": "conditioning.noise",
    "regularisation": "conditioning.regularisation",
    "assessment": "evidence.assessment",
    "plausibility": "evidence.plausibility",
    "validation": "evidence.validation",
    "band": "evidence.band",
    "model_band": "evidence.model_band",
    "vehicle_band": "evidence.vehicle_band",
}
moved_modules(__name__, MOVED)
