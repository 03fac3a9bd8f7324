"""``equiroad compare --frf``: read a calibration record, fit the passive quarter car and
a model from data, and show both (and a model file given) against the measured frequency
response (:mod:`equiroad.methods.identification.frf_comparison`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from equiroad.errors import InputError

__all__ = ["compare_frfs_to"]


def compare_frfs_to(
    measured_path: str | Path,
    excitation_path: str | Path,
    model_path: str | Path | None = None,
    report_dir: str | Path | None = None,
    units: str | None = None,
    resample_hz: float | None = None,
    read_options: Mapping[str, Any] | None = None,
    band_hz: tuple[float, float] | None = None,
    columns: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The measured frequency responses beside the passive fit (the Golden Car where it
    fails, said in ``not_fitted``), the model from data and a model file, with each
    one's error in the coherent band.

    Parameters
    ----------
    measured_path : str or Path
        The calibration record (response channels named as ``simulate`` writes them).
    excitation_path : str or Path
        Its known excitation (``excitation``, m).
    model_path : str or Path, optional
        A linear model file to show too (a quarter car or a ``[state_space]``).
    report_dir : str or Path, optional
        A report folder: the table and a figure per response.
    units, resample_hz, read_options, band_hz, columns
        As for :func:`~equiroad.workflows.identification.identify_to` (``columns``:
        response -> its channel).

    Returns
    -------
    dict
        ``responses``: per response its ``band_hz`` and per model its
        ``relative_error_pct`` and ``max_error_db``; ``not_fitted``: a model that could
        not be fitted -> why; ``best``: per response the model of least error.
    """
    from equiroad.io.model_file import load_model
    from equiroad.methods.identification.black_box import identify_black_box
    from equiroad.methods.identification.frf_comparison import compare_frfs
    from equiroad.methods.identification.passive import IdentificationFailed, identify
    from equiroad.models.quarter_car import GOLDEN_CAR, QuarterCar
    from equiroad.workflows.identification import read_calibration

    measured, fs, excitation = read_calibration(measured_path, excitation_path, None, columns,
                                                units, resample_hz, read_options)  # fmt: skip
    models: dict[str, Any] = {}
    not_fitted: dict[str, str] = {}
    try:
        models["passive fit"] = identify(measured, fs, excitation, band_hz=band_hz).model
    except (IdentificationFailed, InputError) as exc:
        not_fitted["passive fit"] = str(exc)
        # the quarter car a user is left with where the passive fit fails
        models["Golden Car (prior)"] = QuarterCar.from_normalised(**GOLDEN_CAR)
    try:
        models["model from data"] = identify_black_box(measured, fs, excitation,
                                                       band_hz=band_hz)[0].model  # fmt: skip
    except InputError as exc:
        not_fitted["model from data"] = str(exc)
    if model_path is not None:
        given = load_model(model_path)
        if not hasattr(given, "frequency_response"):
            raise InputError(f"{model_path}: a nonlinear model has no frequency response to "
                             f"compare")  # fmt: skip
        models[Path(model_path).name] = given
    compared = compare_frfs(measured, fs, excitation, models, band_hz)
    responses = {name: {"band_hz": got["band_hz"], "models": got["figures"]}
                 for name, got in compared.items()}  # fmt: skip
    best = {name: min(got["figures"], key=lambda k: got["figures"][k]["relative_error_pct"])
            for name, got in compared.items() if got["figures"]}  # fmt: skip
    summary: dict[str, Any] = {"responses": responses, "not_fitted": not_fitted, "best": best,
                               "fs_hz": fs}  # fmt: skip
    if report_dir is not None:
        from equiroad.report.pages import frf_comparison_report

        summary["report"] = str(frf_comparison_report(compared, not_fitted, report_dir))
    return summary
