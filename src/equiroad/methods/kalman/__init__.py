"""The Kalman smoother: the quarter car's and the whole car's.

The augmented quarter car's smoother (:mod:`.smoother`), its compiled
passes (:mod:`.kernels`), the steady-state Riccati solution (:mod:`.riccati`), and the
whole car's (:mod:`.vehicle`).

The names of the module this package replaced (``equiroad.methods.kalman``, now
:mod:`equiroad.methods.kalman.smoother`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "ESTIMATOR": "equiroad.methods.kalman.smoother",
    "LEAK_HZ": "equiroad.methods.kalman.smoother",
    "LEVELS": "equiroad.methods.kalman.smoother",
    "LIKELIHOOD_SAMPLES": "equiroad.methods.kalman.smoother",
    "NOISE_OVER_FLOOR": "equiroad.methods.kalman.smoother",
    "NOISE_UNDER_FLOOR": "equiroad.methods.kalman.smoother",
    "SHAPING_CORNER_HZ": "equiroad.methods.kalman.smoother",
    "STARTS": "equiroad.methods.kalman.smoother",
    "START_S": "equiroad.methods.kalman.smoother",
    "START_TOLERANCE": "equiroad.methods.kalman.smoother",
    "KalmanOptions": "equiroad.methods.kalman.smoother",
    "KalmanPasses": "equiroad.methods.kalman.smoother",
    "augmented_model": "equiroad.methods.kalman.smoother",
    "central_stretch": "equiroad.methods.kalman.smoother",
    "discretise": "equiroad.methods.kalman.smoother",
    "estimate_noise_rms": "equiroad.methods.kalman.smoother",
    "first_guess_log_q": "equiroad.methods.kalman.smoother",
    "kalman_smoother": "equiroad.methods.kalman.smoother",
    "likelihood_level": "equiroad.methods.kalman.smoother",
    "measurement_rows": "equiroad.methods.kalman.smoother",
    "noise_levels": "equiroad.methods.kalman.smoother",
    "noise_rms_of_psd": "equiroad.methods.kalman.smoother",
    "noise_segment": "equiroad.methods.kalman.smoother",
    "parse_noise": "equiroad.methods.kalman.smoother",
    "smooth_state_model": "equiroad.methods.kalman.smoother",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
