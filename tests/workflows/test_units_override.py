"""``--units`` over a channel whose file gives another unit says so, once a channel, with
the factor between them (a g channel read as m/s2 is 9.8 times too small, and the
evidence cannot tell: a wrong unit scales the road, not the model's fit)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import equiroad
from equiroad.cli.app import main
from equiroad.errors import InputWarning
from equiroad.io.formats import write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.workflows.reconstruction import reconstruct_recording


def _drive(tmp_path, unit: str):
    fs = 500.0
    t = np.arange(10_000) / fs
    road = 0.004 * np.sin(2 * np.pi * 1.3 * t) * np.sin(np.pi * t / t[-1])
    accel = equiroad.simulate(road, fs).accel_unsprung
    scale = 1.0 / 9.80665 if unit == "g" else 1.0
    return write_recording(
        tmp_path / "drive.rsp",
        Recording([Channel("FL", accel * scale, fs, unit), Channel("FR", accel * scale, fs, unit)]),
    )


def _said(**kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reconstruct_recording(**kwargs)
    return [str(w.message) for w in caught if w.category is InputWarning
            and "--units" in str(w.message)]  # fmt: skip


def test_a_unit_over_another_scale_is_said_per_channel(tmp_path):
    path = _drive(tmp_path, "g")
    said = _said(path=path, all_channels=True, units="m/s2")
    assert said == [
        f"{path}: channel 'FL' read in m/s2 (--units), not in the file's own g: 0.102 times "
        "the acceleration the file gives",
        f"{path}: channel 'FR' read in m/s2 (--units), not in the file's own g: 0.102 times "
        "the acceleration the file gives",
    ]
    # per channel: only the one overridden
    assert len(_said(path=path, all_channels=True, units="FL=m/s2")) == 1


@pytest.mark.parametrize("units", ["g", "G", "FL=g,FR=g0"])
def test_the_same_unit_in_other_spellings_is_not_said(tmp_path, units):
    assert _said(path=_drive(tmp_path, "g"), all_channels=True, units=units) == []


def test_a_file_without_units_is_not_said(tmp_path):
    assert _said(path=_drive(tmp_path, ""), all_channels=True, units="g") == []


def test_the_command_line_says_it_in_one_line(tmp_path, capsys):
    path = _drive(tmp_path, "g")
    code = main(["reconstruct", str(path), "--column", "FL", "--units", "m/s2",
                 "-o", str(tmp_path / "h.csv")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0
    lines = [line for line in err.splitlines() if "--units" in line]
    assert len(lines) == 1 and "not in the file's own g" in lines[0]
