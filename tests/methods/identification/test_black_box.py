"""A model from data for a car that is not a passive quarter car (an actively damped
body: skyhook), and the model file that holds it.

The car below keeps the body's transmissibility at 0.84 at 0.3 Hz, where a passive
quarter car's tends to 1: every passive fit is refused or poor on it."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.analysis.metrics import band_filter
from equiroad.analysis.spectra import welch_psd
from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.csv import write_csv
from equiroad.io.model_file import load_model, state_space_text
from equiroad.methods.identification.black_box import rational_fit
from equiroad.models.state_space import StateSpaceModel
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road

FS = 500.0
#: wheel and body mass (kg), tyre stiffness and damping, suspension stiffness and
#: damping, and a skyhook damper on the body (N s/m)
M_W, M_B, K_T, C_T, K_S, C_S, C_SKY = 45.0, 400.0, 2.2e5, 50.0, 2.6e4, 1200.0, 9000.0


def active_frf(f):
    """Wheel and body acceleration per metre of h (the equations of motion solved)."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    body = M_B * s**2 + (C_S + C_SKY) * s + K_S
    coupling = -(C_S * s + K_S)
    wheel = M_W * s**2 + (C_S + C_T) * s + K_S + K_T
    det = body * wheel - coupling**2
    tyre = C_T * s + K_T
    return {"accel_sprung": s**2 * (-coupling * tyre / det),
            "accel_unsprung": s**2 * (body * tyre / det)}  # fmt: skip


def respond(h):
    """The active car's exact responses (band-limited, in frequency)."""
    size = 1 << int(np.ceil(np.log2(2 * h.size)))
    spectrum = np.fft.rfft(h, size)
    frf = active_frf(np.fft.rfftfreq(size, 1 / FS))
    return {k: np.fft.irfft(spectrum * np.nan_to_num(v), size)[: h.size] for k, v in frf.items()}


def _noisy(y, share, seed):
    rng = np.random.default_rng(seed)
    return {k: v + share * np.std(v) * rng.standard_normal(v.size) for k, v in y.items()}


def wiener_bound(h, frf, noise_rms, band):
    """The in-band error of the best linear estimate of h from y = G h + white noise."""
    f, s_h = welch_psd(h, FS, segment_s=8.0)
    s_n = noise_rms**2 / (FS / 2)
    s_e = s_h * s_n / (np.abs(frf(f)) ** 2 * s_h + s_n)
    inside = (f >= band[0]) & (f <= band[1])
    return float(np.sqrt(np.sum(s_e[inside]) / np.sum(s_h[inside])))


def test_a_rational_fit_of_exact_responses_is_exact_and_stable():
    f = np.linspace(0.5, 30.0, 120)
    frf = active_frf(f)
    names = ["accel_unsprung", "accel_sprung"]
    den, nums = rational_fit([f, f], [frf[n] for n in names], [np.ones(f.size)] * 2, 4)
    assert np.all(np.roots(den).real < 0)
    for k, name in enumerate(names):
        got = np.polyval(nums[k], 2j * np.pi * f) / np.polyval(den, 2j * np.pi * f)
        np.testing.assert_allclose(got, frf[name], rtol=1e-8)


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    folder = tmp_path_factory.mktemp("active")
    h = gaussian_road(15.0, 120.0, FS, gd_of_class("C"), 2.0, 11)
    body = _noisy({"accel_sprung": respond(h)["accel_sprung"]}, 0.01, 1)["accel_sprung"]
    t = np.arange(h.size) / FS
    rig = write_csv(folder / "rig.csv", {"time": t, "accel_sprung": body})
    road = write_csv(folder / "road.csv", {"time": t, "excitation": h})
    return folder, rig, road


@pytest.fixture(scope="module")
def identified(calibration):
    """``identify`` run once on the calibration (every test that reads car.toml uses
    it, so that each runs alone too): its exit code, output and messages."""
    import contextlib
    import io

    folder, rig, road = calibration
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["identify", str(rig), "--excitation", str(road), "-o",
                     str(folder / "car.toml"), "--json"])  # fmt: skip
    return code, out.getvalue(), err.getvalue()


