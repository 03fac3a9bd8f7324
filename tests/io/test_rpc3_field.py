"""RPC III as the field writes it: files built here byte by byte from the format's
public description (not by our writer), in the layouts other tools produce: no
DATA_TYPE and vendor keys (an nCode GlyphWorks export), several partitions, a last group
cut short, every TIME_TYPE, a header that contradicts itself."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import InputWarning
from equiroad.io.rpc3 import read_rpc3, write_rpc3

BLOCK, RECORD, KEY = 512, 128, 32


def build(path, records, channels, per_frame, per_group, kind="<i2", scales=None,
          cut_last=False, encoding="latin-1", count_padding=False):  # fmt: skip
    """An RPC III file: the three leading records, then ``records`` in order, then the data
    demultiplexed by group (each group: every channel's PTS_PER_GROUP points in turn).
    ``encoding``: the code page of the values; ``count_padding``: NUM_PARAMS counts the
    empty records that fill the last header block, as some writers count them."""
    n = max(c.size for c in channels)
    frames = -(-n // per_frame)
    points = frames * per_frame
    groups = -(-points // per_group)
    body = [*records, ("FRAMES", str(frames))]
    count = len(body) + 3
    blocks = -(-count // 4)
    if count_padding:
        count = 4 * blocks
    head = [("FORMAT", "BINARY"), ("NUM_HEADER_BLOCKS", str(blocks)), ("NUM_PARAMS", str(count))]
    header = bytearray(blocks * BLOCK)
    for i, (key, value) in enumerate(head + body):
        header[i * RECORD : i * RECORD + len(key)] = key.encode()
        raw = value.encode(encoding)
        header[i * RECORD + KEY : i * RECORD + KEY + len(raw)] = raw
    scales = scales or [1.0] * len(channels)
    padded = np.zeros((len(channels), groups * per_group))
    for k, (c, s) in enumerate(zip(channels, scales, strict=True)):
        padded[k, : c.size] = c / s
    if kind.endswith("i2"):
        padded = np.rint(padded)
    cube = padded.reshape(len(channels), groups, per_group).transpose(1, 0, 2).astype(kind)
    data = cube.tobytes()
    if cut_last:  # the last group holds only the points of the frames left
        tail = points - (groups - 1) * per_group
        last = cube[-1, :, :tail].tobytes()
        data = cube[:-1].tobytes() + last
    path.write_bytes(bytes(header) + data)
    return path


def _ncode(tmp_path, time_type=None, limits=False):
    """Five channels at 250 Hz in N, m/s² and mm, as an nCode export writes them: the
    operation named, no DATA_TYPE (so SHORT_INTEGER), vendor statistics per channel."""
    fs, n = 250.0, 1700
    t = np.arange(n) / fs
    values = [
        3000 * np.sin(2 * np.pi * 1.5 * t),
        12 * np.cos(2 * np.pi * 7 * t),
        -4 * np.sin(2 * np.pi * 3 * t),
        25 * np.sin(2 * np.pi * 0.5 * t),
        0.5 * t,
    ]
    units = ["N", "m/s²", "m/s²", "mm", "mm"]
    names = ["Fz_FL", "Acc_FL_z", "Acc_FR_z", "Travel_FL", "Travel_FR"]
    scales = [float(np.max(np.abs(v))) / 32000 for v in values]
    records = [("FILE_TYPE", "TIME_HISTORY"), ("OPERATION", "nCode File Creation"),
               ("CHANNELS", "5"), ("DELTA_T", repr(1 / fs)), ("PTS_PER_FRAME", "256"),
               ("PTS_PER_GROUP", "256"), ("NCODE_STATS", "1")]  # fmt: skip
    if time_type is not None:
        records.append(("TIME_TYPE", time_type))
    for i, (name, unit, scale) in enumerate(zip(names, units, scales, strict=True), start=1):
        records += [(f"DESC.CHAN_{i}", name), (f"UNITS.CHAN_{i}", unit),
                    (f"SCALE.CHAN_{i}", repr(scale)),
                    (f"NCODE_STATMAX.CHAN_{i}", repr(float(np.max(values[i - 1]))))]  # fmt: skip
        if limits:
            records += [(f"LOWER_LIMIT.CHAN_{i}", "-1"), (f"UPPER_LIMIT.CHAN_{i}", "1")]
    path = build(tmp_path / "ncode.rsp", records, values, 256, 256, scales=scales)
    return path, names, units, values, scales


def test_an_ncode_export_reads_with_its_names_units_and_keys(tmp_path):
    path, names, units, values, scales = _ncode(tmp_path)
    recording = read_rpc3(path)
    assert recording.names() == names
    assert [c.unit for c in recording.channels] == units
    for channel, expected, scale in zip(recording.channels, values, scales, strict=True):
        assert channel.fs == pytest.approx(250.0)
        # FRAMES x PTS_PER_FRAME: whole frames, the last one padded (no SAMPLES keyword)
        assert channel.values.size == 7 * 256
        assert_allclose(channel.values[: expected.size], expected, atol=scale / 2 * 1.0001)
    assert recording.metadata["OPERATION"] == "nCode File Creation"
    assert recording.metadata["NCODE_STATMAX.CHAN_4"].startswith("25")


def test_its_vendor_keys_survive_a_round_trip(tmp_path):
    path, names, *_ = _ncode(tmp_path)
    copy = write_rpc3(tmp_path / "copy.rsp", read_rpc3(path))
    back = read_rpc3(copy)
    assert back.names() == names
    for key in ("OPERATION", "NCODE_STATS", *(f"NCODE_STATMAX.CHAN_{i}" for i in range(1, 6))):
        assert back.metadata[key] == read_rpc3(path).metadata[key]


def test_a_vendor_key_of_a_channel_that_moved_is_not_carried(tmp_path):
    path, *_ = _ncode(tmp_path)
    recording = read_rpc3(path)
    recording.channels.reverse()
    back = read_rpc3(write_rpc3(tmp_path / "rev.rsp", recording))
    assert "NCODE_STATMAX.CHAN_1" not in back.metadata
    assert back.metadata["OPERATION"] == "nCode File Creation"


@pytest.mark.parametrize("time_type", [None, "RESPONSE", "DRIVE", "MULT_DRIVE"])
def test_every_time_type_reads(tmp_path, time_type):
    path, names, *_ = _ncode(tmp_path, time_type)
    assert read_rpc3(path).names() == names


def _simple(n, count=3):
    return [np.sin(np.arange(n) / (5.0 + k)) * (k + 1) for k in range(count)]


def test_several_partitions(tmp_path):
    """Partitions group channels for a rig's controller: the layout is the same."""
    values = _simple(1000, 5)
    records = [("FILE_TYPE", "TIME_HISTORY"), ("DATA_TYPE", "FLOATING_POINT"),
               ("CHANNELS", "5"), ("DELTA_T", "0.002"), ("PTS_PER_FRAME", "128"),
               ("PTS_PER_GROUP", "256"), ("PARTITIONS", "2"), ("PART.CHAN_1", "1"),
               ("PART.NCHAN_1", "2"), ("PART.CHAN_2", "3"), ("PART.NCHAN_2", "3")]  # fmt: skip
    records += [(f"SCALE.CHAN_{i}", "1.0") for i in range(1, 6)]
    path = build(tmp_path / "p.rsp", records, values, 128, 256, kind="<f4")
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)  # consistent: no warning
        recording = read_rpc3(path)
    for channel, expected in zip(recording.channels, values, strict=True):
        assert_allclose(channel.values[:1000], expected, rtol=1e-6)


