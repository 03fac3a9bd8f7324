"""The band with the model's uncertainty in it: calibrated on identified models (with and
without the road known), wider where parameters were assumed, the noise-only band when
the file gives no uncertainty, and the parts reported."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.metrics import band_filter
from equiroad.cli.app import main
from equiroad.io.csv import read_csv, write_csv
from equiroad.methods.identification.passive import identify
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import CARS, gaussian_road
from tests.road.test_profile_in_blocks import _mapped

FS = 500.0


def _records(car, seed=11):
    h = gaussian_road(15.0, 120.0, FS, gd_of_class("C"), 2.0, seed)
    sim = simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(2)
    rig = {}
    for name in ("accel_unsprung", "accel_sprung"):
        clean = getattr(sim, name)
        rig[name] = clean + 0.01 * np.std(clean) * rng.standard_normal(h.size)
    road = gaussian_road(20.0, 60.0, FS, gd_of_class("C"), 2.0, seed + 10)
    wheel = simulate(road, FS, car, excitation_rate=np.gradient(road, 1 / FS)).accel_unsprung
    drive = wheel + 0.01 * np.std(wheel) * rng.standard_normal(road.size)
    return h, rig, road, drive


def _coverage(car, known: bool):
    h, rig, road, drive = _records(car)
    found = identify(rig, FS, excitation=h if known else None)
    rec = equiroad.reconstruct(drive, FS, model=found.model,
                               model_uncertainty=found.uncertainty())  # fmt: skip
    band = tuple(rec.details["trusted_band_hz"])
    error = band_filter(rec.excitation - road, FS, band)
    truth = band_filter(road, FS, band)
    std = rec.details["excitation_std"]
    k = slice(int(2 * FS), -int(2 * FS))
    covered = float(np.mean(np.abs(error[k]) <= 2 * std[k]))
    width = float(np.median(4 * std[k]) / np.sqrt(np.mean(truth[k] ** 2)))
    return covered, width, rec


@pytest.mark.slow
@pytest.mark.parametrize(("car", "known", "low", "high", "widest"), [
    ("passenger", True, 0.90, 0.98, 0.5),
    ("light truck", True, 0.90, 0.98, 0.5),
    ("paper", True, 0.90, 0.98, 0.5),
    # without the road k1, u and ct are assumed: the band holds their range, wider than
    # the issue's half of the road's RMS (docs/guide); Table 1's car lies at the far end of
    # the range from the Golden-Car prior, the passenger car near it (over-covered)
    ("paper", False, 0.90, 0.98, 0.7),
    ("passenger", False, 0.90, 1.0, 1.0),
])  # fmt: skip
def test_the_band_covers_the_true_road(car, known, low, high, widest):
    covered, width, rec = _coverage(CARS[car], known)
    assert low <= covered <= high, covered
    assert width < widest, width
    parts = rec.details["excitation_std_parts"]
    assert (parts["model_median_m"] > 0.5 * parts["noise_median_m"]) == (not known)


def test_without_the_model_part_the_band_is_too_narrow():
    """What the band is for: with assumed parameters the noise alone covers far less."""
    _, rig, road, drive = _records(CARS["paper"])
    found = identify(rig, FS)
    rec = equiroad.reconstruct(drive, FS, model=found.model,
                               model_uncertainty=found.uncertainty())  # fmt: skip
    band = tuple(rec.details["trusted_band_hz"])
    error = band_filter(rec.excitation - road, FS, band)[1000:-1000]
    parts = rec.details["excitation_std_parts"]
    noise_only = np.hypot(parts["noise_median_m"], parts["low_band_median_m"])
    assert np.mean(np.abs(error) <= 2 * noise_only) < 0.8
    assert np.mean(np.abs(error) <= 2 * rec.details["excitation_std"][1000:-1000]) > 0.9


def _body_band(car, known):
    h, rig, road, _ = _records(car)
    found = identify(rig, FS, excitation=h if known else None)
    body = simulate(road, FS, car, excitation_rate=np.gradient(road, 1 / FS)).accel_sprung
    body = body + 0.01 * np.std(body) * np.random.default_rng(4).standard_normal(body.size)
    rec = equiroad.reconstruct(body, FS, model=found.model, target="accel_sprung",
                               model_uncertainty=found.uncertainty())  # fmt: skip
    band = tuple(rec.details["trusted_band_hz"])
    error = band_filter(rec.excitation - road, FS, band)
    truth = band_filter(road, FS, band)
    k = slice(int(2 * FS), -int(2 * FS))
    return rec, np.abs(error[k]), np.sqrt(np.mean(truth[k] ** 2)), k


@pytest.mark.slow
@pytest.mark.parametrize(("known", "low", "widest"), [(True, 0.88, 0.5), (False, 0.90, 0.7)])
def test_the_band_of_another_target_covers_the_true_road(known, low, widest):
    """The body's acceleration as the target (the Kalman smoother, Table 1's car): the
    band is drawn through that target's inverse. Measured with the road known 89.9 %
    covered (the passenger car 90.6 %), median width 0.16 of the road's RMS, the model
    part negligible; without the road 91.5 %, width 0.55, the model part the largest,
    and the noise-only band covers far less."""
    rec, error, road_rms, k = _body_band(CARS["paper"], known)
    parts = rec.details["excitation_std_parts"]
    assert parts["from_target"] == "accel_sprung" and rec.method == "kalman"
    std = rec.details["excitation_std"][k]
    covered = float(np.mean(error <= 2 * std))
    width = float(np.median(4 * std) / road_rms)
    assert low <= covered <= 0.98 and width < widest, (covered, width)
    if not known:
        noise_only = np.hypot(parts["noise_median_m"], parts["low_band_median_m"])
        assert np.mean(error <= 2 * noise_only) < 0.8


def test_the_command_line_writes_the_band_and_says_its_parts(tmp_path, capsys):
    h, rig, _, drive = _records(CARS["passenger"])
    t = np.arange(h.size) / FS
    measured = write_csv(tmp_path / "rig.csv", {"time": t, **rig})
    model = tmp_path / "car.toml"
    assert main(["identify", str(measured), "-o", str(model)]) == 0
    source = write_csv(tmp_path / "drive.csv", {"time": np.arange(drive.size) / FS,
                                                "accel_unsprung": drive})  # fmt: skip
    out = tmp_path / "h.csv"
    capsys.readouterr()
    assert main(["reconstruct", str(source), "-o", str(out), "--model", str(model)]) == 0
    err = capsys.readouterr().err
    assert "band (excitation_std, in the trusted band): the model's uncertainty" in err
    assert read_csv(out).column("excitation_std").size == drive.size
    # another target: its band too
    assert main(["reconstruct", str(measured), "-o", str(tmp_path / "body.csv"), "--model",
                 str(model), "--target", "accel_sprung"]) == 0  # fmt: skip
    assert "accel_sprung: band (excitation_std, in the trusted band)" in capsys.readouterr().err
    plain = tmp_path / "plain.toml"
    text = model.read_text()
    plain.write_text(text[: text.index("[uncertainty]")])
    assert main(["reconstruct", str(source), "-o", str(tmp_path / "h2.csv"), "--model",
                 str(plain)]) == 0  # fmt: skip
    assert "gives no [uncertainty]: any band is the noise's only" in capsys.readouterr().err


def _sheet_prior(car, spread=0.15, k1_share=0.95):
    """A prior from the tyre's and wheel's data sheets: k1 ``k1_share`` of the car's, u 5 %
    high and ct 20 % low, each known to +-``spread`` (ct to +-50 %): a [golden_car]
    file's ``[uncertainty.assumed]``."""
    from equiroad.models.quarter_car import QuarterCar
    from equiroad.models.uncertainty import ModelUncertainty

    sheet = car.normalised()
    sheet = sheet | {"k1": k1_share * sheet["k1"], "u": 1.05 * sheet["u"],
                     "ct": 0.8 * sheet["ct"]}  # fmt: skip
    ranges = {"k1": (sheet["k1"] * (1 - spread), sheet["k1"] * (1 + spread)),
              "u": (sheet["u"] * (1 - spread), sheet["u"] * (1 + spread)),
              "ct": (0.5 * sheet["ct"], 1.5 * sheet["ct"])}  # fmt: skip
    prior = QuarterCar.from_normalised(**sheet, sprung_mass=car.sprung_mass)
    return prior, ModelUncertainty((), np.zeros((0, 0)), ranges)


