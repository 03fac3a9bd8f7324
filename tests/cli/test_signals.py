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
