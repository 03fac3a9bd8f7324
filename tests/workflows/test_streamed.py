"""Long records block by block (:mod:`equiroad.workflows.streamed`) against the same
records whole in memory: every series, every figure of the summary, the written files
and the report, for both streaming estimators and every kind of record, on data as a
logger writes it (mid-drive, an offset, gravity, in g, an abrupt end). Blocks are made
small here so that a short record spans many, with filter margins longer than a block.
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
import equiroad.workflows.streamed as streamed
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.result import StoredReconstruction
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import QuarterCar
from equiroad.workflows.reconstruction import reconstruct_recording, write_reconstruction_report

FS = 400.0
SERIES = ("excitation", "accel_simulated", "accel_measured", "preliminary_excitation")


@pytest.fixture(autouse=True)
def small_blocks(monkeypatch, tmp_path):
    """Blocks of 3001 samples (7.5 s: shorter than the low band's 80 s margins), and the
    working files in this test's own folder, to see them go."""
    monkeypatch.setattr(streamed, "BLOCK_SAMPLES", 3001)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(work))
    return work


def _logger_record(path, seconds=150.0, channels=("FL", "FR", "RL", "RR"), seed=0):
    """Wheel accelerations as a logger writes them: cut from a longer drive (mid-drive),
    in g with gravity and an offset, ending abruptly."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    out = []
    for k, name in enumerate(channels):
        t = np.arange(n + 4000) / FS
        road = (np.cumsum(rng.normal(size=t.size)) * 1.5e-5 + 0.004 * np.sin(2 * np.pi * 1.3 * t)
                + 0.003 * np.sin(2 * np.pi * 11 * t + k))  # fmt: skip
        accel = equiroad.simulate(road - road[0], FS).accel_unsprung[4000:]
        accel = accel + 0.05 * (k + 1) + (9.80665 if k % 2 else 0.0)
        out.append(Channel(name, accel / 9.80665, FS, "g"))
    return write_recording(path, Recording(out), overwrite=True)


def _compare(whole, streamed_result, rtol=1e-9, series_tol=1e-9):
    assert len(whole.channels) == len(streamed_result.channels)
    for a, b in zip(whole.channels, streamed_result.channels, strict=True):
        assert isinstance(b.reconstruction, StoredReconstruction)
        assert not isinstance(a.reconstruction, StoredReconstruction)
        car = getattr(a.reconstruction.model, "base", a.reconstruction.model)  # a linear part
        # an acceleration's rounding: eps of the excitation through the tyre's k_t / m
        # (an as-measured record keeps 1 g, whose double integral reaches 1e5 m)
        rounding = (
            1e-14
            * np.max(np.abs(a.reconstruction.excitation))
            * (car.tyre_stiffness / car.unsprung_mass)
        )
        for name in SERIES:
            x, y = getattr(a.reconstruction, name), getattr(b.reconstruction, name)
            scale = np.max(np.abs(x))
            # Virtual RPC one channel alone takes every internal step, the stream maps them
            atol = series_tol * scale + (rounding if name.startswith("accel") else 0.0)
            assert_allclose(y, x, rtol=0, atol=atol, err_msg=f"{a.name} {name}")
        # what the low band took out, which a profile over distance puts back
        part, streamed_part = a.reconstruction.low_band, b.reconstruction.low_band
        assert (part is None) == (streamed_part is None), a.name
        if part is not None:
            assert (part.cutoff_hz, part.fs, part.size) == (
                streamed_part.cutoff_hz,
                streamed_part.fs,
                streamed_part.size,
            )
            assert np.array_equal(part.index, streamed_part.index)
            assert_allclose(streamed_part.values, part.values, rtol=0, atol=series_tol
                            * np.max(np.abs(a.reconstruction.excitation)))  # fmt: skip
        std = a.reconstruction.details.get("excitation_std")  # kalman's own level
        if std is not None:
            assert_allclose(b.reconstruction.details["excitation_std"], std, rtol=0,
                            atol=series_tol * np.max(std))  # fmt: skip
        _same_summary(a.summary(), b.summary(), rtol, rounding)
    assert_allclose(streamed_result.time, whole.time, rtol=0, atol=1e-12)


def _same_summary(a, b, rtol, rounding):
    """The same keys and values; an acceleration error (of an exact inverse, rounding
    itself) within the rounding of the record's accelerations."""
    assert a.keys() == b.keys()
    for key in a:
        x, y = a[key], b[key]
        if isinstance(x, dict):
            _same_summary(x, y, rtol, rounding)
        elif isinstance(x, float) and not isinstance(x, bool):
            floor = rounding if "error" in key and "pct" not in key else 1e-15
            if "error" in key and "pct" in key:  # of the channel's RMS (an RPC history's own)
                floor = 100 * rounding / a.get("rms_accel_measured_m_s2", rounding)
            # kalman's level q is found to its search's tolerance, 1e-3 in log q: the
            # rounding of an as-measured record (1 g integrated) moves it within that
            tolerance = 1e-3 if key == "q" else rtol
            assert y == pytest.approx(x, rel=tolerance, abs=floor), key
        elif isinstance(x, list) and x and isinstance(x[0], float):
            assert_allclose(y, x, rtol=rtol)
        elif isinstance(x, list) and x and isinstance(x[0], dict):  # the evidence's checks
            assert len(x) == len(y), key
            for one, other in zip(x, y, strict=True):
                _same_summary(one, other, rtol, rounding)
        elif key == "parameters":
            continue  # the lanes' own keys
        else:
            assert x == y, key


