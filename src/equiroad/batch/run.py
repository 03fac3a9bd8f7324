"""Many recordings at once: ``equiroad batch``.

Each input file is one job, run on an Executor (a local process pool, or Dask). A job
carries the input path, the output folder and the settings, never arrays. Its result is
a short summary per channel. Work is resumable: beside each output a ``.json`` record
holds the digest of the input file and of the settings; a finished output whose digests
match is skipped. A bad file is reported and skipped; the others go on.

Config file (TOML): the model tables of a model file (``[quarter_car]``, optional
``[quarter_car.NAME]`` and ``[nonlinear]``) and a ``[reconstruct]`` table with any of
``method``, ``columns`` (list), ``all`` (bool), ``units``, ``resample_hz``, ``kp``,
``ki``, ``kd``, ``dt``, ``loop``, ``highpass_hz``, ``noise`` (the chosen method's
options: another method's is an error; without ``method``, Virtual RPC's gains choose
vrpc, else the default, the causal inverse), ``record`` (mid-drive, from-rest, event),
``keep_mean``, ``low_band_hz`` (:mod:`equiroad.methods.conditioning.steps`),
``output_format`` (any writable format; default csv) and ``model``: a separate model
file (relative to the config's folder) instead of model tables in the config itself.

A channel whose excitation no road can have (:mod:`equiroad.methods.evidence.plausibility`) or
whose RPC did not converge gives the file a ``warning: ...`` status; its output is
written. The model file's
digest is part of the config digest, so editing it re-runs the batch.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from pathlib import Path

from equiroad.errors import EquiroadError, InputError, InputWarning, Interrupted
from equiroad.io.digest import file_digest
from equiroad.workflows.job_file import RECORDING_KEYS, load_config

__all__ = [
    "RECORDING_KEYS",
    "SUMMARY_COLUMNS",
    "batch_row",
    "batch_to",
    "load_config",
    "merge_summary",
    "output_suffix",
    "read_summary_csv",
    "run_batch",
    "run_job",
    "summary_rows",
    "write_batch_report",
    "write_summary_csv",
]


def output_suffix(format_name: str) -> str:
    """File extension of a batch output in a format: ``.drv`` for a drive file.

    Parameters
    ----------
    format_name : str
        A format name.
    """
    from equiroad.io.registry import file_format
    from equiroad.io.results import DRIVE_FORMAT

    if format_name == DRIVE_FORMAT:
        return ".drv"
    fmt = file_format(format_name)
    return fmt.extensions[0] if fmt.extensions else f".{fmt.name}"


def _check_outputs(inputs, out_dir, fmt: str) -> None:
    """Outputs that two inputs would share (``d1/a.csv``, ``d2/a.csv``), or that are an
    input: refused before any job runs."""

    seen: dict[Path, str] = {}
    sources = {Path(p).resolve() for p in inputs}
    for path in inputs:
        output = (Path(out_dir) / (Path(path).stem + "_excitation" + output_suffix(fmt))).resolve()
        if output in seen:
            raise InputError(f"{path} and {seen[output]} would both be written to {output}: "
                             f"give inputs of different names, or batch them apart")  # fmt: skip
        if output in sources:
            raise InputError(f"{output}: an output would replace an input")
        seen[output] = str(path)


def run_job(job: dict) -> dict:
    """Reconstruct one file (runs in a worker); never raises for a user's bad file.

    What the readers warn of (a file shorter than its header says, channels skipped or
    bridged) makes the status a warning naming it; an unexpected exception (a bug) is
    that file's error, not the batch's end.

    Parameters
    ----------
    job : dict
        ``input``, ``output``, ``settings``, ``config``, ``config_digest``, ``report``,
        ``speed_m_s``, ``command_line``: paths and settings, never arrays.
    """
    import warnings

    from equiroad.errors import InputWarning
    from equiroad.io.heap import map_large_arrays

    map_large_arrays()  # in the worker: a job's record-length arrays freed as they go
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", InputWarning)
        try:
            result = _run_job(job)
        except Exception as exc:  # a bug must cost one file, not the batch
            result = {"file": job["input"], "output": job["output"], "channels": [],
                      "status": f"error: unexpected {type(exc).__name__}: {exc} (a bug: "
                                f"please report it)"}  # fmt: skip
    heard = [str(w.message) for w in caught if issubclass(w.category, InputWarning)]
    if heard and not result["status"].startswith(("error", "skipped")):
        said = "; ".join(dict.fromkeys(heard))
        result["status"] = (f"{result['status']}; {said}" if result["status"].startswith(
            "warning") else f"warning: {said}")  # fmt: skip
    return result


def _identity(path: str | Path) -> list[int] | None:
    """A file's size and modification time (ns): cheap, and a different file has others."""
    try:
        info = os.stat(path)
    except OSError:
        return None
    return [info.st_size, info.st_mtime_ns]


