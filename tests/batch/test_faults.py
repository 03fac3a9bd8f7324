"""Batches that survive faults: killed at random moments, stopped by SIGINT or SIGTERM,
two on one folder, a Dask worker lost mid-job, a disk that refuses a write; and a status
that tells the truth about truncated, partial and implausible inputs."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.io.csv import write_csv

FS = 1000.0
#: Virtual RPC at a fine step: a job takes about a second, long enough to be killed in.
SLOW = '[reconstruct]\nmethod = "vrpc"\ndt = 1e-6\n'


def _drives(folder, count, seconds=60.0):
    t = np.arange(int(seconds * FS)) / FS
    paths = []
    for i in range(count):
        h = 0.003 * np.sin(2 * np.pi * (2 + i) * t) * np.clip(t, 0, 1)
        accel = equiroad.simulate(h, FS).accel_unsprung
        paths.append(write_csv(folder / f"r{i}.csv", {"time": t, "accel_unsprung": accel}))
    return paths


def _batch(args, **kwargs):
    """``equiroad batch`` in a process (group) of its own."""
    command = [sys.executable, "-m", "equiroad.cli.app", "batch", *map(str, args)]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, text=True, **kwargs)  # fmt: skip


def _wait_for(predicate, timeout_s=60.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _tree(folder):
    """Every file below ``folder``: name -> bytes."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def drives(tmp_path_factory):
    folder = tmp_path_factory.mktemp("drives")
    config = folder / "slow.toml"
    config.write_text(SLOW)
    return folder, _drives(folder, 12, seconds=20.0), config


def test_killed_at_random_moments_it_ends_with_the_uninterrupted_outputs(drives, tmp_path):
    """SIGKILL of the batch and its workers at random moments, then the same command
    again, until one run ends: the folder then holds exactly what one uninterrupted run
    writes, byte for byte (summary rows in any order), no temporary file, no lock. The
    loop is bounded to about a minute."""
    _, inputs, config = drives
    reference = tmp_path / "reference"
    done = _batch([*inputs, "--out", reference, "--config", config])
    assert done.wait(timeout=120) == 0, done.stderr.read()
    out = tmp_path / "out"
    rng = random.Random(17)
    kills, budget = 0, time.monotonic() + 50.0

    def finished():
        return sum(_finished(p) for p in out.glob("*_excitation.csv.json"))

    while kills < 4 and time.monotonic() < budget:
        run = _batch([*inputs, "--out", out, "--config", config])
        if kills == 0:  # the first kill at any moment, start-up included
            time.sleep(rng.uniform(0.1, 2.0))
        else:  # the others some way into a job: after one more finished, at random
            before = finished()
            _wait_for(lambda b=before, r=run: finished() > b or r.poll() is not None, 60)
            time.sleep(rng.uniform(0.0, 0.6))
        if run.poll() is not None:
            assert run.returncode == 0, run.stderr.read()
            break
        os.killpg(run.pid, signal.SIGKILL)
        run.wait()
        kills += 1
    else:
        run = _batch([*inputs, "--out", out, "--config", config])
        assert run.wait(timeout=120) == 0, run.stderr.read()
    assert kills >= 2  # the loop did kill
    got, want = _tree(out), _tree(reference)
    assert sorted(got) == sorted(want)
    for name in want:
        if name == "summary.csv":
            assert sorted(got[name].splitlines()) == sorted(want[name].splitlines())
        else:
            assert got[name] == want[name], name


def _finished(record):
    try:
        return "pending" not in json.loads(record.read_text())
    except (OSError, ValueError):
        return False


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_within_two_seconds_and_keeps_what_finished(drives, tmp_path, signum,
                                                                   code):  # fmt: skip
    _, inputs, config = drives
    out = tmp_path / "out"
    run = _batch([*inputs, "--out", out, "--config", config])
    assert _wait_for(lambda: any(_finished(p) for p in out.glob("*_excitation.csv.json")))
    os.kill(run.pid, signum)  # the batch's own process, as `kill` or a scheduler sends it
    sent = time.monotonic()
    assert run.wait(timeout=10) == code
    assert time.monotonic() - sent < 2.0
    err = run.stderr.read().strip().splitlines()
    assert err[-1].startswith("equiroad: interrupted: ") and "files finished and kept" in err[-1]
    names = [p.name for p in out.iterdir()]
    assert not [n for n in names if ".tmp" in n] and ".equiroad-lock" not in names
    rows = (out / "summary.csv").read_text().splitlines()[1:]
    assert len(rows) == len(inputs)
    finished = [r for r in rows if r.endswith(",ok")]
    assert finished and len(finished) + sum("not run" in r for r in rows) == len(inputs)
    for row in finished:  # every one it says finished is there, whole
        stem = row.split(",")[0].rsplit("/", 1)[-1].removesuffix(".csv")
        assert (out / f"{stem}_excitation.csv.json").is_file()
    # and the same command goes on from there
    again = _batch([*inputs, "--out", out, "--config", config, "--json"])
    stdout, stderr = again.communicate(timeout=120)
    assert again.returncode == 0, stderr
    statuses = [f["status"] for f in json.loads(stdout)["files"]]
    assert statuses.count("skipped (up to date)") >= len(finished)
    assert set(statuses) <= {"ok", "skipped (up to date)"}