@pytest.mark.parametrize("method", ["vrpc", "vrpc-highpass", "inverse", "inverse-lowpass",
                                    "inverse-lowpass-causal", "inverse-lowpass-nyquist",
                                    "inverse-spectral", "kalman",
                                    "kalman-prior", "kalman-prior-highpass", "rpc",
                                    "rpc-frf"])  # fmt: skip
@pytest.mark.parametrize(
    "conditioning",
    [Conditioning(), Conditioning("from-rest"), Conditioning("event"), Conditioning.as_measured(),
     Conditioning(keep_mean=True), Conditioning(low_band_hz=0.5)],
    ids=["mid-drive", "from-rest", "event", "as-measured", "keep-mean", "band-0.5"],
)  # fmt: skip
def test_a_streamed_record_is_the_whole_records_reconstruction(tmp_path, method, conditioning):
    path = _logger_record(tmp_path / "drive.rsp", channels=("FL", "FR"))
    kwargs = {"all_channels": True, "method": method, "conditioning": conditioning}
    tolerance = 1e-9
    if method == "kalman-prior":  # the smoother's own level, and its standard deviation
        kwargs |= {"method": "kalman", "level": "prior"}
        # its h and standard deviation rest on q, found to the search's tolerance (1e-3
        # in log q) from a measurement conditioned in blocks to rounding: measured 1.3e-6
        # of the standard deviation, 5e-9 of the excitation's peak
        tolerance = 1e-5
    if method == "kalman-prior-highpass":  # its zero-phase high-pass a window at a time
        kwargs |= {"method": "kalman", "level": "prior", "highpass_hz": 0.1}
        tolerance = 1e-5
    if method == "vrpc-highpass":  # its measurement high-passed forwards and backwards
        kwargs |= {"method": "vrpc", "highpass_hz": 0.3}
        # the first guess's least-squares line is summed over blocks where memory takes
        # numpy's polyfit of the whole integral: 2e-10 of the guess's peak apart at the
        # record's end, 1.1e-9 of the in-loop acceleration's (measured), within 1e-8
        tolerance = 1e-8
    if method == "rpc-frf":  # a rig's iterations, each over working arrays
        # the error's line by the normal equations where memory takes np.polyfit, over
        # twenty iterations: measured 4e-11 of the drive's peak apart
        kwargs |= {"method": "rpc", "update": "frf"}
    if method == "inverse-spectral":  # the whole padded record's transform out of core
        kwargs |= {"method": "inverse", "form": "spectral"}
    if method.startswith("inverse-lowpass"):  # zero-phase a window at a time, or causal
        form = "causal" if method.endswith("causal") else "zero-phase"
        kwargs |= {"method": "inverse", "lowpass_hz": 15.0, "lowpass_form": form}
    if method == "inverse-lowpass-nyquist":
        # 60 Hz of 400 leaves 5e-4 of the weight at the Nyquist frequency, too much for
        # windows: the whole padded record's transform out of core
        kwargs["lowpass_hz"] = 60.0
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result, rtol=tolerance, series_tol=tolerance)


def test_a_streamed_records_profile_over_distance_is_the_whole_ones(tmp_path):
    """The low band applied over distance (a mid-drive record's), streamed or not: the
    stream once kept no part of it, and a long record's profile went without."""
    path = _logger_record(tmp_path / "drive.rsp", channels=("FL",))
    profiles = []
    for stream in (False, True):
        result = reconstruct_recording(path, stream=stream)
        assert result.channels[0].reconstruction.low_band is not None
        profiles.append(equiroad.to_profile(result.channels[0].reconstruction, speed=15.0))
    whole, streamed_profile = profiles
    assert whole.low_band_per_m is not None
    assert streamed_profile.low_band_per_m == whole.low_band_per_m
    assert_allclose(streamed_profile.elevation, whole.elevation, rtol=0,
                    atol=1e-9 * np.max(np.abs(whole.elevation)))  # fmt: skip


