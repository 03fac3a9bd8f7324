"""The reports of ``reconstruct``, ``verify``, ``tune``, ``compare`` and ``batch``.

Each writes its PNG figures and one self-contained ``index.html`` into a report folder:
the acceleration measured against the re-simulated one, the excitation (with the truth
and the error where known), its PSD with the ISO 8608 class borders, the transfer
function true → estimate with coherence where a truth exists, a metrics table and the
run's metadata (version, method, gains, model, input digests, date, command line).
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import re
import shlex
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.interrupts import defers_signals
from equiroad.methods.evidence.assessment import Assessment, assess
from equiroad.methods.result import Reconstruction
from equiroad.report import figures
from equiroad.report.html import Link, Report, format_value

#: Marks a page as written by equiroad, so a later run may replace it.
GENERATOR = "equiroad"


def check_report_dir(path: str | Path, files: tuple[str | Path | None, ...] = ()) -> Path:
    """Check a ``--report`` folder before any work (the report creates it).

    The folder may be new, empty, or hold an earlier equiroad report (which is
    replaced); anything else is refused, so no user's file is overwritten.

    Parameters
    ----------
    path : str or Path
        The report folder.
    files : tuple of path
        The command's other inputs and outputs (``-o``, the recording): the folder must
        be none of them (an output written first would leave no room for it).
    """
    out = Path(path)
    for other in files:
        if other is not None and Path(other).absolute() == out.absolute():
            raise InputError(f"{out}: --report is a folder of its own, not the same path as "
                             f"an input or an output")  # fmt: skip
    parent = out.parent if str(out.parent) else Path(".")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: --report must be a folder, this is a file")
    if not parent.is_dir():
        raise InputError(f"{out}: --report: parent folder '{parent}' does not exist")
    if out.is_dir() and any(out.iterdir()):
        index = out / "index.html"
        # ours: a finished report, or one an interrupt stopped (its marker comes first)
        if not ((index.is_file() and _is_ours(index)) or (out / REPORT_MARKER).is_file()):
            raise InputError(
                f"{out}: --report folder is not empty and holds no earlier equiroad report; "
                "give a new or empty folder"
            )
    _check_writable(out if out.is_dir() else parent, out)
    return out


#: The file a report folder gets before anything else: a report an interrupt stopped is
#: then still known as equiroad's, and the rerun replaces it.
REPORT_MARKER = ".equiroad-report"


def make_report_dir(path: str | Path) -> Path:
    """Create a report folder (checked before with :func:`check_report_dir`) and mark it
    as equiroad's (:data:`REPORT_MARKER`), before any figure is written.

    Parameters
    ----------
    path : str or Path
        The folder.
    """
    out = Path(path)
    try:
        out.mkdir(exist_ok=True)
        (out / REPORT_MARKER).touch()
    except OSError as exc:
        raise InputError(f"{out}: --report: cannot write there ({exc.strerror or exc})") from None
    return out


@defers_signals
def _check_writable(folder: Path, out: Path) -> None:
    """A file can be made in ``folder``: found before any work, so that a read-only file
    system does not stop the report after the command's other outputs are written. A
    signal waits for the probe to be made and removed (one landing between left it)."""
    import tempfile

    from equiroad.io.atomic import TEMP_TAG

    try:
        handle, probe = tempfile.mkstemp(prefix=f".{TEMP_TAG}probe", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise InputError(f"{out}: --report: cannot write there ({exc.strerror or exc})") from None
    os.close(handle)
    os.unlink(probe)


def _is_ours(index: Path) -> bool:
    try:
        head = index.read_text(encoding="utf-8", errors="replace")[:2000]
    except OSError:
        return False
    return f'<meta name="generator" content="{GENERATOR}' in head


def _version() -> str:
    from equiroad._version import __version__

    return __version__


def model_description(model, label: str = "model") -> dict[str, str]:
    """Model parameters with units, for the metadata table (keys start with ``label``).

    Parameters
    ----------
    model : object
        A QuarterCar or NonlinearQuarterCar.
    label : str
        Key prefix.
    """
    from equiroad.models.nonlinear import NonlinearQuarterCar
    from equiroad.models.quarter_car import QuarterCar

    units = {
        "unsprung_mass": "kg", "sprung_mass": "kg", "tyre_stiffness": "N/m",
        "tyre_damping": "N s/m", "suspension_stiffness": "N/m", "suspension_damping": "N s/m",
    }  # fmt: skip
    if model is None:
        return {label: "user protocol model (parameters not known to equiroad)"}
    if hasattr(model, "corners"):  # a half or full car
        return _vehicle_description(model, label)
    base = model.base if isinstance(model, NonlinearQuarterCar) else model
    out = {}
    if isinstance(base, QuarterCar):
        out = {f"{label}: {k}": f"{format_value(v)} {units[k]}" for k, v in base.to_dict().items()}
    if isinstance(model, NonlinearQuarterCar):
        features = []
        if model.spring_table is not None:
            features.append(f"spring table ({len(model.spring_table)} points)")
        if model.spring_polynomial is not None:
            features.append(f"spring polynomial (order {len(model.spring_polynomial)})")
        if model.damper_table is not None:
            features.append(f"damper table ({len(model.damper_table)} points)")
        if np.isfinite(model.bump_stop_clearance):
            features.append(f"bump stop at {model.bump_stop_clearance:g} m")
        if np.isfinite(model.rebound_stop_clearance):
            features.append(f"rebound stop at {model.rebound_stop_clearance:g} m")
        if model.tyre_lift_off:
            features.append("tyre lift-off")
        out[f"{label}: nonlinear elements"] = ", ".join(features) or "none"
    return out


def _vehicle_description(car, label: str) -> dict[str, str]:
    """A half or full car's parameters: the body's, each corner's, the accelerometers."""
    from dataclasses import fields

    units = {"sprung_mass": "kg", "pitch_inertia": "kg m²", "roll_inertia": "kg m²",
             "antiroll_front": "N m/rad", "antiroll_rear": "N m/rad"}  # fmt: skip
    out = {f"{label}": type(car).__name__}
    for f in fields(car):
        value = getattr(car, f.name)
        if isinstance(value, float):
            out[f"{label}: {f.name}"] = f"{format_value(value)} {units.get(f.name, 'm')}"
    for corner, parts in car.corners.items():
        out[f"{label}: corner {corner}"] = ", ".join(
            f"{k} {format_value(v)}" for k, v in vars(parts).items())  # fmt: skip
    for point in car.accelerometers:
        out[f"{label}: accelerometer {point.name}"] = f"x {point.x:g} m, y {point.y:g} m"
    return out


