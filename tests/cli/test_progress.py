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
