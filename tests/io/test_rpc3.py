import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.io.recording import Channel, Recording
from equiroad.io.rpc3 import RECORD, read_rpc3, write_rpc3


def _recording(n=5000, fs=500.0, seed=0):
    rng = np.random.default_rng(seed)
    return Recording(
        [
            Channel("FL", rng.standard_normal(n) * 4.0, fs, "m/s2"),
            Channel("FR", np.sin(np.arange(n) / 17.0), fs, "m/s2"),
            Channel("RL", np.zeros(n), fs, "m"),
        ]
    )


@pytest.mark.parametrize("data_type", ["SHORT_INTEGER", "FLOATING_POINT"])
@pytest.mark.parametrize("byte_order", ["little", "big"])
@pytest.mark.parametrize(("n", "frames_per_group"), [(5000, 1), (4096, 1), (3001, 3)])
def test_round_trip(tmp_path, data_type, byte_order, n, frames_per_group):
    rec = _recording(n)
    path = write_rpc3(
        tmp_path / "a.rsp", rec, data_type=data_type, byte_order=byte_order,
        frames_per_group=frames_per_group,
    )  # fmt: skip
    back = read_rpc3(path)
    assert back.names() == ["FL", "FR", "RL"]
    for ours, original in zip(back.channels, rec.channels, strict=True):
        assert ours.fs == pytest.approx(500.0) and ours.unit == original.unit
        assert ours.values.size == n
        scale = float(back.metadata[f"SCALE.CHAN_{back.channels.index(ours) + 1}"])
        if data_type == "SHORT_INTEGER":
            # quantisation: at most half a count
            assert np.max(np.abs(ours.values - original.values)) <= scale / 2 * (1 + 1e-9)
        else:
            assert_allclose(ours.values, original.values, rtol=1e-6, atol=1e-6)


def test_drive_file_type(tmp_path):
    path = write_rpc3(tmp_path / "d.drv", _recording(1000), time_type="DRIVE")
    assert read_rpc3(path).metadata["TIME_TYPE"] == "DRIVE"


def test_refuses_to_overwrite(tmp_path):
    path = write_rpc3(tmp_path / "a.rsp", _recording(100))
    with pytest.raises(InputError, match="output file exists"):
        write_rpc3(path, _recording(100))


rpc3 = pytest.importorskip("rpc3", reason="independent RPC III implementation (rpc3-file)")


def test_files_written_by_an_independent_implementation(tmp_path):
    data = [np.sin(np.arange(3000) / 10.0), np.cos(np.arange(3000) / 7.0) * 20]
    channels = [rpc3.Channel(f"C{i}", "m/s²", dt=1 / 500, data=d) for i, d in enumerate(data)]
    for omit in (False, True):
        path = tmp_path / f"theirs{omit}.rsp"
        rpc3.write(str(path), channels, overwrite=True, omit_samples_param=omit)
        ours = read_rpc3(path)
        assert ours.names() == ["C0", "C1"] and ours.channels[0].unit == "m/s²"
        for ch, d in zip(ours.channels, data, strict=True):
            scale = float(ours.metadata[f"SCALE.CHAN_{ours.channels.index(ch) + 1}"])
            assert np.max(np.abs(ch.values[: d.size] - d)) <= scale / 2 * (1 + 1e-9)
        assert ours.channels[0].values.size == (3000 if not omit else 4096)


def test_our_files_read_by_an_independent_implementation(tmp_path):
    rec = _recording(2500)
    path = write_rpc3(tmp_path / "ours.rsp", rec)
    channels, _ = rpc3.read(str(path))
    for theirs, original in zip(channels, rec.channels, strict=True):
        assert theirs.name == original.name
        half_count = np.max(np.abs(original.values)) / 32752 / 2
        assert_allclose(
            np.asarray(theirs.data), original.values, rtol=0, atol=half_count * 1.001 + 1e-12
        )


def _valid_bytes(tmp_path):
    return bytearray(write_rpc3(tmp_path / "v.rsp", _recording(600), overwrite=True).read_bytes())


def _set_value(raw, key, value):
    for i in range(0, 64 * RECORD, RECORD):
        if raw[i : i + 32].split(b"\0")[0] == key.encode():
            raw[i + 32 : i + RECORD] = value.encode().ljust(96, b"\0")
            return raw
    raise KeyError(key)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda raw: raw[:-200], "truncated: CHANNELS 3 x FRAMES 1"),
        (lambda raw: raw[:700], "NUM_HEADER_BLOCKS 10 needs 5120 bytes, file has 700"),
        (lambda raw: raw[:300], "shorter than one 512-byte header block"),
        (lambda raw: _set_value(raw, "NUM_HEADER_BLOCKS", "999"), "NUM_HEADER_BLOCKS 999 needs"),
        (lambda raw: _set_value(raw, "NUM_PARAMS", "500"), "NUM_PARAMS 500 does not fit"),
        (lambda raw: _set_value(raw, "CHANNELS", "4"), "(truncated|no SCALE.CHAN_4)"),
        (lambda raw: _set_value(raw, "DELTA_T", "fast"), "DELTA_T must be a number, got 'fast'"),
        (lambda raw: _set_value(raw, "DATA_TYPE", "DOUBLE"), "DATA_TYPE 'DOUBLE' is not supported"),
        (lambda raw: _set_value(raw, "FORMAT", "ASCII"), "FORMAT 'ASCII' is not supported"),
        (
            lambda raw: raw[:RECORD].replace(b"FORMAT", b"FORMOT") + raw[RECORD:],
            "must start with FORMAT",
        ),
        (lambda raw: raw[: 5 * RECORD] + b"\x01BAD" + raw[5 * RECORD + 4 :], "bad keyword"),
    ],
)
def test_corrupted_files_name_the_field(tmp_path, mutate, message):
    path = tmp_path / "bad.rsp"
    path.write_bytes(bytes(mutate(_valid_bytes(tmp_path))))
    with pytest.raises(InputError, match=message) as info:
        read_rpc3(path)
    assert str(path) in str(info.value)


@settings(
    max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(st.tuples(st.integers(0, 1500), st.integers(0, 255)), min_size=1, max_size=12),
    cut=st.one_of(st.none(), st.integers(0, 2000)),
)
def test_fuzzed_bytes_never_crash(tmp_path, edits, cut):
    raw = _valid_bytes(tmp_path)
    for position, value in edits:
        if position < len(raw):
            raw[position] = value
    if cut is not None:
        raw = raw[:cut]
    path = tmp_path / "fuzz.rsp"
    path.write_bytes(bytes(raw))
    try:
        read_rpc3(path)
    except InputError:
        pass