def vehicle_report(result, directory: str | Path, metadata: dict,
                   speed_m_s: float | None = None) -> Path:  # fmt: skip
    """The report of a whole car's reconstruction: the figures per corner and per
    measured response, the tables, the metadata.

    Parameters
    ----------
    result : VehicleReconstruction
        :func:`~equiroad.methods.vehicle_reconstruct.reconstruct_vehicle`'s result.
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    speed_m_s : float, optional
        Vehicle speed: the roads' PSD over cycles/m.

    Returns
    -------
    Path
        The report's ``index.html``.
    """

    out = Path(directory)
    make_report_dir(out)
    summary = result.summary()
    report = Report(f"equiroad whole car ({summary['model']}, {summary['method']})",
                    subtitle=metadata.get("command line", ""))  # fmt: skip
    overview = report.section("Summary")
    if "message" in summary["parameters"]:
        overview.text(f"RPC: {summary['parameters']['message']}")

    def trusted(c: dict) -> str:
        band = c.get("trusted_band_hz")
        return "-" if band is None else f"{band[0]:.3g}-{band[1]:.3g} Hz"

    overview.table(
        [[c["channel"], 1e3 * c["rms_excitation_m"], 1e3 * c["excitation_ptp_m"],
          1e3 * c["band_median_m"] if "band_median_m" in c else "-", trusted(c),
          c.get("resimulated_error_pct", "not measured")] for c in summary["channels"]],
        header=["corner", "road RMS (mm)", "road peak to peak (mm)",
                "band, one sigma, median (mm)", "trusted band",
                "wheel acceleration re-simulated: error / measured RMS (%)"],
    )  # fmt: skip
    overview.text(f"Band: {summary['band']}.")
    overview.table(
        [[r["response"], r["role"], r["unit"], r["rms_measured"], r["resimulated_error"],
          "n/a" if r["resimulated_error_pct"] is None else r["resimulated_error_pct"]]
         for r in summary["responses"]],
        header=["response", "role", "unit", "measured RMS", "re-simulated error RMS",
                "… / measured RMS (%)"],
    )  # fmt: skip
    overview.text("Each response is re-simulated on the whole car from the roads, open loop, "
                  "and compared with its measurement (a travel's and a force's mean left out); "
                  "a mid-drive record is judged after its first 2 s.")  # fmt: skip
    roads = report.section("Roads")
    t = _from_start(result.time)
    roads.figure(figures.vehicle_roads_figure(t, result.excitations, out / "roads.png",
                                              result.excitation_std),
                 "Every corner's road, shaded ±2σ where it has a band.")  # fmt: skip
    roads.figure(figures.excitation_psd_figure(result.excitations, result.fs,
                                               out / "roads_psd.png", speed_m_s),
                 "PSD of the roads, with the ISO 8608 class borders.")  # fmt: skip
    for name, (_, role) in result.responses.items():
        measured, simulated, unit = result.compared(name)
        path = figures.held_out_figure(t, measured, simulated, name, out / f"{_slug(name)}.png",
                                       unit=unit.replace("^2", "²"), role=role)  # fmt: skip
        report.section(f"{name} ({role})").figure(path, f"{name}: measured and re-simulated.")
    _metadata_section(report, metadata)
    return _write(report, out)


