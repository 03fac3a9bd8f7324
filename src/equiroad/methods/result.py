"""The result type every estimator returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from equiroad.methods.verdict import Evidence

__all__ = [
    "DEPRECATED_SUMMARY_KEYS",
    "RECONSTRUCTION_COLUMNS",
    "Reconstruction",
    "StoredReconstruction",
]

#: Columns of a reconstruction CSV (stable surface).
RECONSTRUCTION_COLUMNS = ("time", "excitation", "accel_simulated", "accel_measured")
#: Summary keys without units (before the vocabulary of units in key names) and the keys
#: that replace them; the old ones stay in summaries as deprecated aliases.
DEPRECATED_SUMMARY_KEYS = {
    "fs": "fs_hz",
    "rms_accel_error": "rms_accel_error_m_s2",
    "rms_accel_measured": "rms_accel_measured_m_s2",
    "rms_excitation": "rms_excitation_m",
    "noise_rms": "noise_rms_m_s2",
}


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into JSON-ready Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _figures_only(details: dict[str, Any], samples: int) -> dict[str, Any]:
    """``details`` without its per-sample series (arrays as long as the record): those
    are columns of the output file (:meth:`Reconstruction.columns`), never figures."""
    out = {}
    for key, value in details.items():
        if isinstance(value, dict):
            out[key] = _figures_only(value, samples)
        elif isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == samples:
            continue
        else:
            out[key] = value
    return out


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
        Unsprung acceleration (m/s^2) of the model: inside the loop for a closed-loop
        estimator (vrpc), else driven open loop by the final excitation.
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
    conditioning : dict
        How :func:`equiroad.reconstruct` fixed the unobservable part: ``keep_mean``,
        ``start``, ``low_band_hz``, ``trend_degree``, ``mean_m_s2`` (the measured mean)
        and ``gravity`` (empty when an estimator was called directly).
    low_band : LowBandPart or None
        What the conditioning's low band took out of ``excitation``
        (:class:`~equiroad.methods.conditioning.steps.LowBandPart`), for a profile over distance
        to apply the band there instead; None with no low band.
    resimulation : tuple or None
        ``(excitation, response)``: the model driven open loop by that excitation, as
        :func:`~equiroad.methods.evidence.assessment.resimulate` gives it, where
        :func:`equiroad.reconstruct` computed it (so that it is not computed again);
        used only while ``excitation`` is that array.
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
    conditioning: dict[str, Any] = field(default_factory=dict)
    low_band: Any = None
    resimulation: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False,
                                                               compare=False)  # fmt: skip

    @property
    def target(self) -> str:
        """The response ``accel_measured`` and ``accel_simulated`` hold: the first target
        (``accel_unsprung`` unless another was measured)."""
        targets = self.parameters.get("targets") or ["accel_unsprung"]
        return str(targets[0])

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return 1.0 / (self.time[1] - self.time[0])

    @property
    def duration_s(self) -> float:
        """From the first sample to the last (s)."""
        return float(self.time[-1] - self.time[0])

    @property
    def excitation_ptp(self) -> float:
        """Peak to peak of the excitation (m)."""
        return float(np.ptp(self.excitation))

    @property
    def rms_accel_error(self) -> float:
        """RMS of measured minus simulated unsprung acceleration (m/s^2), in the loop."""
        return float(np.sqrt(np.mean((self.accel_measured - self.accel_simulated) ** 2)))

    @property
    def rms_accel_measured(self) -> float:
        """RMS of the measured acceleration (m/s^2)."""
        return float(np.sqrt(np.mean(self.accel_measured**2)))

    @property
    def rms_excitation(self) -> float:
        """RMS of the excitation about its mean (m).

        About the mean, because an acceleration does not fix the excitation's level:
        the level is the one part of the excitation that no estimator can know.
        """
        return float(np.std(self.excitation))

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns of the stable surface, and ``excitation_std`` (m) where the
        estimator gives one (kalman with its own level)."""
        out = {name: getattr(self, name) for name in RECONSTRUCTION_COLUMNS}
        if "excitation_std" in self.details:
            out["excitation_std"] = np.asarray(self.details["excitation_std"])
        return out

    def summary(self) -> dict[str, Any]:
        """The figures of this reconstruction as plain data: one definition for the
        terminal, ``--json``, batch summaries and reports.

        Returns
        -------
        dict
            ``method``, ``samples``, ``fs_hz``, ``duration_s``, ``rms_accel_error_m_s2``
            (in the loop), ``rms_accel_measured_m_s2``, ``rms_excitation_m`` (about the
            mean), ``excitation_ptp_m`` (peak to peak), ``parameters`` (the estimator's
            settings), ``details`` when the estimator has any (figures only: a
            per-sample series such as ``excitation_std`` is a column of the output file,
            summarised here by its median and maximum), ``evidence`` (:meth:`evidence`,
            where :func:`equiroad.reconstruct` checked the model), ``conditioning`` (see the
            attribute) when :func:`equiroad.reconstruct` made it, ``noise_rms_m_s2`` when it
            assumed a noise level. The older key names without units (``fs``, ``rms_accel_error``,
            ``rms_accel_measured``, ``rms_excitation``, ``noise_rms``) are there too, as
            deprecated aliases with the same values.
        """
        out: dict[str, Any] = {
            "method": self.method,
            "samples": int(self.time.size),
            "fs_hz": self.fs,
            "duration_s": self.duration_s,
            "rms_accel_error_m_s2": self.rms_accel_error,
            "rms_accel_measured_m_s2": self.rms_accel_measured,
            "rms_excitation_m": self.rms_excitation,
            "excitation_ptp_m": self.excitation_ptp,
            "parameters": _plain(self.parameters),
        }
        if self.details:
            out["details"] = _plain(_figures_only(self.details, self.time.size))
            if "excitation_std" in self.details:
                std = np.asarray(self.details["excitation_std"], dtype=float)
                out["details"]["excitation_std_median_m"] = float(np.median(std))
                out["details"]["excitation_std_max_m"] = float(np.max(std))
        if self.conditioning:
            out["conditioning"] = _plain(self.conditioning)
        if "model_check" in self.details:
            out["evidence"] = self.evidence().as_dict()
        if "noise_rms" in self.parameters:
            out["noise_rms_m_s2"] = self.parameters["noise_rms"]
        for old, new in DEPRECATED_SUMMARY_KEYS.items():
            if new in out:
                out[old] = out[new]
        return out

    def evidence(self, validation: dict | None = None) -> Evidence:
        """What checks this estimate's model (:mod:`equiroad.methods.verdict`): the
        model's resonance in the road, and ``validation`` (held-out channels' figures
        from :func:`~equiroad.methods.evidence.validation.validate`) when given.

        Parameters
        ----------
        validation : dict, optional
            Response -> its held-out figures.
        """
        from equiroad.methods.verdict import evidence_of

        return evidence_of(self.details, validation)

    def to_frame(self):
        """Return the columns as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def save(self, path: str | Path, format: str | None = None, overwrite: bool = False) -> Path:
        """Write the reconstruction atomically in any writable format.

        Parameters
        ----------
        path : str or Path
            Output file; its extension gives the format unless ``format`` does.
        format : str, optional
            A registered format name (``equiroad formats``). CSV holds the stable
            columns (``time``, ``excitation``, ``accel_simulated``, ``accel_measured``);
            RPC III is a rig drive file of the excitation alone; other formats hold one
            channel per column.
        overwrite : bool
            Replace an existing file (else an existing file is an error).

        Returns
        -------
        Path
            The file written.
        """
        from equiroad.io.results import write_reconstructions

        return write_reconstructions(path, [("", self)], format=format, overwrite=overwrite)

    def plot(self, path: str | Path | None = None):
        """Plot excitation and acceleration match; return the matplotlib figure.

        Parameters
        ----------
        path : str or Path, optional
            Also write the figure as a PNG file.
        """
        from equiroad._lazy import resolve

        return resolve(FIGURE)(self, path)


#: What draws :meth:`Reconstruction.plot`: the report's figure, named and imported when a
#: figure is asked for (the result holds numbers; the report, a layer above, draws them).
FIGURE = "equiroad.report.figures:reconstruction_figure"


@dataclass(frozen=True)
class StoredReconstruction(Reconstruction):
    """A reconstruction of a long record, computed block by block
    (:mod:`equiroad.workflows.streamed`): its series are mapped read-only from working
    files (:class:`~equiroad.io.series_store.SeriesStore`), and its figures were
    computed as the blocks went by, so that a summary reads none of them again.

    Attributes
    ----------
    time, excitation, accel_simulated, accel_measured, preliminary_excitation : ndarray
        As for :class:`Reconstruction`, mapped.
    method, parameters, model, details, conditioning, low_band, resimulation
        As for :class:`Reconstruction` (``resimulation`` None: the stored one is
        ``resimulated``).
    figures : dict
        ``fs_hz``, ``duration_s``, ``rms_accel_error_m_s2``, ``rms_accel_measured_m_s2``,
        ``rms_excitation_m``, ``excitation_ptp_m``, ``excitation_range_m`` (its lowest
        and highest value); the re-simulation's
        ``resimulated_error_m_s2`` (judged as
        :func:`~equiroad.workflows.reconstruction.resimulated_error` judges it),
        ``resimulated_error_all_m_s2`` and ``resimulated_error_max_m_s2`` (the whole
        record); ``drift`` and ``implausible`` (:mod:`equiroad.methods.evidence.plausibility`).
    resimulated : ndarray or None
        The model driven open loop by the estimate
        (:func:`~equiroad.methods.evidence.assessment.resimulate`).
    """

    figures: dict[str, Any] = field(default_factory=dict)
    resimulated: np.ndarray | None = field(default=None, repr=False)

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return float(self.figures["fs_hz"])

    @property
    def duration_s(self) -> float:
        """From the first sample to the last (s)."""
        return float(self.figures["duration_s"])

    @property
    def excitation_ptp(self) -> float:
        """Peak to peak of the excitation (m)."""
        return float(self.figures["excitation_ptp_m"])

    @property
    def rms_accel_error(self) -> float:
        """RMS of measured minus simulated acceleration (m/s^2)."""
        return float(self.figures["rms_accel_error_m_s2"])

    @property
    def rms_accel_measured(self) -> float:
        """RMS of the measured acceleration (m/s^2)."""
        return float(self.figures["rms_accel_measured_m_s2"])

    @property
    def rms_excitation(self) -> float:
        """RMS of the excitation about its mean (m)."""
        return float(self.figures["rms_excitation_m"])

    def release(self) -> None:
        """Give back the memory of the series read so far (they stay readable)."""
        from equiroad.io.series_store import release

        series = [v for v in self.details.values() if isinstance(v, np.ndarray)]
        for values in (self.time, self.excitation, self.accel_simulated, self.accel_measured,
                       self.preliminary_excitation, self.resimulated, *series):  # fmt: skip
            if values is not None:
                release(values)