def test_the_active_car_is_refused_as_passive_and_fitted_from_data(calibration, identified, capsys):
    """A 120 s run with the road known, the body's acceleration at 500 Hz with 1 % noise:
    the quarter car does not fit and says so; the model from data (order 4 chosen by the
    held-out 20 %) predicts the held-out body within 0.61 % in band, measured."""
    folder, rig, road = calibration
    code, printed, err = identified
    assert code == 0
    summary = json.loads(printed)
    out = folder / "car.toml"
    assert "a passive quarter car does not fit" in err
    assert summary["form"] == "black-box" and summary["passive_failure"]
    assert summary["error_pct"]["accel_sprung"] < 1.0
    model = load_model(out)
    assert isinstance(model, StateSpaceModel) and model.responses == ("accel_sprung",)
    f = np.linspace(1.0, 30.0, 60)
    error = np.abs(model.frequency_response(f)["accel_sprung"] / active_frf(f)["accel_sprung"] - 1)
    assert np.max(error) < 0.02
    assert main(["identify", str(rig), "--excitation", str(road), "-o", str(folder / "p.toml"),
                 "--form", "passive"]) == 1  # fmt: skip
    capsys.readouterr()
    # the report: the held-out error by order, the measured response beside the model
    # from data and the quarter car the user would be left with (the prior here)
    from equiroad.workflows.identification import identify_to

    fit, _ = identify_to(rig, folder / "again.toml", road)
    assert "passive" in fit.frf["accel_sprung"] and fit.frf["accel_sprung"]["passive_label"]
    report = folder / "rep"
    assert main(["identify", str(rig), "--excitation", str(road), "-o", str(folder / "r.toml"),
                 "--report", str(report)]) == 0  # fmt: skip
    assert "A stable linear model of order 4" in (report / "index.html").read_text()
    assert (report / "frf.png").stat().st_size > 10_000


def test_reconstructed_from_the_body_with_the_model_from_data(calibration, identified):
    """Another drive (class C, 60 s, 1 % noise on the body) reconstructed from the body's
    acceleration with the default for such a model (the Kalman smoother): in 0.5-8 Hz,
    measured, the model from data 0.94 %, 1.71 times the true car's Wiener bound (0.55
    %, from the drive's Welch spectrum; the true car through the same smoother 0.51 %);
    the Golden Car 79 %. Through the spectral inverse the model from data reads 1.83 %
    (its own 0.3 Hz weight), and so does rpc, whose first drive is that inverse; vrpc
    43.6 %, a loop's figure on a body target."""
    folder, _, _ = calibration
    model = load_model(folder / "car.toml")
    road = gaussian_road(20.0, 60.0, FS, gd_of_class("C"), 2.0, 21)
    clean = respond(road)["accel_sprung"]
    noise = 0.01 * np.std(clean)
    body = clean + noise * np.random.default_rng(1).standard_normal(road.size)
    band, k = (0.5, 8.0), slice(int(2 * FS), -int(2 * FS))

    def error(found):
        e = band_filter(found.excitation - road, FS, band)[k]
        return float(np.sqrt(np.mean(e**2)) / np.sqrt(np.mean(band_filter(road, FS, band)[k] ** 2)))

    ours = error(equiroad.reconstruct(body, FS, model=model, target="accel_sprung"))
    golden = error(equiroad.reconstruct(body, FS, model=equiroad.QuarterCar.from_normalised(
        k1=653.0, k2=63.3, c=6.0, u=0.15, ct=0.0), target="accel_sprung"))  # fmt: skip
    bound = wiener_bound(road, lambda f: active_frf(f)["accel_sprung"], noise, band)
    assert ours < 2.0 * bound and golden > 0.5
    # rpc takes it: the drive corrected by its weighted inverse, exact for a linear model
    # at the first drive (measured 1.82 %, as the spectral inverse)
    rpc = equiroad.reconstruct(body, FS, model=model, target="accel_sprung", method="rpc")
    assert rpc.method == "rpc" and "exact for the linear model" in rpc.details["message"]
    assert error(rpc) < 4.0 * bound
    with pytest.raises(InputError, match="not to 'accel_unsprung'"):
        equiroad.reconstruct(body, FS, model=model, method="rpc")
    # vrpc takes it where its loop is stable (Table 2's gains halved twice: 6.25, 0,
    # 0.0485): measured 43.6 %, as a loop on the body reads on any car (the guide's
    # 43-47 % on the whole car): the loop barely tracks where the body barely moves
    vrpc = equiroad.reconstruct(body, FS, model=model, target="accel_sprung", method="vrpc")
    assert vrpc.parameters["kp"] == 6.25 and vrpc.parameters["slowest_pole_1_s"] < 0
    assert 0.3 < error(vrpc) < 0.6


