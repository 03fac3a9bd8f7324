"""The paper's Section 4 verification with its files: ``equiroad verify`` and ``demo``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from equiroad.constants import PAPER_DT_S, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import InputError
from equiroad.io.atomic import check_output_dir, make_output_dir, write_json
from equiroad.studies.paper_verification import run_verification

__all__ = ["DEMO_FS_HZ", "verify_to"]

#: Sample rate (Hz) of the simulated measurements of the verification and the demo.
DEMO_FS_HZ = 10_000.0


def verify_to(
    model: Any = None,
    kp: float = PAPER_KP,
    ki: float = PAPER_KI,
    kd: float = PAPER_KD,
    dt: float = PAPER_DT_S,
    fs: float = DEMO_FS_HZ,
    loop: str = "explicit",
    add_noise_pct: float = 0.0,
    out: str | Path | None = None,
    report: str | Path | None = None,
    model_file: str | Path | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    recommended: bool = False,
) -> dict[str, Any]:
    """Run the verification; write its figures, JSON and report where asked.

    Parameters
    ----------
    model : QuarterCar or NonlinearQuarterCar, optional
        The paper's car by default.
    kp, ki, kd : float
        Virtual RPC gains.
    dt : float
        Largest internal step (s).
    fs : float
        Sample rate (Hz) of the simulated measurements.
    loop : {"explicit", "implicit"}
    add_noise_pct : float
        White noise added to each simulated measurement, % of its RMS.
    out : str or Path, optional
        Folder for the Figure 3-5 counterparts (PNG) and ``verification.json``.
    report : str or Path, optional
        Folder for the HTML report (may lie inside ``out``).
    model_file : str or Path, optional
        The file the model came from, listed in the report with its digest.
    recommended : bool
        Also run equiroad's default method on the same suite (``summary["recommended"]``,
        :func:`~equiroad.studies.paper_verification.recommended_on_the_suite`).
    progress : callable, optional
        ``progress(task, done, total)``.

    Returns
    -------
    dict
        :meth:`VerificationResult.summary`, with ``figures`` and ``report`` paths when
        written.
    """
    from equiroad.models.quarter_car import QuarterCar

    vehicle = QuarterCar.paper() if model is None else model
    import math

    if not (math.isfinite(add_noise_pct) and add_noise_pct >= 0):
        raise InputError(
            f"must be a non-negative percentage, got {add_noise_pct!r}", "add_noise_pct"
        )
    if out is not None:
        out = check_output_dir(out, "--out")
        if report is not None and Path(report).parent == out:
            make_output_dir(out)  # the demo's report lives inside its --out folder
    if report is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report)
    result = run_verification(
        vehicle, kp=kp, ki=ki, kd=kd, dt=dt, fs=fs, loop=loop, noise_pct=add_noise_pct,
        progress=progress,
    )  # fmt: skip
    summary = result.summary()
    if recommended:
        from equiroad.studies.paper_verification import recommended_on_the_suite

        summary["recommended"] = recommended_on_the_suite(vehicle, fs)
    if out is not None:
        from equiroad.report.paper_figures import verification_figures

        make_output_dir(out)
        figures = verification_figures(result, out)
        write_json(out / "verification.json", summary)
        summary["figures"] = [str(p) for p in figures]
    if report is not None:
        from equiroad.report.pages import run_metadata, verification_report

        settings = {"kp": kp, "ki": ki, "kd": kd, "loop": loop, "dt": dt, "fs": fs}
        meta = run_metadata(
            "verify",
            settings | {"noise_pct": add_noise_pct},
            {"model": vehicle},
            () if model_file is None else (model_file,),
        )
        summary["report"] = str(verification_report(result, report, meta))
    return summary
