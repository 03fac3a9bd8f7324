"""The studies with their files: ``equiroad study noise`` and ``equiroad compare``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.atomic import atomic_write, check_output_dir, make_output_dir, write_json

__all__ = ["compare_to", "noise_study_to"]


def noise_study_to(
    model: Any = None,
    duration_s: float = 30.0,
    highpass_hz: tuple[float, ...] | None = None,
    seed: int = 0,
    estimators: dict[str, dict] | None = None,
    out: str | Path | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict[str, Any]:
    """Run the noise study (paper Section 5); write ``noise_cases.csv`` and the summary.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    duration_s : float
        Record length (s), at least 5.
    highpass_hz : tuple of float, optional
        Drift-removal cut-offs (Hz) to compare beside "off"; 0.1 and 0.3 by default.
    seed : int
        Seed of roads and noise.
    estimators : dict, optional
        The study's estimators to run (:func:`~equiroad.studies.noise_study.estimators_of`).
    out : str or Path, optional
        Folder for ``noise_cases.csv`` and ``noise_summary.json``.
    progress : callable, optional
        ``progress(task, done, total)``.

    Returns
    -------
    dict
        ``offset_m_s2``, ``drift_m_s3``, ``duration_s``, ``summary`` (rows) and ``cases``.
    """
    from equiroad.studies.noise_study import (
        DRIFT_M_S3,
        OFFSET_M_S2,
        run_noise_study,
        summarise,
    )

    cutoffs = (None, 0.1, 0.3) if not highpass_hz else (None, *highpass_hz)
    for value in cutoffs[1:]:
        if value is None or not (np.isfinite(value) and 0 < value < 25):
            raise InputError(f"cut-off must be between 0 and 25 Hz, got {value!r}", "highpass_hz")
    if not (np.isfinite(duration_s) and duration_s >= 5):
        raise InputError(f"at least 5 s are needed, got {duration_s!r}", "duration_s")
    if out is not None:
        out = check_output_dir(out, "--out", strict_parent=True)
    cases = run_noise_study(
        model, duration_s=duration_s, highpass_hz=cutoffs, seed=seed, estimators=estimators,
        progress=progress,
    )  # fmt: skip
    rows = summarise(cases)
    if out is not None:
        make_output_dir(out)
        with atomic_write(out / "noise_cases.csv") as handle:
            names = list(cases[0].__dict__)
            handle.write(",".join(names) + "\n")
            for c in cases:
                handle.write(",".join("" if v is None else str(v) for v in c.__dict__.values()))
                handle.write("\n")
        write_json(out / "noise_summary.json", rows)
    return {
        "offset_m_s2": OFFSET_M_S2,
        "drift_m_s3": DRIFT_M_S3,
        "duration_s": duration_s,
        "summary": rows,
        "cases": [c.__dict__ for c in cases],
    }


def compare_to(
    model: Any = None,
    out: str | Path | None = None,
    report: str | Path | None = None,
    model_file: str | Path | None = None,
    progress: Callable[[str, int, int], None] | None = None,
) -> dict[str, Any]:
    """Every estimator on the paper's suite and on noisy ISO roads; ``compare.json`` and a
    report where asked.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    out : str or Path, optional
        Folder for ``compare.json``.
    report : str or Path, optional
        Folder for the HTML report.
    model_file : str or Path, optional
        The file the model came from (listed in the report).
    progress : callable, optional
        ``progress(task, done, total)``.

    Returns
    -------
    dict
        :func:`~equiroad.studies.compare.run_comparison`'s result, with ``report`` when
        written.
    """
    from equiroad.models.quarter_car import QuarterCar
    from equiroad.studies.compare import run_comparison

    vehicle = QuarterCar.paper() if model is None else model
    if out is not None:
        out = check_output_dir(out, "--out", strict_parent=True)
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report)
    examples: dict | None = {} if report is not None else None
    result = run_comparison(vehicle, progress=progress, examples=examples)
    index = None
    if report is not None:
        from equiroad.report.pages import comparison_report, run_metadata

        meta = run_metadata(
            "compare", {"estimators": ", ".join(r["method"] for r in result["estimators"])},
            {"model": vehicle}, () if model_file is None else (model_file,),
        )  # fmt: skip
        index = comparison_report(result, examples or {}, report, meta)
    if out is not None:
        make_output_dir(out)
        write_json(out / "compare.json", result)
    return result | ({"report": str(index)} if index is not None else {})