def _elsewhere(job: dict) -> str | None:
    """Why this worker does not see the batch's files, or None when it does."""
    import socket

    from equiroad.batch.guard import lock_token

    where = job["where"]
    host = socket.gethostname()
    token = where.get("out_token")
    out_dir = Path(where["output"]).parent
    if token is not None and lock_token(out_dir) != token:
        return (f"the worker on {host} does not see this batch's output folder {out_dir} "
                f"(its lock is not this run's): start the workers where the batch's paths "
                f"name the same files")  # fmt: skip
    identity = where.get("input_identity")
    if identity is not None and _identity(where["input"]) != identity:
        return (f"the worker on {host} sees another file (or none) at {where['input']}: "
                f"start the workers where the batch's paths name the same files")  # fmt: skip
    return None


def _run_job(job: dict) -> dict:
    from equiroad.io.atomic import write_json

    where = job.get("where") or {"input": job["input"], "output": job["output"],
                                 "report": job.get("report")}  # fmt: skip
    source = Path(where["input"])
    out = Path(where["output"])
    record = out.with_name(out.name + ".json")
    base = {"file": job["input"], "output": job["output"]}
    if job.get("report"):
        base["report"] = str(Path(job["report"]) / "index.html")
    if job.get("where") and (problem := _elsewhere(job)):
        return base | {"status": f"error: {problem}", "channels": []}
    from equiroad.io.inputs import check_input_file

    try:  # a FIFO or a device would block the digest for ever
        check_input_file(source)
    except InputError as exc:
        return base | {"status": f"error: {exc}", "channels": []}
    try:
        digest = file_digest(source)
    except OSError as exc:
        return base | {"status": f"error: {source}: cannot read ({exc.strerror})", "channels": []}
    report = Path(where["report"]) if where.get("report") else None
    report_done = report is None or (report / "index.html").is_file()
    if out.exists() and not record.exists() and not job.get("overwrite"):
        # every output of ours has its record (written before the output, see below):
        # this file is someone else's
        foreign = f"{out}: a file equiroad did not write has this output's name"
        return base | {"status": f"error: {foreign} (--force replaces it)", "channels": []}
    if out.exists() and record.exists() and report_done:
        try:
            done = json.loads(record.read_text())
        except (OSError, json.JSONDecodeError):
            done = {}
        current = done.get("input_digest") == digest and not done.get("pending")
        # the output as it was written: a truncated or edited one is redone, not kept
        intact = done.get("output_digest") in (None, _digest_or_none(out))
        if current and intact and done.get("config_digest") == job["config_digest"]:
            return base | {"status": "skipped (up to date)", "channels": done.get("channels", []),
                           "recorded_status": done.get("status", "ok")}  # fmt: skip
    try:
        from equiroad.workflows.job import ReconstructionJob

        what = ReconstructionJob.from_settings(job["settings"])
        fmt = what.recording.output_format
        done = what.run(source)
        results = list(done.channels)
        # the record first, marked pending: killed after the output is renamed into
        # place and before the final record, the output is still known as ours
        write_json(record, {"input_digest": digest, "config_digest": job["config_digest"],
                            "pending": True})  # fmt: skip
        done.save(out, fmt, overwrite=True, taper_s=what.recording.taper_s, suffix_always=True)
        if report is not None:
            _write_report(job, source, report, results)
    except EquiroadError as exc:
        return base | {"status": f"error: {exc}", "channels": []}
    summary = [batch_row(r.summary()) for r in results]
    problems = [f"{row['channel']}: {row['status'][len('warning: '):]}" for row in summary
                if row["status"] != "ok"]  # fmt: skip
    status = f"warning: {'; '.join(problems)}" if problems else "ok"
    write_json(record, {"input_digest": digest, "config_digest": job["config_digest"],
                        "output_digest": _digest_or_none(out), "channels": summary,
                        "status": status})  # fmt: skip
    return base | {"status": status, "channels": summary}


