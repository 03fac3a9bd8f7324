"""The whole car's band: calibrated on cars identified from a four-poster run (with the
roads, and without them from a prior whose tyres are far off), too narrow without the
model's part, carried by the model file, and refused in one line when the file's
uncertainty is bad."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.metrics import band_filter
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.model_file import load_vehicle_uncertainty, vehicle_model_text
from equiroad.methods.identification.vehicle import identify_vehicle
from equiroad.methods.vehicle_reconstruct import reconstruct_vehicle
from equiroad.models.vehicle import Corner
from equiroad.models.vehicle_simulate import simulate_vehicle
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road
from tests.methods.identification.test_vehicle import FS, _off, _rig_run
from tests.models.test_vehicle import _full, _half


def _drive(car, seed=40):
    """Another drive (class C, 20 m/s, 60 s) and its wheels with 1 % noise."""
    roads = {c: gaussian_road(20.0, 60.0, FS, gd_of_class("C"), 2.0, seed + k)
             for k, c in enumerate(car.corner_names)}  # fmt: skip
    responses = simulate_vehicle(roads, FS, car)
    rng = np.random.default_rng(5)
    wheels = {}
    for c in car.corner_names:
        clean = responses[f"accel_unsprung_{c}"]
        noise = 0.01 * np.std(clean) * rng.standard_normal(clean.size)
        wheels[f"accel_unsprung_{c}"] = clean + noise
    return roads, wheels


def _coverage(rec, roads):
    """Per corner: the share of the in-band error within +-2 sigma, and the band's median
    width (4 sigma) over the in-band road's RMS, leaving out 2 s at each end."""
    k = slice(int(2 * FS), -int(2 * FS))
    out = {}
    for c, truth in roads.items():
        band = tuple(rec.band[c]["trusted_band_hz"])
        error = band_filter(rec.excitations[c] - truth, FS, band)[k]
        std = rec.excitation_std[c][k]
        rms = np.sqrt(np.mean(band_filter(truth, FS, band)[k] ** 2))
        out[c] = (float(np.mean(np.abs(error) <= 2 * std)), float(np.median(4 * std) / rms))
    return out


def _far_prior(car, factor):
    """The car with every tyre ``factor`` times as stiff and every wheel ``1/factor`` as
    heavy: what a prior from another car gives without the roads."""
    corners = {c: Corner(**(vars(p) | {"tyre_stiffness": p.tyre_stiffness * factor,
                                       "unsprung_mass": p.unsprung_mass / factor}))
               for c, p in car.corners.items()}  # fmt: skip
    return dataclasses.replace(car, corners=corners)


@pytest.mark.slow
def test_with_the_roads_known_the_band_covers_every_corner():
    """Identified with the roads (60 s, 1 % noise), another drive's wheels with 1 %
    noise. Measured: 93.8-100 % covered per corner (96 % on average), median width
    0.32-0.38 of the road's RMS; the model's part is negligible."""
    car = _full(bars=(8000.0, 3000.0))
    roads, measured = _rig_run(car)
    found = identify_vehicle(measured, roads, FS, _off(car))
    truth, wheels = _drive(car)
    rec = reconstruct_vehicle(wheels, FS, found.model, uncertainty=found.uncertainty())
    figures = _coverage(rec, truth)
    assert all(0.9 <= cov <= 1.0 and width < 0.5 for cov, width in figures.values()), figures
    assert 0.9 <= np.mean([cov for cov, _ in figures.values()]) <= 0.98, figures
    assert all(rec.band[c]["model_median_m"] < 0.2 * rec.band[c]["noise_median_m"]
               for c in car.corner_names)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(("make", "factor"), [(lambda: _full(bars=(8000.0, 3000.0)), 1.6),
                                              (_half, 0.6)], ids=["full", "half"])  # fmt: skip
