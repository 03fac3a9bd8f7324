"""PID tuning of Virtual RPC: the paper's grid, fast, and analytic tuning."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "AnalyticTuning": "equiroad.tuning.analytic",
    "analytic_error": "equiroad.tuning.analytic",
    "analytic_tune": "equiroad.tuning.analytic",
    "GridResult": "equiroad.tuning.grid",
    "grid_tune": "equiroad.tuning.grid",
    "GainRange": "equiroad.tuning.ranges",
    "parse_range": "equiroad.tuning.ranges",
    "TrainingCase": "equiroad.tuning.training",
    "default_training_case": "equiroad.tuning.training",
    "training_case_from_files": "equiroad.tuning.training",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