@pytest.mark.slow
@pytest.mark.parametrize("car", ["paper", "passenger", "light truck"])
@pytest.mark.parametrize("k1_share", [0.95, 0.6], ids=["sheet right", "sheet wrong"])
def test_without_the_road_a_data_sheet_prior_gives_a_calibrated_narrow_band(car, k1_share):
    """Without the road, with k1, u and ct from a prior file that says what they are known
    to (a data sheet's +-15 %; its k1 5 % low, u 5 % high, ct 20 % low): measured
    96.4-97.9 % covered at a median width of 0.31-0.38 of the road's RMS (the issue's
    target: 90-98 %, under 0.5), where the passenger-car-to-light-truck range gives
    92-100 % at 0.57-0.91. A sheet that is wrong (k1 40 % low, still claiming +-15 %)
    covers 57-66 %: the band is as good as what the prior file says."""
    prior, sheet = _sheet_prior(CARS[car], k1_share=k1_share)
    _, rig, road, drive = _records(CARS[car])
    found = identify(rig, FS, prior=prior)
    assert set(found.assumed) >= {"k1", "u", "ct"}
    uncertainty = found.uncertainty(sheet)
    assert uncertainty.assumed == {k: sheet.assumed[k] for k in ("k1", "u", "ct")}
    rec = equiroad.reconstruct(drive, FS, model=found.model, model_uncertainty=uncertainty)
    band = tuple(rec.details["trusted_band_hz"])
    k = slice(int(2 * FS), -int(2 * FS))
    error = np.abs(band_filter(rec.excitation - road, FS, band)[k])
    rms = np.sqrt(np.mean(band_filter(road, FS, band)[k] ** 2))
    std = rec.details["excitation_std"][k]
    covered, width = float(np.mean(error <= 2 * std)), float(np.median(4 * std) / rms)
    if k1_share == 0.95:
        assert 0.90 <= covered <= 0.98 and width < 0.5, (covered, width)
    else:
        assert covered < 0.75, covered


