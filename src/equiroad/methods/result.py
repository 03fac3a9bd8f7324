"""The result type every estimator returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

#: Columns of a reconstruction CSV (stable surface).
RECONSTRUCTION_COLUMNS = ("time", "excitation", "accel_simulated", "accel_measured")


@dataclass(frozen=True)
class Reconstruction:
    """An equivalent road excitation and how well it reproduces the measurement.

    Attributes
    ----------
    time : ndarray
        Sample times (s) of the measured signal, starting at 0.
    excitation : ndarray
        Estimated kinematic excitation h (m).
    accel_simulated : ndarray
        Unsprung acceleration (m/s^2) the model produces inside the loop.
    accel_measured : ndarray
        The measured unsprung acceleration (m/s^2) that was reproduced.
    preliminary_excitation : ndarray
        The measured acceleration integrated twice (m), the loop's first guess.
    method : str
        Name of the estimator (``"vrpc"``, ``"inverse"``, ``"rpc"``, ``"kalman"``).
    parameters : dict
        The estimator's settings (gains, internal step ``dt`` in s, ...).
    model : QuarterCar, NonlinearQuarterCar or None
        The vehicle model used (None for a user's protocol model).
    details : dict
        Estimator-specific diagnostics (e.g. RPC's iteration history and convergence).
    """

    time: np.ndarray
    excitation: np.ndarray
    accel_simulated: np.ndarray
    accel_measured: np.ndarray
    preliminary_excitation: np.ndarray
    method: str
    parameters: dict[str, Any] = field(default_factory=dict)
    model: Any = None
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return 1.0 / (self.time[1] - self.time[0])

    @property
    def rms_accel_error(self) -> float:
        """RMS of measured minus simulated unsprung acceleration (m/s^2)."""
        return float(np.sqrt(np.mean((self.accel_measured - self.accel_simulated) ** 2)))

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the stable surface."""
        return {name: getattr(self, name) for name in RECONSTRUCTION_COLUMNS}

    def to_frame(self):
        """Return the columns as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def save(self, path: str | Path, overwrite: bool = False) -> Path:
        """Write the reconstruction CSV atomically; see :func:`equiroad.io.csv.write_csv`."""
        from equiroad.io.csv import write_csv

        return write_csv(path, self.columns(), overwrite=overwrite)

    def plot(self, path: str | Path | None = None):
        """Plot excitation and acceleration match; return the matplotlib figure."""
        from equiroad.report.figures import reconstruction_figure

        return reconstruction_figure(self, path)
