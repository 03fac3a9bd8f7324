"""Figures and self-contained HTML reports."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "reconstruction_report": "equiroad.report.pages",
    "verification_report": "equiroad.report.pages",
    "tuning_report": "equiroad.report.pages",
    "comparison_report": "equiroad.report.pages",
    "batch_summary_report": "equiroad.report.pages",
    "run_metadata": "equiroad.report.pages",
    "check_report_dir": "equiroad.report.pages",
    "verification_figures": "equiroad.report.paper_figures",
    "reconstruction_figure": "equiroad.report.figures",
    "tuning_heatmaps": "equiroad.report.figures",
    "classification_figure": "equiroad.report.figures",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
