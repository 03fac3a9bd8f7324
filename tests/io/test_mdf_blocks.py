"""Long MDF4 channels read a data fragment at a time (asammdf's ``iter_get``) onto
working files: the same channels, rates, starts, units, values and warnings as read
whole, as loggers write them (several groups and rates, invalidation bits, a clock's
rounded stamps, an irregular channel, a complex one); time that goes back is the same
one-line error (issue 31, item 7: memory that does not grow with the record)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from equiroad.errors import InputError, InputWarning
from equiroad.io import mdf as mdf_io
from equiroad.io import series_store
from equiroad.io.formats import read_recording

asammdf = pytest.importorskip("asammdf", reason="needs the mdf extra (pip install equiroad[mdf])")


def _is_mapped(values) -> bool:
    node = values
    while node is not None:
        if isinstance(node, np.memmap):
            return True
        node = getattr(node, "base", None)
    return False


def _logger_file(path):
    rng = np.random.default_rng(11)
    fast = 0.25 + np.arange(6000) / 500.0  # a start other than 0
    slow = np.arange(1500) / 125.0
    flagged = np.zeros(6000, dtype=bool)
    flagged[[10, 11, 4000]] = True
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(rng.standard_normal(6000), fast, name="FL", unit="m/s^2",
                               invalidation_bits=flagged),
                asammdf.Signal(rng.integers(-500, 500, 6000).astype(np.int16), fast,
                               name="counts", unit="")])  # fmt: skip
    mdf.append([asammdf.Signal(rng.standard_normal(1500).astype(np.float32), slow,
                               name="body", unit="g")])  # fmt: skip
    rounded = np.round(np.arange(3000) / 104.7, 3)
    mdf.append([asammdf.Signal(np.sin(np.arange(3000) / 50.0), rounded, name="imu")])
    fixes = np.cumsum(rng.uniform(0.05, 0.15, 2000))
    mdf.append([asammdf.Signal(np.ones(2000), fixes, name="fix_type")])
    mdf.append([asammdf.Signal(np.exp(1j * slow), slow, name="phasor")])
    mdf.save(str(path), overwrite=True)
    return path


def _read(path, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        recording = read_recording(path, **options)
    return recording, sorted(str(w.message) for w in caught if w.category is InputWarning)


@pytest.mark.parametrize("resample_hz", [None, 20.0])
def test_long_channels_in_fragments_are_the_channels_read_whole(tmp_path, monkeypatch,
                                                                resample_hz):  # fmt: skip
    path = _logger_file(tmp_path / "drive.mf4")
    whole, said_whole = _read(path, resample_hz=resample_hz)
    monkeypatch.setattr(mdf_io, "STREAM_FROM_SAMPLES", 1000)
    monkeypatch.setattr(mdf_io, "FRAGMENT_BYTES", 4096)  # many fragments a channel
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 1000)
    blocks, said_blocks = _read(path, resample_hz=resample_hz)
    assert said_blocks == said_whole
    assert any("'FL': 3 samples flagged invalid" in s for s in said_whole)
    assert blocks.names() == whole.names()
    for a, b in zip(whole.channels, blocks.channels, strict=True):
        assert (a.name, a.fs, a.unit, a.start_s) == (b.name, b.fs, b.unit, b.start_s)
        assert np.array_equal(a.values, b.values), a.name
    for name in ("FL", "counts", "body"):  # uniform and long: read in fragments
        assert _is_mapped(blocks.channel(name).values), name


def test_a_long_channel_is_read_without_asammdf_reading_it_whole(tmp_path, monkeypatch):
    """The fragments' path is taken: asammdf's whole-channel get is not called for it."""
    path = _logger_file(tmp_path / "drive.mf4")
    monkeypatch.setattr(mdf_io, "STREAM_FROM_SAMPLES", 1000)
    monkeypatch.setattr(mdf_io, "FRAGMENT_BYTES", 4096)
    asked = []
    original = asammdf.MDF.get

    def counted(self, name=None, *args, data=None, **kwargs):
        if data is None:  # a whole channel (iter_get passes each fragment as data)
            asked.append(name)
        return original(self, name, *args, data=data, **kwargs)

    monkeypatch.setattr(asammdf.MDF, "get", counted)
    _read(path)
    assert "FL" not in asked and "counts" not in asked and "body" not in asked
    assert "imu" in asked  # a clock's rounded stamps: read whole, as before


def test_time_that_goes_back_is_the_same_error(tmp_path, monkeypatch):
    t = np.arange(5000) / 1000.0
    t[3000] = t[2998]
    mdf = asammdf.MDF(version="4.10")
    mdf.append([asammdf.Signal(np.zeros(5000) + np.arange(5000), t, name="FL")])
    path = tmp_path / "back.mf4"
    mdf.save(str(path), overwrite=True)
    with pytest.raises(InputError) as whole:
        read_recording(path)
    monkeypatch.setattr(mdf_io, "STREAM_FROM_SAMPLES", 1000)
    monkeypatch.setattr(mdf_io, "FRAGMENT_BYTES", 4096)
    with pytest.raises(InputError) as blocks:
        read_recording(path)
    assert str(blocks.value) == str(whole.value)
    assert "channel 'FL': time does not increase at sample 3000" in str(whole.value)
