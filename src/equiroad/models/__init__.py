"""Vehicle models and their compiled kernels."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "QuarterCar": "equiroad.models.quarter_car",
    "RESPONSE_NAMES": "equiroad.models.quarter_car",
    "RESPONSE_UNITS": "equiroad.models.quarter_car",
    "NonlinearQuarterCar": "equiroad.models.nonlinear",
    "simulate": "equiroad.models.simulate",
    "Responses": "equiroad.models.simulate",
    "VehicleModel": "equiroad.models.protocol",
    "LinearQuarterCarModel": "equiroad.models.protocol",
    "FmuModel": "equiroad.models.fmu",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