def _digest_or_none(path: Path) -> str | None:
    """A file's digest, or None where it cannot be read."""
    try:
        return file_digest(path)
    except OSError:
        return None


#: Columns of a batch's ``summary.csv`` (and of the text table), units in their names.
#: ``config`` names the config file ("defaults" without one) and ``config_digest`` is
#: its digest's first 12 hex digits: the summary holds one row per input, channel and
#: config, accumulated across runs.
SUMMARY_COLUMNS = (
    "file", "config", "config_digest", "channel", "evidence", "duration_s",
    "rms_accel_error_m_s2", "rms_excitation_m", "resimulated_accel_error_pct",
    "excitation_ptp_m", "drift", "status",
)  # fmt: skip
#: The held-out check's columns (``validate`` in the config), per validated response.
VALIDATION_COLUMNS = ("in_band_error_pct", "correlation", "damage_ratio")


def batch_row(channel_summary: dict) -> dict:
    """A channel's row of the batch summary, from :meth:`ChannelResult.summary`.

    Parameters
    ----------
    channel_summary : dict
        A :meth:`ChannelResult.summary`.
    """
    problems = list(channel_summary.get("implausible", []))
    details = channel_summary.get("details", {})
    if channel_summary["method"] == "rpc" and not details.get("converged", True):
        problems.append(f"rpc {details['message']}")
    evidence = channel_summary.get("evidence")
    return {
        "channel": channel_summary["channel"],
        "evidence": evidence["verdict"] if evidence else None,
        "duration_s": channel_summary["duration_s"],
        "rms_accel_error_m_s2": channel_summary["rms_accel_error_m_s2"],
        "rms_excitation_m": channel_summary["rms_excitation_m"],
        "rms_accel_error": channel_summary["rms_accel_error_m_s2"],
        "rms_excitation": channel_summary["rms_excitation_m"],
        "resimulated_accel_error_pct": channel_summary["resimulated_accel_error_pct"],
        "excitation_ptp_m": channel_summary["excitation_ptp_m"],
        "drift": channel_summary["drift"],
        "status": f"warning: {'; '.join(problems)}" if problems else "ok",
    } | {
        f"validate_{name}_{key}": figures[key]
        for name, figures in (channel_summary.get("validation") or {}).items()
        for key in VALIDATION_COLUMNS
    }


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
    overwrite: bool = False,
) -> list[dict]:
    """Run every input as a job; return the per-file results in input order.

    With ``report_dir`` every recording gets its own report in ``report_dir/<stem>/``
    (the result's ``"report"`` names its ``index.html``); the summary page that links
    them is the caller's (``equiroad batch --report``).

    Parameters
    ----------
    inputs : list of Path
        Recordings, one job each.
    out_dir : Path
        Output folder (existing).
    config : Path, optional
        Batch config (TOML).
    executor : Executor, optional
        Where the jobs run (a local process pool by default).
    progress : callable, optional
        ``progress(files_done, files_total)``.
    report_dir : Path, optional
        Folder of the per-recording reports.
    speed_m_s : float, optional
        Vehicle speed for the reports' PSDs over cycles/m.
    command_line : str, optional
        The command line recorded in the reports.
    overwrite : bool
        Replace a file equiroad did not write that has an output's name.
    """
    results, stopped_by = _run_jobs(
        inputs, out_dir, config, load_config(config), executor, progress, report_dir,
        speed_m_s, command_line, overwrite,
    )  # fmt: skip
    if stopped_by is not None:
        raise Interrupted(_interrupted_message(results, None), stopped_by)
    return results