def _refuse_streams(monkeypatch):
    """Every run refused by the stream, as a protocol model's is (a model stepped from
    Python: minutes for these records), so that the in-memory fallback is seen with a
    fast estimator."""
    monkeypatch.setattr(streamed, "stream_refusal", lambda *args: "a test's refusal")


@pytest.fixture
def cannot_stream(monkeypatch):
    """:func:`_refuse_streams` for a whole test."""
    _refuse_streams(monkeypatch)


def test_wheels_their_estimator_cannot_stream_run_one_by_one_as_in_memory(
    tmp_path, monkeypatch, cannot_stream
):
    """A long record of several wheels for what cannot stream: the
    wheels one after another, each result moved to working files (bounded by one wheel's
    work: kalman 1.58 GB for four wheels of an hour, 578 MB so). The same series, the
    same summary, the same file written, as all wheels whole in memory."""
    path = _logger_record(tmp_path / "drive.rsp", seconds=90.0, channels=("FL", "FR", "RR"))
    kwargs = {"all_channels": True, "method": "rpc", "tolerance_pct": 5.0, "update": "frf",
              "models": {"default": _nonlinear_car()}}  # fmt: skip
    whole = reconstruct_recording(path, stream=False, **kwargs)
    monkeypatch.setattr(streamed, "STREAM_FROM_SAMPLES", 1000)  # a long record's path
    result = reconstruct_recording(path, **kwargs)
    _compare(whole, result, rtol=1e-12)
    for a, b in zip(whole.channels, result.channels, strict=True):
        for name in SERIES:  # the same computation: the same numbers
            assert_allclose(getattr(b.reconstruction, name), getattr(a.reconstruction, name),
                            rtol=0, atol=0)  # fmt: skip
        assert b.resimulated_error_m_s2 == a.resimulated_error_m_s2
        assert b.drift == a.drift and b.implausibilities() == a.implausibilities()
    written = [read_recording(r.save(tmp_path / f"{k}.csv")) for k, r in enumerate((whole, result))]
    for x, y in zip(*(w.channels for w in written), strict=True):
        assert_allclose(y.values, x.values, rtol=0, atol=0)


def test_four_wheels_of_a_csv_file_with_a_start_time_stream_as_read_whole(tmp_path):
    rsp = _logger_record(tmp_path / "drive.rsp", seconds=100.0)
    rec = read_recording(rsp)
    for ch in rec.channels:
        ch.start_s = 1.7e9  # an epoch time, as a logger's CSV has it
    path = write_recording(tmp_path / "drive.csv", rec)
    whole = reconstruct_recording(path, all_channels=True, stream=False)
    result = reconstruct_recording(path, all_channels=True, stream=True)
    _compare(whole, result)
    assert float(result.time[0]) == pytest.approx(1.7e9)


def _jittered_csv(path, seconds=90.0, seed=4):
    """Wheel accelerations (``_logger_record``'s, g with gravity and an offset) with a
    logger's stamps: each up to 0.4 of a step off its sample's time, beyond a clock's
    rounding, so that ``--resample`` interpolates at the stamps."""
    rec = read_recording(_logger_record(path.with_suffix(".rsp"), seconds, ("FL", "FR")))
    n = rec.channels[0].values.size
    stamps = 12.5 + (np.arange(n) + np.random.default_rng(seed).uniform(-0.4, 0.4, n)) / FS
    from equiroad.io.csv import write_csv

    columns = {"time": stamps} | {f"{c.name} [g]": c.values for c in rec.channels}
    return write_csv(path, columns)


@pytest.mark.parametrize("method", ["inverse", "vrpc", "kalman"])
def test_a_jittered_csv_resampled_streams_as_it_runs_in_memory(tmp_path, method, monkeypatch):
    """``--resample`` streams: the stamps put onto the grid a block at a time onto
    working files (blocks of 2000 stamps here), then the grid reconstructed in blocks;
    the same series and figures as the whole record resampled and run in memory."""
    from equiroad import working_arrays

    monkeypatch.setattr(working_arrays, "BLOCK_ROWS", 2000)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 5000)
    path = _jittered_csv(tmp_path / "logger.csv")
    kwargs = {"all_channels": True, "method": method, "resample_hz": FS}
    with pytest.warns(equiroad.errors.InputWarning, match="irregular time stamps"):
        whole = reconstruct_recording(path, stream=False, **kwargs)
    with pytest.warns(equiroad.errors.InputWarning, match="irregular time stamps"):
        result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result, rtol=1e-9 if method != "kalman" else 1e-5,
             series_tol=1e-9 if method != "kalman" else 1e-5)  # fmt: skip
    assert float(result.time[0]) == pytest.approx(12.5, abs=0.5 / FS)


