"""Every writing command stopped at four moments by SIGINT, SIGTERM and SIGKILL: its
output is never there half-written (absent, or the uninterrupted run's bytes), its
inputs never change, a signal it can catch gives one line and 128 + the signal, and the
same command then gives the uninterrupted run's bytes. Every run but the first is
``--force`` over what the runs before it left.

The moments are shares of the command's own uninterrupted time, so that the kills land
while it reads, computes and writes on any machine."""

from __future__ import annotations

import hashlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import equiroad
from equiroad.io.csv import write_csv

FS = 1000.0
#: The share of the uninterrupted run's time at which each signal is sent.
MOMENTS = {signal.SIGINT: (0.3,), signal.SIGTERM: (0.6, 0.95), signal.SIGKILL: (0.45,)}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A logger's record (cut from a drive, in g with gravity and an offset, ending
    abruptly), an excitation file and a road profile."""
    folder = tmp_path_factory.mktemp("inputs")
    rng = np.random.default_rng(4)
    n = int(60 * FS)
    t = np.arange(n + 3000) / FS
    road = np.cumsum(rng.normal(size=t.size)) * 2e-5 + 0.003 * np.sin(2 * np.pi * 1.1 * t)
    accel = equiroad.simulate(road - road[0], FS).accel_unsprung[3000:]
    g = 9.80665
    record = write_csv(folder / "rec.csv", {"time": t[:n], "accel_unsprung": (accel + g + 0.04) / g,
                                            "speed": 15.0 + 0 * t[:n]})  # fmt: skip
    excitation = write_csv(folder / "h.csv", {"time": t[:n], "excitation": road[:n] - road[0]})
    x = np.arange(0, 2000.0, 0.05)
    elevation = np.cumsum(rng.normal(size=x.size)) * 1e-4
    profile = write_csv(folder / "profile.csv", {"distance": x, "elevation": elevation})
    return {"rec": record, "h": excitation, "profile": profile}


#: Each command: its arguments (``{rec}`` and the like are the inputs, ``{out}`` the
#: output folder) and the outputs it writes there.
COMMANDS = {
    "reconstruct csv": (["reconstruct", "{rec}", "--units", "g", "-o", "{out}/road.csv"],
                        ["road.csv"]),
    "reconstruct drv and report": (["reconstruct", "{rec}", "--units", "g", "--method", "kalman",
                                    "-o", "{out}/road.drv", "--report", "{out}/report"],
                                   ["road.drv"]),
    "survey": (["survey", "{rec}", "--units", "accel_unsprung=g", "--speed-channel", "speed",
                "-o", "{out}/segments.csv"], ["segments.csv"]),
    "simulate": (["simulate", "{h}", "-o", "{out}/responses.csv"], ["responses.csv"]),
    "convert": (["convert", "{rec}", "{out}/rec.mat"], ["rec.mat"]),
    "drive": (["drive", "{profile}", "--speed", "20", "-o", "{out}/excitation.csv"],
              ["excitation.csv"]),
}  # fmt: skip


def _argv(args, inputs, out):
    values = {k: str(v) for k, v in inputs.items()} | {"out": str(out)}
    # --force: each run replaces what a run before it left (whole, or nothing)
    return [sys.executable, "-m", "equiroad.cli.app", *(a.format(**values) for a in args),
            "--force"]  # fmt: skip


def _digests(paths):
    return {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_command_killed_at_any_moment_leaves_its_files_whole(tmp_path, inputs, name):
    args, outputs = COMMANDS[name]
    given = _digests(inputs.values())
    reference = tmp_path / "reference"
    reference.mkdir()
    start = time.monotonic()
    done = subprocess.run(_argv(args, inputs, reference), capture_output=True, text=True)
    wall = time.monotonic() - start
    assert done.returncode == 0, done.stderr
    expected = {o: (reference / o).read_bytes() for o in outputs}
    out = tmp_path / "out"
    out.mkdir()
    for signum, shares in MOMENTS.items():
        for share in shares:
            run = subprocess.Popen(_argv(args, inputs, out), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)  # fmt: skip
            time.sleep(share * wall)
            run.send_signal(signum)
            _, err = run.communicate(timeout=120)
            said = f"{name}, {signal.Signals(signum).name} at {share:.0%}: {err[-600:]}"
            if signum != signal.SIGKILL and run.returncode != 0:
                assert run.returncode == 128 + signum, said
                assert err.strip().splitlines()[-1].startswith("equiroad: interrupted"), said
                assert "Traceback" not in err, said
                assert not list(out.rglob(".*.tmp")), said  # nothing left half-written
            for o in outputs:  # absent, or whole
                if (out / o).exists():
                    assert (out / o).read_bytes() == expected[o], said
            assert _digests(inputs.values()) == given, said
    done = subprocess.run(_argv(args, inputs, out), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    for o in outputs:
        assert (out / o).read_bytes() == expected[o], o