def _interrupted_message(results: list[dict], summary: Path | None) -> str:
    finished = sum(1 for r in results if not r["status"].startswith("not run"))
    where = f"; {summary} lists them" if summary is not None else ""
    return (f"{finished} of {len(results)} files finished and kept, the others not run"
            f"{where}; the same command goes on from there")  # fmt: skip


def _run_jobs(
    inputs: list[Path],
    out_dir: Path,
    config: Path | None,
    loaded: tuple[dict, str],
    executor: Executor | None,
    progress: Callable[[int, int], None] | None,
    report_dir: Path | None,
    speed_m_s: float | None,
    command_line: str | None,
    overwrite: bool = False,
    keep_going: bool = True,
) -> tuple[list[dict], int | None]:
    """:func:`run_batch` with the config already read (``load_config``'s result).

    Returns the per-file results in input order, and the signal that stopped the work
    (None when it ran to its end): on SIGINT or SIGTERM the jobs not started are
    cancelled, the workers are stopped, and what finished before is kept.
    """
    from equiroad.executors import open_executor
    from equiroad.interrupts import Signalled

    settings, config_digest = loaded
    fmt = settings.get("output_format", "csv")
    label = {"config": str(config) if config else "defaults", "config_digest": config_digest[:12]}
    from equiroad.batch.guard import lock_token

    token = lock_token(out_dir)
    jobs = []
    for path in inputs:
        name = Path(path).stem + "_excitation" + output_suffix(fmt)
        report = Path(report_dir) / Path(path).stem if report_dir else None
        jobs.append(
            {
                "input": str(path),
                "output": str(Path(out_dir) / name),
                "settings": settings,
                "config": os.path.abspath(config) if config else None,
                "config_digest": config_digest,
                "report": str(report) if report else None,
                "speed_m_s": speed_m_s if speed_m_s is not None else settings.get("speed_m_s"),
                "command_line": command_line,
                "overwrite": overwrite,
                # what a worker reads and writes: absolute, and checked there to be the
                # files this process sees (a worker started in another folder or host)
                "where": {
                    "input": os.path.abspath(path),
                    "output": os.path.abspath(Path(out_dir) / name),
                    "report": os.path.abspath(report) if report else None,
                    "input_identity": _identity(path),
                    "out_token": token,
                },
            }
        )
    results: list[dict | None] = [None] * len(jobs)
    started = time.time()
    stopped_by: int | None = None
    failed_first = False
    lost: str | None = None  # why the executor lost jobs (its scheduler or a worker gone)
    context = open_executor() if executor is None else contextlib.nullcontext(executor)
    with context as pool:
        futures = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
        try:
            for done, future in enumerate(_completed(futures, pool), start=1):
                if future is None:  # the executor is gone with the jobs it held
                    lost = lost or "the Dask scheduler went away"
                    break
                if future.cancelled():
                    # cancelled by nobody here: the scheduler went away with it
                    if not failed_first and lost is None:
                        lost = "the Dask scheduler went away"
                else:
                    try:
                        result = future.result()
                    except Exception as exc:  # run_job catches a job's own errors
                        lost = lost or _lost_reason(exc)
                        continue
                    results[futures[future]] = result
                    failed = result["status"].startswith("error")
                    if failed and not keep_going and not failed_first:
                        failed_first = True
                        for other in futures:
                            other.cancel()
                if progress is not None:
                    progress(done, len(jobs))
        except (KeyboardInterrupt, Signalled) as exc:
            import signal

            stopped_by = exc.signum if isinstance(exc, Signalled) else int(signal.SIGINT)
            for other in futures:
                other.cancel()
            _stop_workers(pool)
            for future, i in futures.items():  # what finished before the stop is kept
                if results[i] is None and future.done() and not future.cancelled():
                    with contextlib.suppress(BaseException):
                        results[i] = future.result(timeout=0)
                if results[i] is None:  # finished in a worker, its result still in flight
                    results[i] = _finished_record(jobs[i], started)
    if lost is not None:  # a worker may have finished a job whose result never came back
        for i, job in enumerate(jobs):
            if results[i] is None:
                results[i] = _finished_record(job, started)
    why = "not run: the batch was interrupted"
    if stopped_by is None and lost is not None:
        why = f"{_LOST}{lost}; the same command runs it"
    elif stopped_by is None:
        why = "not run: the batch stopped at the first failure (--keep-going runs every file)"
    missing = {"status": why, "channels": []}
    out = [(r if r is not None else {"file": j["input"], "output": j["output"]} | missing) | label
           for j, r in zip(jobs, results, strict=True)]  # fmt: skip
    return out, stopped_by


