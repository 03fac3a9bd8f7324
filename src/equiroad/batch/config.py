"""A batch's config file: its ``[reconstruct]`` table and the model it names.

The job description is not the batch's alone (``reconstruct --config``, ``survey
--config`` and the Python API take it too), so it lives in
:mod:`equiroad.workflows.job_file`; its names are here as before.
"""

from __future__ import annotations

from equiroad.workflows.job_file import RECORDING_KEYS, BatchSettings, load_config

__all__ = ["RECORDING_KEYS", "BatchSettings", "load_config"]
