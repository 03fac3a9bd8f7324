"""Signals as an orderly stop, and the steps a signal waits for."""

from __future__ import annotations

import os
import signal
import time

import pytest

from equiroad.interrupts import Signalled, defers_signals, signals_stop_work


def test_a_signal_waits_for_a_function_that_defers_it_then_stops_the_work():
    """SIGTERM sent inside a deferring function lands after it returns (within the
    resend's 20 ms and a margin), not inside it; without the decorator it lands inside
    (the figure can fail)."""
    log = []

    @defers_signals
    def critical():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # Python runs the handler here, inside the function
        log.append("whole")

    def plain():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)
        log.append("plain finished")

    with pytest.raises(Signalled), signals_stop_work():
        critical()
        log.append("returned")
        time.sleep(2.0)  # the signal, sent again, lands here
        log.append("not reached")
    assert log == ["whole", "returned"]
    log.clear()
    with pytest.raises(Signalled), signals_stop_work():
        plain()
    assert log == []


def test_an_interrupt_as_the_temporary_file_is_made_leaves_none(tmp_path, monkeypatch):
    """atomic_write's temporary file made, then a signal before the write starts: the
    file is removed (the kill test found one left at this moment)."""
    import tempfile

    from equiroad.io import atomic

    made = tempfile.mkstemp

    def made_then_signalled(*args, **kwargs):
        out = made(*args, **kwargs)
        os.kill(os.getpid(), signal.SIGTERM)
        return out

    monkeypatch.setattr(tempfile, "mkstemp", made_then_signalled)
    with pytest.raises(Signalled), signals_stop_work():
        with atomic.atomic_write(tmp_path / "out.txt") as handle:
            handle.write("x")
            time.sleep(2.0)
    assert list(tmp_path.iterdir()) == []
