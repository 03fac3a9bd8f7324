"""The ``equiroad`` command line: a root that loads each command's module when it runs.

Each command lives in a short module of this package (parse options, call one library
function, render). The root imports none of them for ``--help`` or ``--version``, so
those answer at once; a command's module, and the numerics it needs, load when that
command runs.

Every error a user can cause ends in one line on stderr and exit code 2; a computation
that fails (an unstable loop) exits with 1; tracebacks only with ``--debug``.
"""

from __future__ import annotations

import importlib
import signal
import sys
import warnings
from typing import Annotated, Any, NamedTuple

import typer
from typer.core import TyperGroup

from equiroad.errors import InputWarning

try:  # typer vendors its click from 0.2x on; older releases use click itself
    from typer._click import exceptions as _click_errors
except ImportError:  # pragma: no cover - older typer
    from click import exceptions as _click_errors  # type: ignore[no-redef]


__all__ = [
    "COMMANDS",
    "INPUT_PARAMETERS",
    "OUTPUT_PARAMETERS",
    "CommandEntry",
    "app",
    "load_command",
    "main",
    "run",
]


class CommandEntry(NamedTuple):
    """Where a command lives and its one-line help (shown without importing it).

    Attributes
    ----------
    module : str
        The module holding the command's Typer ``app``.
    summary : str
        The first paragraph of the command's help.
    """

    module: str
    summary: str


#: Every command, in help order. Adding a command: its module in this package (with a
#: Typer ``app``), and one line here.
COMMANDS: dict[str, CommandEntry] = {
    "demo": CommandEntry(
        "equiroad.cli.verify",
        "The main job on the embedded default: verify into ./equiroad-demo/, print the table.",
    ),
    "simulate": CommandEntry(
        "equiroad.cli.simulate",
        "Simulate the vehicle: excitation in, wheel/body responses out.",
    ),
    "reconstruct": CommandEntry(
        "equiroad.cli.reconstruct",
        "Reconstruct the excitation from wheel accelerations, or other responses (--target).",
    ),
    "identify": CommandEntry(
        "equiroad.cli.identify",
        "Identify the quarter car (k1, k2, c, u, ct per unit sprung mass) from measurements.",
    ),
    "verify": CommandEntry(
        "equiroad.cli.verify",
        "Run the paper's Section 4 verification (sines 1/5/12/25 Hz, chirp 0.1-30 Hz).",
    ),
    "tune": CommandEntry(
        "equiroad.cli.tune", "Tune kp, ki, kd: the paper's grid (fast, parallel) or analytically."
    ),
    "road": CommandEntry(
        "equiroad.cli.road",
        "Synthesise an ISO 8608 road: a profile (--length/--spacing) or an excitation "
        "(--speed/--duration/--fs).",
    ),
    "classify": CommandEntry(
        "equiroad.cli.road",
        "ISO 8608 class of a road: Gd(n0) overall (w = 2 and w free) and per octave band.",
    ),
    "iri": CommandEntry(
        "equiroad.cli.road", "International Roughness Index (Sayers 1986 / ASTM E1926), m/km."
    ),
    "drive": CommandEntry(
        "equiroad.cli.road",
        "Drive a profile at a speed or a speed history: the time excitation with its rate.",
    ),
    "survey": CommandEntry(
        "equiroad.cli.survey",
        "Survey a drive: IRI, ISO 8608 class and speed per segment along the route.",
    ),
    "study": CommandEntry("equiroad.cli.study", "Studies beyond the paper."),
    "compare": CommandEntry(
        "equiroad.cli.compare",
        "Every estimator on the paper's suite and on noisy ISO roads, beside the Wiener "
        "bound; or, with --frf, models against a measured frequency response.",
    ),
    "info": CommandEntry(
        "equiroad.cli.files",
        "List a recording's channels, units, sample rates and durations (an OpenCRG road "
        "surface's extent and heights).",
    ),
    "convert": CommandEntry("equiroad.cli.files", "Convert a recording between file formats."),
    "formats": CommandEntry("equiroad.cli.files", "List the file formats (the format registry)."),
    "methods": CommandEntry(
        "equiroad.cli.methods", "List the estimators and their options (the estimator registry)."
    ),
    "batch": CommandEntry(
        "equiroad.cli.batch",
        "Reconstruct many recordings: progress, summary table, resumable, safe to kill.",
    ),
}


