"""Atomic output files: write to a temporary file beside the target, then rename.

No output ever replaces an input. A command's inputs are known in two ways: what its
caller names (``inputs=``), and every file registered while a :func:`protecting_inputs`
scope is open (:func:`protect_input`): the command line opens one per command and
registers each input option, and :func:`~equiroad.io.inputs.check_input_file` registers
every file it checks. Both the early check
(:func:`check_output_path`) and the rename itself refuse a target that is one of them,
compared as files (device and inode), so a symbolic or hard link to an input is refused
too.

An output checked as new (:func:`check_output_path` without ``overwrite``) is published
without replacing anything: the temporary file is hard-linked to its name, which fails if
another run made that file meanwhile, so of two runs that write one new file the second
says so and leaves the first's (a rename would replace it silently).

Temporary files carry :data:`TEMP_TAG` in their names (``.NAME.equiroad-XXXXXXXX.tmp``):
what a killed run left is told apart from a user's own ``.tmp`` files by it
(:func:`is_our_temporary`), and two writers of one target never share a temporary name.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import re
import secrets
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from equiroad.errors import InputError
from equiroad.interrupts import defers_signals

__all__ = [
    "OUT_MARKER",
    "TEMP_TAG",
    "all_or_nothing",
    "atomic_path",
    "atomic_write",
    "check_output_dir",
    "check_output_path",
    "is_our_temporary",
    "make_output_dir",
    "protect_input",
    "protecting_inputs",
    "write_json",
]

#: What every temporary file of ours has in its name.
TEMP_TAG = "equiroad-"
_TEMP_NAME = re.compile(r"^\..+\.equiroad-[0-9A-Za-z_]{6,}\.tmp(\.[0-9A-Za-z]{1,8})?$")

#: (device, inode) -> path of the files this scope's command reads; None outside a scope.
_PROTECTED: contextvars.ContextVar[dict[tuple[int, int], str] | None] = contextvars.ContextVar(
    "equiroad_protected_inputs", default=None
)
#: The outputs this scope checked as new: published without replacing a file.
_NEW_OUTPUTS: contextvars.ContextVar[set[str] | None] = contextvars.ContextVar(
    "equiroad_new_outputs", default=None
)


@contextlib.contextmanager
def protecting_inputs() -> Iterator[None]:
    """A scope (one command) in which every input registered is never written over, and
    every output checked as new replaces no file another run made meanwhile."""
    token = _PROTECTED.set({})
    new = _NEW_OUTPUTS.set(set())
    try:
        yield
    finally:
        _NEW_OUTPUTS.reset(new)
        _PROTECTED.reset(token)


#: Bytes a temporary name adds to its target's (``.``, ``.equiroad-``, 8 random, ``.tmp``
#: and a suffix), and the longest name most file systems take.
_TEMP_EXTRA_BYTES = 40
_NAME_MAX_BYTES = 255


def _temp_stem(target: Path) -> str:
    """The target's name as its temporary file carries it: cut so that the temporary
    name fits the file system's limit where the target's own name just does."""
    room = _NAME_MAX_BYTES - _TEMP_EXTRA_BYTES
    name = target.name
    while len(os.fsencode(name)) > room:
        name = name[:-1]
    return name


def _publish(tmp: str | Path, target: Path) -> None:
    """Move the finished temporary file onto ``target``: no-clobber for a new output."""
    _refuse_inputs(target)  # an input read after the early check (a speed file)
    new = _NEW_OUTPUTS.get() or set()
    if os.path.abspath(target) not in new:
        os.replace(tmp, target)
        return
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise InputError(
            f"{target}: output file appeared while this run worked (another run writing "
            f"it?): kept as it is, nothing was written (overwrite=True replaces it)",
            "overwrite",
        ) from None
    except OSError:  # a file system without hard links: the check, then the rename
        if os.path.lexists(target):
            raise InputError(f"{target}: output file appeared while this run worked; kept "
                             f"as it is, nothing was written", "overwrite") from None  # fmt: skip
        os.replace(tmp, target)
        return
    os.unlink(tmp)
    new.discard(os.path.abspath(target))  # ours now: a second write of it replaces it


def protect_input(path: str | Path | None) -> None:
    """Register ``path`` as an input of the current scope (a no-op outside one, or for a
    path that is no existing file).

    Parameters
    ----------
    path : str or Path or None
        A file the command reads.
    """
    held = _PROTECTED.get()
    if held is None or path is None:
        return
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return
    held[(info.st_dev, info.st_ino)] = str(path)


def _refuse_inputs(out: Path, inputs: tuple[str | Path, ...] = ()) -> None:
    """Refuse ``out`` when it is (the same file as) a registered or a given input."""
    try:
        info = os.stat(out)
    except (OSError, ValueError):
        return  # no such file yet: it is nobody's input
    key = (info.st_dev, info.st_ino)
    held = _PROTECTED.get() or {}
    named = key in held
    for source in inputs:
        with contextlib.suppress(OSError, ValueError):
            other = os.stat(source)
            named = named or (other.st_dev, other.st_ino) == key
    if named:
        which = held.get(key)
        also = f" ({which})" if which and Path(which) != out else ""
        raise InputError(f"{out}: refusing to overwrite the input file{also}")


def is_our_temporary(name: str) -> bool:
    """Whether a file name is one of equiroad's temporary files (:data:`TEMP_TAG`).

    Parameters
    ----------
    name : str
        A file name (no folder).
    """
    return bool(_TEMP_NAME.match(name))


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: mkstemp makes files private (0600); outputs get the usual mode the umask allows.
_FILE_MODE = 0o666 & ~_read_umask()


def check_output_path(
    path: str | Path, overwrite: bool = False, inputs: tuple[str | Path, ...] = ()
) -> Path:
    """Validate an output path before any work is done.

    Parameters
    ----------
    path : str or Path
        The output file.
    overwrite : bool
        Allow an existing file to be replaced.
    inputs : tuple of path
        Input files the output must not be (besides those registered in the current
        :func:`protecting_inputs` scope).

    Raises
    ------
    InputError
        When the folder does not exist, the path is a folder, names one of ``inputs``,
        or exists and ``overwrite`` is false.
    """
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{out}: output folder '{parent}' does not exist")
    try:
        os.lstat(out)
    except FileNotFoundError:
        pass
    except OSError as exc:  # a name over the file system's limit, a loop of links
        raise InputError(f"{out}: cannot be an output ({exc.strerror or exc})") from None
    # the temporary name beside it is longer: it must fit the file system's limit too
    if out.is_dir():
        raise InputError(f"{out}: output path is a folder")
    _refuse_inputs(out, inputs)
    if out.exists() and not overwrite:
        raise InputError(f"{out}: output file exists (overwrite=True replaces it)", "overwrite")
    new = _NEW_OUTPUTS.get()
    if new is not None and not overwrite:
        new.add(os.path.abspath(out))
    return out


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: str = "w") -> Iterator[IO]:
    """Open a temporary file beside ``path``; rename it onto ``path`` on success.

    On any error the temporary file is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or Path
        The target file.
    mode : str
        ``"w"`` (text) or ``"wb"`` (bytes).
    """
    target = Path(path)
    made: list[tuple[int, str]] = []
    try:
        try:
            _temporary_beside(target, made)
        except OSError as exc:
            raise _write_error(target, exc) from None
        fd, tmp = made[0]
        # text as UTF-8 whatever the locale; a file name that is not UTF-8 (a batch
        # input's, in summary.csv) written back as the bytes it is, not a traceback
        text = "b" not in mode
        with os.fdopen(fd, mode, encoding="utf-8" if text else None,
                       errors="surrogateescape" if text else None,
                       newline="" if text else None) as handle:  # fmt: skip
            yield handle
            handle.flush()
            os.fchmod(handle.fileno(), _FILE_MODE)
            os.fsync(handle.fileno())
        _publish(tmp, target)
    except OSError as exc:  # a full disk, a read-only or special file system
        _remove(made)
        raise _write_error(target, exc) from None
    except BaseException:  # an error or an interrupt, the moment after the file was made too
        _remove(made)
        raise


def _remove(made: list[tuple[int, str]]) -> None:
    for _, name in made:
        with contextlib.suppress(OSError):
            os.unlink(name)


@defers_signals
def _temporary_beside(target: Path, made: list[tuple[int, str]]) -> None:
    """Make the temporary file of ``target`` and put ``(fd, name)`` into ``made``: a
    signal waits until both are done (no temporary file is made that the caller does
    not know of, to remove it)."""
    made.append(tempfile.mkstemp(prefix=f".{_temp_stem(target)}.{TEMP_TAG}", suffix=".tmp",
                                 dir=target.parent or "."))  # fmt: skip


def _write_error(target: Path, exc: OSError) -> InputError:
    """A write that the file system refused, as one line naming the file."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    return InputError(f"{target}: cannot write ({reason}); nothing was written")


