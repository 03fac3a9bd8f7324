"""Estimators of the kinematic excitation."""

from equiroad.methods.reconstruct import METHODS, reconstruct
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc import PAPER_DT, PAPER_GAINS, virtual_rpc

__all__ = ["METHODS", "PAPER_DT", "PAPER_GAINS", "Reconstruction", "reconstruct", "virtual_rpc"]