def test_the_model_file_round_trip_and_its_bad_input(tmp_path):
    f = np.linspace(0.5, 30.0, 120)
    frf = active_frf(f)
    den, nums = rational_fit([f], [frf["accel_sprung"]], [np.ones(f.size)], 4)
    from equiroad.methods.identification.black_box import _realise

    model = _realise(den, nums, ["accel_sprung"], (0.5, 30.0))
    path = tmp_path / "m.toml"
    path.write_text(state_space_text(model, ["a test"]))
    again = load_model(path)
    np.testing.assert_allclose(again.frequency_response(f)["accel_sprung"],
                               model.frequency_response(f)["accel_sprung"], rtol=1e-12)  # fmt: skip
    text = path.read_text()
    one = ('[state_space]\nresponses = ["accel_sprung"]\nband_hz = [0.5, 30.0]\n'
           "A = [[{a}]]\nB = [1.0]\nC = [{c}]\nD = [0.0]\n")  # fmt: skip
    cases = {
        "key": (text.replace("band_hz", "band_hz_x"), r"unknown key 'band_hz_x'"),
        "ragged": (
            text.replace("A = [\n    [", "A = [\n    [1.0, ", 1),
            "not numbers of the right",
        ),
        "unstable": (one.format(a="0.5", c="[1.0]"), r"\[state_space\] A: is not stable"),
        "shape": (one.format(a="-1.0", c="[1.0, 2.0]"), r"C: must be 1 x 1"),
        "band": (
            one.format(a="-1.0", c="[1.0]").replace("[0.5, 30.0]", "[30.0, 0.5]"),
            "band_hz: must be 0 <= LO < HI",
        ),
    }
    for name, (body, said) in cases.items():
        bad = tmp_path / f"{name}.toml"
        bad.write_text(body)
        with pytest.raises(InputError, match=said):
            load_model(bad)
    with pytest.raises(InputError, match="is not stable"):
        StateSpaceModel(np.array([[0.5]]), [1.0], [[1.0]], [0.0], ("accel_sprung",), (0.5, 30.0))
    with pytest.raises(InputError, match="must be 1 x 2"):
        StateSpaceModel(-np.eye(2), [1.0, 1.0], [[1.0]], [0.0], ("accel_sprung",), (0.5, 30.0))
    with pytest.raises(InputError, match="not to 'tyre_force'"):
        model.row("tyre_force")


def test_a_band_beyond_the_records_nyquist_is_one_line(calibration, identified, tmp_path,
                                                      capsys):  # fmt: skip
    """The model from data is valid in 0.5-30 Hz; a record at 50 Hz cannot carry it."""
    folder, _, _ = calibration
    t = np.arange(5000) / 50.0
    slow = write_csv(tmp_path / "slow.csv", {"time": t, "accel_sprung": np.sin(t)})
    assert main(["reconstruct", str(slow), "-o", str(tmp_path / "h.csv"), "--model",
                 str(folder / "car.toml"), "--target", "accel_sprung"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "valid in 0.5-30 Hz, above the record's Nyquist" in err


def test_a_loop_that_is_not_stable_is_one_line(calibration, identified, tmp_path, capsys):
    """vrpc through the model from data with gains whose loop has a pole in the right
    half-plane: refused before any work, naming the pole."""
    folder, rig, _ = calibration
    out = tmp_path / "h.csv"
    assert main(["reconstruct", str(rig), "-o", str(out), "--model", str(folder / "car.toml"),
                 "--target", "accel_sprung", "--method", "vrpc", "--kp", "50"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the loop through the model from data is not stable" in err
    assert not out.exists()


def test_from_the_wheel_the_model_from_data_is_at_the_wiener_bound(calibration, tmp_path):
    """The wheel's acceleration on another drive, mid-drive (the road going on before the
    record: a drive simulated from rest puts a step of h(0) at its start, which the
    non-causal inverse spreads over the record), 1 % noise; the model from data fitted
    to both responses. Measured in 0.5-8 Hz: Kalman 5.4 % against the true car's Wiener
    bound of 6.5 %; the spectral inverse 26.8 %, all of it the noise it amplifies below
    2 Hz (72 % in 0.5-1 Hz, the bound there 8 %; 0.76 % in 4-8 Hz): it has no noise
    weight, which is why Kalman is the default for a model from data."""
    h = gaussian_road(15.0, 120.0, FS, gd_of_class("C"), 2.0, 11)
    t = np.arange(h.size) / FS
    rig = write_csv(tmp_path / "rig.csv", {"time": t, **_noisy(respond(h), 0.01, 1)})
    road_file = write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    assert main(["identify", str(rig), "--excitation", str(road_file), "-o",
                 str(tmp_path / "car.toml"), "--form", "black-box"]) == 0  # fmt: skip
    model = load_model(tmp_path / "car.toml")
    road = gaussian_road(20.0, 64.0, FS, gd_of_class("C"), 2.0, 21)
    cut = int(4 * FS)
    clean = respond(road)["accel_unsprung"][cut:]
    road = road[cut:]
    noise = 0.01 * np.std(clean)
    wheel = clean + noise * np.random.default_rng(1).standard_normal(road.size)
    k = slice(int(2 * FS), -int(2 * FS))

    def error(found, band):
        e = band_filter(found.excitation - road, FS, band)[k]
        return float(np.std(e) / np.std(band_filter(road, FS, band)[k]))

    bound = wiener_bound(road, lambda f: active_frf(f)["accel_unsprung"], noise, (0.5, 8.0))
    kalman = equiroad.reconstruct(wheel, FS, model=model)
    assert kalman.method == "kalman" and error(kalman, (0.5, 8.0)) < 1.2 * bound
    inverse = equiroad.reconstruct(wheel, FS, model=model, method="inverse")
    assert error(inverse, (0.5, 8.0)) > 2 * bound and error(inverse, (4.0, 8.0)) < 0.02
