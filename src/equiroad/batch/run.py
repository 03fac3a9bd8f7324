"""Many recordings at once: ``equiroad batch``.

Each input file is one job, run on an Executor (a local process pool, or Dask). A job
carries the input path, the output folder and the settings, never arrays. Its result is
a short summary per channel. Work is resumable: beside each output a ``.json`` record
holds the digest of the input file and of the settings; a finished output whose digests
match is skipped. A bad file is reported and skipped; the others go on.

Config file (TOML): the model tables of a model file (``[quarter_car]``, optional
``[quarter_car.NAME]`` and ``[nonlinear]``) and a ``[reconstruct]`` table with any of
``method``, ``columns`` (list), ``all`` (bool), ``units``, ``resample_hz``, ``kp``,
``ki``, ``kd``, ``dt``, ``loop``, ``highpass_hz``, ``noise``, ``output_format``
(csv, mat, hdf5, rpc3; default csv) and ``model``: a separate model file (relative to
the config's folder) instead of model tables in the config itself. The model file's
digest is part of the config digest, so editing it re-runs the batch.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import tomllib
from collections.abc import Callable
from concurrent.futures import Executor, as_completed
from pathlib import Path

import numpy as np

from equiroad.errors import ConfigError, EquiroadError
from equiroad.io.digest import file_digest

SETTING_KEYS = (
    "method", "columns", "all", "units", "resample_hz", "kp", "ki", "kd", "dt", "loop",
    "highpass_hz", "noise", "output_format", "model",
)  # fmt: skip
_SUFFIX = {"csv": ".csv", "mat": ".mat", "hdf5": ".h5", "rpc3": ".drv"}


def load_config(path: str | Path | None) -> tuple[dict, str]:
    """Settings of a batch config file and a digest of its text (and of its model file).

    ``settings["model"]``, when given, is resolved to an absolute path; a config with
    model tables of its own has ``settings["model"]`` set to the config itself.
    """
    if path is None:
        return {}, hashlib.sha256(b"").hexdigest()
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such config file")
    text = p.read_bytes()
    try:
        doc = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"{p}: invalid TOML ({exc})") from None
    settings = dict(doc.get("reconstruct", {}))
    unknown = [k for k in settings if k not in SETTING_KEYS]
    if unknown:
        raise ConfigError(
            f"{p}: [reconstruct]: unknown key {unknown[0]!r} (allowed: {', '.join(SETTING_KEYS)})"
        )
    fmt = settings.get("output_format", "csv")
    if fmt not in _SUFFIX:
        raise ConfigError(f"{p}: [reconstruct]: output_format {fmt!r}: use {', '.join(_SUFFIX)}")
    digest = hashlib.sha256(text)
    if "model" in settings:
        if "quarter_car" in doc:
            raise ConfigError(f"{p}: [reconstruct]: 'model' and [quarter_car] tables: give one")
        if not isinstance(settings["model"], str):
            raise ConfigError(f"{p}: [reconstruct]: model must be a file name (text)")
        model = (p.parent / settings["model"]).resolve()
        if not model.is_file():
            raise ConfigError(f"{p}: [reconstruct]: model file {settings['model']!r} not found")
        digest.update(model.read_bytes())
        settings["model"] = str(model)
    elif "quarter_car" in doc:
        settings["model"] = str(p.resolve())
    if "model" in settings:
        from equiroad.io.model_file import load_models

        load_models(settings["model"])  # validate the model tables now, not in every job
    return settings, digest.hexdigest()


def run_job(job: dict) -> dict:
    """Reconstruct one file (runs in a worker); never raises for a user's bad file."""
    from equiroad.batch.job import reconstruct_recording
    from equiroad.io.atomic import atomic_write
    from equiroad.io.formats import write_recording
    from equiroad.io.model_file import load_models
    from equiroad.io.recording import Channel, Recording
    from equiroad.models.quarter_car import QuarterCar

    source = Path(job["input"])
    out = Path(job["output"])
    record = out.with_name(out.name + ".json")
    base = {"file": str(source), "output": str(out)}
    if job.get("report"):
        base["report"] = str(Path(job["report"]) / "index.html")
    try:
        digest = file_digest(source)
    except OSError as exc:
        return base | {"status": f"error: {source}: cannot read ({exc.strerror})", "channels": []}
    report = Path(job["report"]) if job.get("report") else None
    report_done = report is None or (report / "index.html").is_file()
    if out.exists() and record.exists() and report_done:
        try:
            done = json.loads(record.read_text())
        except (OSError, json.JSONDecodeError):
            done = {}
        if done.get("input_digest") == digest and done.get("config_digest") == job["config_digest"]:
            return base | {"status": "skipped (up to date)", "channels": done.get("channels", [])}
    settings = dict(job["settings"])
    model_file = settings.pop("model", None)
    fmt = settings.pop("output_format", "csv")
    columns = settings.pop("columns", None)
    all_channels = settings.pop("all", False)
    units = settings.pop("units", None)
    resample_hz = settings.pop("resample_hz", None)
    try:
        models = load_models(model_file) if model_file else {"default": QuarterCar.paper()}
        t, results = reconstruct_recording(
            source, columns, all_channels, units, resample_hz, models, **settings
        )
        fs = results[0].reconstruction.fs
        if fmt == "rpc3":
            chans = [Channel(r.name, r.reconstruction.excitation, fs, "m") for r in results]
            write_recording(out, Recording(chans), "rpc3", overwrite=True, time_type="DRIVE")
        else:
            chans = []
            for r in results:
                for key, values in r.reconstruction.columns().items():
                    if key != "time":
                        unit = "m" if key == "excitation" else "m/s2"
                        chans.append(Channel(f"{key}_{r.name}", values, fs, unit, float(t[0])))
            write_recording(out, Recording(chans), fmt, overwrite=True)
        if report is not None:
            _write_report(job, source, report, results)
    except EquiroadError as exc:
        return base | {"status": f"error: {exc}", "channels": []}
    summary = [
        {
            "channel": r.name,
            "duration_s": float(t[-1] - t[0]),
            "rms_accel_error": r.reconstruction.rms_accel_error,
            "rms_excitation": float(np.sqrt(np.mean(r.reconstruction.excitation**2))),
            "status": "ok",
        }
        for r in results
    ]
    with atomic_write(record) as handle:
        json.dump(
            {"input_digest": digest, "config_digest": job["config_digest"], "channels": summary},
            handle,
        )
    return base | {"status": "ok", "channels": summary}