def _from_start(time: np.ndarray) -> np.ndarray:
    """``time - time[0]``, a block at a time onto a working array where it is long (an
    hour's copy in memory was 29 MB a figure)."""
    from equiroad.working_arrays import SERIES_MAPPED_FROM, release, spans, table_for

    out = table_for(time.size, 1, SERIES_MAPPED_FROM)[:, 0]
    first = time[0]
    for a, b in spans(time.size):
        out[a:b] = time[a:b] - first
        release(time, out)
    return np.asarray(out)


def run_metadata(
    command: str,
    settings: dict | None = None,
    models: dict | None = None,
    inputs: Iterable[str | Path] = (),
    command_line: str | None = None,
) -> dict[str, str]:
    """Version, date, command line, settings, model parameters and input digests.

    ``models`` maps a label (a channel name) to its model; one model is listed as
    ``model: ...``, several as ``model NAME: ...``, each only once when shared.

    Parameters
    ----------
    command : str
        The command (or function) that made the page.
    settings : dict, optional
        Settings to list; None values and callables are left out.
    models : dict, optional
        Label -> vehicle model.
    inputs : iterable of path
        Input files, listed with their SHA-256.
    command_line : str, optional
        The command line; the running process's by default.
    """
    from equiroad.io.digest import file_digest

    meta = {
        "equiroad version": _version(),
        "command": command,
        "command line": command_line or invocation(),
        "date (UTC)": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S"),
        "Python, numpy": f"{platform.python_version()}, {np.__version__}",
    }
    for key, value in (settings or {}).items():
        if value is not None and not callable(value):
            meta[key] = format_value(value)
    distinct: list[tuple[str, Any]] = []
    for name, model in (models or {}).items():
        if not any(model is m or model == m for _, m in distinct):
            distinct.append((name, model))
    for name, model in distinct:
        meta |= model_description(model, "model" if len(distinct) == 1 else f"model {name}")
    for path in inputs:
        p = Path(path)
        meta[f"input {p.name}"] = f"{p} (SHA-256 {file_digest(p)})"
    return meta


def invocation() -> str:
    """This process's command line, as the user would type it."""
    return shlex.join(["equiroad", *sys.argv[1:]])


def _metadata_section(report: Report, meta: dict) -> None:
    report.section("Run metadata").key_values(meta)


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "channel"


def _estimator_rows(rec: Reconstruction) -> list[list]:
    rows: list[list[Any]] = [["method", rec.method]]
    for key, value in rec.parameters.items():
        if isinstance(value, int | float | str | bool) or value is None:
            rows.append([key, value])
    for key, value in rec.details.items():
        if key == "trusted_band_hz":
            rows.append(["trusted band", _band_text(value)])
        elif isinstance(value, list | tuple):
            if value and all(isinstance(v, int | float) for v in value):
                rows.append([key, f"{len(value)} values, last {format_value(value[-1])}"])
        elif isinstance(value, int | float | str | bool):
            rows.append([key, value])
    return rows


def _give_back(rec) -> None:
    """After a figure: a streamed result's series read for it, and the heap's free
    memory, go back to the system (a long record's figures then need one figure's
    series at a time)."""
    from equiroad.io.series_store import trim_heap

    release = getattr(rec, "release", None)
    if release is not None:
        release()
        trim_heap()


def add_assessment(
    report: Report,
    title: str,
    assessment: Assessment,
    directory: Path,
    prefix: str = "",
    speed_m_s: float | None = None,
    unmeasured: Sequence[tuple[float, float]] = (),
) -> list[Path]:
    """One reconstruction's metrics, settings and its four (or three) figures.

    Parameters
    ----------
    report : Report
        The report being built.
    title : str
        The heading.
    assessment : Assessment
        The reconstruction's assessment.
    directory : Path
        The report folder (for the PNG files).
    prefix : str
        Prefix of the PNG file names.
    speed_m_s : float, optional
        Vehicle speed (m/s); PSDs over cycles/m when given.
    unmeasured : sequence of (float, float)
        Stretches (s, on the reconstruction's time) no sensor measured: shaded in the
        time figures and left out of their error's RMS.
    """
    rec = assessment.reconstruction
    section = report.section(title)
    if rec.details.get("converged") is False:
        section.text(f"Not converged: {rec.details.get('message', '')}", "warn")
    section.table([[n, v, u] for n, v, u in assessment.metrics], header=["metric", "value", "unit"])
    section.table(_estimator_rows(rec), header=["estimator setting", "value"], align_numbers=False)
    written = [figures.acceleration_figure(assessment, directory / f"{prefix}acceleration.png",
                                           unmeasured)]  # fmt: skip
    caption = (
        "Measured wheel acceleration against the model driven open loop by the estimated "
        "excitation: whole record, zoom on the largest error, difference."
    )
    if assessment.accel_resimulated is None:
        caption = "Measured against the estimator's in-loop acceleration (protocol model)."
    section.figure(written[-1], caption)
    _give_back(rec)
    written.append(figures.excitation_figure(assessment, directory / f"{prefix}excitation.png",
                                             unmeasured))  # fmt: skip
    _give_back(rec)
    section.figure(
        written[-1],
        "Estimated excitation, the first guess (measured acceleration integrated twice)"
        + (", the true excitation and the error." if assessment.truth is not None else "."),
    )
    series = {rec.method: rec.excitation}
    if assessment.truth is not None:
        series = {"true": assessment.truth} | series
    written.append(
        figures.excitation_psd_figure(series, rec.fs, directory / f"{prefix}psd.png", speed_m_s)
    )
    section.figure(written[-1], "PSD of the excitation (Welch, Hann) with ISO 8608 class borders.")
    if assessment.truth is not None:
        written.append(
            figures.transfer_figure(
                assessment.truth, {rec.method: rec.excitation}, rec.fs,
                directory / f"{prefix}transfer.png",
            )
        )  # fmt: skip
        section.figure(
            written[-1], "H1 transfer function from the true to the estimated excitation."
        )
    return written


