"""Every command stops on SIGTERM as on Ctrl-C: exit 128 + the signal, one line, and no
output or temporary file left half-written."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import equiroad
from equiroad.io.csv import write_csv


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_reconstruct_stopped_by_a_signal_leaves_nothing(tmp_path, signum, code):
    fs = 1000.0
    t = np.arange(int(120 * fs)) / fs
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t, 0, 1), fs)
    source = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel.accel_unsprung})
    out = tmp_path / "h.csv"
    # Virtual RPC at 1e-7 s: about 17 s of work, stopped after 2.5. At 1e-6 s the compiled
    # loop finished the whole run (3.8 s with its imports) before a signal on a fast machine
    command = [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(source), "-o",
               str(out), "--method", "vrpc", "--dt", "1e-7"]  # fmt: skip
    run = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    time.sleep(2.5)
    run.send_signal(signum)
    sent = time.monotonic()
    assert run.wait(timeout=20) == code
    assert time.monotonic() - sent < 2.0
    err = run.stderr.read().strip().splitlines()
    assert err[-1].startswith(f"equiroad: interrupted ({signal.Signals(signum).name}): ")
    assert not [line for line in err if "Traceback" in line]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.csv"]  # no output, no .tmp


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_tune_stopped_in_its_process_group_says_one_line(tmp_path, signum, code):
    """Ctrl-C reaches the pool's workers too: they end quietly (they printed a traceback
    each), the command says one line, and no half folder is left."""
    import os

    out = tmp_path / "tuned"
    # a grid long enough that the signal at 6 s lands inside it: with 30 s records a
    # warm, idle machine finished the whole tune (8 s, its grid 3.8 s) before the signal
    command = [sys.executable, "-m", "equiroad.cli.app", "tune", "--out", str(out),
               "--duration", "120"]  # fmt: skip
    run = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(6.0)
    os.killpg(run.pid, signum)
    assert run.wait(timeout=60) == code
    err = [line for line in run.stderr.read().strip().splitlines()
           if not line.startswith("gain grid:")]  # fmt: skip
    assert err == [
        f"equiroad: interrupted ({signal.Signals(signum).name}): the file being "
        f"written was not written; files already complete were kept"
    ], err
    assert not out.exists()


@pytest.mark.parametrize("delay_s", [0.2, 0.35, 0.6])
def test_a_signal_while_the_command_line_starts_is_one_line(tmp_path, delay_s):
    """SIGINT while Python still imports the command line: Python's KeyboardInterrupt
    traceback of the import, exit -2 (a fresh install, its modules still compiling, put
    a kill at 30 % of a run there). Now one line and 130, whenever it lands after
    Python's own start (its first few tens of ms, before any of equiroad runs)."""
    fs = 200.0
    t = np.arange(int(20 * fs)) / fs
    source = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": np.sin(t)})
    command = [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(source), "-o",
               str(tmp_path / "h.csv")]  # fmt: skip
    run = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    time.sleep(delay_s)
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=60)
    assert run.returncode in (0, 130), err
    assert "Traceback" not in err
    if run.returncode == 130:
        assert err.strip().splitlines()[-1].startswith("equiroad: interrupted (SIGINT)")
        assert not (tmp_path / "h.csv").exists()


@pytest.mark.parametrize("where", ["entering", "leaving"])
def test_a_signal_as_the_commands_scopes_open_or_close_is_one_line(monkeypatch, capsys, where):
    """SIGINT after the handler is installed but outside the run's own except clauses
    (as the input-protection scope opens, or as it closes once the work is done): a
    kill at 30 % of ``convert`` landed there, the traceback and exit 1."""
    import contextlib
    import importlib

    from equiroad.interrupts import Signalled
    from equiroad.io import atomic

    @contextlib.contextmanager
    def signalled_scope():
        if where == "entering":
            raise Signalled(signal.SIGINT)
        yield
        raise Signalled(signal.SIGINT)

    monkeypatch.setattr(atomic, "protecting_inputs", signalled_scope)
    app = importlib.import_module("equiroad.cli.app")  # the module, not the Typer app
    before = signal.getsignal(signal.SIGINT)  # (ignored where CI runs in the background)
    assert app.main(["--help"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("equiroad: interrupted (SIGINT): ")
    assert signal.getsignal(signal.SIGINT) == before  # restored


def test_a_signal_inside_numbas_native_callback_waits_until_python_runs(monkeypatch):
    """A signal landing in llvmlite's object-cache callback (called from C while numba
    loads a kernel) raised there and crashed the process (SIGSEGV, in a fresh clone's
    first run): it is sent again a moment later instead, and then stops the work."""
    import types

    import equiroad.interrupts as interrupts

    sent = []
    monkeypatch.setattr(interrupts, "_again_soon", lambda signum, **_: sent.append(signum))
    module = compile("def _raw_object_cache_notify(self, data):\n    pass\n",
                     "/venv/site-packages/llvmlite/binding/executionengine.py", "exec")  # fmt: skip
    code = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    inside = types.SimpleNamespace(f_code=code, f_back=None)
    ours = types.SimpleNamespace(f_code=compile("pass", "/src/equiroad/io/csv.py", "exec"),
                                 f_back=None)  # fmt: skip
    with interrupts.signals_stop_work():
        handler = signal.getsignal(signal.SIGTERM)
        handler(signal.SIGTERM, inside)  # deferred: no exception in the callback
        assert sent == [signal.SIGTERM]
        with pytest.raises(interrupts.Signalled):
            handler(signal.SIGTERM, ours)


def test_a_signal_landing_in_a_weakref_callback_as_the_command_line_starts_stops_it():
    """Before the work starts, the handler's exit raised inside a weakref callback
    (numba's type disposal, as the command line imports) was swallowed ("Exception
    ignored") and the run went on to exit 1; now it is sent again and stops the run:
    one line, 130."""
    script = (
        "import sys; sys.argv[0] = '-m'\n"
        "import equiroad.cli, os, signal, time, weakref\n"
        "class Thing: pass\n"
        "def callback(_):\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    deadline = time.monotonic() + 0.2\n"
        "    while time.monotonic() < deadline: pass\n"
        "    print('callback ran to its end')\n"
        "thing = Thing(); ref = weakref.ref(thing, callback); del thing\n"
        "time.sleep(2.0)\n"
        "print('ran on')\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)  # fmt: skip
    assert done.returncode == 130, done.stderr
    assert done.stdout == ""  # stopped inside the callback, and not after it
    assert done.stderr.splitlines() == [
        "equiroad: interrupted (SIGINT) outside its work: no file was left half-written"
    ]