def test_a_record_put_on_another_rate_streams_as_it_runs_in_memory(tmp_path):
    """An RPC III file at 400 Hz onto 200 Hz (``--resample 200``): polyphase a block at a
    time, then streamed; the in-memory run's numbers."""
    path = _logger_record(tmp_path / "drive.rsp", seconds=120.0, channels=("FL", "RR"))
    kwargs = {"all_channels": True, "resample_hz": 200.0}
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result)
    assert result.channels[0].reconstruction.fs == 200.0
    assert result.channels[0].reconstruction.excitation.size == 120 * 200


def test_channels_at_two_rates_resampled_stream_as_in_memory(tmp_path):
    """An HDF5 file whose wheels were logged at 400 and 200 Hz: refused without
    ``--resample`` (naming the rates), streamed onto one rate with it."""
    pytest.importorskip("h5py", reason="needs h5py ([hdf5])")
    rec = read_recording(_logger_record(tmp_path / "drive.rsp", 120.0, ("FL", "FR")))
    fl, fr = rec.channels
    fr = Channel("FR", fr.values[::2].copy(), FS / 2, fr.unit)
    path = write_recording(tmp_path / "two_rates.h5", Recording([fl, fr]))
    with pytest.raises(InputError, match=r"different rates.*--resample"):
        reconstruct_recording(path, all_channels=True, stream=False)
    kwargs = {"all_channels": True, "resample_hz": FS}
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result)


def _record_with_responses(path, seconds=120.0, seed=6, car=None):
    """A wheel's acceleration (in g, with gravity) and its car's other responses as a
    logger has them (deflection in mm with an offset, the body's acceleration in g),
    cut from a longer drive."""
    rng = np.random.default_rng(seed)
    n, lead = int(seconds * FS), 4000
    t = np.arange(n + lead) / FS
    road = np.cumsum(rng.normal(size=t.size)) * 1.5e-5 + 0.004 * np.sin(2 * np.pi * 1.3 * t)
    y = equiroad.simulate(road - road[0], FS, car)
    channels = [Channel("FL", y.accel_unsprung[lead:] / 9.80665 + 1.0, FS, "g"),
                Channel("FL_defl", y.suspension_deflection[lead:] * 1e3 + 41.0, FS, "mm"),
                Channel("FL_body", y.accel_sprung[lead:] / 9.80665, FS, "g")]  # fmt: skip
    return write_recording(path, Recording(channels), overwrite=True)


@pytest.mark.parametrize("method", ["inverse", "vrpc", "kalman"])
def test_a_streamed_records_held_out_check_is_the_whole_records(tmp_path, method):
    """``--validate``: the held-out channels re-simulated from the stored estimate a
    block at a time; the same figures as the whole record's check, and the same series
    for the figure."""
    path = _record_with_responses(tmp_path / "drive.rsp")
    given = {"suspension_deflection": "FL_defl", "accel_sprung": "FL_body"}
    kwargs = {"columns": ["FL"], "method": method, "validate_channels": given}
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    a, b = whole.channels[0], result.channels[0]
    assert isinstance(b.reconstruction, StoredReconstruction)
    tolerance = 1e-9 if method != "kalman" else 1e-5
    assert set(b.validation) == set(given)
    for name, figures in a.validation.items():
        for key, value in figures.items():
            # an error is about 1 % of its series: the series' rounding, 100 times its size
            rel = 100 * tolerance if key in ("rms_error", "in_band_error_pct") else tolerance
            assert b.validation[name][key] == pytest.approx(value, rel=rel, abs=1e-12), (
                name, key)  # fmt: skip
        for x, y in zip(a.validation_series[name], b.validation_series[name], strict=True):
            assert_allclose(y, x, rtol=0, atol=tolerance * np.max(np.abs(x)))
    # the evidence can fail: the deflection re-simulated well, within 2 % in band
    assert a.validation["suspension_deflection"]["in_band_error_pct"] < 2.0


def test_a_streamed_check_with_a_wrong_model_fails_as_in_memory(tmp_path):
    """A drive made on a car with twice the paper's suspension damping, reconstructed on
    the paper's car: the wheel's acceleration is matched (it is the target), the held-out
    deflection is not, streamed as whole: the check sees the wrong model."""
    car = dataclasses.replace(
        QuarterCar.paper(), suspension_damping=2 * QuarterCar.paper().suspension_damping
    )
    path = _record_with_responses(tmp_path / "drive.rsp", car=car)  # fmt: skip
    kwargs = {"columns": ["FL"], "method": "inverse",
              "validate_channels": {"suspension_deflection": "FL_defl"}}  # fmt: skip
    errors = [reconstruct_recording(path, stream=stream, **kwargs).channels[0]
              .validation["suspension_deflection"]["in_band_error_pct"]
              for stream in (False, True)]  # fmt: skip
    assert errors[0] > 10.0
    assert errors[1] == pytest.approx(errors[0], rel=1e-9)


