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
(csv, mat, hdf5, rpc3; default csv).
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

SETTING_KEYS = (
    "method", "columns", "all", "units", "resample_hz", "kp", "ki", "kd", "dt", "loop",
    "highpass_hz", "noise", "output_format",
)  # fmt: skip
_SUFFIX = {"csv": ".csv", "mat": ".mat", "hdf5": ".h5", "rpc3": ".drv"}


def load_config(path: str | Path | None) -> tuple[dict, str]:
    """Settings of a batch config file and a digest of its whole text."""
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
    settings = doc.get("reconstruct", {})
    unknown = [k for k in settings if k not in SETTING_KEYS]
    if unknown:
        raise ConfigError(
            f"{p}: [reconstruct]: unknown key {unknown[0]!r} (allowed: {', '.join(SETTING_KEYS)})"
        )
    fmt = settings.get("output_format", "csv")
    if fmt not in _SUFFIX:
        raise ConfigError(f"{p}: [reconstruct]: output_format {fmt!r}: use {', '.join(_SUFFIX)}")
    if "quarter_car" in doc:
        from equiroad.io.model_file import load_models

        load_models(p)  # validate the model tables now, not in every job
    return settings, hashlib.sha256(text).hexdigest()


def _file_digest(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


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
    try:
        digest = _file_digest(source)
    except OSError as exc:
        return base | {"status": f"error: {source}: cannot read ({exc.strerror})", "channels": []}
    if out.exists() and record.exists():
        try:
            done = json.loads(record.read_text())
        except (OSError, json.JSONDecodeError):
            done = {}
        if done.get("input_digest") == digest and done.get("config_digest") == job["config_digest"]:
            return base | {"status": "skipped (up to date)", "channels": done.get("channels", [])}
    settings = dict(job["settings"])
    fmt = settings.pop("output_format", "csv")
    columns = settings.pop("columns", None)
    all_channels = settings.pop("all", False)
    units = settings.pop("units", None)
    resample_hz = settings.pop("resample_hz", None)
    try:
        models = (
            load_models(job["config"]) if job.get("has_models") else {"default": QuarterCar.paper()}
        )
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


def run_batch(
    inputs: list[Path],
    out_dir: Path,
    config: Path | None = None,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict]:
    """Run every input as a job; return the per-file results in input order."""
    from equiroad.batch.executors import open_executor

    settings, config_digest = load_config(config)
    fmt = settings.get("output_format", "csv")
    has_models = config is not None and "quarter_car" in tomllib.loads(Path(config).read_text())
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
                "has_models": has_models,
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
