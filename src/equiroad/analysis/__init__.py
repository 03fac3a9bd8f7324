"""Signal analysis: checks, integration, spectra, metrics, test excitations."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "USEFUL_BAND_HZ": "equiroad.analysis.checks",
    "check_signal": "equiroad.analysis.checks",
    "check_sample_rate": "equiroad.analysis.checks",
    "double_integrate": "equiroad.analysis.integration",
    "welch_psd": "equiroad.analysis.spectra",
    "transfer_h1": "equiroad.analysis.spectra",
    "band_rms": "equiroad.analysis.metrics",
    "band_filter": "equiroad.analysis.metrics",
    "sine": "equiroad.analysis.excitations",
    "linear_chirp": "equiroad.analysis.excitations",
    "fade_ends": "equiroad.analysis.excitations",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