def test_a_streamed_record_checks_its_other_responses_by_their_names(tmp_path):
    """``validate_channels="auto"`` (the command line's default): a streamed wheel is
    checked against the channels named as responses, as in memory; a stored result was
    once left unchecked."""
    rec = read_recording(_record_with_responses(tmp_path / "drive.rsp"))
    fl, defl, _ = rec.channels
    named = Recording([fl, dataclasses.replace(defl, name="suspension_deflection")])
    path = write_recording(tmp_path / "named.rsp", named)
    checked = [reconstruct_recording(path, columns=["FL"], stream=stream,
                                     validate_channels="auto").channels[0].validation
               for stream in (False, True)]  # fmt: skip
    assert set(checked[0]) == set(checked[1]) == {"suspension_deflection"}
    assert checked[1]["suspension_deflection"]["rms_error"] == pytest.approx(
        checked[0]["suspension_deflection"]["rms_error"], rel=1e-9)  # fmt: skip


@pytest.mark.parametrize("suffix", [".drv", ".csv", ".mat"])
@pytest.mark.parametrize("taper_s", [None, 2.0])
def test_the_written_files_are_the_whole_records(tmp_path, suffix, taper_s):
    path = _logger_record(tmp_path / "drive.rsp", seconds=90.0, channels=("FL", "RR"))
    whole = reconstruct_recording(path, all_channels=True, method="inverse", stream=False)
    result = reconstruct_recording(path, all_channels=True, method="inverse", stream=True)
    a = read_recording(whole.save(tmp_path / f"whole{suffix}", taper_s=taper_s))
    b = read_recording(result.save(tmp_path / f"streamed{suffix}", taper_s=taper_s))
    assert [c.name for c in a.channels] == [c.name for c in b.channels]
    for x, y in zip(a.channels, b.channels, strict=True):
        assert_allclose(y.values, x.values, rtol=0, atol=1e-9 * np.max(np.abs(x.values)))
    if suffix == ".drv":  # a rig drive file: the header's limits and scales agree too
        for key, value in a.metadata.items():
            if key.startswith(("SCALE", "LOWER_LIMIT", "UPPER_LIMIT")):
                assert float(b.metadata[key]) == pytest.approx(float(value), rel=1e-9)


def test_the_report_of_a_streamed_record_reads_as_the_whole_records(tmp_path):
    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "FR"))
    pages = []
    for stream in (False, True):
        result = reconstruct_recording(path, all_channels=True, method="vrpc", stream=stream)
        index = write_reconstruction_report(result, tmp_path / f"report_{stream}")
        text = index.read_text()
        pages.append([line for line in text.splitlines() if "2026-" not in line
                      and "wall" not in line.lower()])  # fmt: skip
        assert (index.parent / "FL_psd.png").stat().st_size > 10_000
    assert pages[0] == pages[1]


def test_long_records_stream_by_default_and_short_ones_do_not(tmp_path, monkeypatch):
    path = _logger_record(tmp_path / "drive.rsp", seconds=40.0, channels=("FL", "FR"))
    samples = 2 * int(40.0 * FS)
    monkeypatch.setattr(streamed, "STREAM_FROM_SAMPLES", samples)
    channels = reconstruct_recording(path, all_channels=True).channels
    assert {type(c.reconstruction) for c in channels} == {StoredReconstruction}
    monkeypatch.setattr(streamed, "STREAM_FROM_SAMPLES", samples + 1)
    channels = reconstruct_recording(path, all_channels=True).channels
    assert StoredReconstruction not in {type(c.reconstruction) for c in channels}
    monkeypatch.setattr(streamed, "STREAM_FROM_SAMPLES", 1)
    whole = {"method": "rpc", "update": "frf", "tolerance_pct": 5.0,
             "models": {"default": _nonlinear_car()}}  # fmt: skip
    result = reconstruct_recording(path, columns=["FL"], **whole)  # a nonlinear car streams
    assert isinstance(result.channels[0].reconstruction, StoredReconstruction)
    # what cannot stream runs in memory, however long: one wheel whole; several one
    # after another, each result moved to working files
    _refuse_streams(monkeypatch)
    result = reconstruct_recording(path, columns=["FL"], **whole)
    assert not isinstance(result.channels[0].reconstruction, StoredReconstruction)
    result = reconstruct_recording(path, all_channels=True, **whole)
    assert {type(c.reconstruction) for c in result.channels} == {StoredReconstruction}


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [({"method": "rpc", "noise": "3%"}, "rpc's noise"),
     ({"target_columns": {"accel_unsprung": "FL"}, "targets": ("accel_unsprung",
       "suspension_deflection")}, "--target")],
)  # fmt: skip
def test_what_cannot_stream_is_refused_when_asked_for(tmp_path, kwargs, reason):
    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL", "FR"))
    with pytest.raises(InputError, match=reason):
        reconstruct_recording(path, columns=["FL"], stream=True, **kwargs)