def test_one_batch_at_a_time_and_a_stale_lock_is_taken_over(drives, tmp_path, capsys):
    import socket

    _, inputs, _ = drives
    out = tmp_path / "out"
    out.mkdir()
    (out / ".equiroad-out").touch()
    lock = out / ".equiroad-lock"
    host = socket.gethostname()
    lock.write_text(json.dumps({"pid": os.getpid(), "host": host, "started": "now"}))
    assert main(["batch", str(inputs[0]), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"another batch (PID {os.getpid()}" in err[0]
    lock.write_text(json.dumps({"pid": 1, "host": "elsewhere", "started": "then"}))
    assert main(["batch", str(inputs[0]), "--out", str(out)]) == 2
    assert "a batch on host elsewhere" in capsys.readouterr().err
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    lock.write_text(json.dumps({"pid": dead.pid, "host": host, "started": "then"}))
    (out / ".r0_excitation.csv.equiroad-abc12345.tmp").write_text("half")  # a killed run's
    assert main(["batch", str(inputs[0]), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"took over the lock of a batch that is no longer running (PID {dead.pid})" in err
    assert not lock.exists() and not list(out.glob(".*.tmp"))


def test_a_lost_dask_worker_costs_time_not_files(tmp_path):
    """A LocalCluster's worker killed while it runs a job: the job runs again on a worker
    (the nanny starts a new one) and every file comes out."""
    distributed = pytest.importorskip("distributed", reason="needs the dask extra")
    from equiroad.batch.run import batch_to

    inputs = _drives(tmp_path, 4)
    config = tmp_path / "slow.toml"
    config.write_text(SLOW)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:  # fmt: skip
        import threading

        box = {}
        worker = threading.Thread(
            target=lambda: box.update(done=batch_to(inputs, tmp_path / "out", config,
                                                    executor=client.get_executor())))  # fmt: skip
        worker.start()
        assert _wait_for(lambda: any(client.processing().values()), 60)
        busy = next(addr for addr, tasks in client.processing().items() if tasks)
        pid = client.run(os.getpid, workers=[busy])[busy]
        os.kill(pid, signal.SIGKILL)
        worker.join(timeout=180)
    statuses = [r["status"] for r in box["done"]["files"]]
    assert statuses == ["ok"] * 4


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _finished(record):
    try:
        return not json.loads(record.read_text()).get("pending")
    except (OSError, ValueError):
        return False


def _answers(address):
    import socket

    host, port = address.removeprefix("tcp://").rsplit(":", 1)
    try:
        socket.create_connection((host, int(port)), timeout=1).close()
    except OSError:
        return False
    return True


@pytest.mark.slow
def test_a_lost_dask_scheduler_is_an_honest_status_and_the_rerun_goes_on(tmp_path):
    """A scheduler and a worker in processes of their own; the scheduler SIGKILLed while
    the batch runs: the files it finished are ok, the others "error: no result" (it said
    "0 failed", exit 0, with a traceback), one line says so, exit 1; the same command on
    a local pool then runs only those."""
    pytest.importorskip("distributed", reason="needs the dask extra")
    inputs = _drives(tmp_path, 6)
    config = tmp_path / "slow.toml"
    config.write_text(SLOW)
    address = f"tcp://127.0.0.1:{_free_port()}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                                  "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                                  "--no-dashboard"], **quiet)  # fmt: skip
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                               "--nthreads", "1", "--no-dashboard", "--no-nanny"],
                              cwd=tmp_path, **quiet)  # fmt: skip
    out = tmp_path / "out"
    try:
        assert _wait_for(lambda: _answers(address), 60), "the scheduler did not start"
        run = _batch([*inputs, "--out", out, "--config", config, "--scheduler", address,
                      "--json"])  # fmt: skip
        assert _wait_for(lambda: _finished(out / "r0_excitation.csv.json"), 120), \
            run.communicate(timeout=60)  # fmt: skip
        scheduler.kill()
        stdout, stderr = run.communicate(timeout=120)
    finally:
        for process in (scheduler, worker):
            process.kill()
            process.wait()
    assert run.returncode == 1, stderr
    assert "Traceback" not in stderr
    statuses = [f["status"] for f in json.loads(stdout)["files"]]
    lost = [s for s in statuses if s != "ok"]
    assert statuses[0] == "ok" and lost, statuses
    assert all(s == "error: no result: the Dask scheduler went away; the same command runs it"
               for s in lost), statuses  # fmt: skip
    assert f"{len(lost)} of 6 files have no result: the Dask scheduler went away" in stderr
    again = _batch([*inputs, "--out", out, "--config", config, "--json"])
    stdout, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    statuses = [f["status"] for f in json.loads(stdout)["files"]]
    assert statuses.count("ok") >= len(lost) - 1  # the job the worker held may be done
    assert all(s in ("ok", "skipped (up to date)") for s in statuses), statuses


