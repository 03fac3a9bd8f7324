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
    "read_rpc3",
    "write_rpc3",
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
        handle.seek(blocks * BLOCK)
        raw = np.frombuffer(handle.read(cut_bytes if cut_last else data_bytes), dtype=order + kind)
    if cut_last:
        full = (groups - 1) * per_group * n_chan
        last = np.zeros((1, n_chan, per_group), dtype=raw.dtype)
        last[0, :, :tail] = raw[full:].reshape(n_chan, tail)
        cube = np.concatenate([raw[:full].reshape(groups - 1, n_chan, per_group), last])
    else:
        cube = (raw.reshape(groups, n_chan, per_group) if groups
                else np.zeros((0, n_chan, per_group)))  # fmt: skip
    fs = 1.0 / dt
    channels = []
    for i in range(n_chan):
        scale = _number(p, f"SCALE.CHAN_{i + 1}", params.get(f"SCALE.CHAN_{i + 1}", "1"))
        values = cube[:, i, :].reshape(-1)[:samples].astype(float) * scale
        name = params.get(f"DESC.CHAN_{i + 1}", f"CHAN_{i + 1}") or f"CHAN_{i + 1}"
        channels.append(Channel(name, values, fs, params.get(f"UNITS.CHAN_{i + 1}", "")))
    return Recording(channels, metadata=params, source=p)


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
    if data_type not in _DATA_TYPES:
        raise InputError(f"data type {data_type!r}: use SHORT_INTEGER or FLOATING_POINT")
    order = {"little": "<", "big": ">"}[byte_order]
    kind = _DATA_TYPES[data_type]
    per_group = pts_per_frame * frames_per_group
    frames = math.ceil(n / pts_per_frame)
    groups = math.ceil(frames * pts_per_frame / per_group)
    scales = []
    params = {
        "FORMAT": "BINARY_IEEE_LITTLE_END" if order == "<" else "BINARY_IEEE_BIG_END",
        "NUM_HEADER_BLOCKS": "0",
        "NUM_PARAMS": "0",
        "FILE_TYPE": "TIME_HISTORY",
        "TIME_TYPE": time_type,
        "DATA_TYPE": data_type,
        "CHANNELS": str(len(chans)),
        "DELTA_T": repr(float(1.0 / chans[0].fs)),
        "PTS_PER_FRAME": str(pts_per_frame),
        "PTS_PER_GROUP": str(per_group),
        "FRAMES": str(frames),
        "SAMPLES": str(n),
        "INT_FULL_SCALE": str(INT_FULL_SCALE),
        "REPEATS": "1",
        "HALF_FRAMES": "0",
        "BYPASS_FILTER": "0",
        "PARTITIONS": "1",
        "PART.CHAN_1": "1",
        "PART.NCHAN_1": str(len(chans)),
    }
    for i, ch in enumerate(chans, start=1):
        peak = float(np.max(np.abs(ch.values))) if ch.values.size else 0.0
        scale = (peak / INT_FULL_SCALE if peak > 0 else 1.0) if kind == "i2" else 1.0
        scales.append(scale)
        params[f"DESC.CHAN_{i}"] = ch.name
        params[f"UNITS.CHAN_{i}"] = ch.unit
        params[f"SCALE.CHAN_{i}"] = repr(float(scale))
        params[f"LOWER_LIMIT.CHAN_{i}"] = repr(float(np.min(ch.values)) if ch.values.size else 0.0)
        params[f"UPPER_LIMIT.CHAN_{i}"] = repr(float(np.max(ch.values)) if ch.values.size else 0.0)
        params[f"MAP.CHAN_{i}"] = str(i)
    # the source's own keywords (a vendor's): a round trip keeps them
    params |= {k: v for k, v in _passed_through(recording).items() if k not in params}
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
    cube = np.zeros((groups, len(chans), per_group), dtype=order + kind)
    for i, (ch, scale) in enumerate(zip(chans, scales, strict=True)):
        padded = np.zeros(groups * per_group)
        padded[: ch.values.size] = ch.values / scale
        if kind == "i2":
            padded = np.clip(np.rint(padded), -32768, 32767)
        cube[:, i, :] = padded.reshape(groups, per_group)
    with atomic_write(out, "wb") as handle:
        handle.write(bytes(header))
        handle.write(cube.tobytes())
    return out


FORMATS = (
    FileFormat(
        "rpc3", "MTS RPC III time history (a drive file with time_type='DRIVE')",
        (".rsp", ".tim", ".drv", ".rpc"), read_rpc3, write_rpc3,
    ),
)  # fmt: skip
