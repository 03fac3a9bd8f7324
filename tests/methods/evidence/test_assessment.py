"""Metrics of a reconstruction against analytic values; the open-loop re-simulation."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.methods.evidence.assessment import assess, resimulate
from equiroad.methods.reconstruct import reconstruct
from equiroad.methods.result import Reconstruction
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate

FS = 1000.0


def _fake(excitation, accel_measured, model=None):
    """A reconstruction whose estimate we choose (no estimator involved)."""
    t = np.arange(excitation.size) / FS
    return Reconstruction(
        t, excitation, accel_measured.copy(), accel_measured, np.zeros_like(excitation),
        "test", model=model,
    )  # fmt: skip


def _truth(n=20_000):
    t = np.arange(n) / FS
    ramp = np.clip(t / 1.0, 0, 1)
    return ramp * (0.004 * np.sin(2 * np.pi * 1.3 * t) + 0.001 * np.sin(2 * np.pi * 9.0 * t))


def test_resimulation_of_the_truth_reproduces_the_measurement():
    model = QuarterCar.paper()
    h = _truth()
    measured = simulate(h, FS, model).accel_unsprung
    resim = resimulate(_fake(h, measured, model))
    assert_allclose(resim, measured, rtol=0, atol=1e-12)
    metrics = assess(_fake(h, measured, model), h).as_dict()
    assert metrics["re-simulated acceleration error RMS (m/s²)"] < 1e-12
    assert metrics["excitation error max (mm)"] == 0.0


def test_error_metrics_of_a_known_error_sine():
    """estimate = truth + A sin(2π 5 t): RMS A/√2, max A, in-band RMS A/√2 (5 Hz in band)."""
    h = _truth()
    t = np.arange(h.size) / FS
    amplitude = 0.0005
    estimate = h + amplitude * np.sin(2 * np.pi * 5.0 * t)
    metrics = assess(_fake(estimate, np.zeros_like(h)), h).as_dict()
    assert_allclose(metrics["excitation error RMS (mm)"], 1e3 * amplitude / np.sqrt(2), rtol=1e-3)
    assert_allclose(metrics["excitation error max (mm)"], 1e3 * amplitude, rtol=1e-6)
    in_band = metrics["excitation error RMS 0.5-25 Hz (PSD) (mm)"]
    assert_allclose(in_band, 1e3 * amplitude / np.sqrt(2), rtol=0.01)
    # out of band (60 Hz) the band metric sees almost nothing
    estimate = h + amplitude * np.sin(2 * np.pi * 60.0 * t)
    metrics = assess(_fake(estimate, np.zeros_like(h)), h).as_dict()
    assert metrics["excitation error RMS 0.5-25 Hz (PSD) (mm)"] < 0.01 * 1e3 * amplitude


def test_in_band_share_of_white_noise_is_the_band_width():
    """White noise of variance s^2: in-band RMS = s sqrt((25 - 0.5) / (fs / 2))."""
    rng = np.random.default_rng(3)
    n = 400_000
    h = np.zeros(n)
    noise = 0.001 * rng.standard_normal(n)
    t = np.arange(n) / FS
    rec = Reconstruction(t, noise, np.zeros(n), np.zeros(n), np.zeros(n), "test")
    metrics = assess(rec, h).as_dict()
    expected = 1e3 * 0.001 * np.sqrt(24.5 / (FS / 2))
    assert_allclose(metrics["excitation error RMS 0.5-25 Hz (PSD) (mm)"], expected, rtol=0.03)


def test_no_model_means_no_resimulation_and_a_wrong_truth_is_refused():
    h = _truth(2000)
    rec = _fake(h, np.ones_like(h))
    a = assess(rec)
    assert a.accel_resimulated is None
    assert "re-simulated acceleration error RMS (m/s²)" not in a.as_dict()
    with pytest.raises(ValueError, match="samples"):
        assess(rec, h[:-1])


def test_resimulated_error_of_virtual_rpc_is_close_to_its_in_loop_error():
    """The loop's own acceleration and an independent forward run of its estimate agree
    to within a small share of the measured RMS (they differ by the loop's sub-steps)."""
    model = QuarterCar.paper()
    h = _truth(10_000)
    measured = simulate(h, FS, model).accel_unsprung
    rec = reconstruct(measured, FS, model)
    metrics = assess(rec, h).as_dict()
    rms = metrics["measured acceleration RMS (m/s²)"]
    in_loop = metrics["in-loop acceleration error RMS (m/s²)"]
    resim = metrics["re-simulated acceleration error RMS (m/s²)"]
    assert abs(resim - in_loop) < 0.05 * rms


def test_the_resimulation_computed_with_the_estimate_is_reused_only_for_that_estimate():
    """equiroad.reconstruct keeps the open-loop response it computed (the summary, the
    report and the assessment re-simulated it again: a pass of the model each); it is
    the fresh computation's, and a changed excitation is re-simulated anew."""
    import dataclasses

    import equiroad
    from equiroad.methods.evidence.assessment import resimulate

    fs = 500.0
    t = np.arange(int(40 * fs)) / fs
    accel = equiroad.simulate(0.004 * np.sin(2 * np.pi * 1.7 * t) * np.clip(t, 0, 1), fs)
    rec = equiroad.reconstruct(accel.accel_unsprung, fs)
    assert rec.resimulation is not None and rec.resimulation[0] is rec.excitation
    fresh = resimulate(dataclasses.replace(rec, resimulation=None))
    held = resimulate(rec)
    assert held is rec.resimulation[1]
    np.testing.assert_allclose(held, fresh, rtol=0, atol=1e-12 * np.max(np.abs(fresh)))
    doubled = dataclasses.replace(rec, excitation=2.0 * rec.excitation)  # keeps the tuple
    np.testing.assert_allclose(resimulate(doubled), 2.0 * fresh, rtol=0,
                               atol=1e-9 * np.max(np.abs(fresh)))  # fmt: skip