def test_without_the_roads_the_assumed_tyres_widen_the_band_to_cover(make, factor):
    """Without the roads the tyres and wheel masses are the prior's, here 1.6x (0.6x) the
    car's stiffness and 1/1.6 (1/0.6) its wheel mass. Measured: the noise-only band
    covers 71-78 % (full car) and 33-41 % (half car); with the assumed ranges 100 % and
    90.5-90.9 %, at a median width of 0.98-1.32 and 1.07-1.35 of the road's RMS: the
    range of passenger car to light truck is wide, and a car near the prior is
    over-covered (docs/guide)."""
    car = make()
    _, measured = _rig_run(car)
    accelerations = {k: v for k, v in measured.items() if not k.startswith("suspension")}
    found = identify_vehicle(accelerations, None, FS, _far_prior(car, factor))
    truth, wheels = _drive(car)
    banded = _coverage(reconstruct_vehicle(wheels, FS, found.model,
                                           uncertainty=found.uncertainty()), truth)  # fmt: skip
    noise_only = _coverage(reconstruct_vehicle(wheels, FS, found.model), truth)
    assert all(cov >= 0.9 and width < 1.5 for cov, width in banded.values()), banded
    assert all(cov < 0.8 for cov, _ in noise_only.values()), noise_only


def test_the_model_file_carries_the_band_to_the_command_line(tmp_path, capsys):
    """identify writes the whole car's [uncertainty]; reconstruct reads it, writes each
    corner's band beside its road and says what the band holds; a car without one says
    that its band is the noise's only."""
    car = _half()
    roads, measured = _rig_run(car, seconds=40.0)
    accelerations = {k: v for k, v in measured.items() if not k.startswith("suspension")}
    t = np.arange(roads["F"].size) / FS
    write_csv(tmp_path / "rig.csv", {"time": t} | accelerations)
    prior = tmp_path / "prior.toml"
    prior.write_text(vehicle_model_text(_off(car)))
    model = tmp_path / "car.toml"
    assert main(["identify", str(tmp_path / "rig.csv"), "-o", str(model), "--prior",
                 str(prior)]) == 0  # fmt: skip
    uncertainty = load_vehicle_uncertainty(model)
    assert "F.suspension_stiffness" in uncertainty.fitted
    assert set(uncertainty.assumed) == {f"{a}.{k}" for a in "FR"
                                        for k in ("unsprung_mass", "tyre_stiffness",
                                                  "tyre_damping")}  # fmt: skip
    _, wheels = _drive(car)
    write_csv(tmp_path / "drive.csv", {"time": np.arange(wheels["accel_unsprung_F"].size) / FS}
              | wheels)  # fmt: skip
    capsys.readouterr()
    out = tmp_path / "roads.csv"
    assert main(["reconstruct", str(tmp_path / "drive.csv"), "-o", str(out), "--model",
                 str(model), "--json", "--report", str(tmp_path / "report")]) == 0  # fmt: skip
    stdout = capsys.readouterr().out
    assert len(stdout) < 20_000  # figures, not the band's samples
    summary = json.loads(stdout)
    page = (tmp_path / "report" / "index.html").read_text()
    assert "band, one sigma, median (mm)" in page and "the model&#x27;s uncertainty" in page
    assert summary["band"].startswith("the model's uncertainty")
    front = summary["channels"][0]
    assert front["band_parts"]["model_draws"] > 0 and front["band_median_m"] > 0
    written = read_csv(out)
    assert {"excitation_std_F", "excitation_std_R"} <= set(written.columns)
    assert np.all(written.columns["excitation_std_F"] > 0)
    assert main(["reconstruct", str(tmp_path / "drive.csv"), "-o", str(tmp_path / "b.csv"),
                 "--model", str(prior)]) == 0  # fmt: skip
    stdout = capsys.readouterr().out
    assert "band: the noise's and the conditioning's only" in stdout
    assert "F: excitation RMS" in stdout and "band +-" in stdout


