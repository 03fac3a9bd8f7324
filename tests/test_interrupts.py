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


def _signal_inside(callback_kind: str, signum: int, finished: list) -> None:
    """Send ``signum`` so that its handler runs inside a callback Python calls from C,
    where a raised exception is only printed ("Exception ignored in ..."); ``finished``
    gains an item if the callback ran to its end (the handler did not raise in it)."""
    import gc
    import weakref

    sent = []

    def land_here(*_):
        if sent:  # a gc callback runs at a collection's start and at its end: once
            return
        sent.append(signum)
        os.kill(os.getpid(), signum)
        deadline = time.monotonic() + 0.2
        while time.monotonic() < deadline:  # the handler runs on one of these steps
            pass
        finished.append(True)

    class Thing:
        pass

    if callback_kind == "weakref":
        thing = Thing()
        ref = weakref.ref(thing, land_here)  # noqa: F841 (kept for its callback)
        del thing
    elif callback_kind == "finalize":
        thing = Thing()
        weakref.finalize(thing, land_here)
        del thing
    elif callback_kind == "__del__":
        Thing.__del__ = land_here
        Thing()
    else:
        gc.callbacks.append(land_here)
        try:
            gc.collect()
        finally:
            gc.callbacks.remove(land_here)


@pytest.mark.parametrize("kind", ["weakref", "finalize", "__del__", "gc"])
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_landing_in_a_callback_from_c_still_stops_the_work(kind, signum):
    """The handler raises inside a weakref callback, a finaliser, a ``__del__`` or a
    garbage collector's callback, where Python swallows the exception (numba's type
    disposal: the kill test's run went on and exited 0): it is sent again and stops the
    work after the callback. Without the hook the sleep below runs to its end (the test
    fails there), as the next test checks with the hook taken out."""
    log, finished = [], []
    with pytest.raises(Signalled) as stopped, signals_stop_work(interrupt=True):
        _signal_inside(kind, signum, finished)
        time.sleep(2.0)  # the signal, sent again, lands here (or in the collection after)
        log.append("not reached")
    assert stopped.value.signum == signum
    assert finished == []  # it was raised inside the callback, and swallowed there
    assert log == []


def test_without_the_hook_the_swallowed_signal_is_lost(monkeypatch):
    """The counter-check: with the unraisable hook that resends taken out (Python's own
    hook put back), the same signal in a weakref callback is swallowed and the work
    runs on; so the test above can fail."""
    import sys

    from equiroad import interrupts

    monkeypatch.setattr(interrupts, "swallowed_signal", lambda info: False)
    monkeypatch.setattr(sys, "unraisablehook", lambda info: None)  # quiet, as lost
    log, finished = [], []
    with signals_stop_work(interrupt=True):
        _signal_inside("weakref", signal.SIGTERM, finished)
        time.sleep(0.3)
        log.append("ran on")
    assert log == ["ran on"] and finished == []


def test_other_unraisable_exceptions_go_to_the_previous_hook(monkeypatch):
    """Only a signal's exception is taken: any other one reaches the hook that was in
    place, and that hook is back after the block."""
    import sys
    import weakref

    seen = []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: seen.append(info.exc_type))
    before = sys.unraisablehook

    def fails(_):
        raise ValueError("in a callback")

    class Thing:
        pass

    with signals_stop_work():
        thing = Thing()
        ref = weakref.ref(thing, fails)  # noqa: F841
        del thing
    assert seen == [ValueError]
    assert sys.unraisablehook is before