#: The status of a job its executor lost.
_LOST = "error: no result: "


#: How often (s) a wait for results asks whether the executor is still there.
_POLL_S = 1.0


def _completed(futures, pool: Executor):
    """``futures`` as they complete, then None if the executor went away with some
    (a Dask client that closed after its scheduler went: its futures may never
    resolve)."""
    from equiroad.executors import executor_gone

    pending = set(futures)
    while pending:
        finished, pending = wait(pending, timeout=_POLL_S, return_when=FIRST_COMPLETED)
        yield from finished
        if not finished and executor_gone(pool):
            yield None
            return


def _lost_reason(exc: BaseException) -> str:
    """Why an executor gave an exception for a job (run_job returns a job's own errors):
    its scheduler, or a worker, went away."""
    from concurrent.futures.process import BrokenProcessPool

    said = " ".join(str(exc).split())[:200]
    if isinstance(exc, BrokenProcessPool):
        return "a worker of the pool was killed (out of memory?) and the pool with it"
    name = type(exc).__name__
    if type(exc).__module__.startswith("distributed") or isinstance(exc, (OSError, TimeoutError)):
        return f"the Dask scheduler or its worker went away ({name}: {said})"
    return f"the executor lost it ({name}: {said})"


def _finished_record(job: dict, since: float) -> dict | None:
    """A job's result from its record, when its worker finished it during this run
    (the record written since ``since``, complete, of this config) but the stop came
    before the result reached the batch: the summary must not call it not run."""
    out = Path(job["output"])
    record = out.with_name(out.name + ".json")
    try:
        if not out.exists() or record.stat().st_mtime < since:
            return None
        done = json.loads(record.read_text())
    except (OSError, ValueError):
        return None
    if done.get("pending") or done.get("config_digest") != job["config_digest"]:
        return None
    return {"file": job["input"], "output": job["output"],
            "status": done.get("status", "ok"), "channels": done.get("channels", [])}  # fmt: skip


def _stop_workers(pool: Executor) -> None:
    """End a local pool's worker processes now (a job in a worker may run for minutes);
    a Dask executor's tasks are cancelled with their futures."""
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        with contextlib.suppress(Exception):
            process.kill()


def summary_rows(results: list[dict]) -> list[dict]:
    """One row per channel of every file (one row for a file that failed or did not run).

    A file skipped as up to date has the status its run recorded.

    Parameters
    ----------
    results : list of dict
        Per-file results of :func:`run_batch`.
    """
    rows = []
    for r in results:
        label = {"config": r.get("config", ""), "config_digest": r.get("config_digest", "")}
        status = r.get("recorded_status", r["status"])
        if r["channels"]:
            for ch in r["channels"]:
                rows.append({"file": r["file"], **label, **ch, "status": status})
        else:
            rows.append({"file": r["file"], **label, "channel": "", "status": status})
    return rows


