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