def _held_out_section(report, name, rec, checked, series, directory: Path, prefix: str) -> None:
    """The held-out check of one channel: its figures and one figure per response."""
    section = report.section(f"Held-out check: {name}")
    section.text(
        "Measured channels that were not targets, against the model driven open loop by "
        "the estimated excitation (means removed). With no true road, this is how a "
        "reconstruction of a real drive is judged."
    )
    section.table(
        [[response, v["rms_error"], v["correlation"], v["in_band_error_pct"], v["damage_ratio"]]
         for response, v in checked.items()],
        header=["response", "RMS error (its unit)", "correlation", "in-band error (%)",
                "pseudo-damage ratio"],
    )  # fmt: skip
    for response, (measured, simulated) in series.items():
        path = figures.held_out_figure(rec.time, measured, simulated, response,
                                       directory / f"{prefix}held_out_{response}.png")  # fmt: skip
        section.figure(path, f"Held out {response}: measured and re-simulated, and the error.")


def _write(report: Report, directory: Path) -> Path:
    report.generator = f"{GENERATOR} {_version()}"
    return report.write(directory)


def reconstruction_report(
    directory: str | Path,
    results: list[tuple[str, Reconstruction]],
    metadata: dict,
    speed_m_s: float | None = None,
    title: str = "equiroad reconstruction",
    held_out: dict | None = None,
    summaries: dict[str, dict] | None = None,
    unmeasured: Mapping[str, Sequence[tuple[float, float]]] | None = None,
) -> Path:
    """Report of one recording's reconstructed channels; returns the ``index.html`` path.

    Parameters
    ----------
    directory : str or Path
        The report folder.
    results : list of (str, Reconstruction)
        Channel name and reconstruction.
    metadata : dict
        :func:`run_metadata`.
    speed_m_s : float, optional
        Vehicle speed: PSDs over cycles/m instead of Hz.
    title : str
        The page's title.
    held_out : dict, optional
        Channel -> ``(figures, series)`` of its held-out check (``--validate``): a
        section with a table and a figure per validated response.
    summaries : dict, optional
        Channel -> its summary as the terminal and ``--json`` give it
        (:meth:`~equiroad.workflows.reconstruction.ChannelResult.summary`): the first
        table then shows the evidence, the same re-simulated figure, the conditioning
        and the trusted band as they do.
    unmeasured : dict, optional
        Channel -> the stretches (s, on its reconstruction's time) no sensor measured:
        shaded in its time figures and left out of their error's RMS.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report(title, subtitle=metadata.get("command line", ""))
    overview = report.section("Summary")
    if speed_m_s is None:
        overview.text(
            "No vehicle speed was given (--speed): the PSD is over time frequency and the "
            f"ISO 8608 borders are drawn for an assumed {figures.REFERENCE_SPEED_M_S:g} m/s.",
            "warn",
        )
    rows, evidence_rows = [], []
    single = len(results) == 1
    # one channel at a time: its re-simulation is dropped before the next one is made
    for name, rec in results:
        a = assess(rec)
        m = a.as_dict()
        given = (summaries or {}).get(name)
        if given is not None:
            from equiroad.methods.verdict import headline

            evidence_rows.append([name, given["evidence"]["verdict"],
                                  headline(given["evidence"]).split(": ", 2)[-1]])  # fmt: skip
            pct = given.get("resimulated_accel_error_pct")
            rows.append([name, rec.method, given.get("resimulated_accel_error_m_s2"),
                         "n/a (protocol model)" if pct is None else pct,
                         _band_text(given.get("trusted_band_hz", False)),
                         _conditioning_text(given.get("conditioning") or {}),
                         m["excitation RMS (mm)"]])  # fmt: skip
        else:
            rows.append(
                [
                    name, rec.method,
                    m.get("re-simulated acceleration error RMS (m/s²)", "n/a (protocol model)"),
                    m.get("re-simulated acceleration error RMS / measured RMS (%)", "n/a"),
                    _band_text(rec.details.get("trusted_band_hz", False)),
                    _conditioning_text(rec.conditioning or {}), m["excitation RMS (mm)"],
                ]
            )  # fmt: skip
        prefix = "" if single else f"{_slug(name)}_"
        for line in (given or {}).get("bad_samples", []):
            overview.text(f"{line}: shaded in the figures and left out of the plotted error RMS",
                          "warn")  # fmt: skip
        if given is not None:
            a = _as_summarised(a, given)
        add_assessment(report, f"Channel {name}", a, out, prefix, speed_m_s,
                       (unmeasured or {}).get(name, ()))  # fmt: skip
        if held_out and name in held_out:
            checked, series = held_out[name]
            _held_out_section(report, name, rec, checked, series, out, prefix)
        del a
        _give_back(rec)
    if evidence_rows:
        overview.table(evidence_rows, header=["channel", "evidence", "the check it rests on"],
                       align_numbers=False)  # fmt: skip
        if any(r[1] == "unchecked" for r in evidence_rows):
            from equiroad.methods.verdict import UNCHECKED_ADVICE

            overview.text(f"Unchecked: {UNCHECKED_ADVICE}. The re-simulated error below is "
                          f"numerical consistency, not evidence: an exact inverse reproduces "
                          f"the measurement through any model.", "warn")  # fmt: skip
    overview.table(
        rows,
        header=["channel", "method", "re-simulated accel. error RMS (m/s²): numerical "
                "consistency", "… / measured RMS (%)", "trusted band", "conditioning",
                "excitation RMS (mm)"],
    )  # fmt: skip
    _metadata_section(report, metadata)
    return _write(report, out)


def _as_summarised(a: Assessment, given: dict) -> Assessment:
    """``a`` with the terminal's re-simulated figures (judged as it judges them: after
    the lead-in of a mid-drive record), one value per figure wherever it is read."""
    import dataclasses

    judged = {
        "re-simulated acceleration error RMS": given.get("resimulated_accel_error_m_s2"),
        "re-simulated acceleration error RMS / measured RMS":
            given.get("resimulated_accel_error_pct"),
    }  # fmt: skip
    metrics: list[tuple[str, float, str]] = []
    for name, value, unit in a.metrics:
        figure = judged.get(name)
        if figure is not None:
            value = float(figure)
        elif name == "re-simulated acceleration error max":
            name = "re-simulated acceleration error max (whole record, lead-in included)"
        metrics.append((name, value, unit))
    return dataclasses.replace(a, metrics=metrics)


def _band_text(band: Any) -> str:
    """A trusted band as the terminal gives it: ``0.25-27.6 Hz``."""
    if band is False:
        return "n/a"
    if band is None:
        return "nowhere: the noise"
    return f"{band[0]:.3g}-{band[1]:.3g} Hz"


def _conditioning_text(info: dict) -> str:
    """What the conditioning did, in a few words."""
    if not info:
        return "none"
    parts = [str(info.get("record", "?"))]
    if info.get("gravity"):
        parts.append(f"gravity removed ({info.get('mean_removed_m_s2', 0.0):.4g} m/s²)")
    elif info.get("mean_removed_m_s2"):
        parts.append(f"mean {info['mean_removed_m_s2']:.3g} removed")
    if info.get("trend_degree") is not None and info.get("trend_degree", -1) >= 0:
        parts.append(f"trend of degree {info['trend_degree']} removed")
    low = info.get("low_band_hz")
    if isinstance(low, int | float):
        parts.append(f"low band cut at {low:g} Hz")
    return ", ".join(parts)


def verification_report(result, directory: str | Path, metadata: dict) -> Path:
    """The paper's Section 4 suite: paper vs ours, Figures 3-5, per-case figures.

    Parameters
    ----------
    result : VerificationResult
        The verification.
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    from equiroad.report.paper_figures import verification_figures

    out = Path(directory)
    make_report_dir(out)
    summary = result.summary()
    report = Report("equiroad verification against the paper (Section 4)",
                    subtitle=metadata.get("command line", ""))  # fmt: skip
    table = report.section("Paper vs ours")
    rows = []
    for ours, theirs in zip(summary["sines"], summary["paper"]["sines"], strict=True):
        rows.append([f"sine {ours['frequency_hz']:g} Hz: max error (% of amplitude)",
                     ours["max_error_pct"], ours["oracle_error_pct"],
                     theirs["max_error_pct"] if theirs["max_error_pct"] is not None
                     else "not stated"])  # fmt: skip
    c, pc = summary["chirp"], summary["paper"]["chirp"]
    rows.append(["chirp: max |H1| − 1 (%)", c["max_magnitude_error_pct"], "",
                 pc["max_magnitude_error_pct"]])  # fmt: skip
    rows.append(["chirp: at frequency (Hz)", c["at_frequency_hz"], "", pc["at_frequency_hz"]])
    rows.append(["chirp: phase at 30 Hz (deg)", c["phase_deg_at_30hz"], "",
                 f"|phase| ≈ {pc['phase_deg_at_30hz']:g}"])  # fmt: skip
    table.table(rows, header=["case", "ours", "closed-loop oracle |1 − T|", "paper"])
    table.text(
        "The oracle is the loop's exact closed-loop response; ours agrees with it, so a gap "
        "to the paper is not a numerical error of this implementation (see "
        "docs/guide/paper-figures.md)."
    )
    paper_figs = verification_figures(result, out)
    captions = (
        "Counterpart of the paper's Figure 3: original and reconstructed 1 Hz and 5 Hz sines "
        "and their errors (last periods).",
        "Counterpart of the paper's Figure 4: 12 Hz and 25 Hz sines.",
        "Counterpart of the paper's Figure 5: relative error and phase shift over the chirp.",
    )
    figs = report.section("The paper's Figures 3-5")
    for path, caption in zip(paper_figs, captions, strict=True):
        figs.figure(path, caption)
    sines = report.section("Sines: re-simulation and error metrics")
    names: list[str] = []
    rows = []
    for case in result.sines:
        m = assess(case.reconstruction, case.true_excitation).metrics
        names = names or [f"{n} ({u})" if u else n for n, _, u in m]
        rows.append([f"{case.frequency_hz:g} Hz", *(v for _, v, _ in m)])
    sines.table([[name, *(row[i + 1] for row in rows)] for i, name in enumerate(names)],
                header=["metric", *(row[0] for row in rows)])  # fmt: skip
    chirp = result.chirp
    add_assessment(
        report, "Chirp 0.1-30 Hz: reconstruction in detail",
        assess(chirp.reconstruction, chirp.true_excitation), out, "chirp_detail_",
    )  # fmt: skip
    _metadata_section(report, metadata)
    return _write(report, out)