def test_a_disk_that_refuses_the_summary_is_one_line_and_leaves_no_part(
    drives, tmp_path, capsys, monkeypatch
):
    """A write that fails with ENOSPC (a fault injected into the atomic rename): one line
    naming the file, exit 2, no temporary file; the outputs written before are whole."""
    import equiroad.io.atomic as atomic

    _, inputs, _ = drives
    real = os.replace

    def full(src, dst):
        if str(dst).endswith("summary.csv"):
            raise OSError(28, "No space left on device")
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", full)
    out = tmp_path / "out"
    assert main(["batch", str(inputs[0]), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "summary.csv: cannot write (No space left on device)" in err[0]
    names = sorted(p.name for p in out.iterdir())
    assert names == [".equiroad-out", "r0_excitation.csv", "r0_excitation.csv.json"]


def test_a_read_only_output_folder_is_one_line(drives, tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders (the tmpfs tests cover it)")
    _, inputs, _ = drives
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        assert main(["batch", str(inputs[0]), "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "cannot write" in err[0]
    finally:
        out.chmod(0o755)
    assert list(out.iterdir()) == []


# -- honest status ---------------------------------------------------------------------


def _statuses(capsys, args):
    code = main(["batch", *map(str, args), "--json"])
    payload = json.loads(capsys.readouterr().out)
    return code, {os.path.basename(f["file"]): f["status"] for f in payload["files"]}, payload


def test_truncated_partial_and_implausible_inputs_are_not_ok(tmp_path, capsys):
    pytest.importorskip("nptdms", reason="needs the tdms extra")
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    t = np.arange(20_000) / FS
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t, 0, 1), FS)
    wheels = {name: accel.accel_unsprung * (1 + 0.1 * k)
              for k, name in enumerate(("FL", "FR", "RL", "RR"))}  # fmt: skip
    good = tmp_path / "good.tdms"
    write_recording(good, Recording([Channel(n, v, FS, "m/s2") for n, v in wheels.items()]))
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(good.read_bytes()[: int(0.6 * good.stat().st_size)])
    partial = write_csv(tmp_path / "partial.csv", {"time": t, "FL": wheels["FL"]})
    wild = write_csv(tmp_path / "wild.csv", {"time": t, "FL": 300.0 * np.sign(np.sin(40 * t))})
    config = tmp_path / "four.toml"
    config.write_text('[reconstruct]\ncolumns = ["FL", "FR", "RL", "RR"]\n')
    out = tmp_path / "out"
    code, status, _ = _statuses(capsys, [good, cut, partial, "--out", out, "--config", config])
    assert code == 1
    assert status["good.tdms"] == "ok"
    assert status["cut.tdms"].startswith(("warning:", "error:"))
    assert "shorter than" in status["cut.tdms"] or "no channel" in status["cut.tdms"]
    assert status["partial.csv"].startswith("error:") and "no channel 'FR'" in status["partial.csv"]
    summary = (out / "summary.csv").read_text()
    assert "no channel 'FR'" in summary  # the reason is in the table and the CSV
    code, status, _ = _statuses(capsys, [wild, "--out", tmp_path / "out2", "--config",
                                         _columns(tmp_path, ["FL"])])  # fmt: skip
    assert status["wild.csv"].startswith("warning:"), status


def _columns(folder, names):
    path = folder / "cols.toml"
    path.write_text(f"[reconstruct]\ncolumns = {json.dumps(names)}\n")
    return path


def test_fail_fast_starts_nothing_after_the_first_failure(tmp_path):
    """One worker, the broken file first: with --fail-fast the files still waiting are
    not run (the one the worker took meanwhile may be); with --keep-going all run."""
    from concurrent.futures import ThreadPoolExecutor

    from equiroad.batch.run import batch_to

    inputs = _drives(tmp_path, 4, seconds=3.0)
    bad = tmp_path / "a_broken.csv"
    bad.write_text("time,accel_unsprung\n0,1\n")
    for keep_going in (False, True):
        with ThreadPoolExecutor(max_workers=1) as pool:
            done = batch_to([bad, *inputs], tmp_path / f"out_{keep_going}", executor=pool,
                            keep_going=keep_going)  # fmt: skip
        statuses = [f["status"] for f in done["files"]]
        assert statuses[0].startswith("error:") and done["failed"] == 1
        not_run = [s for s in statuses[1:] if s.startswith("not run: the batch stopped")]
        assert set(statuses[1:]) <= {"ok", *not_run}
        assert (len(not_run) >= 2) if not keep_going else not not_run


def test_a_file_finished_while_its_result_was_in_flight_is_not_called_not_run(tmp_path):
    """The stop can come after a worker wrote a file's final record and before its
    result reached the batch (CI saw it once, under load): the summary then takes the
    record, written in this run, complete and of this config; not a pending one, an
    older one or another config's."""
    import time as _time

    from equiroad.batch.run import _finished_record

    out = tmp_path / "r0_excitation.csv"
    record = tmp_path / "r0_excitation.csv.json"
    job = {"input": str(tmp_path / "r0.csv"), "output": str(out), "config_digest": "abc"}
    since = _time.time() - 1.0
    out.write_text("time,excitation\n")
    record.write_text(json.dumps({"config_digest": "abc", "status": "ok",
                                  "channels": [{"channel": "accel_unsprung"}]}))  # fmt: skip
    got = _finished_record(job, since)
    assert got is not None and got["status"] == "ok" and got["channels"]
    record.write_text(json.dumps({"config_digest": "abc", "pending": True}))
    assert _finished_record(job, since) is None
    record.write_text(json.dumps({"config_digest": "other", "status": "ok"}))
    assert _finished_record(job, since) is None
    record.write_text(json.dumps({"config_digest": "abc", "status": "ok"}))
    assert _finished_record(job, _time.time() + 10.0) is None  # written before this run
    out.unlink()
    assert _finished_record(job, since) is None


def test_a_pool_worker_killed_as_out_of_memory_is_an_honest_status(drives, tmp_path):
    """SIGKILL of one pool worker (what the kernel's out-of-memory killer does): the pool
    breaks; the files finished are ok, the others "error: no result" in one line, exit
    1, no traceback; the same command then runs only those."""
    _, inputs, config = drives
    out = tmp_path / "out"
    run = _batch([*inputs, "--out", out, "--config", config, "--json"])
    assert _wait_for(lambda: _finished(out / "r0_excitation.csv.json"), 120)
    workers = _children_of(run.pid)
    assert run.poll() is None and workers, "the batch ended before its pool started"
    os.kill(workers[0], signal.SIGKILL)
    stdout, stderr = run.communicate(timeout=120)
    assert run.returncode == 1, stderr
    assert "Traceback" not in stderr
    statuses = [f["status"] for f in json.loads(stdout)["files"]]
    lost = [s for s in statuses if s != "ok"]
    assert "ok" in statuses and lost, statuses
    assert set(lost) == {"error: no result: a worker of the pool was killed (out of memory?) "
                         "and the pool with it; the same command runs it"}, statuses  # fmt: skip
    assert f"{len(lost)} of {len(inputs)} files have no result: a worker" in stderr
    again = _batch([*inputs, "--out", out, "--config", config, "--json"])
    stdout, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    statuses = [f["status"] for f in json.loads(stdout)["files"]]
    assert all(s in ("ok", "skipped (up to date)") for s in statuses), statuses


def _children_of(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    fields = stat.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_a_batch_killed_by_its_pid_takes_its_workers_with_it(drives, tmp_path):
    """SIGKILL of the batch process alone (its PID, as a user's kill does, not its group):
    the pool's workers end with it (they went on writing outputs, then hung for ever at
    about 188 MB each)."""
    _, inputs, config = drives
    run = _batch([*inputs, "--out", tmp_path / "out", "--config", config])
    assert _wait_for(lambda: len(_children_of(run.pid)) >= 2 or run.poll() is not None, 60)
    workers = _children_of(run.pid)
    assert run.poll() is None and workers, "the batch ended before its pool started"
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    # 30 s: a worker ends at its next check of its parent; on a machine loaded by other
    # work (a CI run beside a 3 h benchmark) one outlived 10 s
    assert _wait_for(lambda: not any(_alive(w) for w in workers), 30), [
        w for w in workers if _alive(w)]  # fmt: skip