def _write_report(job: dict, source: Path, report: Path, results) -> None:
    """This recording's own report (in the worker, where its arrays are)."""
    from equiroad.report.pages import reconstruction_report, run_metadata

    shown = dict(job["settings"])
    if job.get("speed_m_s") is not None:
        shown["speed_m_s"] = job["speed_m_s"]
    inputs = [source]
    for extra in (job.get("config"), job["settings"].get("model")):
        if extra and Path(extra).resolve() not in [p.resolve() for p in inputs]:
            inputs.append(Path(extra))
    meta = run_metadata(
        "batch", shown, {r.name: r.reconstruction.model for r in results}, inputs,
        command_line=job.get("command_line"),
    )  # fmt: skip
    reconstruction_report(
        report, [(r.name, r.reconstruction) for r in results], meta, job.get("speed_m_s"),
        title=f"equiroad reconstruction: {source.name}",
    )  # fmt: skip


def run_batch(
    inputs: list[Path],
    out_dir: Path,
    config: Path | None = None,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    report_dir: Path | None = None,
    speed_m_s: float | None = None,
    command_line: str | None = None,
) -> list[dict]:
    """Run every input as a job; return the per-file results in input order.

    With ``report_dir`` every recording gets its own report in ``report_dir/<stem>/``
    (the result's ``"report"`` names its ``index.html``); the summary page that links
    them is the caller's (``equiroad batch --report``).
    """
    from equiroad.executors import open_executor

    settings, config_digest = load_config(config)
    fmt = settings.get("output_format", "csv")
    jobs = []
    for path in inputs:
        name = Path(path).stem + "_excitation" + _SUFFIX[fmt]
        jobs.append(
            {
                "input": str(path),
                "output": str(Path(out_dir) / name),
                "settings": settings,
                "config": str(config) if config else None,
                "config_digest": config_digest,
                "report": str(Path(report_dir) / Path(path).stem) if report_dir else None,
                "speed_m_s": speed_m_s,
                "command_line": command_line,
            }
        )
    results: list[dict | None] = [None] * len(jobs)
    context = open_executor() if executor is None else contextlib.nullcontext(executor)
    with context as pool:
        futures = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
        for done, future in enumerate(as_completed(futures), start=1):
            results[futures[future]] = future.result()
            if progress is not None:
                progress(done, len(jobs))
    return results  # type: ignore[return-value]
