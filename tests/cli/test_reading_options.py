"""One reading layer (issue 29): every command that reads a recording takes the same
reader options, from one definition, shown in one help group; and they act."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import load_command, main
from equiroad.cli.common import READING
from equiroad.io.csv import write_csv
from equiroad.io.registry import format_names

ALL = {"--format", "--delimiter", "--decimal", "--time-column", "--units", "--resample",
       "--column"}  # fmt: skip
#: What each command that reads a file takes (a profile's text file: its delimiter and
#: decimal mark; its columns are found by their names).
EXPECTED = {
    "reconstruct": ALL,
    "identify": ALL,
    "survey": ALL,
    "simulate": ALL,
    "compare": ALL,
    "tune": ALL,
    "info": ALL - {"--column"},
    "convert": ALL | {"--rename"},
    "iri": {"--delimiter", "--decimal"},
    "classify": {"--delimiter", "--decimal"},
    "drive": {"--delimiter", "--decimal"},
}
#: Options whose help is the same everywhere (one definition).
SHARED = ("--delimiter", "--decimal", "--time-column", "--resample")


def _options(command):
    return {flag: param for param in command.params for flag in getattr(param, "opts", [])
            if flag.startswith("--")}  # fmt: skip


def test_every_command_that_reads_takes_the_reader_options_in_one_group():
    helps: dict[str, set[str]] = {flag: set() for flag in SHARED}
    for name, expected in EXPECTED.items():
        options = _options(load_command(name))
        missing = expected - set(options)
        assert not missing, f"{name} lacks {sorted(missing)}"
        for flag in expected:
            assert options[flag].rich_help_panel == READING, f"{name} {flag}"
        for flag in SHARED:
            if flag in options:
                helps[flag].add(options[flag].help)
    assert all(len(texts) == 1 for texts in helps.values()), helps


def _help_groups(out: str) -> dict[str, str]:
    """``--help``'s text by group title ("Options", "Reading the file", ...)."""
    import re

    parts = re.split(r"^(\S[^\n]*):\n", out, flags=re.MULTILINE)
    return {title: text for title, text in zip(parts[1::2], parts[2::2], strict=True)}


def test_help_shows_the_group(capsys):
    assert main(["reconstruct", "--help"]) == 0
    groups = _help_groups(capsys.readouterr().out)
    reading = groups[READING]
    for flag in ALL:
        assert f"  {flag} " in reading
        assert all(f"  {flag} " not in text for title, text in groups.items() if title != READING)
    assert "  --model " in groups["Model"] and "  --model " not in reading


def test_reconstructs_help_puts_every_flag_in_its_group_once(capsys):
    """Issue 32: the flags grouped (input, model, method, conditioning, outputs), each
    method's own options once, in its method's group; nothing left ungrouped but --help."""
    from equiroad.cli.common import CONDITIONING, OUTPUTS, VRPC

    assert main(["reconstruct", "--help"]) == 0
    groups = _help_groups(capsys.readouterr().out)
    flags = {title: re.findall(r"^  (-o, --output|-[-\w]+)", text, flags=re.MULTILINE)
             for title, text in groups.items()}  # fmt: skip
    assert flags["Options"] == ["--help"]
    listed = [f for group in flags.values() for f in group]
    assert len(listed) == len(set(listed))  # once each
    assert {"--kp", "--ki", "--kd", "--dt", "--gains", "--loop"} == set(flags[VRPC])
    assert {"--record", "--keep-mean", "--low-band"} == set(flags[CONDITIONING])
    assert {"-o, --output", "--report", "--force", "--json", "--taper"} <= set(flags[OUTPUTS])
    assert "--lowpass" in flags["The inverse's options (--method inverse)"]
    assert "--config" in flags["Method"]


def test_the_format_help_names_every_registered_format():
    (param,) = [p for p in load_command("identify").params if "--format" in p.opts]
    for name in format_names():
        assert name in param.help


def _pair(tmp_path):
    """A training pair on 4 s at 500 Hz: the paper's car over a smooth random road."""
    from equiroad.models.quarter_car import QuarterCar
    from equiroad.models.simulate import simulate

    fs = 500.0
    t = np.arange(2000) / fs
    rng = np.random.default_rng(3)
    road = np.convolve(rng.standard_normal(t.size), np.ones(25) / 25, "same") * 0.01
    accel = simulate(road, fs, QuarterCar.paper()).accel_unsprung
    return t, road, accel


def _german(path, names, columns):
    """A German spreadsheet's CSV: ``sep=;`` first, ``;`` between, ``,`` as the mark."""
    rows = ["sep=;", ";".join(names)]
    rows += [";".join(f"{v:.10g}".replace(".", ",") for v in row)
             for row in zip(*columns, strict=True)]  # fmt: skip
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