def test_a_last_group_cut_short_and_partitions_that_contradict(tmp_path):
    """FRAMES 7 of 128 points, 3 frames per group: the last group holds one frame, and
    this writer stored only that frame. The partitions claim 4 channels of 3: CHANNELS
    wins, with a warning that says so."""
    values = _simple(850)
    records = [("FILE_TYPE", "TIME_HISTORY"), ("DATA_TYPE", "FLOATING_POINT"),
               ("CHANNELS", "3"), ("DELTA_T", "0.001"), ("PTS_PER_FRAME", "128"),
               ("PTS_PER_GROUP", "384"), ("PARTITIONS", "1"), ("PART.CHAN_1", "1"),
               ("PART.NCHAN_1", "4")]  # fmt: skip
    records += [(f"SCALE.CHAN_{i}", "1.0") for i in range(1, 4)]
    path = build(tmp_path / "cut.rsp", records, values, 128, 384, kind="<f4", cut_last=True)
    with pytest.warns(InputWarning, match="PART.NCHAN_n \\[4\\] do not add up to CHANNELS 3: "
                                          "CHANNELS wins"):  # fmt: skip
        recording = read_rpc3(path)
    for channel, expected in zip(recording.channels, values, strict=True):
        assert channel.values.size == 7 * 128
        assert_allclose(channel.values[:850], expected, rtol=1e-6)


