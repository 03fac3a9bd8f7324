"""The format registry: one module and one registration make a format usable by
``read_recording``/``write_recording``, ``convert``, ``info`` and ``batch``."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.formats import format_of, read_recording, write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import (
    FileFormat,
    format_names,
    formats,
    register_format,
    unregister_format,
    writable_format_names,
)


def _read_toy(path):
    lines = path.read_text().split()
    fs = float(lines[0])
    return Recording([Channel("accel_unsprung", np.array(lines[1:], float), fs, "m/s2")], {}, path)


def _write_toy(path, recording, overwrite=False):
    from equiroad.io.atomic import atomic_write, check_output_path

    out = check_output_path(path, overwrite=overwrite)
    ch = recording.channels[0]
    with atomic_write(out) as handle:
        handle.write(f"{ch.fs!r}\n" + "\n".join(repr(float(v)) for v in ch.values) + "\n")
    return out


TOY = FileFormat("toy", "one channel as text", (".toy",), _read_toy, _write_toy)


@pytest.fixture
def toy():
    register_format(TOY)
    yield TOY
    unregister_format("toy")


def test_builtin_formats():
    assert format_names() == ("csv", "rpc3", "mat", "mat73", "hdf5", "mdf", "tdms")
    assert set(writable_format_names()) == set(format_names())
    extras = {f.name: f.extra for f in formats()}
    assert extras == {"csv": None, "rpc3": None, "mat": None, "mat73": "hdf5", "hdf5": "hdf5",
                      "mdf": "mdf", "tdms": "tdms"}  # fmt: skip


def test_a_registered_format_converts_both_ways(toy, tmp_path, capsys):
    fs = 200.0
    values = np.sin(np.arange(400) / 10.0)
    source = write_recording(tmp_path / "a.csv", Recording([Channel("accel_unsprung", values, fs)]))
    assert main(["convert", str(source), str(tmp_path / "b.toy")]) == 0
    assert main(["convert", str(tmp_path / "b.toy"), str(tmp_path / "c.csv")]) == 0
    assert main(["info", str(tmp_path / "b.toy")]) == 0
    assert "accel_unsprung" in capsys.readouterr().out
    back = read_recording(tmp_path / "c.csv").channel("accel_unsprung")
    assert_allclose(back.values, values, rtol=1e-11)
    assert back.fs == pytest.approx(fs)
    assert format_of("x.TOY") == "toy" and "toy" in format_names()


def test_registration_rules(toy):
    with pytest.raises(InputError, match="already registered"):
        register_format(TOY)
    with pytest.raises(InputError, match="start with a dot"):
        register_format(FileFormat("bad", "x", ("bad",), _read_toy))
    with pytest.raises(InputError, match="format: unknown format 'xlsx'"):
        format_of("a.csv", "xlsx")


def test_read_only_format_cannot_be_written(tmp_path):
    register_format(FileFormat("ro", "read only", (".ro",), _read_toy))
    try:
        rec = Recording([Channel("a", np.zeros(10), 10.0)])
        with pytest.raises(InputError, match="cannot be written"):
            write_recording(tmp_path / "x.ro", rec)
    finally:
        unregister_format("ro")


@pytest.mark.skipif(importlib.util.find_spec("h5py") is None, reason="needs h5py ([hdf5])")
def test_mat_v5_and_v73_share_the_extension_and_are_told_apart_by_content(tmp_path):
    rec = Recording([Channel("a", np.arange(20.0), 100.0)])
    v5 = write_recording(tmp_path / "v5.mat", rec)  # the extension's default: v5
    v73 = write_recording(tmp_path / "v73.mat", rec, "mat73")
    assert v5.read_bytes()[:10] != v73.read_bytes()[:10]
    for path in (v5, v73):
        assert_allclose(read_recording(path).channel("a").values, np.arange(20.0))