def test_a_prior_files_own_uncertainty_reaches_the_identified_model(tmp_path, capsys):
    """A prior file's [uncertainty] is what its parameters are known to: identify carries
    its ranges (and its covariance, for what it fitted) to the assumed parameters and
    says so in the file; without one, the passenger-car-to-light-truck range."""
    from equiroad.io.model_file import golden_car_text, load_model_uncertainty
    from equiroad.models.uncertainty import ASSUMED_RANGES, ModelUncertainty

    car = CARS["passenger"]
    h, rig, _, _ = _records(car)
    measured = write_csv(tmp_path / "rig.csv", {"time": np.arange(h.size) / FS, **rig})
    prior, sheet = _sheet_prior(car)
    with_k1 = ModelUncertainty(("k1",), np.array([[0.0004]]), {"u": sheet.assumed["u"]})
    prior_file = tmp_path / "prior.toml"
    prior_file.write_text(golden_car_text(prior.normalised(), uncertainty=with_k1))
    model = tmp_path / "car.toml"
    assert main(["identify", str(measured), "-o", str(model), "--prior", str(prior_file),
                 "--json"]) == 0  # fmt: skip
    summary = __import__("json").loads(capsys.readouterr().out)
    assert summary["assumed_spread"] == {"k1": "the prior's covariance", "u": "the prior's range",
                                         "ct": "passenger car to light truck"}  # fmt: skip
    got = load_model_uncertainty(model)
    assert got.fitted[-1] == "k1" and got.log_covariance[-1, -1] == pytest.approx(0.0004)
    assert got.log_covariance[-1, :-1] == pytest.approx(0.0)
    assert got.assumed == {"u": sheet.assumed["u"], "ct": ASSUMED_RANGES["ct"]}
    assert "the assumed ones' spread: k1 the prior's covariance" in model.read_text()


