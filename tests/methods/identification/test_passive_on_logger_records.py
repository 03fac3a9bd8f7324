"""identify on records as loggers write them: in g, with gravity and offsets on each
channel, conditioned as reconstruct conditions them; and what it cannot trust refused.

Before the conditioning, the rig run below (150 s at 500 Hz, known road) gave a residual
734 % of the responses' RMS and standard errors up to 830 on k1 = 345, with exit 0."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.methods.identification.passive import IdentificationFailed, Identified, identify
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import CARS, gaussian_road

FS = 500.0
G = 9.80665


@pytest.fixture(scope="module")
def rig():
    car = CARS["paper"]
    h = gaussian_road(15.0, 150.0, FS, gd_of_class("C"), 2.0, 11)
    sim = simulate(h, FS, car, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(2)

    def logged(clean, offset_g):
        noisy = clean + 0.005 * np.std(clean) * rng.standard_normal(clean.size)
        return noisy / G + 1.0 + offset_g  # in g, gravity and an offset

    return car, h, logged(sim.accel_unsprung, 0.007), logged(sim.accel_sprung, -0.003)


def _write(folder, rig):
    _, h, wheel, body = rig
    t = np.arange(h.size) / FS
    measured = folder / "rig.csv"
    measured.write_text("time,accel_unsprung [g],accel_sprung [g]\n" + "\n".join(
        f"{a:.6f},{b:.9f},{c:.9f}" for a, b, c in zip(t, wheel, body, strict=True)))  # fmt: skip
    road = folder / "road.csv"
    road.write_text(
        "time,excitation\n"
        + "\n".join(f"{a:.6f},{b:.9e}" for a, b in zip(t, h + 0.012, strict=True))
    )  # a rig's level: fmt: skip
    return measured, road


@pytest.mark.parametrize("known", [True, False])
def test_a_logger_form_rig_run_gives_the_car(tmp_path, rig, capsys, known):
    """Measured: with the road every normalised parameter within 0.005 % (errors within
    1.1 standard errors); from the transmissibility alone k2 +0.073 % and c +0.087 %
    (3.6 and 5.2 standard errors: the wheel's own noise, the fit's input, biases them)."""
    car, _, _, _ = rig
    measured, road = _write(tmp_path, rig)
    out = tmp_path / "car.toml"
    extra = ["--excitation", str(road)] if known else []
    assert main(["identify", str(measured), "-o", str(out), "--json", *extra]) == 0
    captured = capsys.readouterr()
    assert "accel_unsprung mean 9.875 m/s^2 (+1.0070 g: gravity)" in captured.err
    import json

    summary = json.loads(captured.out)
    true = car.normalised()
    for key in summary["fitted"]:
        error = summary["parameters"][key] - true[key]
        assert abs(error) < 0.005 * true[key], key
        if known:
            assert abs(error) < 3 * summary["std_errors"][key], key
    assert summary["residual_pct"] < 1.0 and summary["residual_verdict"] == "good"
    assert summary["conditioning"]["accel_sprung"]["gravity"] is True
    if known:
        assert summary["conditioning"]["excitation"]["removed"] == pytest.approx(0.012, abs=1e-4)


def test_a_wheel_channel_out_of_step_is_refused(rig):
    """The wheel's channel 0.1 s late against the body's: no passive car maps one onto
    the other (a fit on its bound, or a residual of 105 % of the responses' RMS)."""
    _, _, wheel, body = rig
    with pytest.raises(IdentificationFailed):
        identify({"accel_unsprung": np.roll(wheel, 50) * G, "accel_sprung": body * G}, FS)


def test_a_poor_fit_is_written_with_a_warning(tmp_path, rig, capsys):
    """The body channel 3x too large (a unit): a passive car fits, badly (34 % with the
    road), written with a warning when asked for; the default refuses it as a unit
    question rather than fit a model from data to it."""
    car, h, wheel, body = rig
    measured, road = _write(tmp_path, (car, h, wheel, 3 * body))
    assert main(["identify", str(measured), "-o", str(tmp_path / "c.toml"),
                 "--excitation", str(road), "--form", "passive"]) == 0  # fmt: skip
    captured = capsys.readouterr()
    assert "poor" in captured.out and "(poor): the model is written" in captured.err
    # by default (auto) no model from data is fitted to it: its scale is no car's (4.8
    # times the road's acceleration at 0.5-1 Hz, measured; the right body 1.6, the
    # passenger car's and the light truck's 1.4 and 1.3, their wheels 1.05-1.11, the
    # actively damped body 0.49), said as a unit question
    assert main(["identify", str(measured), "-o", str(tmp_path / "d.toml"),
                 "--excitation", str(road)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "accel_sprung: " in err and "is its unit or sensitivity right" in err, err
    assert err.count("\n") == 1 and not (tmp_path / "d.toml").exists()
    # the right body passes the check (the passive car fits, no switch either)
    from equiroad.methods.identification.passive import SCALE_RANGE, low_band_scale

    scales = low_band_scale({"accel_unsprung": wheel * G, "accel_sprung": body * G}, FS, h)
    assert all(SCALE_RANGE[0] <= v <= SCALE_RANGE[1] for v, _ in scales.values()), scales
    assert not SCALE_RANGE[0] <= low_band_scale({"accel_sprung": 3 * G * body}, FS, h)[
        "accel_sprung"][0] <= SCALE_RANGE[1]  # fmt: skip


def test_a_standard_error_or_a_residual_larger_than_allowed_is_refused_by_name(rig):
    _, h, wheel, body = rig
    found = identify({"accel_unsprung": wheel * G, "accel_sprung": body * G}, FS, excitation=h)
    from equiroad.methods.identification.passive import refuse_untrustworthy

    refuse_untrustworthy(found)  # the right car passes
    loose = Identified(**{**vars(found), "std_errors": {**found.std_errors, "u": 0.3}})
    with pytest.raises(IdentificationFailed, match=r"do not fix u = 0.125 ± 0.3"):
        refuse_untrustworthy(loose)
    worse = Identified(**{**vars(found), "residual": 1.05})
    with pytest.raises(IdentificationFailed, match=r"residual is 105 % of the responses' RMS"):
        refuse_untrustworthy(worse)


def test_every_reader_option_and_jittered_stamps(tmp_path, rig, capsys):
    """Semicolons, decimal commas, a German time header, no units (in g: --units g),
    stamps rounded to 0.1 ms with 0.4 ms of jitter: refused without --resample (which it
    names), and with it the same car as from the clean file (within 0.01 %)."""
    car, h, wheel, body = rig
    t = np.arange(h.size) / FS
    stamps = np.round(t + np.random.default_rng(7).uniform(-4e-4, 4e-4, t.size), 4)

    def german(path, columns):
        rows = [
            ";".join(f"{v:.9g}" for v in row).replace(".", ",")
            for row in zip(*columns, strict=True)
        ]
        path.write_text("Zeit [s];" + ";".join(columns_names[path.name]) + "\n"
                        + "\n".join(rows) + "\n")  # fmt: skip
        return path

    columns_names = {"rig.csv": ["accel_unsprung", "accel_sprung"], "road.csv": ["excitation"]}
    measured = german(tmp_path / "rig.csv", [stamps, wheel, body])
    road = german(tmp_path / "road.csv", [stamps, h])
    args = ["identify", str(measured), "-o", str(tmp_path / "car.toml"), "--excitation",
            str(road), "--time-column", "Zeit", "--units", "g", "--delimiter", ";",
            "--decimal", ",", "--json"]  # fmt: skip
    assert main(args) == 2
    assert "--resample HZ puts jittered" in capsys.readouterr().err
    assert main([*args, "--resample", "500"]) == 0
    captured = capsys.readouterr()
    assert "time stamps within 0.4" in captured.err and "uniform 500 Hz clock" in captured.err
    import json

    summary = json.loads(captured.out)
    true = car.normalised()
    for key in summary["fitted"]:
        assert abs(summary["parameters"][key] / true[key] - 1) < 1e-4, key


def test_the_held_out_end_is_predicted_and_a_wrong_model_is_caught(tmp_path, rig, capsys):
    """The model fitted to the first 120 s predicts the last 30 s: in-band error 0.22 %
    and 0.16 % (wheel, body), measured; with the body channel 3x too large the fit is
    poor and the held-out body 48.6 % off (correlation 0.896): said, the model written."""
    car, h, wheel, body = rig
    found = identify({"accel_unsprung": wheel * G, "accel_sprung": body * G}, FS, excitation=h)
    held = found.validation
    assert held["start_s"] == pytest.approx(120.0) and held["duration_s"] == pytest.approx(30.0)
    for got in held["responses"].values():
        assert got["in_band_error_pct"] < 1.0 and got["correlation"] > 0.999
    assert found.validation_problems() == []
    measured, road = _write(tmp_path, (car, h, wheel, 3 * body))
    args = ["--excitation", str(road), "--report", str(tmp_path / "rep"), "--form", "passive"]
    assert main(["identify", str(measured), "-o", str(tmp_path / "c.toml"), *args]) == 0
    captured = capsys.readouterr()
    assert "does not predict its held-out end: accel_sprung: in-band error" in captured.err
    assert "held out (last 30 s): accel_sprung" in captured.out
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "Held-out validation: the last 30 s" in page and "Not predicted: accel_sprung" in page


def test_the_holdout_share_is_checked_and_zero_validates_nothing(rig):
    _, h, wheel, body = rig
    meas = {"accel_unsprung": wheel * G, "accel_sprung": body * G}
    from equiroad.errors import InputError

    with pytest.raises(InputError, match=r"holdout: must be a share from 0 to 0\.5"):
        identify(meas, FS, excitation=h, holdout=0.6)
    short = {k: v[: int(35 * FS)] for k, v in meas.items()}
    with pytest.raises(InputError, match=r"35 s less the held-out 20 % leaves 28 s to fit"):
        identify(short, FS, excitation=h[: int(35 * FS)], holdout=0.2)
    # by default a short record holds out what it can spare: 5 s of 35
    spared = identify(short, FS, excitation=h[: int(35 * FS)]).validation
    assert spared["start_s"] == pytest.approx(30.0) and spared["responses"]
    assert identify(short, FS, holdout=0.0).validation == {}


def test_the_band_is_the_datas_and_can_be_given(tmp_path, rig, capsys):
    """The body sampled at 100 Hz (simulated at 1 kHz, anti-aliased down): from the
    transmissibility alone k2 and c within 0.1 % (a first-order hold's own error had
    put them 2.5 % and 4.9 % off); the band it used is said, and --band sets it."""
    from scipy import signal

    car = CARS["passenger"]
    h = gaussian_road(15.0, 300.0, 1000.0, gd_of_class("C"), 2.0, 3)
    sim = simulate(h, 1000.0, car, excitation_rate=np.gradient(h, 1e-3))
    rng = np.random.default_rng(4)
    down = {k: signal.resample_poly(getattr(sim, k), 1, 10) for k in ("accel_unsprung",
                                                                       "accel_sprung")}  # fmt: skip
    share = {"accel_unsprung": 0.01, "accel_sprung": 0.02}  # of each one's RMS
    measured = {k: v + share[k] * np.std(v) * rng.standard_normal(v.size) for k, v in down.items()}
    found = identify(measured, 100.0)
    true = car.normalised()
    for key in ("k2", "c"):
        assert abs(found.parameters[key] / true[key] - 1) < 1e-3, key
    assert found.bands["transmissibility"] == pytest.approx((0.5, 30.0))
    given = identify(measured, 100.0, band_hz=(0.5, 8.0))
    assert given.bands["transmissibility"] == pytest.approx((0.5, 8.0))
    assert given.validation["responses"]["accel_sprung"]["band_hz"] == pytest.approx([0.5, 8.0])
    from equiroad.errors import InputError

    with pytest.raises(InputError, match=r"band: must be 0 < LO < HI <= 50 Hz"):
        identify(measured, 100.0, band_hz=(8.0, 60.0))
    # noise only in the body above the wheel's coherence: less than an octave is refused
    noise = 3.0 * np.std(down["accel_sprung"]) * rng.standard_normal(h.size // 10)
    fuzzy = dict(measured, accel_sprung=down["accel_sprung"] + noise)
    with pytest.raises(InputError, match=r"accel_sprung: coherent with the wheel"):
        identify(fuzzy, 100.0)


def test_progress_goes_through_the_stages(rig):
    _, h, wheel, body = rig
    calls = []
    identify({"accel_unsprung": wheel * G, "accel_sprung": body * G}, FS, excitation=h,
             progress=lambda done, total: calls.append((done, total)))  # fmt: skip
    assert calls == [(0, 3), (1, 3), (2, 3), (3, 3)]


def test_a_dropout_in_calibration_is_said_and_a_dead_channel_refused(tmp_path, rig, capsys):
    car, h, wheel, body = rig
    dropped = body.copy()
    dropped[20000:20250] = dropped[20000]  # the logger held one value for 0.5 s
    measured, road = _write(tmp_path, (car, h, wheel, dropped))
    assert main(["identify", str(measured), "-o", str(tmp_path / "c.toml"), "--excitation",
                 str(road)]) == 0  # fmt: skip
    err = capsys.readouterr().err
    assert (
        "channel 'accel_sprung': 1 stretch holding one value" in err and "the fit takes it" in err
    )
    measured, road = _write(tmp_path, (car, h, wheel, np.zeros_like(body)))
    assert main(["identify", str(measured), "-o", str(tmp_path / "d.toml"), "--excitation",
                 str(road), "--force"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "nothing to identify accel_sprung from" in err and not (tmp_path / "d.toml").exists()
