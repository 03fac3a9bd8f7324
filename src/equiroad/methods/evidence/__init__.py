"""What an estimate is judged by.

Its re-simulation (:mod:`.assessment`), the held-out
channels (:mod:`.validation`), the trusted band (:mod:`.band`) with the model's
uncertainty (:mod:`.model_band`, :mod:`.vehicle_band`) and the road's plausibility
(:mod:`.plausibility`). The verdict itself is :mod:`equiroad.methods.verdict`.

The names of the module this package replaced (``equiroad.methods.evidence``, now
:mod:`equiroad.methods.verdict`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "HELD_OUT_CORRELATION_MIN": "equiroad.methods.verdict",
    "HELD_OUT_DAMAGE_RANGE": "equiroad.methods.verdict",
    "HELD_OUT_IN_BAND_MAX_PCT": "equiroad.methods.verdict",
    "RESONANCE_BETA_LIMIT": "equiroad.methods.verdict",
    "RESONANCE_T_LIMIT": "equiroad.methods.verdict",
    "UNCHECKED_ADVICE": "equiroad.methods.verdict",
    "Check": "equiroad.methods.verdict",
    "Evidence": "equiroad.methods.verdict",
    "evidence_of": "equiroad.methods.verdict",
    "headline": "equiroad.methods.verdict",
    "held_out_checks": "equiroad.methods.verdict",
    "resonance_check": "equiroad.methods.verdict",
    "resonance_checks": "equiroad.methods.verdict",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
