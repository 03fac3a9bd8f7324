"""One definition per option: the check itself, and the same words for a bad value from
the Python API, a batch config file and the command line, for every option of every
registered estimator (the cases are made from the definitions, so a new option is
covered when it is declared)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pytest

import equiroad
from equiroad.errors import InputError
from equiroad.methods.registry import estimator, estimators
from equiroad.options import check_value, describe_option, option


@dataclass(frozen=True)
class Toy:
    count: int = option(3, "", "a count", minimum=1, maximum=10)
    rate_hz: float | None = option(None, "Hz", "a rate", above=0.0)
    mode: str = option("fast", "", "a mode", choices=("fast", "slow"))
    flag: bool = option(False, "", "a switch")


FIELDS = {f.name: f for f in dataclasses.fields(Toy)}


@pytest.mark.parametrize(
    ("name", "value", "expected"),
    [
        ("count", 4, 4),
        ("count", 4.0, 4),  # a whole float from a config file is a whole number
        ("rate_hz", 2, 2),
        ("rate_hz", None, None),
        ("mode", " SLOW ", "slow"),
        ("flag", True, True),
    ],
)
def test_a_good_value_passes_normalised(name, value, expected):
    out = check_value(FIELDS[name], value)
    assert out == expected and type(out) is type(expected)


@pytest.mark.parametrize(
    ("name", "value", "says"),
    [
        ("count", 0, "at least 1"),
        ("count", 11, "at most 10"),
        ("count", 2.5, "a whole number"),
        ("count", True, "a whole number"),  # bool is not a number here
        ("count", "3", "a whole number"),
        ("count", None, "got None"),
        ("count", math.inf, "finite"),  # a whole number's test must not overflow
        ("count", math.nan, "finite"),
        ("rate_hz", 0.0, "above 0"),
        ("rate_hz", math.nan, "finite"),
        ("rate_hz", math.inf, "finite"),
        ("mode", "medium", "fast or slow"),
        ("mode", 5, "fast or slow"),
        ("flag", "yes", "true or false"),
        ("flag", 1, "true or false"),
    ],
)
def test_a_bad_value_is_one_message_naming_the_option(name, value, says):
    with pytest.raises(InputError, match=says) as caught:
        check_value(FIELDS[name], value)
    assert caught.value.parameter == name
    assert str(caught.value).startswith(f"{name}: must be ")


def test_annotations_as_objects_are_read_as_their_text():
    """A plug-in's options without postponed annotations: real types, not strings."""
    plain = dataclasses.make_dataclass(
        "Plain",
        [("rate_hz", float | None, option(None, "Hz", "a rate", above=0.0)),
         ("count", int, option(3, "", "a count", minimum=1))],
        frozen=True,
    )  # fmt: skip
    fields = {f.name: f for f in dataclasses.fields(plain)}
    assert check_value(fields["rate_hz"], None) is None
    assert check_value(fields["count"], 4.0) == 4
    with pytest.raises(InputError, match="rate_hz: must be a number above 0, got 0"):
        check_value(fields["rate_hz"], 0)


def test_describe_says_what_an_option_accepts():
    described = describe_option(FIELDS["count"])
    assert described["accepts"] == "a whole number at least 1 and at most 10"
    assert describe_option(FIELDS["mode"])["choices"] == ["fast", "slow"]


def _bad_values(field):
    """Values the definition refuses: out of range, not finite, not a choice, wrong type."""
    meta, kinds = field.metadata, str(field.type)
    out = []
    if meta.get("choices"):
        out.append("nonsense")
    if "float" in kinds or "int" in kinds:
        if meta.get("above") is not None:
            out.append(meta["above"])
        if meta.get("minimum") is not None:
            out.append(meta["minimum"] - 1)
        if meta.get("maximum") is not None:
            out.append(2 * meta["maximum"] + 1)
        if "float" in kinds:
            out.append(math.inf)
        if "str" not in kinds:
            out.append("text")
    elif "str" in kinds and not meta.get("choices"):
        out.append(5)
    return out


CASES = [
    (spec.name, f.name, value)
    for spec in estimators()
    for f in dataclasses.fields(spec.options)
    for value in _bad_values(f)
]


def test_every_estimator_option_has_a_case_or_takes_anything():
    covered = {(m, name) for m, name, _ in CASES}
    for spec in estimators():
        for f in dataclasses.fields(spec.options):
            if (spec.name, f.name) not in covered:
                assert f.name in ("kp", "ki", "kd", "noise"), (spec.name, f.name)  # any number


def _toml(value):
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return repr(value)


@pytest.mark.parametrize(
    ("method", "name", "value"), CASES, ids=[f"{m}-{n}-{v!r}" for m, n, v in CASES]
)
def test_one_definition_one_message_from_api_config_and_flag(tmp_path, capsys, method, name, value):
    from equiroad.batch.config import load_config
    from equiroad.cli.app import main
    from equiroad.cli.errors import FLAGS

    with pytest.raises(InputError) as api:
        estimator(method).make_options({name: value})
    detail = api.value.detail
    assert api.value.parameter == name and detail.startswith("must be ")

    # the top-level API checks before it runs anything
    accel = np.zeros(2000)
    with pytest.raises(InputError, match=detail.replace("(", r"\(").replace(")", r"\)")[:40]):
        equiroad.reconstruct(accel, 1000.0, method=method, **{name: value})

    config = tmp_path / "c.toml"
    config.write_text(f'[reconstruct]\nmethod = "{method}"\n{name} = {_toml(value)}\n')
    with pytest.raises(InputError) as batch:
        load_config(config)
    assert f"[reconstruct]: {name}: {detail}" in str(batch.value)

    flag = FLAGS.get(name)
    if flag is None or (isinstance(value, str) and value == "text"):
        return  # Python and config only; a flag's type is the command line's own check
    from equiroad.io.csv import write_csv

    t = np.arange(2000) / 1000.0
    source = write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": np.sin(t)})
    argv = ["reconstruct", str(source), "-o", str(tmp_path / "h.csv"), "--method", method]
    code = main([*argv, flag, str(value)])
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("equiroad: error: ")]
    assert code == 2 and len(errors) == 1, err
    field = {f.name: f for f in dataclasses.fields(estimator(method).options)}[name]
    if field.metadata.get("accepts"):  # text its owner parses: the flag passes text
        assert errors[0].startswith(f"equiroad: error: {flag}: "), err
    else:
        assert errors[0] == f"equiroad: error: {flag}: {detail}", err
    assert not (tmp_path / "h.csv").exists()