def identification_report(result, directory: str | Path, metadata: dict) -> Path:
    """The identified car: its parameters with standard errors, and the FRF figure.

    Parameters
    ----------
    result : Identified
        :func:`equiroad.methods.identification.passive.identify`'s result.
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad identify", subtitle=metadata.get("command line", ""))
    whole_car = hasattr(result.model, "corners")
    section = report.section("Identified parameters (SI)" if whole_car else
                             "Identified parameters (per unit sprung mass)")  # fmt: skip
    keys = result.fitted if whole_car else ("k1", "k2", "c", "u", "ct", "sprung_mass")
    rows = [
        [
            key,
            result.parameters[key],
            result.std_errors.get(key, 0.0),
            "fitted" if key in result.fitted else "assumed (prior)",
        ]
        for key in keys
        if key in result.parameters
    ]
    if whole_car:
        rows += [[key, "", "", "assumed (prior)"] for key in result.assumed]
    section.table(rows, header=["parameter", "value", "standard error", "from"])  # fmt: skip
    if result.correlations:
        section.table([[k, v] for k, v in result.correlations.items()],
                      header=["pair", "correlation"])  # fmt: skip
    verdict = getattr(result, "residual_verdict", "")
    section.key_values({"responses": ", ".join(result.responses),
                        "residual (% of the responses' RMS)":
                            f"{100 * result.residual:.4g} % {verdict}".strip()},
                       header=("item", "value"))  # fmt: skip
    conditioning = getattr(result, "conditioning", None)
    if conditioning:
        section.text(result.conditioning_text())
    validation = getattr(result, "validation", None) or {}
    if validation.get("responses"):
        held = report.section(
            f"Held-out validation: the last {validation['duration_s']:.4g} s "
            f"({100 * validation['share']:.3g} %), predicted by the model fitted to the rest"
        )  # fmt: skip
        header = ["response", "band (Hz)", "in-band error (%)", "correlation"]
        held.table([[name, "{:g}-{:g}".format(*got["band_hz"]), got["in_band_error_pct"],
                     got["correlation"]] for name, got in validation["responses"].items()],
                   header=header)  # fmt: skip
        for problem in result.validation_problems():
            held.text(f"Not predicted: {problem}.")
    path = figures.identification_figure(result.frf, out / "frf.png")
    section.figure(path, "Measured (H1) and identified frequency responses, the band fitted.")
    _metadata_section(report, metadata)
    return _write(report, out)


def black_box_report(fit, directory: str | Path) -> Path:
    """A model from data: its order, the held-out error by order, and the measured
    against the fitted frequency responses.

    Parameters
    ----------
    fit : BlackBoxFit
        :func:`equiroad.methods.identification.black_box.identify_black_box`'s fit.
    directory : str or Path
        The report folder.
    """
    out = Path(directory)
    make_report_dir(out)
    model = fit.model
    report = Report("equiroad identify: a model from data")
    section = report.section(f"A stable linear model of order {fit.order}, valid in "
                             f"{model.band_hz[0]:g}-{model.band_hz[1]:g} Hz")  # fmt: skip
    names = list(model.responses)
    header = ["order", *(f"{n}: held-out in-band error (%)" for n in names)]
    section.table([[order, *(errors.get(n, float("nan")) for n in names)]
                   for order, errors in fit.held_out.items()], header=header)  # fmt: skip
    path = figures.identification_figure(fit.frf, out / "frf.png")
    section.figure(path, "Measured (H1) and fitted frequency responses, the band fitted.")
    return _write(report, out)


def frf_comparison_report(compared: dict, not_fitted: dict, directory: str | Path) -> Path:
    """Models against the measured frequency responses: per response the table of each
    model's error in the coherent band and the figure.

    Parameters
    ----------
    compared : dict
        :func:`equiroad.methods.identification.frf_comparison.compare_frfs`'s result.
    not_fitted : dict
        A model that could not be fitted -> why.
    directory : str or Path
        The report folder.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad compare: models against the measured frequency response")
    for name, got in compared.items():
        low, high = got["band_hz"]
        section = report.section(f"{name} ({low:.3g}-{high:.3g} Hz, its coherent band)")
        section.table([[label, v["relative_error_pct"], v["max_error_db"]]
                       for label, v in got["figures"].items()],
                      header=["model", "relative error, coherence-weighted RMS (%)",
                              "largest error (dB)"])  # fmt: skip
        path = figures.frf_comparison_figure(name, got, out / f"frf_{name}.png")
        section.figure(path, f"{name}: measured (H1) and every model's response.")
    if not_fitted:
        section = report.section("Not fitted")
        for label, why in not_fitted.items():
            section.text(f"{label}: {why}")
    return _write(report, out)


