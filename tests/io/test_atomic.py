"""Atomic outputs: a new output replaces no file another run made meanwhile."""

from __future__ import annotations

import pytest

from equiroad.errors import InputError
from equiroad.io.atomic import atomic_path, atomic_write, check_output_path, protecting_inputs


def test_two_runs_writing_one_new_file_the_second_says_so_and_keeps_the_first(tmp_path):
    """A rename replaces silently: both runs exited 0 and one result was lost (3 of 3)."""
    target = tmp_path / "h.csv"
    with protecting_inputs():
        check_output_path(target)  # the first run's early check: the file is new
        with protecting_inputs():  # the second run, in the same moment
            check_output_path(target)
            with atomic_write(target) as handle:
                handle.write("second\n")
        with pytest.raises(InputError, match="appeared while this run worked"):
            with atomic_write(target) as handle:
                handle.write("first\n")
    assert target.read_text() == "second\n"
    assert [p.name for p in tmp_path.iterdir()] == ["h.csv"]  # no temporary left
    with protecting_inputs():  # with overwrite the run replaces it, as asked
        check_output_path(target, overwrite=True)
        with atomic_path(target) as path:
            path.write_text("third\n")
    assert target.read_text() == "third\n"


def _measured(folder):
    import numpy as np

    from equiroad.io.csv import write_csv

    t = np.arange(4000) / 200.0
    return write_csv(folder / "m.csv", {"time": t, "accel_unsprung": np.sin(2 * np.pi * 3 * t)})


def test_an_output_name_over_the_limit_is_one_line_and_one_just_under_it_is_written(
    tmp_path, capsys
):
    """Over 255 bytes: a traceback before. A 250-byte name fits, though its temporary
    file's name (40 bytes longer) would not: the temporary name is cut to fit."""
    from equiroad.cli.app import main

    measured = _measured(tmp_path)
    too_long = tmp_path / ("a" * 300 + ".csv")
    assert main(["reconstruct", str(measured), "-o", str(too_long)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot be an output (File name too long)" in err
    just_fits = tmp_path / ("b" * 246 + ".csv")
    assert main(["reconstruct", str(measured), "-o", str(just_fits)]) == 0
    assert just_fits.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["m.csv", just_fits.name])


def test_a_path_the_file_system_refuses_anywhere_is_one_line_exit_2(tmp_path, capsys):
    """An input name over the limit reached the reader as an OSError."""
    from equiroad.cli.app import main

    assert main(["info", str(tmp_path / ("c" * 300 + ".csv"))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("equiroad: error: ") and err.count("\n") == 1