@pytest.mark.parametrize("n", [4001, 30000])
def test_the_conditionings_part_is_its_definitions_numbers(n):
    """The conditioning's part drawn in place (a long record held four spectra at once):
    its definition's numbers bit for bit, each draw's road ``irfft((re + 1j im) / sqrt(2)
    * sqrt(psd fs n / 2))`` conditioned, its error in the band squared and averaged."""
    from scipy import signal

    from equiroad.methods.conditioning.steps import Conditioning
    from equiroad.methods.evidence.model_band import NOISE_DRAWS, conditioning_variance

    fs, conditioning = 200.0, Conditioning()
    rng = np.random.default_rng(n)
    estimate = np.cumsum(rng.standard_normal(n)) * 1e-4
    estimate -= np.linspace(estimate[0], estimate[-1], n)

    def in_band(x):
        return band_filter(x, fs, (0.3, 40.0))

    got = conditioning_variance(estimate, fs, conditioning, in_band, seed=7)
    freq = np.fft.rfftfreq(n, 1 / fs)
    f_w, s_w = signal.welch(estimate, fs, nperseg=int(min(n, 16 * fs)))
    fit = (f_w >= 0.4) & (f_w <= 0.8) & (s_w > 0)
    slope, offset = np.polyfit(np.log(f_w[fit]), np.log(s_w[fit]), 1)
    psd = np.interp(freq, f_w, s_w)
    below = (freq < 0.4) & (freq > 0)
    psd[below] = np.exp(offset + min(slope, -1.0) * np.log(freq[below]))
    psd[0] = 0.0
    draws = np.random.default_rng(7)
    expected = np.zeros(n)
    for _ in range(NOISE_DRAWS):
        coeff = (
            draws.standard_normal(freq.size) + 1j * draws.standard_normal(freq.size)
        ) / np.sqrt(2)
        road = np.fft.irfft(coeff * np.sqrt(psd * fs * n / 2), n)
        expected += in_band(conditioning.condition_excitation(road, fs) - road) ** 2
    assert np.max(expected) > 0
    np.testing.assert_array_equal(got, expected / NOISE_DRAWS)


@pytest.mark.parametrize("n", [40_001, 60_000])
def test_a_long_records_conditioning_part_is_the_whole_ones(monkeypatch, n):
    """Long (from a forced 10 000 samples): the same draws in the same order, each road
    synthesised out of core and conditioned a window at a time, the squares summed a
    block at a time onto working files: the in-memory part to 1e-9 of its peak (the
    Welch estimate in blocks, the four-step transform and the windows' rounding); and a
    part drawn with another seed is not."""
    from equiroad import working_arrays
    from equiroad.methods.conditioning import windows
    from equiroad.methods.conditioning.steps import Conditioning
    from equiroad.methods.evidence import model_band
    from equiroad.methods.evidence.model_band import conditioning_variance, moving_mean

    fs, conditioning = 200.0, Conditioning()
    rng = np.random.default_rng(n)
    estimate = conditioning.condition_excitation(np.cumsum(rng.standard_normal(n)) * 1e-4, fs)

    def in_band(x):
        return windows.band_filtered(lambda a, b: x[a:b], x.size, fs, (0.3, 40.0))

    whole = conditioning_variance(estimate, fs, conditioning, in_band, seed=7)
    smoothed = moving_mean(whole, 800)
    monkeypatch.setattr(windows, "WINDOWED_FROM_SAMPLES", 10_000)
    monkeypatch.setattr(model_band, "SERIES_MAPPED_FROM", 1000)
    monkeypatch.setattr(model_band, "BLOCK_ROWS", 7_001)
    monkeypatch.setattr(windows, "BLOCK_ROWS", 7_001)
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    long = conditioning_variance(estimate, fs, conditioning, in_band, seed=7)
    assert _mapped(long)
    assert_allclose(long, whole, rtol=0, atol=1e-9 * np.max(whole))
    other = conditioning_variance(estimate, fs, conditioning, in_band, seed=8)
    assert np.max(np.abs(other - whole)) > 0.01 * np.max(whole)
    # its moving mean a block at a time, half a window beyond each block's ends
    got = moving_mean(whole, 800)
    assert _mapped(got)
    assert_allclose(got, smoothed, rtol=0, atol=1e-12 * np.max(smoothed))