@pytest.mark.parametrize(("table", "message"), [
    ('parameters = ["F.tyre_stiffness"]\nlog_covariance = [[-1.0]]', "not positive semi-definite"),
    ('parameters = ["F.tyre_stiffness"]\nlog_covariance = [[1.0, 0.0]]', "must be a 1 x 1"),
    ('parameters = ["X.tyre_stiffness"]\nlog_covariance = [[0.01]]', "'X.tyre_stiffness' is no "
                                                                     "parameter"),
    ('parameters = []\nlog_covariance = []\n[uncertainty.assumed]\n"F.tyre_stiffness" = [0, 1]',
     "reaches 0"),
])  # fmt: skip
def test_a_bad_uncertainty_is_one_line_exit_2(tmp_path, capsys, table, message):
    car = _half()
    model = tmp_path / "car.toml"
    model.write_text(vehicle_model_text(car) + "\n[uncertainty]\n" + table + "\n")
    _, wheels = _drive(car)
    write_csv(tmp_path / "drive.csv", {"time": np.arange(wheels["accel_unsprung_F"].size) / FS}
              | wheels)  # fmt: skip
    code = main(["reconstruct", str(tmp_path / "drive.csv"), "-o", str(tmp_path / "r.csv"),
                 "--model", str(model)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and message in err and str(model) in err, err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "r.csv").exists()


def test_with_a_wheel_missing_from_the_targets_there_is_no_band_and_it_says_why():
    car = _half()
    truth, wheels = _drive(car)
    body = simulate_vehicle(truth, FS, car)["dash"]
    rec = reconstruct_vehicle({"accel_unsprung_F": wheels["accel_unsprung_F"], "dash": body},
                              FS, car, method="kalman",
                              targets=("accel_unsprung_F", "dash"))  # fmt: skip
    assert rec.excitation_std == {} and "not every wheel is a target" in rec.summary()["band"]


def test_a_prior_files_own_uncertainty_reaches_the_identified_car():
    """Without the roads the tyres are the prior's: a prior that says what they are
    known to (a range, or a covariance from an earlier rig run) gives them that spread,
    not the passenger-car-to-light-truck range."""
    from equiroad.models.vehicle_uncertainty import VehicleUncertainty, assumed_corner_ranges

    car = _half()
    _, measured = _rig_run(car, seconds=40.0)
    accelerations = {k: v for k, v in measured.items() if not k.startswith("suspension")}
    found = identify_vehicle(accelerations, None, FS, _off(car))
    prior = VehicleUncertainty(("F.tyre_stiffness",), np.array([[0.0009]]),
                               {"R.tyre_stiffness": (1.9e5, 2.1e5)})  # fmt: skip
    got = found.uncertainty(prior)
    assert got.fitted[-1] == "F.tyre_stiffness" and got.log_covariance[-1, -1] == 0.0009
    assert got.assumed["R.tyre_stiffness"] == (1.9e5, 2.1e5)
    assert got.assumed["F.unsprung_mass"] == assumed_corner_ranges(
        found.model, ["F.unsprung_mass"])["F.unsprung_mass"]  # fmt: skip
    assert "F.tyre_stiffness" not in got.assumed


class _TwoCars:
    """An uncertainty that draws two cars 5 % off (what the band's model part needs)."""

    def draws(self, car, draws, seed):
        return [_far_prior(car, 1.05), _far_prior(car, 0.95)]


def test_a_long_records_series_on_working_files_are_the_same_numbers(monkeypatch):
    """A long record's whole car keeps its record-length series on working files (the
    inverse's and the simulation's outputs, the conditioned measurements and roads, the
    band's draws and parts: 1234 -> 710 MB for an hour of four wheels): every series,
    the band and the summary are the in-memory run's, bit for bit (they were not while
    the mapped series were numpy memmaps: scipy's Welch estimate of one took another
    path and the band's low-band part differed by up to 1e-11 of itself)."""
    from equiroad import working_arrays
    from equiroad.methods import vehicle_reconstruct
    from equiroad.methods.evidence import vehicle_band

    car = _full(bars=(8000.0, 3000.0))
    _, wheels = _drive(car)
    plain = reconstruct_vehicle(wheels, FS, car, uncertainty=_TwoCars())
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 16)
    for module in (vehicle_reconstruct, vehicle_band):
        monkeypatch.setattr(module, "SERIES_MAPPED_FROM", 16)
    mapped = reconstruct_vehicle(wheels, FS, car, uncertainty=_TwoCars())
    for series in ("excitations", "measured", "resimulated", "excitation_std"):
        a, b = getattr(plain, series), getattr(mapped, series)
        assert list(a) == list(b) and a, series
        for name in a:
            assert _mapped(b[name]) and not _mapped(a[name]), (series, name)
            assert np.array_equal(b[name], a[name]), (series, name)
    assert np.array_equal(plain.time, mapped.time) and plain.band["FL"]["model_draws"] == 2
    assert plain.band == mapped.band
    summaries = [{k: v for k, v in r.summary().items() if k != "wall_s"} for r in (plain, mapped)]
    assert summaries[0] == summaries[1]