def test_a_protocol_model_is_refused_when_asked_for(tmp_path):
    """A model stepped from Python (the protocol) runs in memory; a nonlinear car
    streams with every method that takes it."""
    from equiroad.models.protocol import LinearQuarterCarModel

    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL",))
    with pytest.raises(InputError, match="a protocol model is run in memory"):
        reconstruct_recording(path, columns=["FL"], stream=True, method="rpc", update="frf",
                              models={"default": LinearQuarterCarModel()})  # fmt: skip
    # a nonlinear car with an estimator of linear models: named as what it is
    with pytest.raises(InputError, match="a nonlinear model with kalman is run in memory"):
        reconstruct_recording(path, columns=["FL"], stream=True, method="kalman",
                              models={"default": _nonlinear_car()})  # fmt: skip


def test_rpc_frf_on_a_nonlinear_car_streams_as_it_runs_in_memory(tmp_path):
    """rpc's frf update on a nonlinear car: the FRF identified on its own random drive
    (bounded), each iteration's response the car's compiled simulation with its state
    carried; the in-memory run's history, drive and figures. (Mid-drive only: from rest,
    this record's gravity and offset integrate to a 90 m drive, the stops are hit at
    every sample and the iterations diverge to 1000 % in memory too, where the last
    bit of rounding decides the next iteration.)"""
    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "FR"))
    kwargs = {"all_channels": True, "method": "rpc", "update": "frf", "max_iterations": 4,
              "models": {"default": _nonlinear_car()}}  # fmt: skip
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result, series_tol=1e-8)
    for a, b in zip(whole.channels, result.channels, strict=True):
        assert type(b.reconstruction.model) is NonlinearQuarterCar
        ha, hb = (c.reconstruction.details["history"] for c in (a, b))
        assert len(ha) == len(hb) > 1
        assert_allclose([h["rms_error_pct"] for h in hb], [h["rms_error_pct"] for h in ha],
                        rtol=1e-9)  # fmt: skip


@pytest.mark.parametrize("conditioning", [Conditioning(), Conditioning("from-rest")],
                         ids=["mid-drive", "from-rest"])  # fmt: skip
def test_rpc_on_a_nonlinear_car_streams_as_it_runs_in_memory(tmp_path, conditioning):
    """rpc's model update on a nonlinear car: a Newton iteration with the linear part's
    causal inverse, each iteration passes over working arrays; the in-memory run's
    iterations (the same history), drive and figures."""
    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "FR"))
    kwargs = {"all_channels": True, "method": "rpc", "models": {"default": _nonlinear_car()},
              "max_iterations": 6, "conditioning": conditioning}  # fmt: skip
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    # the series to 1e-9 of their peaks; what the low band took out of the drive (four
    # times the road's peak) carries six iterations' rounding: measured 7.4e-11 m, 1.6e-9
    # of itself, 6.4e-9 of the road's peak that the tolerance is scaled by
    _compare(whole, result, series_tol=1e-8)
    for a, b in zip(whole.channels, result.channels, strict=True):
        ha, hb = (c.reconstruction.details["history"] for c in (a, b))
        assert len(ha) == len(hb) > 1  # a nonlinear car is not exact at its first drive
        assert_allclose([h["rms_error_pct"] for h in hb], [h["rms_error_pct"] for h in ha],
                        rtol=1e-9)  # fmt: skip


def _nonlinear_car():
    """A progressive spring and a degressive damper by tables, bump and rebound stops that
    this record's travel (-7 to +5 mm) reaches, and a tyre that may lift off (this record
    keeps it on the ground: its dynamic force falls to -810 N of 4400 N)."""
    base = QuarterCar.paper()
    travel = np.linspace(-0.15, 0.15, 13)
    spring = base.suspension_stiffness * travel * (1.0 + 8.0 * travel**2)
    speed = np.linspace(-2.0, 2.0, 11)
    damper = base.suspension_damping * np.sign(speed) * np.abs(speed) ** 0.7
    return NonlinearQuarterCar(base, spring_table=tuple(zip(travel, spring, strict=True)),
                               damper_table=tuple(zip(speed, damper, strict=True)),
                               bump_stop_clearance=0.003, bump_stop_stiffness=4e5,
                               rebound_stop_clearance=0.004, rebound_stop_stiffness=4e5,
                               tyre_lift_off=True)  # fmt: skip