def test_tune_reads_a_pair_as_every_command_does(tmp_path, capsys):
    t, road, accel = _pair(tmp_path)
    plain = (write_csv(tmp_path / "e.csv", {"time": t, "excitation": road}),
             write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel}))  # fmt: skip
    german = (
        _german(tmp_path / "e_de.csv", ["Zeit", "excitation"], [t, road]),
        _german(tmp_path / "m_de.csv", ["Zeit", "wheel (g)"], [t, accel / 9.80665]),
    )
    small = ["--analytic", "--kp-range", "10:50:3", "--ki-range", "0:10:2", "--kd-range",
             "0:0.2:2", "--json"]  # fmt: skip
    runs = []
    for k, (exc, meas, extra) in enumerate([
        (*plain, []),
        (*german, ["--delimiter", ";", "--decimal", ",", "--time-column", "Zeit",
                   "--column", "wheel"]),
    ]):  # fmt: skip
        code = main(["tune", "--excitation", str(exc), "--measured", str(meas), "--out",
                     str(tmp_path / f"t{k}"), *small, *extra])  # fmt: skip
        out, err = capsys.readouterr()
        assert code == 0, err
        runs.append(json.loads(out)["best"])
    assert runs[0]["kp"] == runs[1]["kp"] and runs[0]["kd"] == runs[1]["kd"]
    assert_allclose(runs[1]["error"], runs[0]["error"], rtol=1e-6)
    # without a pair there is nothing to read
    assert main(["tune", "--delimiter", ";", "--out", str(tmp_path / "x")]) == 2
    assert "--delimiter: reads a training pair" in capsys.readouterr().err
    # a wrong channel is named
    assert main(["tune", "--excitation", str(plain[0]), "--measured", str(plain[1]),
                 "--column", "nope", "--out", str(tmp_path / "y"), *small]) == 2  # fmt: skip
    assert "no channel 'nope'" in capsys.readouterr().err


def test_simulate_takes_a_channel_and_its_unit(tmp_path, capsys):
    t, road, _ = _pair(tmp_path)
    metres = write_csv(tmp_path / "road.csv", {"time": t, "excitation": road})
    millimetres = write_csv(tmp_path / "logger.csv", {"time": t, "h_left": road * 1e3})
    assert main(["simulate", str(metres), "-o", str(tmp_path / "a.csv")]) == 0
    assert main(["simulate", str(millimetres), "-o", str(tmp_path / "b.csv"), "--column",
                 "h_left", "--units", "mm"]) == 0  # fmt: skip
    capsys.readouterr()
    a = np.loadtxt(tmp_path / "a.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(tmp_path / "b.csv", delimiter=",", skiprows=1)
    assert_allclose(b, a, rtol=1e-9, atol=1e-12)
    # the unit is checked: a speed is no road
    assert main(["simulate", str(millimetres), "-o", str(tmp_path / "c.csv"), "--column",
                 "h_left", "--units", "m/s"]) == 2  # fmt: skip
    assert "h_left" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["iri", "classify"])
def test_a_profile_from_a_german_spreadsheet(tmp_path, capsys, command):
    x = np.arange(4000) * 0.05
    y = 0.004 * np.sin(2 * np.pi * x / 7.0) + 0.001 * np.sin(2 * np.pi * x / 1.3)
    plain = write_csv(tmp_path / "p.csv", {"distance": x, "elevation": y})
    german = _german(tmp_path / "p_de.csv", ["distance", "elevation [mm]"], [x, y * 1e3])
    assert main([command, str(plain), "--json"]) == 0
    expected = json.loads(capsys.readouterr().out)
    # the sep= line gives the delimiter; the decimal mark is said
    assert main([command, str(german), "--decimal", ",", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    key = "iri" if command == "iri" else "gd_n0"
    assert_allclose(got[key], expected[key], rtol=1e-6)
    # without the mark, the commas split the numbers: refused, naming the file
    assert main([command, str(german), "--json"]) == 2
    assert str(german) in capsys.readouterr().err


def test_a_profile_takes_no_time_column(tmp_path, capsys):
    from equiroad.workflows.roads import iri_file

    x = np.arange(400) * 0.05
    path = write_csv(tmp_path / "p.csv", {"distance": x, "elevation": 0.001 * np.sin(x)})
    with pytest.raises(Exception, match="a profile file takes --delimiter and --decimal, "
                                        "not --time-column"):  # fmt: skip
        iri_file(path, read_options={"time_column": "x"})