def test_a_long_records_band_a_window_at_a_time_is_the_whole_ones(monkeypatch):
    """Long (from a forced 5000 samples, blocks of 7001): the measurements and roads
    conditioned, the band's draws, its filters, sums and moving means, a block or a
    window at a time on working files (an hour of four wheels: 688 -> 445 MB): every
    series and the band's figures are the whole record's to rounding."""
    from equiroad import working_arrays
    from equiroad.methods import vehicle_reconstruct
    from equiroad.methods.conditioning import windows
    from equiroad.methods.evidence import model_band, vehicle_band

    car = _full(bars=(8000.0, 3000.0))
    _, wheels = _drive(car)
    plain = reconstruct_vehicle(wheels, FS, car, uncertainty=_TwoCars())
    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", 5000)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    for module in (vehicle_reconstruct, vehicle_band, model_band, windows):
        monkeypatch.setattr(module, "BLOCK_ROWS", 7001)
    for module in (vehicle_reconstruct, vehicle_band, model_band):
        monkeypatch.setattr(module, "SERIES_MAPPED_FROM", 1000)
    long = reconstruct_vehicle(wheels, FS, car, uncertainty=_TwoCars())
    for series in ("excitations", "measured", "resimulated", "excitation_std"):
        a, b = getattr(plain, series), getattr(long, series)
        assert list(a) == list(b) and a, series
        for name in a:
            assert _mapped(b[name]), (series, name)
            assert_allclose(b[name], a[name], rtol=0, atol=1e-9 * np.max(np.abs(a[name])),
                            err_msg=f"{series} {name}")  # fmt: skip
    assert np.array_equal(plain.time, long.time)
    assert plain.band.keys() == long.band.keys()
    for corner, parts in plain.band.items():
        if not isinstance(parts, dict):  # what the band is made of, said
            assert long.band[corner] == parts
            continue
        for key, value in parts.items():
            if isinstance(value, float):
                assert long.band[corner][key] == pytest.approx(value, rel=1e-9), (corner, key)
            else:
                assert long.band[corner][key] == value, (corner, key)
    # the summary's figures a block at a time: the same to rounding
    summaries = [{k: v for k, v in r.summary().items() if k != "wall_s"} for r in (plain, long)]
    _assert_close(summaries[1], summaries[0], "summary")
    assert summaries[0]["channels"][0]["band_median_m"] > 0


def _assert_close(got, expected, where: str) -> None:
    """Nested figures equal to 1e-9 (numbers), or equal (everything else)."""
    if isinstance(expected, dict):
        assert got.keys() == expected.keys(), where
        for key in expected:
            _assert_close(got[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list | tuple):
        assert len(got) == len(expected), where
        for k, (a, b) in enumerate(zip(got, expected, strict=True)):
            _assert_close(a, b, f"{where}[{k}]")
    elif isinstance(expected, float) and not isinstance(expected, bool):
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-15), where
    else:
        assert got == expected, where


def _mapped(x: np.ndarray) -> bool:
    """Whether an array's memory is a mapped working file's."""
    while isinstance(x, np.ndarray):
        if getattr(x, "_mmap", None) is not None:
            return True
        x = x.base
    return False
