"""equiroad: the equivalent kinematic road excitation from measured vehicle responses.

The method of record is the "Virtual RPC" loop: the measured wheel acceleration
integrated twice is the first guess, and a quarter-car model in closed loop with a PID
tracking controller corrects it until the simulated wheel acceleration matches the
measured one. Other estimators (an exact inverse, iterative RPC, a Kalman smoother) sit
behind the same call.

The index of the package, top layer first (imports point down only; the contract is in
``pyproject.toml``):

- :mod:`equiroad.cli` - the ``equiroad`` command: one short module per command.
- :mod:`equiroad.batch` - many recordings on an Executor, resumable.
- :mod:`equiroad.workflows` - what each command does, as library functions (read,
  compute, write): :func:`reconstruct_recording`, ``simulate_file``, ``verify_to`` ...
- :mod:`equiroad.report` - figures and self-contained HTML reports.
- :mod:`equiroad.studies` - the paper's verification, comparisons, the noise study.
- :mod:`equiroad.tuning` - PID tuning (grid and analytic).
- :mod:`equiroad.methods` - the estimators behind one registry: :func:`reconstruct`,
  :func:`register_estimator`; the result type :class:`Reconstruction`.
- :mod:`equiroad.io` - recordings in every format behind one registry
  (:func:`read_recording`, :func:`register_format`), model and gains files, units.
- :mod:`equiroad.road`, :mod:`equiroad.models` - ISO 8608, IRI and enveloping; the
  vehicle models (linear, nonlinear, protocol, FMU) and their compiled kernels.
- :mod:`equiroad.analysis` - spectra, metrics, signal checks, integration.
- :mod:`equiroad.errors` - one error hierarchy; :mod:`equiroad.constants`.

Names are imported on first use, so ``import equiroad`` is quick.
"""

from equiroad._lazy import lazy_exports
from equiroad._numba_cache import choose_numba_cache

choose_numba_cache()  # before any kernel is compiled

#: Public name -> the module that defines it (imported on first use).
_EXPORTS = {
    "__version__": "equiroad._version",
    "Conditioning": "equiroad.methods.conditioning.steps",
    "FullCar": "equiroad.models.vehicle",
    "HalfCar": "equiroad.models.vehicle",
    "PAPER_GAINS": "equiroad.methods.vrpc.common",
    "QuarterCar": "equiroad.models.quarter_car",
    "Recording": "equiroad.io.recording",
    "RecordingReconstruction": "equiroad.workflows.reconstruction",
    "Reconstruction": "equiroad.methods.result",
    "ReconstructionJob": "equiroad.workflows.job",
    "Responses": "equiroad.models.simulate",
    "describe_estimators": "equiroad.methods.registry",
    "read_recording": "equiroad.io.formats",
    "reconstruct": "equiroad.methods.reconstruct",
    "reconstruct_recording": "equiroad.workflows.reconstruction",
    "reconstruct_vehicle": "equiroad.methods.vehicle_reconstruct",
    "reconstruct_vehicle_recording": "equiroad.workflows.vehicle_reconstruction",
    "register_estimator": "equiroad.methods.registry",
    "register_format": "equiroad.io.registry",
    "simulate": "equiroad.models.simulate",
    "simulate_vehicle": "equiroad.models.vehicle_simulate",
    "survey": "equiroad.workflows.survey",
    "to_profile": "equiroad.methods.profile",
    "write_recording": "equiroad.io.formats",
    **{
        name: "equiroad.errors"
        for name in (
            "ConfigError",
            "EquiroadError",
            "InputError",
            "MissingDependency",
            "ReconstructionDiverged",
        )
    },
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
