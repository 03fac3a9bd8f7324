"""Files: recordings in every format behind one registry, model and gains files, units."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "Channel": "equiroad.io.recording",
    "Recording": "equiroad.io.recording",
    "FileFormat": "equiroad.io.registry",
    "register_format": "equiroad.io.registry",
    "formats": "equiroad.io.registry",
    "format_names": "equiroad.io.registry",
    "file_format": "equiroad.io.registry",
    "read_recording": "equiroad.io.formats",
    "write_recording": "equiroad.io.formats",
    "format_of": "equiroad.io.formats",
    "write_reconstructions": "equiroad.io.results",
    "read_csv": "equiroad.io.csv",
    "write_csv": "equiroad.io.csv",
    "load_model": "equiroad.io.model_file",
    "load_models": "equiroad.io.model_file",
    "load_gains": "equiroad.io.gains_file",
    "write_gains": "equiroad.io.gains_file",
    "resolve_gains": "equiroad.io.gains_file",
    "to_si": "equiroad.io.units",
    "acceleration_to_si": "equiroad.io.units",
    "read_series": "equiroad.io.profile",
    "check_output_path": "equiroad.io.atomic",
    "atomic_write": "equiroad.io.atomic",
    "file_digest": "equiroad.io.digest",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