def survey_report(result, directory: str | Path, metadata: dict) -> Path:
    """A surveyed drive: the segment table, the road along the route and, with GPS, the
    route coloured by IRI.

    Parameters
    ----------
    result : Survey
        :func:`equiroad.workflows.survey.survey`'s result.
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    from equiroad.report.survey_figures import route_figure, survey_figure

    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad survey", subtitle=metadata.get("command line", ""))
    section = report.section("The road along the route")
    section.key_values({"length (m)": float(result.profile.distance[-1]),
                        "IRI, whole route (m/km; the mean of the wheels')": result.total_iri,
                        "channels": ", ".join(c.channel for c in result.channels),
                        "method": result.reconstruction.method,
                        "what": "the enveloped profile: what the tyre felt, not the surface"},
                       header=("item", "value"))  # fmt: skip
    caption = "Profile over distance, IRI per segment, ISO 8608 class, mean speed."
    for one in result.channels:
        path = survey_figure(one, result.reconstruction.method, out / f"survey_{one.channel}.png")
        section.figure(path, f"{one.channel}: {caption}")
    if result.segments and "lat_start" in result.segments[0]:
        section.figure(route_figure(result, out / "route.png"),
                       "The route coloured by IRI (plain projection, no map tiles).")  # fmt: skip
    rows = [[c.channel, f"{r['start_m']:.6g}-{r['end_m']:.6g}", r["iri"], r["iso_class"] or "-",
             "-" if r["speed_m_s"] is None else r["speed_m_s"], "yes" if r["standstill"] else ""]
            for c in result.channels for r in c.segments]  # fmt: skip
    report.section("Segments").table(
        rows, header=["channel", "distance (m)", "IRI (m/km)", "ISO 8608 class", "speed (m/s)",
                      "stop"],
    )  # fmt: skip
    _metadata_section(report, metadata)
    return _write(report, out)


def tuning_report(
    grid, summary: dict, best: Reconstruction | None, truth: np.ndarray | None,
    directory: str | Path, metadata: dict,
) -> Path:  # fmt: skip
    """Tuning: the best gains, the heat maps and the training case run with the best gains.

    Parameters
    ----------
    grid : GridResult
        The tuning grid.
    summary : dict
        The tuning summary (best gains, margins).
    best : Reconstruction or None
        The training case run with the best gains.
    truth : ndarray or None
        The training case's true excitation (m).
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad PID tuning", subtitle=metadata.get("command line", ""))
    b = summary["best"]
    section = report.section("Best gains")
    if b["kp"] is None:
        section.text("Every gain set of the grid diverged.", "warn")
    else:
        rows = [["kp (–)", b["kp"]], ["ki (1/s)", b["ki"]], ["kd (s)", b["kd"]],
                ["band RMS excitation error (mm)", b["error"] * 1e3],
                ["… of the true band RMS (%)", b["error_pct"]]]  # fmt: skip
        if "simulated_error" in summary:
            rows.append(["simulated error with these gains (mm)", summary["simulated_error"] * 1e3])
        for key, value in summary.get("margins", {}).items():
            rows.append([key, value])
        section.table(rows, header=["item", "value"])
    section.key_values(
        {"method": summary["method"], "loop": summary["loop"], "dt (s)": summary["dt"],
         "training": summary["training"],
         "grid shape": " × ".join(map(str, summary["grid_shape"])),
         "unstable sets": summary["unstable_count"], "wall time (s)": summary["wall_s"],
         "error definition": summary["error_definition"]},
        header=("setting", "value"),
    )  # fmt: skip
    maps = report.section("Error over the gain grid")
    for path in figures.tuning_heatmaps(grid, out):
        maps.figure(path, f"{path.stem}: band RMS error over kp and ki (grey ×: unstable).")
    if best is not None:
        add_assessment(report, "Training case with the best gains", assess(best, truth), out,
                       "best_")  # fmt: skip
    _metadata_section(report, metadata)
    return _write(report, out)


