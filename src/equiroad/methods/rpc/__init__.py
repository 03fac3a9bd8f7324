"""Iterative offline RPC: the wheel's, other targets' and the whole car's.

Against the model, as rigs do it (:mod:`.iterative`), the
iteration every drive update shares (:mod:`.iteration`), other targets (:mod:`.targets`)
and the whole car (:mod:`.vehicle`).

The names of the module this package replaced (``equiroad.methods.rpc``, now
:mod:`equiroad.methods.rpc.iterative`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "DEFAULT_HIGHPASS_HZ": "equiroad.methods.rpc.iterative",
    "DEFAULT_LOWPASS_HZ": "equiroad.methods.rpc.iterative",
    "DIVERGENCE_FACTOR": "equiroad.methods.rpc.iterative",
    "ESTIMATOR": "equiroad.methods.rpc.iterative",
    "MIN_COHERENCE": "equiroad.methods.rpc.iterative",
    "TAPER_S": "equiroad.methods.rpc.iterative",
    "RpcOptions": "equiroad.methods.rpc.iterative",
    "fit_quarter_car": "equiroad.methods.rpc.iterative",
    "identify_frf": "equiroad.methods.rpc.iterative",
    "iterative_rpc": "equiroad.methods.rpc.iterative",
    "model_update_parameters": "equiroad.methods.rpc.iterative",
    "random_drive": "equiroad.methods.rpc.iterative",
    "rig_windows": "equiroad.methods.rpc.iterative",
    "run_details": "equiroad.methods.rpc.iterative",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
