"""Models from measurements: the passive quarter car, a model from data, the whole car.

The passive quarter car (:mod:`.passive`), a linear model from
data (:mod:`.black_box`), the whole car (:mod:`.vehicle`), and models against a measured
frequency response (:mod:`.frf_comparison`).

The names of the module this package replaced (``equiroad.methods.identification``, now
:mod:`equiroad.methods.identification.passive`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "DEFAULT_HOLDOUT": "equiroad.methods.identification.passive",
    "IDENTIFY_BAND_HZ": "equiroad.methods.identification.passive",
    "MIN_COHERENCE": "equiroad.methods.identification.passive",
    "MIN_DURATION_S": "equiroad.methods.identification.passive",
    "IdentificationFailed": "equiroad.methods.identification.passive",
    "Identified": "equiroad.methods.identification.passive",
    "check_band": "equiroad.methods.identification.passive",
    "checked_record": "equiroad.methods.identification.passive",
    "conditioned_inputs": "equiroad.methods.identification.passive",
    "conditioning_text": "equiroad.methods.identification.passive",
    "fit_band": "equiroad.methods.identification.passive",
    "identify": "equiroad.methods.identification.passive",
    "low_band_scale": "equiroad.methods.identification.passive",
    "refuse_untrustworthy": "equiroad.methods.identification.passive",
    "transmitted": "equiroad.methods.identification.transmissibility",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