#: Every path option of every command is an input or an output (a test holds every
#: command to this). An input is registered before the command runs, so that no output
#: of the command can replace it (:func:`equiroad.io.atomic.protecting_inputs`).
INPUT_PARAMETERS = frozenset(
    {"measured", "excitation", "model", "gains", "speed_file", "path", "source", "config",
     "inputs"}
)  # fmt: skip
OUTPUT_PARAMETERS = frozenset(
    {"output", "out", "old_out", "report", "profile_out", "figure", "target"}
)


def _guarding_inputs(callback: Any) -> Any:
    """``callback`` registering its input options' files before it runs."""
    import functools

    @functools.wraps(callback)
    def guarded(*args: Any, **kwargs: Any) -> Any:
        from equiroad.io.atomic import protect_input

        for key in INPUT_PARAMETERS.intersection(kwargs):
            value = kwargs[key]
            for path in value if isinstance(value, list | tuple) else [value]:
                if path is not None and not isinstance(path, bool):
                    protect_input(path)
        return callback(*args, **kwargs)

    return guarded


def load_command(name: str) -> Any:
    """The (click) command ``name``, its module imported now.

    Parameters
    ----------
    name : str
        A key of :data:`COMMANDS`.

    Returns
    -------
    click command
        What typer builds from the module's ``app``.
    """
    module = importlib.import_module(COMMANDS[name].module)
    command = typer.main.get_command(module.app)
    inner = getattr(command, "commands", {})
    if name in inner:
        command = inner[name]  # a module holding several commands
    command.name = name
    for leaf in [command, *getattr(command, "commands", {}).values()]:
        if leaf.callback is not None:
            leaf.callback = _guarding_inputs(leaf.callback)
    return command


class _LazyGroup(TyperGroup):
    """The root group: commands listed from :data:`COMMANDS`, loaded when they run."""

    def list_commands(self, ctx: Any) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        return load_command(cmd_name) if cmd_name in COMMANDS else None

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        with formatter.section("Commands"):
            formatter.write_dl([(name, entry.summary) for name, entry in COMMANDS.items()])


app = typer.Typer(
    name="equiroad",
    cls=_LazyGroup,
    help="Equivalent kinematic road excitation from measured wheel acceleration.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        from equiroad._version import __version__

        typer.echo(f"equiroad {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks on errors.")] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
) -> None:
    """Equivalent kinematic road excitation from measured wheel acceleration."""


def _usage_message(exc: Any, args: list[str]) -> str:
    """The tool's own one-line text for a parser error (a bad number, say)."""
    value_error = isinstance(exc, _click_errors.BadParameter) and not isinstance(
        exc, _click_errors.MissingParameter
    )
    if value_error and exc.param is not None:
        opts = getattr(exc.param, "opts", None) or [exc.param.name or "value"]
        flag = max(opts, key=len)
        given = [args[i + 1] for i, a in enumerate(args[:-1]) if a in opts]
        text = exc.message.lower()
        if given and ("integer" in text or "valid int" in text):
            return f"{flag}: expected a whole number, got {given[-1]!r}"
        if given and ("number" in text or "float" in text):
            return f"{flag}: expected a number, got {given[-1]!r}"
        return f"{flag}: {exc.message.rstrip('.')}"
    return exc.format_message()


