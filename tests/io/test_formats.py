import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.formats import format_of, read_recording, write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import file_format, format_names, formats


def _rec():
    t = np.arange(2000) / 500.0
    return Recording(
        [Channel("FL", np.sin(t * 7), 500.0, "m/s2"), Channel("FR", np.cos(t * 3), 500.0, "g")]
    )


#: The package each optional extra brings.
EXTRA_PACKAGES = {"hdf5": "h5py", "mdf": "asammdf", "tdms": "nptdms"}
#: Every registered format with every extension it claims (from the registry).
CASES = [(f.name, ext) for f in formats() for ext in f.extensions]
#: Formats that store no units.
NO_UNITS = ("csv", "mat73")


def _require(fmt):
    extra = file_format(fmt).extra
    if extra:
        package = EXTRA_PACKAGES[extra]
        pytest.importorskip(package, reason=f"needs {package} (equiroad[{extra}])")


def test_every_extension_has_one_default_format():
    assert len(CASES) >= 12 and {name for name, _ in CASES} == set(format_names())
    for _name, ext in CASES:
        assert format_of(f"a{ext}") in {n for n, e in CASES if e == ext}


@pytest.mark.parametrize(("fmt", "suffix"), CASES)
def test_round_trip_every_format(tmp_path, fmt, suffix):
    _require(fmt)
    path = write_recording(tmp_path / f"a{suffix}", _rec(), fmt)
    back = read_recording(path)  # by extension and content: mat73 is recognised
    assert back.names() == ["FL", "FR"]
    for ours, original in zip(back.channels, _rec().channels, strict=True):
        assert ours.fs == pytest.approx(500.0)
        assert_allclose(ours.values, original.values, atol=1e-4)
        if fmt not in NO_UNITS:
            assert ours.unit == original.unit


def test_format_errors(tmp_path):
    with pytest.raises(InputError, match=r"unknown file extension .\.xyz."):
        format_of(tmp_path / "a.xyz")
    with pytest.raises(InputError, match="format: unknown format 'xlsx'"):
        format_of(tmp_path / "a.csv", "xlsx")
    mixed = Recording([Channel("a", np.zeros(10), 100.0), Channel("b", np.zeros(10), 50.0)])
    with pytest.raises(InputError, match="one time base needed"):
        write_recording(tmp_path / "m.csv", mixed)
    with pytest.raises(InputError, match="no channel 'RR' \\(channels: FL, FR\\)"):
        _rec().channel("RR")


def test_info_convert_and_drive_output(capsys, tmp_path):
    src = write_recording(tmp_path / "in.csv", _rec())
    assert main(["convert", str(src), str(tmp_path / "out.rsp")]) == 0
    capsys.readouterr()
    assert main(["info", str(tmp_path / "out.rsp"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in summary["channels"]] == ["FL", "FR"]
    assert summary["channels"][0]["samples"] == 2000
    # a reconstruction written as an RPC III drive file
    import equiroad

    t = np.arange(3000) / 1000.0
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 4 * t), 1000.0).accel_unsprung
    meas = write_recording(
        tmp_path / "meas.rsp", Recording([Channel("accel_unsprung", accel, 1000.0, "m/s2")])
    )
    assert main(["reconstruct", str(meas), "-o", str(tmp_path / "road.drv")]) == 0
    drive = read_recording(tmp_path / "road.drv")
    assert drive.names() == ["excitation"] and drive.metadata["TIME_TYPE"] == "DRIVE"
    assert drive.channels[0].unit == "m"
    code = main(["convert", str(src), str(src), "--force"])
    err = capsys.readouterr().err
    assert code == 2 and "refusing to overwrite the input" in err


@settings(
    max_examples=40, deadline=5000, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    case=st.sampled_from(CASES),
    edits=st.lists(st.tuples(st.integers(0, 4000), st.integers(0, 255)), min_size=1, max_size=10),
    cut=st.one_of(st.none(), st.integers(0, 6000)),
)
def test_every_reader_survives_corrupted_bytes(tmp_path, case, edits, cut):
    fmt, suffix = case
    _require(fmt)
    name = f"f{suffix}"
    raw = bytearray(write_recording(tmp_path / name, _rec(), fmt, overwrite=True).read_bytes())
    for position, value in edits:
        if position < len(raw):
            raw[position] = value
    if cut is not None:
        raw = raw[:cut]
    (tmp_path / name).write_bytes(bytes(raw))
    try:
        read_recording(tmp_path / name, fmt)
    except InputError:
        pass
