"""The identification of a long record, a block at a time: the inputs on working files,
each pass over them in blocks, the same car as the record held in memory."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import equiroad
from equiroad import working_arrays
from equiroad.analysis.excitations import fade_ends
from equiroad.methods.identification import block_fit, transmissibility
from equiroad.methods.identification.passive import identify
from equiroad.models.quarter_car import QuarterCar
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 400.0


def _drive(noise_pct: float = 1.0):
    t, h = road_excitation(20.0, 90.0, FS, gd_of_class("C"), seed=3)
    h = fade_ends(t, h) + 0.02  # a road level the fit must take off
    r = equiroad.simulate(h, FS, QuarterCar.paper())
    rng = np.random.default_rng(8)
    measured = {}
    for name in ("accel_unsprung", "accel_sprung", "suspension_deflection"):
        y = getattr(r, name)
        measured[name] = y + noise_pct / 100 * np.std(y) * rng.standard_normal(y.size)
    measured["accel_sprung"] = measured["accel_sprung"] + 9.80665  # a body sensor in gravity
    return h, measured


def _mapped(x: np.ndarray) -> np.ndarray:
    out = working_arrays.working_table(x.size, 1)[:, 0]
    out[:] = x
    return out


def _same(a, b, rel, figures_rel):
    for key, value in a.parameters.items():
        assert b.parameters[key] == pytest.approx(value, rel=rel, abs=1e-12), key
    for key, value in a.std_errors.items():
        assert b.std_errors[key] == pytest.approx(value, rel=figures_rel, abs=1e-12), key
    assert b.residual == pytest.approx(a.residual, rel=figures_rel)
    for name, got in a.validation["responses"].items():
        other = b.validation["responses"][name]
        assert other["in_band_error_pct"] == pytest.approx(got["in_band_error_pct"],
                                                           rel=figures_rel)  # fmt: skip
        assert other["correlation"] == pytest.approx(got["correlation"], rel=1e-9)


@pytest.mark.parametrize("with_road", [False, True])
def test_mapped_inputs_in_small_blocks_give_the_car_held_in_memory(monkeypatch, with_road):
    """Blocks of 1000 samples for every pass, working files from 5000 values, 997 rows
    per QR, and the transmissibility by overlap-save on a 2^13 grid (36 000 samples: 9
    transforms): the parameters are the in-memory run's to 1e-7 (measured 3e-8; with the
    road 3e-11), their standard errors, the residual and the held-out figures to 1e-5
    (measured 4e-6, the filter's cut; with the road, where nothing is cut, 3e-7)."""
    h, measured = _drive()
    names = ("accel_unsprung", "accel_sprung") if not with_road else tuple(measured)
    whole = identify({k: measured[k] for k in names}, FS, excitation=h if with_road else None)
    monkeypatch.setattr(working_arrays, "BLOCK_ROWS", 1000)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 5000)
    monkeypatch.setattr(block_fit, "_ROWS", 997)
    if not with_road:  # the filter's cut changes its numbers by 1e-7 of the body's peak
        monkeypatch.setattr(transmissibility, "MAX_GRID", 1 << 13)
    blocks = identify({k: _mapped(measured[k]) for k in names}, FS,
                      excitation=_mapped(h) if with_road else None)  # fmt: skip
    _same(whole, blocks, rel=1e-7, figures_rel=1e-5 if not with_road else 1e-6)
    assert blocks.conditioning["accel_sprung"]["gravity"]
    assert set(blocks.validation["responses"]) == ({"accel_sprung"} if not with_road
                                                   else set(names))  # fmt: skip


def test_the_block_fit_sees_another_car_and_a_mismatched_pair():
    """The evidence can fail: a car with twice the suspension damping identifies with
    twice the damping, k2 unchanged (measured 12.502 for 12.5, 48.18 for 48.25); its body
    beside the first car's wheel (a channel of another corner) is no car's pair: a
    residual of 25 % (measured 25.5 %, the right pair 0.4 %), not a good verdict."""
    h, measured = _drive(noise_pct=0.0)
    paper = QuarterCar.paper()
    doubled = dataclasses.replace(paper, suspension_damping=2 * paper.suspension_damping)
    other = equiroad.simulate(h, FS, doubled)
    found = identify({"accel_unsprung": other.accel_unsprung,
                      "accel_sprung": other.accel_sprung}, FS)  # fmt: skip
    assert found.parameters["c"] == pytest.approx(2 * paper.normalised()["c"], rel=0.005)
    assert found.parameters["k2"] == pytest.approx(paper.normalised()["k2"], rel=0.005)
    assert found.residual < 0.01
    mismatched = identify({"accel_unsprung": measured["accel_unsprung"],
                           "accel_sprung": other.accel_sprung}, FS)  # fmt: skip
    assert mismatched.residual > 0.2 and mismatched.residual_verdict != "good"