def test_a_signal_swallowed_twice_is_sent_again_once(monkeypatch):
    """Two copies swallowed before the resend lands (a gc callback at a collection's
    start and end): one sender, so that no second copy lands after the work has stopped
    (it killed the test run with the default handler, exit 143); once a handler acts
    on it, it is not sent again."""
    from equiroad import interrupts

    sent = []

    def kill(pid, signum):
        sent.append(signum)
        interrupts.handled(signum)  # the handler acts on the first copy

    monkeypatch.setattr(os, "kill", kill)
    interrupts._again_soon(signal.SIGTERM)
    interrupts._again_soon(signal.SIGTERM)
    time.sleep(0.2)
    assert sent == [signal.SIGTERM]
    interrupts._again_soon(signal.SIGTERM)  # acted on: a later one is sent again
    time.sleep(0.2)
    assert sent == [signal.SIGTERM, signal.SIGTERM]


def test_a_resend_no_handler_acts_on_is_sent_again_until_one_does(monkeypatch):
    """A copy lost before any handler saw it (a loaded machine's cold start: the run
    went on and exited 1) is sent again every 20 ms until a handler acts on it."""
    from equiroad import interrupts

    sent = []
    monkeypatch.setattr(os, "kill", lambda pid, signum: sent.append(time.monotonic()))
    start = time.monotonic()
    interrupts._again_soon(signal.SIGUSR1)
    time.sleep(0.5)
    interrupts.handled(signal.SIGUSR1)
    count = len(sent)
    time.sleep(0.6)
    assert 5 <= count <= 26 and len(sent) == count  # every 20 ms; then no more
    assert sent[0] - start == pytest.approx(0.02, abs=0.05)


def _frame_in(filename: str, function: str, self_class: str | None = None):
    """A frame of a function named ``function`` in a file named ``filename`` (with a
    local ``self`` of a class so named), as a signal handler would see it."""
    import sys

    source = (f"class {self_class or 'Other'}:\n    pass\n"
              f"def {function}(self):\n    return sys._getframe()\n")  # fmt: skip
    namespace = {"sys": sys}
    exec(compile(source, filename, "exec"), namespace)
    return namespace[function](namespace[self_class or "Other"]())


@pytest.mark.parametrize(
    ("filename", "function", "self_class", "defers"),
    [("/site-packages/llvmlite/binding/executionengine.py", "_raw_object_cache_notify", None,
      True),
     ("/site-packages/llvmlite/binding/executionengine.py", "_raw_object_cache_getbuffer",
      None, True),
     ("/site-packages/llvmlite/binding/ffi.py", "__call__", None, False),
     ("<frozen importlib._bootstrap_external>", "exec_module", "ExtensionFileLoader", True),
     ("<frozen importlib._bootstrap_external>", "create_module", "ExtensionFileLoader", True),
     ("<frozen importlib._bootstrap_external>", "exec_module", "SourceFileLoader", False),
     ("/site-packages/numba/core/caching.py", "load_overload", None, False)],
    ids=["llvmlite notify", "llvmlite getbuffer", "llvmlite ffi call", "extension exec",
         "extension create", "python import", "numba"],
)  # fmt: skip
def test_a_signal_waits_only_where_c_cannot_unwind_it(filename, function, self_class, defers):
    """Deferred: llvmlite's object-cache callbacks (C calls them: SIGSEGV) and an extension
    module's initialisation (ImportError); raised: anything else, a pure-Python import
    and llvmlite's wrappers of its C calls too (deferring all of those kept a signal out
    of a short run's whole work: numba loading its cache is such calls end to end)."""
    from equiroad.interrupts import _in_native_callback

    assert _in_native_callback(_frame_in(filename, function, self_class)) is defers


def test_a_signal_deferred_as_an_inner_block_ends_stops_the_outer_work():
    """A signal deferred in the last step of a nested block (a batch inside the command
    line's work) is not dropped as that block ends: the outer block's handler acts on
    its copy, and the outer work stops."""
    log = []

    @defers_signals
    def last_step():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # the handler runs here, and defers it

    with pytest.raises(Signalled), signals_stop_work():
        with signals_stop_work():
            last_step()
        log.append("inner ended")
        time.sleep(2.0)  # the outer work: the copy lands here
        log.append("not reached")
    assert log == ["inner ended"]
