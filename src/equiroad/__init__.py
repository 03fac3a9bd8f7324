"""equiroad: the equivalent kinematic road excitation from measured vehicle responses.

The method of record is the "Virtual RPC" loop: the measured wheel acceleration
integrated twice is the first guess, and a quarter-car model in closed loop with a PID
tracking controller corrects it until the simulated wheel acceleration matches the
measured one.
"""

from equiroad.errors import (
    ConfigError,
    EquiroadError,
    InputError,
    ReconstructionDiverged,
)
from equiroad.methods import PAPER_GAINS, Reconstruction, reconstruct
from equiroad.models import QuarterCar
from equiroad.models.simulate import Responses, simulate

__version__ = "0.1.0"

__all__ = [
    "PAPER_GAINS",
    "ConfigError",
    "EquiroadError",
    "InputError",
    "QuarterCar",
    "Reconstruction",
    "ReconstructionDiverged",
    "Responses",
    "__version__",
    "reconstruct",
    "simulate",
]
