"""Vehicle models and their compiled kernels."""

from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar

__all__ = ["RESPONSE_NAMES", "QuarterCar"]
