"""Warnings that name the real cause: a channel in g read as m/s^2, a given noise level
the data contradict. Each can fail: the right unit and the right level say nothing."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.errors import InputWarning
from equiroad.io.csv import write_csv
from equiroad.methods.kalman.smoother import noise_levels
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


@pytest.fixture(scope="module")
def wheel():
    t, h = road_excitation(20.0, 30.0, FS, gd_of_class("C"), seed=2)
    accel = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS)).accel_unsprung
    noisy = accel + 0.005 * np.std(accel) * np.random.default_rng(4).standard_normal(t.size)
    return t, noisy


def _warnings(args, capsys):
    code = main(args)
    err = capsys.readouterr().err
    assert code == 0, err
    return [line for line in err.splitlines() if line.startswith("equiroad: warning: ")]


def test_a_channel_in_g_without_a_unit_is_asked_about(tmp_path, capsys, wheel):
    t, accel = wheel
    in_g = write_csv(tmp_path / "g.csv", {"time": t, "FL": accel / 9.80665 + 1.0 + 0.007})
    said = _warnings(["reconstruct", str(in_g), "-o", str(tmp_path / "h.csv"), "--column",
                      "FL"], capsys)  # fmt: skip
    assert any("in g?" in line and "--units g" in line for line in said), said
    said = _warnings(["reconstruct", str(in_g), "-o", str(tmp_path / "h2.csv"), "--column",
                      "FL", "--units", "g"], capsys)  # fmt: skip
    assert not any("in g?" in line for line in said) and any("gravity" in s for s in said)
    in_si = write_csv(tmp_path / "si.csv", {"time": t, "FL": accel})
    said = _warnings(["reconstruct", str(in_si), "-o", str(tmp_path / "h3.csv"), "--column",
                      "FL"], capsys)  # fmt: skip
    assert not any("in g?" in line for line in said)


@pytest.mark.parametrize(("given", "warned"), [("0.5%", False), ("1%", True), ("0.1%", True)])
def test_a_given_noise_the_data_contradict_is_warned_of(wheel, given, warned):
    _, accel = wheel
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        noise_levels(given, ("accel_unsprung",), [accel], FS)
    said = [str(w.message) for w in caught if issubclass(w.category, InputWarning)]
    assert bool(said) == warned, said
    if warned:
        assert "noise floor" in said[0] and given in said[0]


def test_a_low_rate_floor_that_holds_road_is_no_reason_to_warn():
    """At 100 Hz the floor at 30-45 Hz is mostly road: the right level is far below it,
    and the floor is not white, so nothing is said."""
    fs = 100.0
    t, h = road_excitation(20.0, 120.0, fs, gd_of_class("C"), seed=2)
    accel = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    noisy = accel + 0.005 * np.std(accel) * np.random.default_rng(4).standard_normal(t.size)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        noise_levels("0.5%", ("accel_unsprung",), [noisy], fs)
    assert not [w for w in caught if issubclass(w.category, InputWarning)]
