"""What a record and an estimate go through around any estimator.

The conditioning steps
(:mod:`.steps`: gravity, mean, trend, the low band), the measurement's noise
(:mod:`.noise`) and the frequency-domain regularisation (:mod:`.regularisation`).

The names of the module this package replaced (``equiroad.methods.conditioning``, now
:mod:`equiroad.methods.conditioning.steps`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "DEFAULT_LOW_BAND_HZ": "equiroad.methods.conditioning.steps",
    "GRAVITY_TOLERANCE": "equiroad.methods.conditioning.steps",
    "RECORD_KINDS": "equiroad.methods.conditioning.steps",
    "Conditioning": "equiroad.methods.conditioning.steps",
    "LowBandPart": "equiroad.methods.conditioning.steps",
    "MeanRemoval": "equiroad.methods.conditioning.steps",
    "detect_gravity": "equiroad.methods.conditioning.steps",
    "remove_trend": "equiroad.methods.conditioning.steps",
    "zero_phase_highpass": "equiroad.methods.conditioning.steps",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
