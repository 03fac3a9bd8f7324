"""MTS RPC III time-history files (.rsp, .tim, .drv), read and written in-house.

The format, from its public description: the file is a sequence of 512-byte blocks. The
header is ``NUM_HEADER_BLOCKS`` blocks of 128-byte parameter records, each a 32-byte
keyword and a 96-byte value (ASCII, NUL padded); the first three records are always
FORMAT, NUM_HEADER_BLOCKS and NUM_PARAMS. Data follow the header, demultiplexed in groups:
for each group of ``PTS_PER_GROUP`` points, every channel's points in turn; the record is
``FRAMES x PTS_PER_FRAME`` points per channel, the last group padded. ``SHORT_INTEGER``
data are int16 scaled per channel by ``SCALE.CHAN_n``; ``FLOATING_POINT`` data are
float32 (also multiplied by the scale). FORMAT says the byte order: BINARY_IEEE_LITTLE_END
or BINARY_IEEE_BIG_END (BINARY means little-endian too). The standard header has no exact
sample count (records are whole frames); an optional SAMPLES parameter, which some tools
write, gives it, and is read and written here (readers that do not know it ignore it).

As the field writes it (nCode GlyphWorks, RPC Pro and Connect, Tecware): every optional
keyword has the public description's default. ``DATA_TYPE`` absent is SHORT_INTEGER;
``INT_FULL_SCALE``, ``PARTITIONS`` and ``PART.*``, ``REPEATS``, ``HALF_FRAMES``,
``BYPASS_FILTER``, ``UPPER_LIMIT``/``LOWER_LIMIT`` and ``MAP`` are optional and not needed
to read the data (partitions group channels for a rig's controller; the data are laid
out by group whatever the partitions). ``TIME_TYPE`` may be anything a time history
carries (RESPONSE, DRIVE, MULT_DRIVE, none). The last group may be written padded or cut
to the frames it holds: both read. Where a header contradicts itself the data layout
wins, with an :class:`~equiroad.errors.InputWarning` saying which value was used. Every
other keyword, a vendor's included, is kept in ``Recording.metadata`` and written back.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equiroad.errors import InputError, InputWarning
from equiroad.io.atomic import atomic_write, check_output_path
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import FileFormat

__all__ = [
    "BLOCK",
    "FORMATS",
    "INT_FULL_SCALE",
    "KEY_LEN",
    "PARAMS_PER_BLOCK",
    "RECORD",
    "Rpc3Layout",
    "Rpc3Output",
    "read_rpc3",
    "write_rpc3",
    "write_rpc3_blocks",
]

BLOCK = 512
RECORD = 128
KEY_LEN = 32
PARAMS_PER_BLOCK = BLOCK // RECORD
#: Largest integer used for full scale when writing SHORT_INTEGER data.
INT_FULL_SCALE = 32752
_FORMATS = {"BINARY_IEEE_LITTLE_END": "<", "BINARY": "<", "BINARY_IEEE_BIG_END": ">"}
_DATA_TYPES = {"SHORT_INTEGER": "i2", "FLOATING_POINT": "f4"}
_REQUIRED = ("CHANNELS", "DELTA_T", "PTS_PER_FRAME", "PTS_PER_GROUP", "FRAMES")
#: The public description's default for a missing DATA_TYPE.
DEFAULT_DATA_TYPE = "SHORT_INTEGER"
#: Keywords the writer computes from the channels (never copied from metadata).
_STRUCTURAL = frozenset({
    "FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS", "FILE_TYPE", "TIME_TYPE", "DATA_TYPE",
    "CHANNELS", "DELTA_T", "PTS_PER_FRAME", "PTS_PER_GROUP", "FRAMES", "SAMPLES",
    "INT_FULL_SCALE", "REPEATS", "HALF_FRAMES", "BYPASS_FILTER", "PARTITIONS",
})  # fmt: skip
#: ``KEY.CHAN_n`` per-channel keywords and ``PART.KEY_n`` partition ones.
_CHANNEL_KEY = re.compile(r"^(?P<stem>.+)\.CHAN_(?P<index>\d+)$")
#: Per-channel keywords the writer computes.
_WRITTEN_PER_CHANNEL = frozenset({"DESC", "UNITS", "SCALE", "LOWER_LIMIT", "UPPER_LIMIT", "MAP"})
_PARTITION_KEY = re.compile(r"^PART\.(CHAN|NCHAN)_\d+$")


def _parse_header(path: Path, raw: bytes) -> dict[str, str]:
    if len(raw) < BLOCK:
        raise InputError(f"{path}: {len(raw)} bytes, shorter than one 512-byte header block")

    def record(index: int) -> tuple[str, str]:
        chunk = raw[index * RECORD : (index + 1) * RECORD]
        try:
            key = chunk[:KEY_LEN].split(b"\0", 1)[0].decode("ascii").strip()
        except UnicodeDecodeError:
            raise InputError(f"{path}: header record {index + 1} has a non-ASCII keyword") from None
        # values are text in the writer's 8-bit code page (units like m/s², descriptions):
        # Windows tools write code page 1252, which is Latin-1 but for 0x80-0x9F (the en
        # dash, euro, quotes); a byte 1252 leaves undefined is read as Latin-1
        raw_value = chunk[KEY_LEN:].split(b"\0", 1)[0]
        try:
            value = raw_value.decode("cp1252").strip()
        except UnicodeDecodeError:
            value = raw_value.decode("latin-1").strip()
        return key, value

    expected = ("FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS")
    first = [record(i) for i in range(3)]
    for (key, _), want in zip(first, expected, strict=True):
        if key != want:
            raise InputError(f"{path}: header must start with {want}, found keyword {key!r}")
    params = dict(first)
    blocks = _integer(path, "NUM_HEADER_BLOCKS", params["NUM_HEADER_BLOCKS"], low=1)
    count = _integer(path, "NUM_PARAMS", params["NUM_PARAMS"], low=3)
    if count > blocks * PARAMS_PER_BLOCK:
        raise InputError(
            f"{path}: NUM_PARAMS {count} does not fit NUM_HEADER_BLOCKS {blocks} "
            f"({PARAMS_PER_BLOCK} records per block)"
        )
    if len(raw) < blocks * BLOCK:
        raise InputError(
            f"{path}: NUM_HEADER_BLOCKS {blocks} needs {blocks * BLOCK} bytes, file has {len(raw)}"
        )
    for index in range(3, count):
        key, value = record(index)
        if not key and not value:
            continue  # an empty record: some writers count the last block's padding
        if not key or not all(33 <= ord(c) < 127 for c in key):
            raise InputError(f"{path}: header record {index + 1} has a bad keyword {key!r}")
        params[key] = value
    return params


def _integer(path: Path, key: str, value: str, low: int = 0) -> int:
    try:
        number = int(float(value))
    except ValueError:
        raise InputError(f"{path}: {key} must be a number, got {value!r}") from None
    if number < low or number > 2**40:
        raise InputError(f"{path}: {key} = {value!r} is out of range")
    return number


def _number(path: Path, key: str, value: str) -> float:
    try:
        number = float(value)
    except ValueError:
        raise InputError(f"{path}: {key} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(f"{path}: {key} must be finite, got {value!r}")
    return number


def read_rpc3(path: str | Path) -> Recording:
    """Read an RPC III time history.

    Parameters
    ----------
    path : str or Path
        The file.

    Raises
    ------
    InputError
        For a truncated or corrupted file (header order, block or parameter counts, bad
        keywords, missing or invalid parameters, a channel count that the parameters do
        not support, data shorter than the header announces), naming the file, the
        field and the value.
    """
    from equiroad.io.series_store import release, table_for

    layout = Rpc3Layout.open(path)
    # the channels side by side, a long file's in a working file; read a block of
    # groups at a time (the same numbers: each sample's count times its scale)
    table = table_for(layout.samples, layout.channels)
    step = layout.per_group * 256
    for start in range(0, layout.samples, step):
        stop = min(start + step, layout.samples)
        table[start:stop] = layout.read(start, stop)
        release(table)
    named = zip(layout.names, layout.units, strict=True)
    channels = [Channel(name, table[:, i], layout.fs, unit) for i, (name, unit) in enumerate(named)]
    return Recording(channels, metadata=layout.params, source=layout.path)


@dataclass(frozen=True)
class Rpc3Layout:
    """Where an RPC III file's samples are, checked: what :func:`read_rpc3` reads, and
    what lets a long file be read a block of samples at a time (:meth:`read`).

    Attributes
    ----------
    path : Path
    params : dict
        The header's keywords.
    dtype : str
        The samples' numpy type (byte order and kind).
    channels : int
    per_group : int
        Points per group (each group holds every channel's points in turn).
    groups : int
    samples : int
        Samples per channel.
    cut_last : bool
        The last group is cut to the points it holds (``tail``) instead of padded.
    tail : int
        Points in the last group.
    data_offset : int
        Bytes before the first group.
    scales, names, units : tuple
        Per channel.
    fs : float
        Sample rate (Hz).
    """

    path: Path
    params: dict[str, str]
    dtype: str
    channels: int
    per_group: int
    groups: int
    samples: int
    cut_last: bool
    tail: int
    data_offset: int
    scales: tuple[float, ...]
    names: tuple[str, ...]
    units: tuple[str, ...]
    fs: float

    @classmethod
    def open(cls, path: str | Path) -> Rpc3Layout:
        """The layout of the file at ``path`` (its header read and checked, as
        :func:`read_rpc3` checks it)."""
        p = Path(path)
        if not p.is_file():
            raise InputError(f"{p}: no such file")
        size = p.stat().st_size
        with p.open("rb") as handle:
            head = handle.read(min(size, 64 * BLOCK))
            params = _parse_header(p, head)
            blocks = int(params["NUM_HEADER_BLOCKS"])
            if len(head) < blocks * BLOCK:  # a long header
                handle.seek(0)
                params = _parse_header(p, handle.read(blocks * BLOCK))
        order = _FORMATS.get(params["FORMAT"])
        if order is None:
            raise InputError(f"{p}: FORMAT {params['FORMAT']!r} is not supported")
        missing = [k for k in _REQUIRED if k not in params]
        if missing:
            raise InputError(f"{p}: header has no {missing[0]}")
        file_type = params.get("FILE_TYPE", "TIME_HISTORY")
        if file_type != "TIME_HISTORY":
            raise InputError(f"{p}: FILE_TYPE {file_type!r} is not a time history")
        data_type = params.get("DATA_TYPE", DEFAULT_DATA_TYPE) or DEFAULT_DATA_TYPE
        kind = _DATA_TYPES.get(data_type)
        if kind is None:
            raise InputError(f"{p}: DATA_TYPE {data_type!r} is not supported")
        n_chan = _integer(p, "CHANNELS", params["CHANNELS"], low=1)
        if n_chan > 4096:
            raise InputError(f"{p}: CHANNELS = {n_chan} is out of range")
        dt = _number(p, "DELTA_T", params["DELTA_T"])
        if dt <= 0:
            raise InputError(f"{p}: DELTA_T must be positive, got {params['DELTA_T']!r}")
        per_frame = _integer(p, "PTS_PER_FRAME", params["PTS_PER_FRAME"], low=1)
        per_group = _integer(p, "PTS_PER_GROUP", params["PTS_PER_GROUP"], low=1)
        frames = _integer(p, "FRAMES", params["FRAMES"], low=0)
        points = frames * per_frame
        groups = math.ceil(points / per_group) if points else 0
        samples = points
        if "SAMPLES" in params:
            samples = _integer(p, "SAMPLES", params["SAMPLES"], low=0)
            if samples > points:
                raise InputError(
                    f"{p}: SAMPLES {samples} exceeds FRAMES x PTS_PER_FRAME = {points}"
                )
        itemsize = np.dtype(kind).itemsize
        _check_partitions(p, params, n_chan)
        data_bytes = groups * per_group * n_chan * itemsize
        # the last group cut to the points it holds instead of padded: some writers do
        tail = points - (groups - 1) * per_group if groups else 0
        cut_bytes = ((groups - 1) * per_group + tail) * n_chan * itemsize if groups else 0
        available = size - blocks * BLOCK
        cut_last = available < data_bytes and available >= cut_bytes and tail < per_group
        if available < data_bytes and not cut_last:
            raise InputError(
                f"{p}: truncated: CHANNELS {n_chan} x FRAMES {frames} x PTS_PER_FRAME "
                f"{per_frame} need {cut_bytes} data bytes, file has {available}"
            )
        for i in range(1, n_chan + 1):
            if f"SCALE.CHAN_{i}" not in params and kind == "i2":
                raise InputError(f"{p}: header has no SCALE.CHAN_{i} (CHANNELS = {n_chan})")
        scales = tuple(_number(p, f"SCALE.CHAN_{i}", params.get(f"SCALE.CHAN_{i}", "1"))
                       for i in range(1, n_chan + 1))  # fmt: skip
        names = tuple(params.get(f"DESC.CHAN_{i}", f"CHAN_{i}") or f"CHAN_{i}"
                      for i in range(1, n_chan + 1))  # fmt: skip
        units = tuple(params.get(f"UNITS.CHAN_{i}", "") for i in range(1, n_chan + 1))
        return cls(p, params, order + kind, n_chan, per_group, groups, samples, cut_last, tail,
                   blocks * BLOCK, scales, names, units, 1.0 / dt)  # fmt: skip

    def read(self, start: int, stop: int) -> np.ndarray:
        """Samples [start, stop) of every channel, scaled, shape (stop - start, channels).

        Only the groups that hold them are read.

        Parameters
        ----------
        start, stop : int
            The samples (per channel).
        """
        stop = min(stop, self.samples)
        if stop <= start:
            return np.zeros((0, self.channels))
        first, last = start // self.per_group, (stop - 1) // self.per_group + 1
        cube = self.groups_of(first, last)
        values = cube.transpose(0, 2, 1).reshape(-1, self.channels)
        offset = start - first * self.per_group
        out = values[offset : offset + stop - start].astype(float)
        out *= np.asarray(self.scales)
        return out

    def groups_of(self, first: int, last: int) -> np.ndarray:
        """Groups [first, last) as stored, shape (groups, channels, per_group); a cut
        last group padded with zeros.

        Parameters
        ----------
        first, last : int
            The groups.
        """
        itemsize = np.dtype(self.dtype).itemsize
        group_bytes = self.per_group * self.channels * itemsize
        cut = self.cut_last and last == self.groups and last > first
        whole = last - first - (1 if cut else 0)
        with self.path.open("rb") as handle:
            handle.seek(self.data_offset + first * group_bytes)
            raw = np.frombuffer(handle.read(whole * group_bytes), dtype=self.dtype)
            cube = raw.reshape(whole, self.channels, self.per_group)
            if cut:
                end = np.frombuffer(handle.read(self.tail * self.channels * itemsize),
                                    dtype=self.dtype)  # fmt: skip
                padded = np.zeros((1, self.channels, self.per_group), dtype=self.dtype)
                padded[0, :, : self.tail] = end.reshape(self.channels, self.tail)
                cube = np.concatenate([cube, padded])
        return cube


def _check_partitions(path: Path, params: dict[str, str], n_chan: int) -> None:
    """Partitions that do not add up to CHANNELS: the channels win, with a warning."""
    if "PARTITIONS" not in params:
        return
    try:
        count = int(float(params["PARTITIONS"]))
        sizes = [int(float(params.get(f"PART.NCHAN_{k}", "0"))) for k in range(1, count + 1)]
    except ValueError:
        message = (f"{path}: PARTITIONS/PART.NCHAN_n are not numbers: ignored (they do not "
                   f"change the data's layout)")  # fmt: skip
        warnings.warn(InputWarning(message), stacklevel=3)
        return
    if sum(sizes) != n_chan:
        message = (f"{path}: PARTITIONS {count} with PART.NCHAN_n {sizes} do not add up to "
                   f"CHANNELS {n_chan}: CHANNELS wins (the data's layout does not depend on "
                   f"partitions)")  # fmt: skip
        warnings.warn(InputWarning(message), stacklevel=3)


def _passed_through(recording: Recording) -> dict[str, str]:
    """The source file's own keywords to write back: a vendor's, DATE, OPERATION ...

    Only from an RPC III source (its metadata holds NUM_HEADER_BLOCKS). Per-channel ones
    (``KEY.CHAN_n``) only where channel n still has the source's name there; partitions
    and structural keywords are the writer's own.
    """
    source = recording.metadata
    if "NUM_HEADER_BLOCKS" not in source:
        return {}
    kept = {}
    for key, value in source.items():
        if key in _STRUCTURAL or _PARTITION_KEY.match(key):
            continue
        match = _CHANNEL_KEY.match(key)
        if match is not None:
            index = int(match.group("index"))
            stem = match.group("stem")
            name = source.get(f"DESC.CHAN_{index}", f"CHAN_{index}")
            same = 1 <= index <= len(recording.channels)
            same = same and recording.channels[index - 1].name == name
            if stem in _WRITTEN_PER_CHANNEL or not same:
                continue
        kept[key] = str(value)
    return kept


def write_rpc3(
    path: str | Path,
    recording: Recording,
    data_type: str = "SHORT_INTEGER",
    time_type: str = "RESPONSE",
    byte_order: str = "little",
    pts_per_frame: int = 1024,
    frames_per_group: int = 1,
    overwrite: bool = False,
) -> Path:
    """Write channels (one common sample rate) as an RPC III time history, atomically.

    ``time_type="DRIVE"`` marks a rig drive file. SHORT_INTEGER data are scaled per
    channel so the peak maps to 32752 counts (quantisation error <= SCALE / 2).

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    data_type : str
        "SHORT_INTEGER" (scaled int16) or "FLOATING_POINT" (float32).
    time_type : str
        "RESPONSE", or "DRIVE" for a rig drive file.
    byte_order : str
        "little" or "big".
    pts_per_frame : int
        Points per frame.
    frames_per_group : int
        Frames per group.
    overwrite : bool
        Replace an existing file.
    """
    out = check_output_path(path, overwrite=overwrite)
    chans = recording.channels
    if not chans:
        raise InputError(f"{out}: nothing to write (no channels)")
    rates = {round(ch.fs, 9) for ch in chans}
    if len(rates) != 1:
        raise InputError(f"{out}: RPC III needs one sample rate; channels have {sorted(rates)} Hz")
    n = max(ch.values.size for ch in chans)
    if any(ch.values.size != n for ch in chans):
        raise InputError(f"{out}: RPC III needs channels of one length")
    from equiroad.io.series_store import stacked_rows

    limits = [_limits(ch.values) for ch in chans]
    columns = [ch.values for ch in chans]
    layout = Rpc3Output([ch.name for ch in chans], [ch.unit for ch in chans], chans[0].fs, n,
                        limits, data_type, time_type, byte_order, pts_per_frame,
                        frames_per_group, _passed_through(recording))  # fmt: skip
    step = layout.per_group * 64

    return layout.write(out, (stacked_rows(columns, s, s + step) for s in range(0, n, step)))


def _limits(values: np.ndarray) -> tuple[float, float]:
    """A channel's lowest and highest value, a block at a time ((0, 0) when empty)."""
    from equiroad.io.series_store import in_blocks

    if not values.size:
        return 0.0, 0.0
    low, high = np.inf, -np.inf
    for _, block in in_blocks(values):
        low, high = min(low, float(np.min(block))), max(high, float(np.max(block)))
    return low, high


def write_rpc3_blocks(
    path: str | Path,
    names: Sequence[str],
    units: Sequence[str],
    fs: float,
    samples: int,
    limits: Sequence[tuple[float, float]],
    blocks: Iterable[np.ndarray],
    time_type: str = "RESPONSE",
    data_type: str = "SHORT_INTEGER",
    overwrite: bool = False,
) -> Path:
    """Write an RPC III time history from blocks of samples, atomically, holding one
    block at a time: what :func:`write_rpc3` writes for channels too long to hold.

    Parameters
    ----------
    path : str or Path
        The file.
    names, units : sequence of str
        Per channel.
    fs : float
        Sample rate (Hz).
    samples : int
        Samples per channel, in all.
    limits : sequence of (float, float)
        Each channel's lowest and highest value (the header's limits, and the scale of
        SHORT_INTEGER data, come before the data).
    blocks : iterable of ndarray, each shape (M, channels)
        The samples in order, ``samples`` in all.
    time_type, data_type, overwrite
        As for :func:`write_rpc3`.
    """
    out = check_output_path(path, overwrite=overwrite)
    layout = Rpc3Output(list(names), list(units), fs, samples, list(limits), data_type,
                        time_type)  # fmt: skip
    return layout.write(out, blocks)


class Rpc3Output:
    """An RPC III file's header and layout, made before its data (see :func:`write_rpc3`).

    Parameters
    ----------
    names, units : sequence of str
        Per channel.
    fs : float
        Sample rate (Hz).
    samples : int
        Samples per channel.
    limits : sequence of (float, float)
        Each channel's lowest and highest value.
    data_type, time_type, byte_order, pts_per_frame, frames_per_group
        As for :func:`write_rpc3`.
    passed_through : dict, optional
        A source file's own keywords, kept.
    """

    def __init__(self, names, units, fs, samples, limits, data_type="SHORT_INTEGER",
                 time_type="RESPONSE", byte_order="little", pts_per_frame=1024,
                 frames_per_group=1, passed_through=None) -> None:  # fmt: skip
        if data_type not in _DATA_TYPES:
            raise InputError(f"data type {data_type!r}: use SHORT_INTEGER or FLOATING_POINT")
        order = {"little": "<", "big": ">"}[byte_order]
        kind = _DATA_TYPES[data_type]
        self.dtype = order + kind
        self.channels = len(names)
        self.samples = samples
        self.per_group = pts_per_frame * frames_per_group
        frames = math.ceil(samples / pts_per_frame)
        self.groups = math.ceil(frames * pts_per_frame / self.per_group)
        params = {
            "FORMAT": "BINARY_IEEE_LITTLE_END" if order == "<" else "BINARY_IEEE_BIG_END",
            "NUM_HEADER_BLOCKS": "0",
            "NUM_PARAMS": "0",
            "FILE_TYPE": "TIME_HISTORY",
            "TIME_TYPE": time_type,
            "DATA_TYPE": data_type,
            "CHANNELS": str(len(names)),
            "DELTA_T": repr(float(1.0 / fs)),
            "PTS_PER_FRAME": str(pts_per_frame),
            "PTS_PER_GROUP": str(self.per_group),
            "FRAMES": str(frames),
            "SAMPLES": str(samples),
            "INT_FULL_SCALE": str(INT_FULL_SCALE),
            "REPEATS": "1",
            "HALF_FRAMES": "0",
            "BYPASS_FILTER": "0",
            "PARTITIONS": "1",
            "PART.CHAN_1": "1",
            "PART.NCHAN_1": str(len(names)),
        }
        scales = []
        for i, (name, unit, (low, high)) in enumerate(zip(names, units, limits, strict=True),
                                                      start=1):  # fmt: skip
            peak = max(abs(low), abs(high))
            scale = (peak / INT_FULL_SCALE if peak > 0 else 1.0) if kind == "i2" else 1.0
            scales.append(scale)
            params[f"DESC.CHAN_{i}"] = name
            params[f"UNITS.CHAN_{i}"] = unit
            params[f"SCALE.CHAN_{i}"] = repr(float(scale))
            params[f"LOWER_LIMIT.CHAN_{i}"] = repr(float(low))
            params[f"UPPER_LIMIT.CHAN_{i}"] = repr(float(high))
            params[f"MAP.CHAN_{i}"] = str(i)
        # the source's own keywords (a vendor's): a round trip keeps them
        params |= {k: v for k, v in (passed_through or {}).items() if k not in params}
        self.scales = np.array(scales)
        self.params = params

    def header(self, out: Path) -> bytes:
        """The header blocks.

        Parameters
        ----------
        out : Path
            The file, for messages.
        """
        params = dict(self.params)
        count = len(params)
        blocks = math.ceil(count / PARAMS_PER_BLOCK)
        params["NUM_HEADER_BLOCKS"] = str(blocks)
        params["NUM_PARAMS"] = str(count)
        header = bytearray(blocks * BLOCK)
        for index, (key, value) in enumerate(params.items()):
            value_bytes = value.encode("cp1252", "replace")  # as Windows tools read it
            if len(key) > KEY_LEN or len(value_bytes) > RECORD - KEY_LEN:
                raise InputError(f"{out}: header record {key}={value!r} does not fit 128 bytes")
            start = index * RECORD
            header[start : start + len(key)] = key.encode("ascii")
            header[start + KEY_LEN : start + KEY_LEN + len(value_bytes)] = value_bytes
        return bytes(header)

    def _groups(self, values: np.ndarray) -> bytes:
        """Whole groups of (M, channels) samples, M a multiple of the group, as stored."""
        scaled = values / self.scales
        if self.dtype.endswith("i2"):
            scaled = np.clip(np.rint(scaled), -32768, 32767)
        cube = scaled.reshape(-1, self.per_group, self.channels).transpose(0, 2, 1)
        return np.ascontiguousarray(cube, dtype=self.dtype).tobytes()

    def write(self, out: Path, blocks: Iterable[np.ndarray]) -> Path:
        """Write the header and the blocks' samples (padded to whole groups).

        Parameters
        ----------
        out : Path
            The file, written atomically.
        blocks : iterable of ndarray, each shape (M, channels)
            The samples in order.
        """
        header = self.header(out)
        written = 0
        pending = np.zeros((0, self.channels))
        with atomic_write(out, "wb") as handle:
            handle.write(header)
            for block in blocks:
                block = np.asarray(block, dtype=float).reshape(-1, self.channels)
                written += block.shape[0]
                pending = np.concatenate([pending, block]) if pending.size else block
                whole = pending.shape[0] // self.per_group * self.per_group
                if whole:
                    handle.write(self._groups(pending[:whole]))
                    pending = pending[whole:]
            if written != self.samples:
                raise InputError(f"{out}: {written} samples given, the header says {self.samples}")
            padded = self.groups * self.per_group - (written - pending.shape[0])
            if padded:
                tail = np.zeros((padded, self.channels))
                tail[: pending.shape[0]] = pending
                handle.write(self._groups(tail))
        return out


FORMATS = (
    FileFormat(
        "rpc3", "MTS RPC III time history (a drive file with time_type='DRIVE')",
        (".rsp", ".tim", ".drv", ".rpc"), read_rpc3, write_rpc3,
    ),
)  # fmt: skip