@contextlib.contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path beside ``path`` for libraries that write by file name.

    The temporary file is renamed onto ``path`` on success and removed on any error.
    ``suffix`` keeps an extension some writers insist on.

    Parameters
    ----------
    path : str or Path
        The file.
    suffix : str
        Extension the temporary name keeps.
    """
    target = Path(path)
    # unique: two writers of one target must not write one temporary file
    tmp = target.with_name(f".{_temp_stem(target)}.{TEMP_TAG}{secrets.token_hex(4)}.tmp{suffix}")
    try:
        yield tmp
        _publish(tmp, target)
    except OSError as exc:  # the library's write, or the rename, refused
        raise _write_error(target, exc) from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def all_or_nothing(folder: str | Path) -> Iterator[Path]:
    """Write a set of files into ``folder``: on any error (a full disk at the third of
    them, an interrupt) the files the block added are removed again, and the folder too
    if the block made it, so no half-set is left. (Each file is written atomically
    itself; a file the block replaced is not brought back.)

    Parameters
    ----------
    folder : str or Path
        The output folder (made inside the block, or existing).
    """
    out = Path(folder)
    existed = out.is_dir()
    before = {p.name for p in out.iterdir()} if existed else set()
    try:
        yield out
    except BaseException:
        if out.is_dir():
            for path in out.iterdir():
                if path.name not in before and path.is_file() and not path.is_symlink():
                    with contextlib.suppress(OSError):
                        path.unlink()
            if not existed:
                with contextlib.suppress(OSError):
                    (out / OUT_MARKER).unlink(missing_ok=True)
                    out.rmdir()
        raise


#: The file that marks a folder as equiroad's output folder (written by
#: :func:`make_output_dir`): a non-empty folder without it holds someone else's files.
OUT_MARKER = ".equiroad-out"


def make_output_dir(path: str | Path) -> Path:
    """Create an output folder (if new) and mark it as equiroad's (:data:`OUT_MARKER`).

    A folder that already holds others' files (given with ``overwrite``) is written
    into but not marked: it stays someone else's, and the next run needs ``overwrite``
    again.

    Parameters
    ----------
    path : str or Path
        The folder, checked before with :func:`check_output_dir`.
    """
    out = Path(path)
    try:
        out.mkdir(exist_ok=True)
        if (out / OUT_MARKER).exists() or not any(out.iterdir()):
            (out / OUT_MARKER).touch()
    except OSError as exc:
        raise _write_error(out, exc) from None
    return out


def check_output_dir(
    path: str | Path, name: str = "out", strict_parent: bool = False, overwrite: bool = False
) -> Path:
    """Validate an output folder before any work: a folder, or a new one in an existing one.

    Parameters
    ----------
    path : str or Path
        The folder (created later by the caller, with :func:`make_output_dir`).
    name : str
        How the caller names it in messages (``"--out"`` on the command line).
    strict_parent : bool
        Say "must be a folder in an existing folder" for both faults (one message).
    overwrite : bool
        Allow a folder that holds files equiroad did not write (their names may be
        replaced).

    Raises
    ------
    InputError
        When ``path`` is a file, its parent folder does not exist, or it holds files
        and is not an equiroad output folder (without ``overwrite``).
    """
    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    if strict_parent and ((out.exists() and not out.is_dir()) or not parent.is_dir()):
        raise InputError(f"{out}: {name} must be a folder in an existing folder")
    if out.exists() and not out.is_dir():
        raise InputError(f"{out}: {name} must be a folder")
    if not parent.is_dir():
        raise InputError(f"{out}: parent folder '{parent}' does not exist")
    if out.is_dir() and not overwrite and not (out / OUT_MARKER).exists():
        held = sorted(p.name for p in out.iterdir())
        if held:
            raise InputError(f"{out}: {name} folder holds files equiroad did not write "
                             f"({held[0]}{', ...' if len(held) > 1 else ''}): give a new or "
                             f"empty folder")  # fmt: skip
    return out


def write_json(path: str | Path, payload: object) -> Path:
    """Write ``payload`` as indented JSON, atomically; return the path.

    Parameters
    ----------
    path : str or Path
        The file.
    payload : object
        JSON-ready data.
    """
    from equiroad.io.json_safe import json_text

    with atomic_write(path) as handle:
        handle.write(json_text(payload, indent=2))
    return Path(path)
