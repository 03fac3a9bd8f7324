"""The causal inverse: the quarter car's and the whole car's.

The quarter car's (:mod:`.causal`: the wheel's, any target's, the
spectral one), and the whole car's (:mod:`.vehicle`, :mod:`.vehicle_spectral`).

The names of the module this package replaced (``equiroad.methods.inverse``, now
:mod:`equiroad.methods.inverse.causal`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "DEFAULT_PAD_S": "equiroad.methods.inverse.causal",
    "ESTIMATOR": "equiroad.methods.inverse.causal",
    "LOWPASS_FORMS": "equiroad.methods.inverse.causal",
    "SPECTRAL_HIGHPASS_HZ": "equiroad.methods.inverse.causal",
    "CausalInverse": "equiroad.methods.inverse.causal",
    "InverseOptions": "equiroad.methods.inverse.options",
    "causal_inverse": "equiroad.methods.inverse.causal",
    "interpolation_corrected": "equiroad.methods.inverse.causal",
    "inverse_state_space": "equiroad.methods.inverse.causal",
    "lowpass": "equiroad.methods.inverse.causal",
    "model_inverse": "equiroad.methods.inverse.causal",
    "target_inverse": "equiroad.methods.inverse.causal",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