#: summary.csv columns of earlier versions, by the names they have now.
_LEGACY_COLUMNS = {"rms_accel_error": "rms_accel_error_m_s2", "rms_excitation": "rms_excitation_m"}


def read_summary_csv(path: str | Path) -> list[dict]:
    """The rows of an existing ``summary.csv`` (none for a missing file).

    Parameters
    ----------
    path : str or Path
        The file.

    Raises
    ------
    InputError
        For a file that is not a batch summary (it is never replaced then).
    """
    import csv

    p = Path(path)
    if not p.exists():
        return []
    try:
        with p.open(newline="", encoding="utf-8", errors="surrogateescape") as handle:
            rows = list(csv.DictReader(handle))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{p}: cannot read the batch summary ({exc})") from None
    if rows and not {"file", "status"} <= set(rows[0]):
        raise InputError(f"{p}: is not a batch summary (no file and status columns): move it")
    return [{_LEGACY_COLUMNS.get(k, k): v for k, v in row.items()} for row in rows]


def merge_summary(earlier: list[dict], rows: list[dict]) -> list[dict]:
    """``rows`` of this run over the ``earlier`` rows: one row set per input and config
    digest, this run's replacing earlier ones (a file this run did not get to keeps its
    earlier rows).

    Parameters
    ----------
    earlier : list of dict
        Rows of the summary as it was.
    rows : list of dict
        This run's :func:`summary_rows`.
    """

    def key(row: dict) -> tuple[str, str]:
        return row.get("file", ""), row.get("config_digest", "")

    ran: list[dict] = []
    not_run: list[dict] = []
    for row in rows:
        (not_run if str(row.get("status", "")).startswith("not run") else ran).append(row)
    replaced, have = {key(r) for r in ran}, {key(r) for r in earlier}
    return ([r for r in earlier if key(r) not in replaced] + ran
            + [r for r in not_run if key(r) not in have])  # fmt: skip


def write_summary_csv(path: str | Path, rows: list[dict]) -> Path:
    """Write the batch's ``summary.csv`` (:data:`SUMMARY_COLUMNS`, then any held-out
    check's ``validate_<response>_<figure>`` columns), atomically, as RFC 4180 CSV.

    Parameters
    ----------
    path : str or Path
        Output file.
    rows : list of dict
        The rows (:func:`merge_summary` of the earlier ones and :func:`summary_rows`).
    """
    import csv

    from equiroad.io.atomic import atomic_write

    extra = sorted({k for row in rows for k in row if k.startswith("validate_")})
    columns = (*SUMMARY_COLUMNS, *extra)
    with atomic_write(path) as handle:
        writer = csv.DictWriter(handle, columns, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: row.get(k, "") for k in columns} for row in rows)
    return Path(path)


def write_batch_report(
    report: Path,
    rows: list[dict],
    results: list[dict],
    config: Path | None,
    command_line: str | None = None,
) -> Path:
    """The batch summary page, linking each recording's own report.

    Parameters
    ----------
    report : Path
        The report folder (holding the per-recording pages).
    rows : list of dict
        :func:`summary_rows`.
    results : list of dict
        Per-file results of :func:`run_batch`.
    config : Path or None
        The batch config, listed with its digest.
    command_line : str, optional
        The command line recorded on the page.
    """
    from equiroad.report.pages import batch_summary_report, run_metadata

    links = {}
    for r in results:
        page = Path(r["report"]) if r.get("report") else None
        if page is not None and page.is_file():
            links[r["file"]] = page.relative_to(report).as_posix()
    inputs = [] if config is None else [config]
    meta = run_metadata(
        "batch", {"recordings": len(results)}, None, inputs, command_line=command_line
    )
    return batch_summary_report(rows, links, report, meta)


