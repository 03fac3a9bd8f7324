"""Any measured response as the target: the body acceleration, the suspension travel, the
tyre force, or several at once (kalman), through equiroad.reconstruct and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

import equiroad
from equiroad.analysis.excitations import fade_ends
from equiroad.analysis.metrics import band_rms
from equiroad.errors import InputError
from equiroad.road.iso8608 import gd_of_class, road_excitation

FS = 1000.0


@pytest.fixture(scope="module")
def drive():
    """40 s of class C at 20 m/s on Table 1, from rest, 1 % noise on every response."""
    t, h = road_excitation(20.0, 40.0, FS, gd_of_class("C"), seed=5)
    h = fade_ends(t, h)
    clean = equiroad.simulate(h, FS, excitation_rate=np.gradient(h, 1 / FS))
    rng = np.random.default_rng(2)
    measured = {}
    for name in ("accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force"):
        y = getattr(clean, name)
        measured[name] = y + 0.01 * np.std(y) * rng.standard_normal(y.size)
    return t, h, measured


def _in_band_pct(rec, h):
    return 100 * float(band_rms(rec.excitation - h, FS, settle_s=1.0) / band_rms(h, FS, settle_s=1))


@pytest.mark.parametrize(
    ("target", "bound_pct"),
    [("accel_sprung", 0.5), ("suspension_deflection", 1.5), ("tyre_force", 0.5)],
)
def test_each_response_alone(drive, target, bound_pct):
    """Taken as mid-drive (the default). Measured in band: body 0.22 %, travel 0.84 %,
    tyre force 0.21 % (the wheel acceleration 1.3 %). The travel read 2.6 % where scipy's
    Riccati solver refused some noise levels of the likelihood search (methods.kalman.riccati)."""
    _, h, measured = drive
    rec = equiroad.reconstruct(measured[target], FS, target=target)
    assert rec.method == "kalman" and rec.target == target
    assert rec.parameters["level"] == "prior"
    assert _in_band_pct(rec, h) < bound_pct
    assert rec.accel_measured.shape == h.shape


def test_a_mapping_of_several(drive):
    _, h, measured = drive
    names = ("accel_unsprung", "accel_sprung")
    rec = equiroad.reconstruct(measured, FS, target=names, noise={n: "1%" for n in names})
    assert rec.parameters["targets"] == list(names)
    assert rec.conditioning["targets"] == list(names)
    assert _in_band_pct(rec, h) < 0.5


@pytest.mark.parametrize(
    ("target", "bound_pct"),
    [(("accel_sprung",), 1.5), (("suspension_deflection",), 7.0), (("tyre_force",), 1.5),
     (("accel_unsprung", "accel_sprung"), 1.5)],
)  # fmt: skip
def test_the_inverse_of_any_target(drive, target, bound_pct):
    """The spectral form with the target's frequency response, channels weighted by their
    noise. Measured in band (mid-drive, its own 0.3 Hz weight): body 1.08 %, travel
    5.3 %, tyre force 1.12 %, wheel and body 1.08 % (kalman 0.22 / 0.81 / 0.21 / 0.17 %)."""
    _, h, measured = drive
    rec = equiroad.reconstruct(measured, FS, method="inverse", target=target)
    assert rec.parameters["form"] == "spectral" and rec.parameters["targets"] == list(target)
    assert _in_band_pct(rec, h) < bound_pct


def test_targets_are_checked():
    accel = np.zeros(1000)
    both = ("accel_unsprung", "accel_sprung")
    with pytest.raises(InputError, match="'vrpc' takes one target; for several use: "
                       "inverse, rpc, kalman"):  # fmt: skip
        equiroad.reconstruct(np.zeros((1000, 2)), FS, method="vrpc", target=both)
    with pytest.raises(InputError, match="noise: weighs several targets"):
        equiroad.reconstruct(accel, FS, method="inverse", noise="1%")
    with pytest.raises(InputError, match="unknown response 'body'"):
        equiroad.reconstruct(accel, FS, target="body")
    with pytest.raises(InputError, match="one column per target"):
        equiroad.reconstruct(accel, FS, target=("accel_unsprung", "accel_sprung"))
    with pytest.raises(InputError, match="no measured channel for target 'tyre_force'"):
        equiroad.reconstruct({"accel_sprung": accel}, FS, target=("accel_sprung", "tyre_force"))
    with pytest.raises(InputError, match="needs the wheel acceleration"):
        equiroad.reconstruct(accel, FS, method="kalman", target="accel_sprung", level="measured")


def test_the_cli_targets(tmp_path, capsys, drive):
    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    t, _, measured = drive
    src = write_csv(tmp_path / "m.csv", {"time": t, "wheel_z": measured["accel_unsprung"],
                                         "accel_sprung": measured["accel_sprung"]})  # fmt: skip
    out = tmp_path / "h.csv"
    args = ["reconstruct", str(src), "-o", str(out), "--target", "accel_unsprung", "--target",
            "accel_sprung", "--column", "accel_unsprung=wheel_z", "--noise",
            "accel_unsprung=1%,accel_sprung=1%", "--json"]  # fmt: skip
    assert main(args) == 0
    channel = json.loads(capsys.readouterr().out)["channels"][0]
    assert channel["channel"] == "wheel_z+accel_sprung" and channel["method"] == "kalman"
    assert channel["targets"] == ["accel_unsprung", "accel_sprung"]
    assert out.exists()
    bad = ["reconstruct", str(src), "-o", str(tmp_path / "x.csv"), "--column", "accel_sprung=x"]
    assert main(bad) == 2 and "needs --target" in capsys.readouterr().err
    unknown = ["reconstruct", str(src), "-o", str(tmp_path / "y.csv"), "--target", "wheel"]
    assert main(unknown) == 2 and "--target: unknown 'wheel'" in capsys.readouterr().err
