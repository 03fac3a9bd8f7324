"""Studies: the paper's verification, estimator comparison, the noise study."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "run_verification": "equiroad.studies.paper_verification",
    "VerificationResult": "equiroad.studies.paper_verification",
    "run_comparison": "equiroad.studies.compare",
    "wiener_bound": "equiroad.studies.compare",
    "run_noise_study": "equiroad.studies.noise_study",
    "NoiseCase": "equiroad.studies.noise_study",
    "estimators_of": "equiroad.studies.noise_study",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
