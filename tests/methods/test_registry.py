"""The estimator registry: one module and one registration make an estimator usable
through :func:`equiroad.reconstruct`, ``reconstruct_recording`` and the CLI."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
from equiroad.analysis.integration import double_integrate
from equiroad.errors import InputError
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.registry import (
    BUILTIN_MODULES,
    BUILTIN_SUMMARIES,
    Estimator,
    UnknownOption,
    estimator,
    estimator_names,
    estimators,
    option,
    register_estimator,
    unregister_estimator,
)
from equiroad.methods.result import Reconstruction


@dataclasses.dataclass(frozen=True)
class ToyOptions:
    """The toy's one option."""

    scale: float = option(1.0, "1", "factor on the twice-integrated acceleration")


def _toy(accel, fs, model, options: ToyOptions, progress) -> Reconstruction:
    z, _ = double_integrate(np.asarray(accel, float), fs)
    n = z.size
    return Reconstruction(
        np.arange(n) / fs, options.scale * z, np.asarray(accel, float), np.asarray(accel, float),
        z, "toy", {"scale": options.scale},
    )  # fmt: skip


TOY = Estimator("toy", "double integration, scaled", ToyOptions, _toy)


@pytest.fixture
def toy():
    register_estimator(TOY)
    yield TOY
    unregister_estimator("toy")


def test_builtins_are_registered_in_order():
    assert estimator_names()[:4] == ("vrpc", "inverse", "rpc", "kalman")
    assert len(BUILTIN_MODULES) == 4


def test_a_registered_estimator_runs_through_reconstruct(toy):
    fs = 500.0
    accel = np.sin(2 * np.pi * 3 * np.arange(1000) / fs)
    rec = equiroad.reconstruct(
        accel, fs, method="toy", scale=2.0, conditioning=Conditioning.as_measured()
    )
    assert_allclose(rec.excitation, 2.0 * double_integrate(accel, fs)[0], rtol=1e-12)
    assert rec.method == "toy" and "toy" in estimator_names()


def test_a_registered_estimator_runs_through_the_cli(toy, tmp_path, capsys):
    from equiroad.cli.app import main
    from equiroad.io.csv import read_csv, write_csv

    fs = 500.0
    t = np.arange(1000) / fs
    src = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": np.sin(2 * np.pi * 3 * t)})
    out = tmp_path / "h.csv"
    args = ["reconstruct", str(src), "-o", str(out), "--method", "toy", "--json"]
    assert main([*args, "--record", "from-rest", "--keep-mean", "--allow-implausible"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "toy"
    expected = double_integrate(np.sin(2 * np.pi * 3 * t), fs)[0]
    assert_allclose(read_csv(out).column("excitation"), expected, rtol=1e-9, atol=1e-15)
    # a vrpc flag does not apply to the toy: an error naming the flag and the method
    code = main(["reconstruct", str(src), "-o", str(tmp_path / "x.csv"), "--method", "toy",
                 "--kp", "3"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "--kp: does not apply to method 'toy'" in err


def test_unknown_option_is_an_error_naming_the_valid_ones():
    fs = 500.0
    accel = np.zeros(1000)
    with pytest.raises(UnknownOption, match="method 'inverse' takes no option 'kp'; its options: "
                       "form, lowpass_hz, lowpass_form, highpass_hz, pad_s"):  # fmt: skip
        equiroad.reconstruct(accel, fs, method="inverse", kp=30.0)
    with pytest.raises(InputError, match="takes no option 'noise'"):
        equiroad.reconstruct(accel, fs, method="vrpc", noise="3%")


def test_options_carry_defaults_units_and_help():
    spec = estimator("vrpc")
    assert spec.defaults() == {
        "kp": 25.0, "ki": 0.0, "kd": 0.194, "dt": 1e-5, "loop": "explicit", "highpass_hz": None,
    }  # fmt: skip
    described = {o["name"]: o for o in spec.describe()["options"]}
    assert described["kd"]["unit"] == "s" and described["highpass_hz"]["unit"] == "Hz"
    for e in equiroad.describe_estimators():
        assert e["summary"] and all(o["help"] for o in e["options"]), e["name"]


def test_option_values_are_checked_when_made():
    with pytest.raises(InputError, match="loop: must be explicit or implicit, got 'sideways'"):
        estimator("vrpc").make_options({"loop": "sideways"})
    assert estimator("vrpc").make_options({"loop": "Implicit"}).loop == "implicit"
    with pytest.raises(InputError, match="noise: expected an RMS"):
        estimator("kalman").make_options({"noise": "lots"})


def test_register_refuses_duplicates_and_options_without_defaults(toy):
    with pytest.raises(InputError, match="already registered"):
        register_estimator(TOY)

    @dataclasses.dataclass(frozen=True)
    class NoDefault:
        """An option without a default."""

        scale: float

    with pytest.raises(InputError, match="every option needs a default"):
        register_estimator(Estimator("nodefault", "x", NoDefault, _toy))


def test_model_check_names_usable_methods():
    from equiroad.models.nonlinear import NonlinearQuarterCar

    car = NonlinearQuarterCar(equiroad.QuarterCar.paper(), tyre_lift_off=True)
    with pytest.raises(InputError, match="needs a linear model; for this model use: vrpc, rpc"):
        equiroad.reconstruct(np.zeros(1000), 500.0, car, method="kalman")


def test_the_summaries_known_without_importing_are_the_modules():
    builtin = [e for e in estimators() if e.name in BUILTIN_SUMMARIES]
    assert [e.name for e in builtin] == list(BUILTIN_SUMMARIES)
    assert {e.name: e.summary for e in builtin} == BUILTIN_SUMMARIES


def test_a_commands_help_imports_no_estimator():
    """Loading ``reconstruct`` (its --method help) imports no estimator module (each
    brings its kernels and scipy.signal: 2 s of every start): of the estimator families
    only their packages' lazy tables and the options its flags' help is read from
    (``vrpc.options``, ``inverse.options``), and neither numba nor scipy.signal."""
    import subprocess
    import sys

    probe = (
        "import sys; from equiroad.cli.app import load_command; load_command('reconstruct');"
        " families = ('vrpc', 'rpc', 'kalman', 'inverse');"
        " print(sorted(m for m in sys.modules if (m.startswith('equiroad.methods.')"
        " and len(m.split('.')) > 3 and m.split('.')[2] in families"
        " and m.split('.')[3] != 'options') or m in ('numba', 'scipy.signal')))"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", done.stdout