@pytest.mark.parametrize("loop", ["explicit", "implicit"])
def test_a_nonlinear_car_streams_with_virtual_rpc_as_in_memory(tmp_path, loop):
    """Virtual RPC on a nonlinear car (tables, stops, tyre lift-off), two wheels, in
    blocks: each lane's own compiled loop with its state carried, its re-simulation
    through the nonlinear car's compiled simulation likewise; the whole record's series
    and figures."""
    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "RR"))
    car = _nonlinear_car()
    kwargs = {"all_channels": True, "method": "vrpc", "loop": loop, "models": {"default": car},
              "conditioning": Conditioning("from-rest")}  # fmt: skip
    whole = reconstruct_recording(path, stream=False, **kwargs)
    result = reconstruct_recording(path, stream=True, **kwargs)
    _compare(whole, result)
    assert type(result.channels[0].reconstruction.model) is NonlinearQuarterCar


def test_a_bad_sample_is_named_with_its_file_channel_and_index(tmp_path):
    values = np.sin(np.arange(20_000) / FS * 2 * np.pi * 3.0)
    values[12_345] = np.nan
    path = write_recording(tmp_path / "bad.rsp",
                           Recording([Channel("FL", values, FS, "m/s2")]),
                           data_type="FLOATING_POINT")  # fmt: skip
    with pytest.raises(InputError) as raised:
        reconstruct_recording(path, columns=["FL"], stream=True)
    assert f"{path}: channel 'FL': sample 12345 is nan" in str(raised.value)


def test_a_diverging_loop_raises_as_in_memory(tmp_path):
    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL",))
    errors = []
    for stream in (False, True):
        with pytest.raises(ReconstructionDiverged) as raised:
            reconstruct_recording(path, columns=["FL"], stream=stream, method="vrpc", kp=400.0,
                                  kd=2.0)  # fmt: skip
        errors.append(str(raised.value))
    assert errors[0] == errors[1]


def test_a_full_disk_is_one_error_and_leaves_no_working_file(tmp_path, small_blocks, monkeypatch):
    """The working files hit ENOSPC: an InputError naming the file and TMPDIR; the folder
    of working files is gone, and no output was written."""
    import errno

    import equiroad.io.series_store as store_module

    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL",))
    real_file = store_module.tempfile.TemporaryFile
    written = {"bytes": 0}

    class Full:
        def __init__(self, handle):
            self.handle = handle

        def write(self, data):
            written["bytes"] += len(data)
            if written["bytes"] > 200_000:
                raise OSError(errno.ENOSPC, "No space left on device")
            return self.handle.write(data)

        def __getattr__(self, name):
            return getattr(self.handle, name)

    monkeypatch.setattr(store_module.tempfile, "TemporaryFile",
                        lambda *a, **k: Full(real_file(*a, **k)))  # fmt: skip
    with pytest.raises(InputError, match=r"No space left on device.*TMPDIR"):
        reconstruct_recording(path, columns=["FL"], stream=True)
    assert list(small_blocks.iterdir()) == []


def test_the_working_files_are_gone_once_the_result_is_made(tmp_path, small_blocks):
    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL", "FR"))
    result = reconstruct_recording(path, all_channels=True, stream=True)
    assert list(small_blocks.iterdir()) == []
    # and the mapped series stay readable
    assert math.isfinite(float(np.sum(result.channels[1].reconstruction.excitation)))


