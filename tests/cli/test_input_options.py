"""Every path option of every command is declared an input or an output, so that the
command line protects each input from each output (the contract's catalogue tries the
cases: a speed file, an excitation, through links)."""

from __future__ import annotations

import click

from equiroad.cli.app import COMMANDS, INPUT_PARAMETERS, OUTPUT_PARAMETERS, load_command


def _leaves(command):
    if isinstance(command, click.Group):
        for sub in command.commands.values():
            yield from _leaves(sub)
    else:
        yield command


def test_every_path_option_is_an_input_or_an_output():
    assert not INPUT_PARAMETERS & OUTPUT_PARAMETERS
    unclassified = []
    for name in COMMANDS:
        for command in _leaves(load_command(name)):
            for param in command.params:
                if isinstance(param.type, click.Path) and not (
                    param.name in INPUT_PARAMETERS or param.name in OUTPUT_PARAMETERS
                ):
                    unclassified.append(f"{name} {param.name}")
    assert unclassified == []


def test_input_options_are_registered_before_the_command_runs(tmp_path, capsys):
    """`convert a.csv b.csv` with b a link to a: refused as the input, whatever the
    command's own checks."""
    import numpy as np

    from equiroad.cli.app import main
    from equiroad.io.csv import write_csv

    t = np.arange(1000) / 1000.0
    source = write_csv(tmp_path / "a.csv", {"time": t, "accel_unsprung": np.sin(t)})
    (tmp_path / "b.csv").symlink_to(source)
    before = source.read_bytes()
    assert main(["convert", str(source), str(tmp_path / "b.csv"), "--force"]) == 2
    assert "refusing to overwrite the input file" in capsys.readouterr().err
    assert source.read_bytes() == before
