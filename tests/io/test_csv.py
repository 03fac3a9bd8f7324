import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.io.csv import read_csv, uniform_sample_rate, write_csv


def _write(path, text):
    path.write_text(text)
    return path


def _series(n=20, fs=100.0):
    t = np.arange(n) / fs
    return "time,excitation\n" + "".join(f"{ti},{0.001 * i}\n" for i, ti in enumerate(t))


def test_roundtrip(tmp_path):
    cols = {"time": np.arange(50) / 200.0, "x": np.random.default_rng(0).standard_normal(50)}
    out = write_csv(tmp_path / "a.csv", cols)
    table = read_csv(out)
    assert list(table.columns) == ["time", "x"]
    assert_allclose(table.column("x"), cols["x"], rtol=1e-11)
    assert table.sample_rate() == pytest.approx(200.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty file or missing header"),
        ("time,excitation\n", "no data rows"),
        ("0,1\n0.01,2\n", "header row looks numeric"),
        ("time,time\n0,1\n", "duplicate column 'time'"),
        (
            _series().replace("0.05,0.005", "0.05,abc"),
            "line 7, column 'excitation': non-numeric value 'abc'",
        ),
        (_series().replace("0.05,0.005", "0.05,"), "line 7, column 'excitation': empty cell"),
        (_series().replace("0.05,0.005", "0.05,0.005,9"), "line 7 has 3 values"),
        (_series().replace("0.05,0.005", "0.05,nan"), "line 7, column 'excitation': value nan"),
        (_series().replace("0.05,0.005", "0.05,inf"), "line 7, column 'excitation': value inf"),
        (_series(5), "5 rows, at least 8"),
    ],
)
def test_bad_files(tmp_path, text, message):
    path = _write(tmp_path / "bad.csv", text)
    with pytest.raises(InputError, match=message) as info:
        read_csv(path)
    assert str(path) in str(info.value)


def test_missing_file_and_column(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_csv(tmp_path / "nope.csv")
    table = read_csv(_write(tmp_path / "ok.csv", _series()))
    with pytest.raises(
        InputError, match=r"missing column 'accel_unsprung' \(columns: time, excitation\)"
    ):
        table.column("accel_unsprung")


def test_time_checks():
    t = np.arange(20) / 100.0
    assert uniform_sample_rate(t) == pytest.approx(100.0)
    back = t.copy()
    back[5] = back[3]
    with pytest.raises(InputError, match="not increasing at line 7"):
        uniform_sample_rate(back)
    jitter = t.copy()
    jitter[10] += 0.004
    with pytest.raises(InputError, match="not uniformly sampled at line 12"):
        uniform_sample_rate(jitter)
    # any positive rate reads: the band's floor is the reconstruction's
    assert uniform_sample_rate(np.arange(20) / 10.0) == pytest.approx(10.0)


def test_write_refuses_existing_input_and_missing_folder(tmp_path):
    cols = {"time": np.arange(10) / 100.0}
    target = write_csv(tmp_path / "a.csv", cols)
    before = target.read_bytes()
    with pytest.raises(InputError, match="output file exists"):
        write_csv(target, {"time": np.zeros(10)})
    with pytest.raises(InputError, match="refusing to overwrite the input"):
        write_csv(target, cols, overwrite=True, inputs=(target,))
    with pytest.raises(InputError, match=r"output folder .* does not exist"):
        write_csv(tmp_path / "missing" / "b.csv", cols)
    assert target.read_bytes() == before
    write_csv(target, {"time": np.ones(10)}, overwrite=True)
    assert target.read_bytes() != before


def test_failed_write_leaves_nothing_behind(tmp_path):
    with pytest.raises(ValueError):
        write_csv(tmp_path / "c.csv", {"a": np.zeros(3), "b": np.zeros(4)})
    assert os.listdir(tmp_path) == []


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=2,
                max_size=400))  # fmt: skip
def test_written_rows_are_numpys_savetxt_bytes(values):
    """The fast writer's bytes are np.savetxt's with the same formats, for any double
    (NaN, inf, -0, subnormals, huge exponents)."""
    import io
    import tempfile

    from equiroad.io.csv import write_csv

    n = len(values)
    data = {"time": np.arange(n) / 1000.0, "x": np.asarray(values)}
    reference = io.StringIO()
    np.savetxt(reference, np.column_stack([data["time"], data["x"]]), delimiter=",",
               fmt=["%.12g", "%.12g"])  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        path = write_csv(Path(folder) / "t.csv", data)
        assert path.read_text() == "time,x\n" + reference.getvalue()
