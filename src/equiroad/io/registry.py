"""The file-format registry: one module per format, one line per module here.

A format is a :class:`FileFormat`: its name, the extensions it claims, a reader, an
optional writer, the optional extra whose package it needs, and an optional content
sniffer. A module holding formats lists them in a module-level ``FORMATS`` tuple; the
built-in modules are named in :data:`BUILTIN_MODULES`, and any other format is added at
run time with :func:`register_format`.

Several formats may claim one extension (``.mat``: MATLAB v5 and v7.3). The first one
registered is the extension's default, for writing; on reading, a claimant whose sniffer
recognises the file's first bytes is taken instead.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from equiroad._registry import Registry
from equiroad.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    from equiroad.io.recording import Recording

__all__ = [
    "BUILTIN_MODULES",
    "SNIFF_BYTES",
    "FileFormat",
    "describe_formats",
    "extensions",
    "file_format",
    "format_for_path",
    "format_names",
    "formats",
    "read_head",
    "register_format",
    "unregister_format",
    "writable_format_names",
]

#: Modules holding the built-in formats (each with a ``FORMATS`` tuple), in the order
#: their extensions are claimed. Adding a built-in format: its module, and one line here.
BUILTIN_MODULES: tuple[str, ...] = (
    "equiroad.io.csv",
    "equiroad.io.rpc3",
    "equiroad.io.mat",
    "equiroad.io.hdf5",
    "equiroad.io.mdf",
    "equiroad.io.tdms",
)
#: How many bytes of a file the sniffers see.
SNIFF_BYTES = 1024


@dataclass(frozen=True)
class FileFormat:
    """One file format of recordings.

    Attributes
    ----------
    name : str
        The name given to ``format=`` and ``--format`` (lower case).
    description : str
        One line for help texts.
    extensions : tuple of str
        Lower-case file extensions with the dot (``(".csv",)``); may be empty.
    read : callable
        ``read(path) -> Recording``.
    write : callable, optional
        ``write(path, recording, overwrite=False, **options) -> Path``; None when the
        format is read-only.
    extra : str, optional
        The equiroad extra that installs the package this format needs.
    sniff : callable, optional
        ``sniff(head: bytes) -> bool``: True when the first :data:`SNIFF_BYTES` bytes
        are of this format.
    single_rate : bool
        True when the writer needs every channel on one time base.
    """

    name: str
    description: str
    extensions: tuple[str, ...]
    read: Callable[[Path], Recording]
    write: Callable[..., Path] | None = None
    extra: str | None = None
    sniff: Callable[[bytes], bool] | None = None
    single_rate: bool = False

    def help_line(self) -> str:
        """``name (.ext, .ext): description [extra]`` for help texts."""
        exts = f" ({', '.join(self.extensions)})" if self.extensions else ""
        extra = f" [needs equiroad[{self.extra}]]" if self.extra else ""
        mode = "" if self.write is not None else ", read only"
        return f"{self.name}{exts}: {self.description}{mode}{extra}"


_REGISTRY: Registry[FileFormat] = Registry(
    "format", BUILTIN_MODULES, lambda module: module.FORMATS, lambda fmt: fmt.name
)


def register_format(fmt: FileFormat, replace: bool = False) -> FileFormat:
    """Add a format to the registry; ``fmt`` is returned.

    Parameters
    ----------
    fmt : FileFormat
        The format; its name must be new unless ``replace``.
    replace : bool
        Replace a format of the same name.
    """
    bad = [e for e in fmt.extensions if not e.startswith(".") or e != e.lower()]
    if bad:
        raise InputError(f"must be lower case and start with a dot, got {bad[0]!r}", "extensions")
    return _REGISTRY.add(fmt, replace)


def unregister_format(name: str) -> None:
    """Remove a format registered at run time (for tests and plug-ins).

    Parameters
    ----------
    name : str
        The format's name; an unknown name is ignored.
    """
    _REGISTRY.remove(name)


def formats() -> tuple[FileFormat, ...]:
    """Every registered format, built-in ones first."""
    return _REGISTRY.all()


def format_names() -> tuple[str, ...]:
    """Names of every registered format."""
    return tuple(f.name for f in formats())


def writable_format_names() -> tuple[str, ...]:
    """Names of the formats that can be written."""
    return tuple(f.name for f in formats() if f.write is not None)


def extensions() -> dict[str, str]:
    """Extension -> default format name (the first format that claims it)."""
    table: dict[str, str] = {}
    for fmt in formats():
        for ext in fmt.extensions:
            table.setdefault(ext, fmt.name)
    return table


def file_format(name: str) -> FileFormat:
    """The format called ``name`` (case-insensitive).

    Parameters
    ----------
    name : str
        A format name.

    Raises
    ------
    InputError
        For an unknown name; ``parameter`` is ``"format"`` and the message lists the
        registered names.
    """
    return _REGISTRY.get(name, "format")


def format_for_path(path: str | Path, name: str | None = None, sniff: bool = False) -> FileFormat:
    """The format of ``path``: the one named, else by extension (and content).

    Parameters
    ----------
    path : str or Path
    name : str, optional
        An explicit format name, which wins.
    sniff : bool
        Look at the file's first bytes: among the formats that claim its extension, one
        whose sniffer recognises them is taken (reading). Off for an output path.

    Raises
    ------
    InputError
        For an unknown name, or an extension no format claims.
    """
    if name is not None:
        return file_format(name)
    suffix = Path(path).suffix.lower()
    table = extensions()
    if suffix not in table:
        raise InputError(
            f"{path}: unknown file extension {suffix!r} (known: {', '.join(table)}); give --format"
        )
    default = file_format(table[suffix])
    if sniff:
        claimants = [f for f in formats() if suffix in f.extensions and f.sniff is not None]
        if claimants:
            head = read_head(path)
            for fmt in claimants:
                if head and fmt.sniff is not None and fmt.sniff(head):
                    return fmt
    return default


def read_head(path: str | Path) -> bytes:
    """The first :data:`SNIFF_BYTES` bytes of a file (empty when it cannot be read).

    Parameters
    ----------
    path : str or Path
        The file.
    """
    try:
        with Path(path).open("rb") as handle:
            return handle.read(SNIFF_BYTES)
    except OSError:
        return b""


def describe_formats() -> list[dict[str, Any]]:
    """The registry as plain data (for ``equiroad formats`` and docs/guide/python.md)."""
    return [
        {
            "name": f.name,
            "extensions": list(f.extensions),
            "read": True,
            "write": f.write is not None,
            "extra": f.extra,
            "description": f.description,
        }
        for f in formats()
    ]
