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
    # Virtual RPC at 1e-6 s: about ten seconds of work, stopped after two
    command = [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(source), "-o",
               str(out), "--method", "vrpc", "--dt", "1e-6"]  # fmt: skip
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
    command = [sys.executable, "-m", "equiroad.cli.app", "tune", "--out", str(out),
               "--duration", "30"]  # fmt: skip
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
