import io

from rich.console import Console

from equiroad.cli import progress


def test_bar_renders_when_enabled(monkeypatch):
    buffer = io.StringIO()
    monkeypatch.setattr(
        "rich.console.Console", lambda **kw: Console(file=buffer, force_terminal=True, width=80)
    )
    with progress.progress_bar(enabled=True) as update:
        update("Virtual RPC", 5, 10)
        update("Virtual RPC", 10, 10)
    assert "Virtual RPC" in buffer.getvalue()


def test_silent_when_disabled(capsys):
    with progress.progress_bar(enabled=False) as update:
        update("x", 1, 2)
    assert capsys.readouterr() == ("", "")


class _Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_a_long_run_says_early_how_long_it_will_take(monkeypatch, capsys):
    clock = _Clock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    with progress.progress_bar(enabled=False, title="compare") as update:
        clock.now += 0.5
        update("sine 1 Hz", 1, 100)  # 1 % after 0.5 s: too early to tell
        assert capsys.readouterr().err == ""
        clock.now += 0.5
        update("sine 5 Hz", 5, 100)  # 5 % after 1 s: 20 s in all
        clock.now += 10.0
        update("chirp", 50, 100)  # said once only
    err = capsys.readouterr().err
    assert err == "compare: about 20 s in all, 19 s to go (from the first 5 %)\n"


def test_an_estimate_after_two_seconds_and_in_minutes(monkeypatch, capsys):
    clock = _Clock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    with progress.progress_bar(enabled=False) as update:
        clock.now += 2.0
        update("reconstruct", 1, 100)  # 1 % after 2 s: 200 s
    assert "reconstruct: about 3.3 min in all" in capsys.readouterr().err


def test_a_short_run_says_nothing(monkeypatch, capsys):
    clock = _Clock()
    monkeypatch.setattr(progress.time, "perf_counter", clock)
    with progress.progress_bar(enabled=False) as update:
        clock.now += 0.1
        update("x", 10, 100)  # 1 s in all
    assert capsys.readouterr().err == ""


def test_durations_read_well():
    assert [progress.format_duration(s) for s in (4.2, 95.0, 7200.0)] == ["4 s", "1.6 min", "2.0 h"]
