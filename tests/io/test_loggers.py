"""MDF4 and TDMS as loggers write them: several groups at their own rates, masters that
start late, CAN signals stored raw with a conversion rule, invalid samples flagged, names
that repeat across groups, waveform properties that are wrong."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.errors import InputError, InputWarning
from equiroad.io.formats import read_recording

asammdf = pytest.importorskip("asammdf", reason="needs the mdf extra (pip install equiroad[mdf])")


def _logger_mdf(path):
    """Group ``IMU`` at 1 kHz from t = 12.5 s (a late master), group ``CAN`` at 100 Hz
    with the wheel speed stored raw (0.01 km/h per bit, offset -100) and two samples
    flagged invalid, and a channel ``acc`` in both groups."""
    import equiroad

    t1 = 12.5 + np.arange(5000) / 1000.0
    t2 = np.arange(700) / 100.0
    road = 0.003 * np.sin(2 * np.pi * 3 * (t1 - t1[0])) * np.clip((t1 - t1[0]) / 0.5, 0, 1)
    wheel = equiroad.simulate(road, 1000.0).accel_unsprung
    raw = np.round((np.linspace(30, 60, t2.size) + 100) / 0.01)
    invalid = np.zeros(t2.size, dtype=bool)
    invalid[[100, 101]] = True
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(wheel, t1, name="acc", unit="m/s^2"),
                asammdf.Signal(np.cos(t1), t1, name="FL", unit="g")], acq_name="IMU")  # fmt: skip
    conversion = {"a": 0.01, "b": -100.0}
    mdf.append([asammdf.Signal(raw, t2, name="v_wheel", unit="km/h", conversion=conversion,
                               invalidation_bits=invalid),
                asammdf.Signal(np.ones(t2.size), t2, name="acc", unit="m/s2")],
               acq_name="CAN")  # fmt: skip
    mdf.save(str(path), overwrite=True)
    return t1, t2


def test_an_mdf_logger_file(tmp_path):
    path = tmp_path / "log.mf4"
    _, t2 = _logger_mdf(path)
    said = r"channel 'v_wheel': 2 samples flagged invalid \(the first at t = 1 s\), bridged"
    with pytest.warns(InputWarning, match=said):
        rec = read_recording(path)
    assert rec.names() == ["IMU/acc", "FL", "v_wheel", "CAN/acc"]
    fl, speed = rec.channel("FL"), rec.channel("v_wheel")
    assert fl.fs == pytest.approx(1000.0) and fl.start_s == pytest.approx(12.5)
    assert speed.fs == pytest.approx(100.0) and speed.unit == "km/h"
    # the conversion rule applied: physical km/h, not raw counts
    assert_allclose(speed.values, np.linspace(30, 60, t2.size), atol=0.006)
    assert rec.channel("IMU/acc").fs == pytest.approx(1000.0)
    with pytest.raises(InputError, match="'acc' is in several groups: give one of IMU/acc, "
                                         "CAN/acc"):  # fmt: skip
        rec.channel("acc")


def test_info_and_column_by_group(tmp_path, capsys):
    path = tmp_path / "log.mf4"
    _logger_mdf(path)
    assert main(["info", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    names = [c["name"] for c in json.loads(captured.out)["channels"]]
    assert names == ["IMU/acc", "FL", "v_wheel", "CAN/acc"]
    assert len(captured.err.strip().splitlines()) == 1  # the invalid-samples warning
    out = tmp_path / "h.csv"
    assert main(["reconstruct", str(path), "-o", str(out), "--column", "IMU/acc",
                 "--record", "from-rest"]) == 0  # fmt: skip


def test_equal_time_stamps_are_an_error(tmp_path):
    t = np.full(50, 3.0)
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.arange(50.0), t, name="x")])
    path = tmp_path / "flat.mf4"
    mdf.save(str(path), overwrite=True)
    with pytest.raises(InputError, match=r"channel 'x': time does not increase at sample 1"):
        read_recording(path)


nptdms = pytest.importorskip("nptdms", reason="needs the tdms extra (pip install equiroad[tdms])")


def _tdms(path, groups, file_properties=None):
    objects = [nptdms.RootObject(file_properties or {})]
    for group, channels in groups.items():
        for name, values, properties in channels:
            objects.append(nptdms.ChannelObject(group, name, values, properties))
    with nptdms.TdmsWriter(str(path)) as writer:
        writer.write_segment(objects)
    return path


def test_a_tdms_file_with_groups_and_waveform_properties(tmp_path):
    fast = {"wf_increment": 0.001, "wf_start_offset": 4.0, "unit_string": "g"}
    slow = {"wf_increment": 0.01, "wf_start_offset": 0.0, "unit_string": "km/h"}
    path = _tdms(tmp_path / "daq.tdms", {
        "Wheels": [("FL", np.sin(np.arange(3000) / 9), fast), ("speed", np.ones(300), slow)],
        "Body": [("FL", np.zeros(3000), fast)],
    }, {"operator": "test rig"})  # fmt: skip
    rec = read_recording(path)
    assert sorted(rec.names()) == ["Body/FL", "Wheels/FL", "speed"]
    assert rec.channel("Wheels/FL").start_s == 4.0 and rec.channel("speed").fs == pytest.approx(100)
    assert rec.metadata["operator"] == "test rig"


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("fast", "wf_increment 'fast' is not a number"),
        (float("inf"), "wf_increment inf is not finite"),
    ],
)
def test_bad_waveform_properties(tmp_path, value, message):
    path = _tdms(tmp_path / "bad.tdms", {"g": [("a", np.ones(100), {"wf_increment": value})]})
    with pytest.raises(InputError, match=message):
        read_recording(path)


def test_a_truncated_tdms_file_says_so_in_one_line(tmp_path, capsys):
    props = {"wf_increment": 0.001, "unit_string": "m/s2"}
    path = _tdms(tmp_path / "full.tdms", {"g": [("FL", np.arange(5000.0), props),
                                                ("FR", np.arange(5000.0), props)]})  # fmt: skip
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size - 60000])  # FR: no data left
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rec = read_recording(cut)
    said = [str(w.message) for w in caught if issubclass(w.category, InputWarning)]
    assert rec.names() == ["FL"]  # FR is left out, and said
    assert any("channel 'FR' holds 0 samples" in m for m in said)
    capsys.readouterr()
    assert main(["info", str(cut)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    # npTDMS's own log lines stay out: only ours, one line each
    assert len(err) == 2 and all(line.startswith("equiroad: warning: ") for line in err)
    assert "read as far as it holds data" in err[0]


def test_a_truncated_mdf_file_is_one_line_at_any_length(tmp_path):
    """asammdf logged a traceback and its half-made object's destructor printed another
    beside our error; now one line, whatever the length (a subprocess: the destructor
    runs at its own time)."""
    import subprocess
    import sys

    path = tmp_path / "log.mf4"
    _logger_mdf(path)
    data = path.read_bytes()
    for length in (100, 1000, len(data) // 3, len(data) - 50):
        cut = tmp_path / f"cut{length}.mf4"
        cut.write_bytes(data[:length])
        run = subprocess.run([sys.executable, "-c", "import sys; from equiroad.cli.app import "
                              "main; sys.exit(main(sys.argv[1:]))", "info", str(cut)],
                             capture_output=True, text=True, timeout=120)  # fmt: skip
        lines = run.stderr.strip().splitlines()
        assert run.returncode == 2, run.stderr
        assert len(lines) == 1 and "not a readable MDF file" in lines[0], run.stderr


def test_a_tdms_group_without_waveform_timing_does_not_block_the_others(tmp_path):
    """NI DAQmx logs: a group of scalars without wf_increment beside the waveforms is left
    out, said; a group that carries its own time channel is read on it."""
    wave = {"wf_increment": 0.001, "unit_string": "g"}
    t = 2.0 + np.arange(500) / 50.0
    path = _tdms(tmp_path / "daq.tdms", {
        "Waveforms": [("FL", np.sin(np.arange(3000) / 9), wave)],
        "Scalars": [("fix_type", np.ones(40), {})],
        "GNSS": [("Time", t, {}), ("speed", np.full(500, 12.0), {"unit_string": "m/s"})],
    })  # fmt: skip
    with pytest.warns(InputWarning, match=r"1 channel\(s\) without waveform timing .* fix_type"):
        rec = read_recording(path)
    assert sorted(rec.names()) == ["FL", "speed"]
    speed = rec.channel("speed")
    assert speed.fs == pytest.approx(50.0) and speed.start_s == pytest.approx(2.0)
    only = _tdms(tmp_path / "scalars.tdms", {"Scalars": [("fix_type", np.ones(40), {})]})
    said = r"no waveform channels: 'fix_type' .* and its group no time channel"
    with pytest.raises(InputError, match=said):
        read_recording(only)