def test_the_command_line_streams_and_writes_what_in_memory_writes(tmp_path):
    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "FR"))
    outputs = []
    for flag in ("--stream", "--in-memory"):
        out = tmp_path / f"road{flag}.drv"
        done = subprocess.run(
            [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(path), "-o", str(out),
             "--all", flag, "--json"],
            capture_output=True, text=True, env={**os.environ, "TMPDIR": str(tmp_path)},
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        outputs.append(read_recording(out).channels)
    for a, b in zip(*outputs, strict=True):
        assert_allclose(a.values, b.values, rtol=0, atol=1e-9 * np.max(np.abs(b.values)))
    refused = subprocess.run(
        [sys.executable, "-m", "equiroad.cli.app", "reconstruct", str(path), "-o",
         str(tmp_path / "k.drv"), "--all", "--stream", "--method", "rpc", "--noise", "3%"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert refused.returncode == 2
    assert "cannot stream" in refused.stderr
    assert "Traceback" not in refused.stderr
    assert not (tmp_path / "k.drv").exists()


@pytest.mark.parametrize("stream", [None, True])
def test_a_warning_of_the_channel_choice_is_said_once_whichever_path_runs(tmp_path, stream):
    """Opened to stream, a record may run whole after all (short): what choosing its
    channels warns of is said once, by the path that runs."""
    path = _logger_record(tmp_path / "drive.rsp", seconds=30.0, channels=("FL", "FR"))
    rec = read_recording(path)
    rec.channels.append(Channel("speed", np.full(rec.channels[0].values.size, 20.0), FS, "m/s"))
    path = write_recording(tmp_path / "with_speed.rsp", rec)
    with pytest.warns(equiroad.errors.InputWarning) as caught:
        reconstruct_recording(path, all_channels=True, stream=stream)
    said = [str(w.message) for w in caught if "--all takes" in str(w.message)]
    assert len(said) == 1


def test_a_killed_stream_leaves_no_working_file(tmp_path):
    """SIGKILL in the middle of a streamed reconstruction: its working files are unnamed,
    so the system frees them with the process; the temporary folder is as it was (they
    took 665-788 MB of it for an hour of four channels)."""
    import contextlib
    import os
    import signal
    import subprocess
    import sys
    import time

    path = _logger_record(tmp_path / "drive.rsp", seconds=600.0)
    work = tmp_path / "tmp"
    work.mkdir()
    child = subprocess.Popen(
        [sys.executable, "-c", "from equiroad.cli.app import run; run()", "reconstruct",
         str(path), "-o", str(tmp_path / "road.drv"), "--all", "--stream"],
        env={**os.environ, "TMPDIR": str(work)}, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip

    def working_files() -> list[str]:
        found = []
        with contextlib.suppress(OSError):
            for fd in os.listdir(f"/proc/{child.pid}/fd"):
                with contextlib.suppress(OSError):
                    target = os.readlink(f"/proc/{child.pid}/fd/{fd}")
                    if target.startswith(str(work)):
                        found.append(target)
        return found

    deadline = time.monotonic() + 90.0
    while time.monotonic() < deadline and child.poll() is None and not working_files():
        time.sleep(0.05)
    held = working_files()
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert held, "the run ended before it held a working file"
    assert list(work.iterdir()) == []
    assert not (tmp_path / "road.drv").exists()


def test_a_streamed_record_says_its_bad_samples_as_in_memory(tmp_path):
    """A dropout of zeros in one wheel of a streamed record: the same lines and stretches
    as the whole record's reconstruction gives (it was not checked when streamed)."""
    from equiroad.io.formats import read_recording

    path = _logger_record(tmp_path / "drive.rsp", seconds=60.0, channels=("FL", "FR"))
    recording = read_recording(path)
    values = recording.channel("FR").values.copy()
    values[8000:8400] = 0.0
    recording.channels[1] = dataclasses.replace(recording.channels[1], values=values)
    dropped = write_recording(tmp_path / "dropped.rsp", recording)
    streamed_result = reconstruct_recording(dropped, all_channels=True, stream=True)
    whole = reconstruct_recording(dropped, all_channels=True, stream=False)
    for a, b in zip(whole.channels, streamed_result.channels, strict=True):
        assert a.bad_samples == b.bad_samples and a.bad_stretches == b.bad_stretches
    assert streamed_result.channels[1].bad_stretches == (("zeros", 20.0, 20.9975),)
    assert not streamed_result.channels[0].bad_samples


@pytest.mark.parametrize("stream", [False, True])
def test_held_out_channels_are_not_wheels_with_all(tmp_path, stream):
    """``--all --validate suspension_deflection=FL_defl ...``: the held-out channels are
    checked, not reconstructed as wheel accelerations (a travel in mm read as one)."""
    path = _record_with_responses(tmp_path / "drive.rsp", seconds=60.0)
    given = {"suspension_deflection": "FL_defl", "accel_sprung": "FL_body"}
    result = reconstruct_recording(path, all_channels=True, stream=stream,
                                   validate_channels=given)  # fmt: skip
    assert [c.name for c in result.channels] == ["FL"]
    assert set(result.channels[0].validation) == set(given)


@pytest.mark.parametrize("columns", [["FL"], ["FL", "FR"]])
def test_a_long_record_that_cannot_stream_is_resampled_once(
    tmp_path, monkeypatch, cannot_stream, columns
):
    """``--resample`` on a long record whose estimator cannot stream: one wheel runs in
    memory and is resampled there alone (the stream once resampled it first, then gave
    up); several wheels are resampled once and run one after another."""
    from equiroad.workflows import reconstruction

    path = _jittered_csv(tmp_path / "logger.csv", seconds=40.0)
    calls = []
    original = reconstruction.common_time_base

    def counted(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(reconstruction, "common_time_base", counted)
    monkeypatch.setattr(streamed, "STREAM_FROM_SAMPLES", 1000)  # a long record's path
    kwargs = {"columns": columns, "resample_hz": FS, "method": "rpc", "update": "frf",
              "tolerance_pct": 5.0,
              "models": {"default": _nonlinear_car()}}  # fmt: skip
    with pytest.warns(equiroad.errors.InputWarning, match="irregular time stamps"):
        result = reconstruct_recording(path, **kwargs)
    assert len(calls) == 1
    assert [c.name for c in result.channels] == columns