def comparison_report(result: dict, examples: dict, directory: str | Path, metadata: dict) -> Path:
    """Every estimator side by side: the table, the road case and the chirp.

    Parameters
    ----------
    result : dict
        :func:`~equiroad.studies.compare.run_comparison`'s result.
    examples : dict
        The records behind the figures (``examples=`` of ``run_comparison``).
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad estimators compared", subtitle=metadata.get("command line", ""))
    rows = result["estimators"]
    section = report.section("Table")
    section.table(
        [[case, *(r["cases"][case] for r in rows)] for case in rows[0]["cases"]]
        + [[f"wall time (s): {case}", *(r["wall_s"][case] for r in rows)]
           for case in rows[0]["wall_s"]],
        header=["case", *(r["method"] for r in rows)],
    )  # fmt: skip
    section.text(
        f"Wiener bound of the road case: {result['wiener_bound_mm']:.4g} mm (in-band RMS "
        "error of the best linear estimator for the known road and noise spectra)."
    )
    written = []
    road = examples.get("road")
    if road is not None:
        sec = report.section(f"Road case (seed {road['seed']}): every estimator")
        estimates = {k: r.excitation for k, r in road["estimates"].items()}
        written.append(figures.excitation_psd_figure(
            {"true": road["truth"], **estimates}, road["fs"], out / "road_psd.png",
            road["speed_m_s"]))  # fmt: skip
        sec.figure(written[-1], "Spatial PSD of the true and estimated excitations.")
        written.append(
            figures.transfer_figure(
                road["truth"], estimates, road["fs"], out / "road_transfer.png", segment_s=8.0
            )
        )
        sec.figure(written[-1], "H1 true → estimate with coherence (noise lowers it).")
        for name, rec in road["estimates"].items():
            add_assessment(report, f"Road case: {name}", assess(rec, road["truth"]), out,
                           f"road_{name}_", road["speed_m_s"])  # fmt: skip
    if result.get("whole_car"):
        from equiroad.studies.whole_car import whole_car_tables

        for title, header, body in whole_car_tables(result["whole_car"]):
            report.section(title).table(body, header=header)
    chirp = examples.get("chirp")
    if chirp is not None:
        sec = report.section("Chirp 0.1-30 Hz: every estimator")
        estimates = {k: r.excitation for k, r in chirp["estimates"].items()}
        written.append(figures.transfer_figure(chirp["truth"], estimates, chirp["fs"],
                                               out / "chirp_transfer.png"))  # fmt: skip
        sec.figure(written[-1], "H1 true → estimate over the chirp.")
    _metadata_section(report, metadata)
    return _write(report, out)


def batch_summary_report(
    rows: list[dict], links: dict[str, str], directory: str | Path, metadata: dict
) -> Path:
    """One page that lists every recording and links its own report.

    Parameters
    ----------
    rows : list of dict
        One row per channel of every recording.
    links : dict of str to str
        Input file -> its own report, relative to ``directory``.
    directory : str or Path
        The report folder.
    metadata : dict
        :func:`run_metadata`.
    """
    out = Path(directory)
    make_report_dir(out)
    report = Report("equiroad batch", subtitle=metadata.get("command line", ""))
    section = report.section("Recordings")
    table = []
    for row in rows:
        href = links.get(row["file"])
        name = Path(row["file"]).name
        table.append([
            Link(name, href) if href else name, row.get("channel", ""),
            row.get("duration_s", ""), row.get("rms_accel_error_m_s2", ""),
            row["rms_excitation_m"] * 1e3 if "rms_excitation_m" in row else "", row["status"],
        ])  # fmt: skip
    section.table(table, header=["recording (report)", "channel", "duration (s)",
                                 "in-loop accel. error RMS (m/s²)", "excitation RMS (mm)",
                                 "status"])  # fmt: skip
    ok = [r for r in rows if "rms_accel_error_m_s2" in r]
    if ok:
        written = _batch_overview_figure(ok, out / "batch_overview.png")
        section.figure(written, "RMS acceleration error and excitation RMS per channel.")
    _metadata_section(report, metadata)
    return _write(report, out)


def _batch_overview_figure(rows: list[dict], path: Path) -> Path:
    from equiroad.report.style import figure_style, save_png

    labels = [f"{Path(r['file']).stem}:{r.get('channel', '')}" for r in rows]
    with figure_style() as plt:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 2.0 + 0.25 * len(rows) * 2 + 2))
        y = np.arange(len(rows))
        ax1.barh(y, [r["rms_accel_error_m_s2"] for r in rows], color="C3")
        ax1.set_yticks(y, labels)
        ax1.set_xlabel("in-loop acceleration error RMS (m/s²)")
        ax2.barh(y, [r["rms_excitation_m"] * 1e3 for r in rows], color="C0")
        ax2.set_yticks(y, labels)
        ax2.set_xlabel("excitation RMS (mm)")
        fig.tight_layout()
        return save_png(fig, path)


__all__ = [
    "REPORT_MARKER",
    "add_assessment",
    "batch_summary_report",
    "black_box_report",
    "check_report_dir",
    "comparison_report",
    "frf_comparison_report",
    "identification_report",
    "invocation",
    "make_report_dir",
    "model_description",
    "reconstruction_report",
    "run_metadata",
    "survey_report",
    "tuning_report",
    "vehicle_report",
    "verification_report",
]
