"""Many recordings at once on an Executor (``equiroad batch``), resumable."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "batch_to": "equiroad.batch.run",
    "run_batch": "equiroad.batch.run",
    "run_job": "equiroad.batch.run",
    "load_config": "equiroad.batch.config",
    "summary_rows": "equiroad.batch.run",
    "write_summary_csv": "equiroad.batch.run",
    "write_batch_report": "equiroad.batch.run",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
