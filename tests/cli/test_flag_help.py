"""Issue 32: one definition per option. The method options' flags take their help, unit
and default from the option's definition (:func:`equiroad.options.option`), so ``--help``
cannot drift from what the registry, a job file and the Python API check."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import pytest

from equiroad.cli import common, reconstruct_flags
from equiroad.cli.common import key_help, option_help, shared_option_help
from equiroad.methods.inverse.options import InverseOptions
from equiroad.methods.kalman.options import KalmanOptions
from equiroad.methods.rpc.options import RpcOptions
from equiroad.methods.vrpc.options import VrpcOptions
from equiroad.options import option
from equiroad.workflows.job_settings import BatchSettings

FLAGS = [
    (common.KpOption, VrpcOptions, "kp", "[25]"),
    (common.KiOption, VrpcOptions, "ki", "[0]"),
    (common.KdOption, VrpcOptions, "kd", "[0.194]"),
    (common.DtOption, VrpcOptions, "dt", "[1e-05]"),
    (common.LoopOption, VrpcOptions, "loop", "[explicit]"),
    (reconstruct_flags.Form, InverseOptions, "form", "[causal]"),
    (reconstruct_flags.LowpassForm, InverseOptions, "lowpass_form", "[zero-phase]"),
    (reconstruct_flags.Lowpass, InverseOptions, "lowpass_hz", ", Hz."),
]


@pytest.mark.parametrize(("flag", "options", "name", "shown"), FLAGS)
def test_a_method_flags_help_is_its_options_definition(flag, options, name, shown):
    """The flag's help is built from the definition: its words, its unit, its default."""
    help_text = flag.__metadata__[0].help
    field = {f.name: f for f in dataclasses.fields(options)}[name]
    assert help_text == option_help(options, name, help_text.split(":")[0])
    assert field.metadata["help"] in help_text
    assert help_text.endswith(shown if shown.endswith(".") else shown + ".")


@pytest.mark.parametrize(
    ("flag", "name", "methods"),
    [(reconstruct_flags.Highpass, "highpass_hz", (("vrpc", VrpcOptions), ("kalman", KalmanOptions),
      ("inverse", InverseOptions), ("rpc", RpcOptions))),
     (reconstruct_flags.Noise, "noise", (("kalman", KalmanOptions), ("inverse", InverseOptions),
      ("rpc", RpcOptions)))],
)  # fmt: skip
def test_a_flag_several_methods_take_says_each_ones_definition(flag, name, methods):
    """--highpass and --noise: each method's own words, unit and default, from its
    definition (rpc's --highpass default 0.3 Hz; vrpc's off)."""
    help_text = flag.__metadata__[0].help
    for method, options in methods:
        assert option_help(options, name, method)[len(method) + 2 : -1] in help_text, method
    assert "rpc: low-frequency regularisation, Hz [0.3]." in help_text or name == "noise"


@pytest.mark.parametrize(("flag", "key"), [
    (common.DelimiterOption, "delimiter"), (common.DecimalOption, "decimal"),
    (common.TimeColumnOption, "time_column"), (common.UnitsOption, "units"),
    (common.FormatOption, "input_format"), (common.ResampleOption, "resample_hz"),
    (common.BadSamplesOption, "bad_samples"), (reconstruct_flags.DamageSlope, "damage_slope"),
])  # fmt: skip
def test_a_reading_flags_help_is_its_job_keys_definition(flag, key):
    """The flags every command shares for reading a file say what the job file's key
    says (:class:`BatchSettings`): one definition, its unit and its default."""
    help_text = flag.__metadata__[0].help
    field = {f.name: f for f in dataclasses.fields(BatchSettings)}[key]
    assert help_text == key_help(key)
    assert field.metadata["help"][1:] in help_text
    if field.metadata["unit"] == "Hz":
        assert help_text.endswith(", Hz.")
    if isinstance(field.default, str):
        assert help_text.endswith(f"[{field.default}].")


def test_methods_whose_definitions_read_alike_are_named_together():
    @dataclasses.dataclass(frozen=True)
    class One:
        cut: float | None = option(None, "Hz", "a cut-off; off", above=0.0)

    @dataclasses.dataclass(frozen=True)
    class Other:
        cut: float = option(0.5, "Hz", "a regularisation", above=0.0)

    methods = (("a", One), ("b", Other), ("c", One))
    assert shared_option_help("cut", methods, "Head.", "Tail.") == (
        "Head. a, c: a cut-off; off, Hz. b: a regularisation, Hz [0.5]. Tail."
    )


def test_the_help_follows_the_definition():
    """Another definition, another help: the text is read from the definition, not
    written beside it."""

    @dataclasses.dataclass(frozen=True)
    class Options:
        length: float = option(3.5, "m", "a length", above=0.0)
        mode: str = option("fast", "", "fast or slow", choices=("fast", "slow"))
        ratio: float = option(2.0, "1", "a ratio")
        cut: float | None = option(None, "Hz", "a cut-off; off", above=0.0)

    assert option_help(Options, "length", "x") == "x: a length, m [3.5]."
    assert option_help(Options, "mode", "x") == "x: fast or slow [fast]."
    assert option_help(Options, "ratio", "x") == "x: a ratio [2]."
    assert option_help(Options, "cut", "x") == "x: a cut-off; off, Hz."


def test_the_definitions_the_help_reads_are_light_to_import():
    """Every command's shared flags import them: no numpy, no numba (the estimators'
    modules take 0.7 s to import)."""
    code = (
        "import sys, equiroad.cli.common, equiroad.methods.inverse.options, "
        "equiroad.methods.kalman.options, equiroad.methods.rpc.options, "
        "equiroad.workflows.job_settings; "
        "print(sorted(m for m in ('numpy', 'numba', 'scipy') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