def test_the_warning_is_one_line_on_the_command_line(tmp_path, capsys):
    from equiroad.cli.app import main

    values = _simple(600)
    records = [("FILE_TYPE", "TIME_HISTORY"), ("CHANNELS", "3"), ("DELTA_T", "0.001"),
               ("PTS_PER_FRAME", "128"), ("PTS_PER_GROUP", "128"), ("PARTITIONS", "2"),
               ("PART.NCHAN_1", "1"), ("PART.NCHAN_2", "1")]  # fmt: skip
    records += [(f"SCALE.CHAN_{i}", "0.001") for i in range(1, 4)]
    path = build(tmp_path / "w.rsp", records, values, 128, 128, scales=[0.001] * 3)
    assert main(["info", str(path)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("equiroad: warning: ") and "CHANNELS wins" in err[0]


rpc3 = pytest.importorskip("rpc3", reason="independent RPC III implementation (rpc3-file)")


def test_the_independent_reader_reads_these_files_as_we_do(tmp_path):
    """rpc3-file needs LOWER_LIMIT.CHAN_n (optional in the format), so this copy has
    them; it takes the missing DATA_TYPE as SHORT_INTEGER too."""
    path, names, *_ = _ncode(tmp_path, limits=True)
    channels, _ = rpc3.read(str(path))
    ours = read_rpc3(path)
    assert [c.name for c in channels] == names
    for theirs, mine in zip(channels, ours.channels, strict=True):
        assert_allclose(np.asarray(theirs.data)[: mine.values.size],
                        mine.values[: len(theirs.data)], rtol=1e-6, atol=1e-9)  # fmt: skip


def test_info_shows_the_header_keys(tmp_path, capsys):
    import json

    from equiroad.cli.app import main

    path, *_ = _ncode(tmp_path)
    assert main(["info", str(path), "--json"]) == 0
    metadata = json.loads(capsys.readouterr().out)["metadata"]
    assert metadata["OPERATION"] == "nCode File Creation" and "NCODE_STATMAX.CHAN_5" in metadata
    assert main(["info", str(path)]) == 0
    text = capsys.readouterr().out
    assert "file header:" in text and "NCODE_STATS" in text


def test_padding_records_counted_in_num_params_and_windows_text(tmp_path):
    """Two layouts of Windows tools: NUM_PARAMS counting the empty records that fill the
    last 512-byte block (a public reader skips empty records for this reason), and
    descriptions in code page 1252 (an en dash and an umlaut; m/s² is the same byte in
    1252 and Latin-1)."""
    fs = 512.0
    values = [np.sin(np.arange(1024) / 40.0), np.cos(np.arange(1024) / 25.0)]
    records = [("CHANNELS", "2"), ("DELTA_T", repr(1 / fs)), ("PTS_PER_FRAME", "128"),
               ("PTS_PER_GROUP", "256"), ("DATA_TYPE", "FLOATING_POINT"),
               ("DESC.CHAN_1", "Radträger – vorne links"), ("UNITS.CHAN_1", "m/s²"),
               ("DESC.CHAN_2", "Radträger – vorne rechts"), ("UNITS.CHAN_2", "m/s²")]  # fmt: skip
    path = build(tmp_path / "win.rsp", records, values, 128, 256, kind="<f4",
                 encoding="cp1252", count_padding=True)  # fmt: skip
    assert path.read_bytes()[2 * RECORD + KEY : 2 * RECORD + KEY + 2] == b"16"  # 4 x 4 records
    rec = read_rpc3(path)
    assert rec.names() == ["Radträger – vorne links", "Radträger – vorne rechts"]
    assert [c.unit for c in rec.channels] == ["m/s²", "m/s²"]
    for channel, expected in zip(rec.channels, values, strict=True):
        assert_allclose(channel.values, expected, rtol=1e-6, atol=1e-7)
    write_rpc3(tmp_path / "back.rsp", rec)  # and back, in the same code page
    assert read_rpc3(tmp_path / "back.rsp").names() == rec.names()
