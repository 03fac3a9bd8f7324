"""What the commands do, as library functions: read files, run the numerics, write
results. The command line (:mod:`equiroad.cli`) only parses options, calls one of these
and renders what it returns."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "ChannelResult": "equiroad.workflows.reconstruction",
    "RecordingReconstruction": "equiroad.workflows.reconstruction",
    "ReconstructionJob": "equiroad.workflows.job",
    "reconstruct_recording": "equiroad.workflows.reconstruction",
    "write_reconstruction_report": "equiroad.workflows.reconstruction",
    "simulate_file": "equiroad.workflows.simulation",
    "read_excitation": "equiroad.workflows.simulation",
    "verify_to": "equiroad.workflows.verification",
    "tune_to": "equiroad.workflows.tuning",
    "synthesise_road": "equiroad.workflows.roads",
    "classify_file": "equiroad.workflows.roads",
    "iri_file": "equiroad.workflows.roads",
    "noise_study_to": "equiroad.workflows.studies",
    "compare_to": "equiroad.workflows.studies",
    "convert_recording": "equiroad.workflows.files",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