def main(argv: list[str] | None = None) -> int:
    """Entry point: run the app and map errors to one line on stderr and an exit code.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        The exit code: 0 success, 1 a failed computation, 2 bad input or usage.
    """
    from equiroad.io.heap import map_large_arrays

    map_large_arrays()  # a freed record-length array back to the system at once
    args = sys.argv[1:] if argv is None else argv
    debug = "--debug" in args
    with warnings.catch_warnings():
        # our own warnings are one line each; a library's (npTDMS, numpy) stay out of
        # stderr unless --debug: what they say that matters is an error or our warning
        warnings.simplefilter("always", InputWarning)
        warnings.showwarning = _warning_printer(debug)
        from equiroad.interrupts import Signalled, signals_stop_work
        from equiroad.io.atomic import protecting_inputs

        # SIGTERM and Ctrl-C: no temporary file left; no output replaces an input
        try:
            with signals_stop_work(interrupt=True), protecting_inputs():
                return _run(args, debug)
        except (KeyboardInterrupt, Signalled) as exc:
            # a signal between the handler's installation and _run's own except clauses
            # (entering or leaving the scopes): the same one line and exit code
            return _interrupted(exc.signum if isinstance(exc, Signalled) else int(signal.SIGINT))


def _warning_printer(debug: bool):
    """``warnings.showwarning`` for the command line."""
    from equiroad.cli.errors import one_line

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        if issubclass(category, InputWarning):
            sys.stderr.write(f"equiroad: warning: {one_line(str(message))}\n")
        elif debug:
            sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))

    return show


def _interrupted(signum: int) -> int:
    """One line for work a signal stopped; the exit code 128 + the signal."""
    name = signal.Signals(signum).name
    sys.stderr.write(f"equiroad: interrupted ({name}): the file being written was not "
                     f"written; files already complete were kept\n")  # fmt: skip
    return 128 + signum


def _run(args: list[str], debug: bool) -> int:
    """Run the app and map errors to one line on stderr and an exit code."""
    from equiroad.cli.errors import one_line, user_message
    from equiroad.errors import EquiroadError, Interrupted
    from equiroad.interrupts import Signalled

    try:
        result = app(args=args, prog_name="equiroad", standalone_mode=False)
        return result if isinstance(result, int) else 0
    except typer.Exit as exc:
        return exc.exit_code
    except _click_errors.NoArgsIsHelpError as exc:
        # bare ``equiroad`` or ``equiroad study``: the help, as asked for
        sys.stdout.write(exc.ctx.get_help() + "\n" if exc.ctx else "")
        return 0
    except (typer.Abort, KeyboardInterrupt, Signalled) as exc:
        # Ctrl-C (click turns it into Abort) or SIGTERM: outputs are written whole (a
        # temporary file renamed) or not at all, and the temporary file is removed
        return _interrupted(exc.signum if isinstance(exc, Signalled) else int(signal.SIGINT))
    except Interrupted as exc:
        sys.stderr.write(f"equiroad: interrupted: {one_line(str(exc))}\n")
        return exc.exit_code
    except EquiroadError as exc:
        if debug:
            raise
        sys.stderr.write(f"equiroad: error: {user_message(exc)}\n")
        return exc.exit_code
    except _click_errors.ClickException as exc:
        if debug:
            raise
        sys.stderr.write(f"equiroad: error: {one_line(_usage_message(exc, args))}\n")
        return int(exc.exit_code)
    except OSError as exc:
        # the file system refused a path no check foresaw (a name over the file system's
        # limit, a loop of links, a full or read-only disk): one line naming it, not a
        # traceback; an error with no file named is ours, and stays a traceback
        if debug or exc.filename is None:
            raise
        reason = exc.strerror or type(exc).__name__
        sys.stderr.write(f"equiroad: error: {one_line(f'{exc.filename}: {reason}')}\n")
        return 2


def run() -> None:  # pragma: no cover - console-script shim
    """Console-script entry point."""
    code = main()
    # the work is done and its files are whole: a signal while Python shuts down ended
    # the process with no line and the signal's status, as if it had stopped work. It is
    # ignored now (a Python handler would not do: finalisation resets those to the
    # default, and finalisation is where the window is)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
