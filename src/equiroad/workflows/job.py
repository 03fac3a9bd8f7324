"""One reconstruction of a recording, described once (issue 32: one job description).

A :class:`ReconstructionJob` is what a ``[reconstruct]`` table describes: how the
recording is read and which channels (:class:`~equiroad.workflows.job_file.BatchSettings`),
how it is conditioned (:class:`~equiroad.methods.conditioning.steps.Conditioning`), the
method and its options (its registry's options dataclass), the held-out check. The same
keys come from a job file (:meth:`ReconstructionJob.from_file`: a batch config), from
keywords (:meth:`ReconstructionJob.of`) or from the command line's flags; each key has one
definition (:func:`equiroad.options.option`), checked before any work, and an unknown one
is refused naming the valid keys. ``batch`` runs every file's job through
:meth:`ReconstructionJob.run`, and ``reconstruct`` on quarter cars builds one from its flags
and runs it.

    >>> job = ReconstructionJob.of(columns=["FL"], units="g", method="kalman",
    ...                            level="prior", low_band_hz=0.3)     # doctest: +SKIP
    >>> result = job.run("drive.csv")                                   # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.workflows.job_file import BatchSettings, check_settings, load_config

__all__ = ["ReconstructionJob"]

_CONDITIONING = tuple(f.name for f in dataclasses.fields(Conditioning))
_RECORDING = tuple(f.name for f in dataclasses.fields(BatchSettings)
                   if f.name not in ("validate", "targets"))  # fmt: skip


@dataclass(frozen=True)
class ReconstructionJob:
    """A reconstruction of a recording, its keys checked.

    Parameters
    ----------
    recording : BatchSettings
        How it is read, which channels, the model file, the method, the output's format.
    conditioning : Conditioning
        How the record is conditioned (its kind, the mean, the low band).
    options : mapping
        The method's own options as given (``level``, ``kp``, ...); checked against its
        options dataclass (:attr:`method_options`).
    held_out : mapping or None
        Response -> channel of the held-out check; ``{}`` for none; None (the default)
        for every channel named as a response.
    targets : mapping or None
        Response -> channel of the measured responses reconstructed from together (one
        result); None (the default): each channel is a wheel acceleration of its own.
    """

    recording: BatchSettings = field(default_factory=BatchSettings)
    conditioning: Conditioning = field(default_factory=Conditioning)
    options: Mapping[str, Any] = field(default_factory=dict)
    held_out: Mapping[str, str] | None = None
    targets: Mapping[str, str] | None = None

    @classmethod
    def of(cls, **keys: Any) -> ReconstructionJob:
        """The job of ``[reconstruct]`` keys given as keywords (a model file relative
        to the working folder).

        Parameters
        ----------
        **keys
            The keys, as a job file's ``[reconstruct]`` table has them.

        Raises
        ------
        ConfigError
            For an unknown key (naming the valid ones) or a bad value.
        """
        return cls.from_settings(check_settings(keys, "job"))

    @classmethod
    def from_file(cls, path: str | Path) -> ReconstructionJob:
        """The job of a job file's (a batch config's) ``[reconstruct]`` table.

        Parameters
        ----------
        path : str or Path
            The file (TOML).
        """
        return cls.from_settings(load_config(path)[0])

    @classmethod
    def from_settings(cls, settings: Mapping[str, Any]) -> ReconstructionJob:
        """The job of settings already checked (:func:`~equiroad.workflows.job_file.
        load_config`'s or :func:`~equiroad.workflows.job_file.check_settings`' result).

        Parameters
        ----------
        settings : mapping
            The checked settings.
        """
        given = dict(settings)
        held_out, targets = given.pop("validate", None), given.pop("targets", None)
        recording = BatchSettings(**{k: given.pop(k) for k in _RECORDING if k in given})
        conditioning = Conditioning(**{k: given.pop(k) for k in _CONDITIONING if k in given})
        return cls(recording, conditioning, given, held_out, targets)

    @property
    def method_options(self) -> Any:
        """The method's options dataclass (its registry's), from :attr:`options`."""
        from equiroad.methods.reconstruct import default_method
        from equiroad.methods.registry import estimator

        method = self.recording.method or default_method(None, tuple(self.targets or ()) or
                                                         ("accel_unsprung",))  # fmt: skip
        return estimator(method).make_options(dict(self.options))

    def run(
        self, path: str | Path, progress: Any = None, stream: bool | None = None,
        refusal: str = "bad_samples = refuse", **more: Any,
    ) -> Any:  # fmt: skip
        """Reconstruct the recording ``path`` as the job says.

        Parameters
        ----------
        path : str or Path
            The recording.
        progress : callable, optional
            ``progress(done, total)``.
        stream : bool, optional
            As :func:`~equiroad.workflows.reconstruction.reconstruct_recording` takes it;
            the job's ``stream`` key when None.
        refusal : str
            How a refusal of bad samples names the job's choice (the command line's
            ``--bad-samples refuse``).
        **more
            What a job file does not hold, passed on to
            :func:`~equiroad.workflows.reconstruction.reconstruct_recording`: the models
            already loaded (``models``), ``model_uncertainty``.

        Returns
        -------
        RecordingReconstruction
            The channels reconstructed and checked.

        Raises
        ------
        InputError
            For a bad sample where the job refuses them (``bad_samples = "refuse"``),
            and what the reconstruction refuses.
        """
        from equiroad.io.model_file import load_models
        from equiroad.models.quarter_car import QuarterCar
        from equiroad.workflows.reconstruction import AUTO_VALIDATE, reconstruct_recording

        r = self.recording
        models = more.pop("models", None)
        if models is None:
            models = load_models(r.model) if r.model else {"default": QuarterCar.paper()}
        from equiroad.io.csv_dialect import named_delimiter

        reading = {"time_column": r.time_column, "delimiter": named_delimiter(r.delimiter),
                   "decimal": r.decimal}  # fmt: skip
        reading = {k: v for k, v in reading.items() if v is not None}
        held_out = AUTO_VALIDATE if self.held_out is None else (dict(self.held_out) or None)
        given: dict[str, Any] = {"speed_channel": r.speed_channel}
        if self.targets:
            given |= {"targets": tuple(self.targets), "target_columns": dict(self.targets)}
        done = reconstruct_recording(
            path, list(r.columns) if r.columns else None, r.all, r.units, r.resample_hz, models,
            file_format=r.input_format, method=r.method, progress=progress,
            conditioning=self.conditioning, validate_channels=held_out,
            damage_slope=r.damage_slope, read_options=reading,
            stream=r.stream if stream is None else stream,
            **(given | more), **self.options,
        )  # fmt: skip
        flagged = [line for c in done.channels for line in c.bad_samples]
        if r.bad_samples == "refuse" and flagged:
            others = f" (and {len(flagged) - 1} more)" if len(flagged) > 1 else ""
            raise InputError(f"{flagged[0]}{others}: refused ({refusal}); nothing written")
        return done