def batch_to(
    inputs: list[Path],
    out_dir: Path,
    config: Path | None = None,
    executor: Executor | None = None,
    progress: Callable[[int, int], None] | None = None,
    report_dir: Path | None = None,
    speed_m_s: float | None = None,
    command_line: str | None = None,
    overwrite: bool = False,
    keep_going: bool = True,
) -> dict:
    """Run a batch into ``out_dir``: outputs, ``summary.csv`` and the report pages.

    Parameters
    ----------
    inputs : list of Path
        Recordings.
    out_dir : Path
        Output folder (created; its parent must exist).
    config : Path, optional
        Batch config (TOML, see the module notes).
    executor : Executor, optional
        Where the jobs run (a local process pool by default).
    progress : callable, optional
        ``progress(files_done, files_total)``.
    report_dir : Path, optional
        Folder for one report per recording and the summary page.
    speed_m_s : float, optional
        Vehicle speed for the reports' PSDs over cycles/m.
    command_line : str, optional
        The command line to record in the reports.
    overwrite : bool
        Replace files equiroad did not write that have an output's name, in a folder
        that holds others' files (``--force``); without it such a file is that job's
        error and stays as it was.
    keep_going : bool
        Run every file whatever fails (the default); False stops starting new ones at
        the first failure. Either way ``failed`` counts the files that failed.

    Returns
    -------
    dict
        ``files`` (per-file results), ``rows`` (the summary rows), ``failed`` (count),
        ``summary`` (path of summary.csv) and ``report`` (the summary page, or None).
    """
    from equiroad.io.atomic import check_output_dir, make_output_dir
    from equiroad.workflows.reconstruction import check_speed

    check_output_dir(out_dir, "--out", overwrite=overwrite)
    check_speed(speed_m_s)
    if report_dir is not None:
        from equiroad.report.pages import check_report_dir

        check_report_dir(report_dir)
    loaded = load_config(config)  # a bad config fails before any folder is made
    _check_outputs(inputs, out_dir, loaded[0].get("output_format", "csv"))
    make_output_dir(out_dir)
    from equiroad.batch.guard import folder_lock, remove_temporaries
    from equiroad.interrupts import signals_stop_work

    summary_path = Path(out_dir) / "summary.csv"
    with folder_lock(out_dir), signals_stop_work():
        earlier = read_summary_csv(summary_path)  # an alien summary.csv: refused now
        remove_temporaries(out_dir, report_dir)  # a killed run's; the lock says none is live
        if report_dir is not None:
            from equiroad.report.pages import make_report_dir

            make_report_dir(report_dir)
        results, stopped_by = _run_jobs(
            inputs, Path(out_dir), config, loaded, executor, progress, report_dir, speed_m_s,
            command_line, overwrite, keep_going,
        )  # fmt: skip
        remove_temporaries(out_dir, report_dir)  # of workers stopped mid-write
        rows = summary_rows(results)
        summary = write_summary_csv(summary_path, merge_summary(earlier, rows))
        failed = sum(1 for r in results if r["status"].startswith("error"))
        lost = [r["status"] for r in results if r["status"].startswith(_LOST)]
        if lost:
            import warnings

            warnings.warn(f"{len(lost)} of {len(results)} files have no result: "
                          f"{lost[0][len(_LOST):].split('; the same')[0]}; {summary} lists "
                          f"them; the same command goes on from there", InputWarning,
                          stacklevel=2)  # fmt: skip
        if stopped_by is not None:
            raise Interrupted(_interrupted_message(results, summary), stopped_by)
        index = None
        if report_dir is not None:
            index = write_batch_report(Path(report_dir), rows, results, config, command_line)
    return {"files": results, "rows": rows, "failed": failed, "summary": summary, "report": index}
