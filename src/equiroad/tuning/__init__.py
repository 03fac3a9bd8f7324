"""PID tuning of Virtual RPC: the paper's grid, fast, and analytic tuning."""

from equiroad.tuning.analytic import AnalyticTuning, analytic_error, analytic_tune
from equiroad.tuning.grid import GridResult, grid_tune
from equiroad.tuning.ranges import GainRange, parse_range
from equiroad.tuning.training import TrainingCase, default_training_case, training_case_from_files

__all__ = [
    "AnalyticTuning",
    "GainRange",
    "GridResult",
    "TrainingCase",
    "analytic_error",
    "analytic_tune",
    "default_training_case",
    "grid_tune",
    "parse_range",
    "training_case_from_files",
]
