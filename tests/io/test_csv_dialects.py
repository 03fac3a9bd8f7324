"""CSV as people export it: semicolons and decimal commas, tabs, quoted numbers, units in
the header or in a unit row, time columns of any spelling; written back readable."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.errors import InputError
from equiroad.io.csv import read_csv, read_recording
from equiroad.io.recording import Channel, Recording

FS = 1000.0
T = np.arange(200) / FS
WHEEL = np.sin(2 * np.pi * 7 * T)  # in g below


def _write(path, text):
    path.write_text(text, encoding="utf-8")
    return path


def _rows(delimiter, decimal, values, quote=False):
    lines = []
    for row in values:
        cells = [f"{v:.9g}".replace(".", decimal) for v in row]
        lines.append(delimiter.join(f'"{c}"' if quote else c for c in cells))
    return "\n".join(lines) + "\n"


def test_semicolons_decimal_commas_and_units_in_the_header(tmp_path):
    """An Excel export in a German locale: FL (g) is read as g, so in m/s² it is 9.81
    times the file's numbers (it used to be taken as m/s² without a word)."""
    text = "Time [s];FL (g);Travel [mm]\n" + _rows(";", ",", zip(T, WHEEL, 3 * WHEEL, strict=True))
    path = _write(tmp_path / "excel.csv", text)
    table = read_csv(path)
    assert list(table.columns) == ["time", "FL", "Travel"]
    assert table.units == {"FL": "g", "Travel": "mm"}
    assert_allclose(table.columns["time"], T, atol=1e-12)
    recording = read_recording(path)
    assert [c.unit for c in recording.channels] == ["g", "mm"]
    from equiroad.io.units import acceleration_to_si

    si = acceleration_to_si(recording.channel("FL").values, "g", "x")
    assert_allclose(si, WHEEL * STANDARD_GRAVITY_M_S2, rtol=1e-8)


def test_tabs_a_unit_row_and_milliseconds(tmp_path):
    text = "time\taccel_unsprung\tbody\nms\tmg\tm/s^2\n" + _rows(
        "\t", ".", zip(1e3 * T, 1e3 * WHEEL, WHEEL, strict=True))  # fmt: skip
    table = read_csv(_write(tmp_path / "logger.txt", text))
    assert_allclose(table.columns["time"], T, atol=1e-12)
    assert table.units == {"accel_unsprung": "mg", "body": "m/s^2"}


def test_quoted_numbers_read(tmp_path):
    """RFC 4180: every cell quoted, numbers too."""
    text = '"time","accel_unsprung"\n' + _rows(",", ".", zip(T, WHEEL, strict=True), quote=True)
    table = read_csv(_write(tmp_path / "quoted.csv", text))
    assert_allclose(table.columns["accel_unsprung"], WHEEL, atol=1e-9)


@pytest.mark.parametrize("header", ["Time", "TIME", "time [s]", "Time (s)"])
def test_the_time_column_in_any_spelling(tmp_path, header):
    text = f"{header},x\n" + _rows(",", ".", zip(T, WHEEL, strict=True))
    assert "time" in read_csv(_write(tmp_path / "t.csv", text)).columns


def test_a_named_time_column_and_its_errors(tmp_path):
    text = "Zeit;a\n" + _rows(";", ",", zip(T, WHEEL, strict=True))
    path = _write(tmp_path / "zeit.csv", text)
    assert_allclose(read_csv(path, time_column="Zeit").columns["time"], T, atol=1e-12)
    with pytest.raises(InputError, match=r"time-column: .*no column 'Uhr'"):
        read_csv(path, time_column="Uhr")
    bad = _write(tmp_path / "h.csv", "time [h],a\n" + _rows(",", ".", zip(T, WHEEL, strict=True)))
    with pytest.raises(InputError, match="unit 'h' is not a time unit"):
        read_csv(bad)


def test_a_delimiter_that_does_not_fit_is_named(tmp_path):
    path = _write(tmp_path / "bad.csv", "time;a\n0;1\n0,001;2,5;7\n")
    with pytest.raises(InputError, match=r"no delimiter .* give --delimiter"):
        read_csv(path)
    with pytest.raises(InputError, match="delimiter: must be one of"):
        read_csv(path, delimiter="|")


def test_what_we_write_reads_back(tmp_path):
    """Units as header decorations; a comma in a name is quoted; an epoch time keeps its
    milliseconds (twelve digits rounded every row to the same second)."""
    epoch = 1.7e9 + np.arange(300) * 1e-3
    recording = Recording(
        [
            Channel("Fz, FL", np.arange(300.0), FS, "N", float(epoch[0])),
            Channel("FL", WHEEL[:1].repeat(300), FS, "g", float(epoch[0])),
        ]
    )
    from equiroad.io.csv import write_recording

    path = write_recording(tmp_path / "out.csv", recording)
    back = read_recording(path)
    assert back.names() == ["Fz, FL", "FL"] and [c.unit for c in back.channels] == ["N", "g"]
    assert_allclose(back.channels[0].time, epoch, rtol=0, atol=1e-6)
    with pytest.raises(InputError, match="a channel named 'Time' would be read as the time"):
        write_recording(tmp_path / "t.csv", Recording([Channel("Time", np.ones(300), FS)]))
    with pytest.raises(InputError, match="two channels named 'a'"):
        write_recording(
            tmp_path / "d.csv",
            Recording([Channel("a", np.ones(300), FS), Channel("a", np.ones(300), FS)]),
        )


def test_the_command_line_reads_a_logger_export(tmp_path, capsys):
    """The only channel needs no --column; its g is converted (measured: within 0.04 % of
    the road, the file's 9 digits); a wrong --delimiter is a one-line error."""
    import equiroad

    t = np.arange(3000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t / 0.5, 0, 1)  # from rest
    accel = equiroad.simulate(h, FS).accel_unsprung / STANDARD_GRAVITY_M_S2
    text = "Time [s];Rad VL [g]\n" + _rows(";", ",", zip(t, accel, strict=True))
    source = _write(tmp_path / "vl.csv", text)
    out = tmp_path / "h.csv"
    assert main(["reconstruct", str(source), "-o", str(out), "--record", "from-rest",
                 "--json"]) == 0  # fmt: skip
    summary = json.loads(capsys.readouterr().out)
    assert summary["channels"][0]["channel"] == "Rad VL"
    excitation = read_csv(out).columns["excitation"]
    assert np.max(np.abs(excitation - h)) < 0.001 * 0.003
    assert main(["info", str(source), "--delimiter", ";", "--decimal", ","]) == 0
    capsys.readouterr()
    assert main(["info", str(source), "--delimiter", "tab"]) == 2
    err = capsys.readouterr().err
    assert "non-numeric value" in err and len(err.strip().splitlines()) == 1


def test_the_convert_of_an_ncode_file_keeps_names_and_units(tmp_path, capsys):
    """The issue's nCode-style RPC III file (no DATA_TYPE, vendor keys, N, m/s², mm) to
    CSV: every channel with its name and unit, read back as they were."""
    from tests.io.test_rpc3_field import _ncode

    path, names, units, values, scales = _ncode(tmp_path)
    out = tmp_path / "ncode.csv"
    assert main(["convert", str(path), str(out)]) == 0
    back = read_recording(out)
    assert back.names() == names and [c.unit for c in back.channels] == units
    for channel, expected, scale in zip(back.channels, values, scales, strict=True):
        assert_allclose(channel.values[: expected.size], expected, atol=scale)


def test_profiles_with_units_and_the_implausible_iri(tmp_path, capsys):
    """elevation [mm] is read as mm; an unknown unit is an error; a profile in mm under
    a bare `elevation` reads 1000x rough, and the IRI says so (it gave 8730 m/km with
    exit 0, not a word)."""
    x = np.arange(0.0, 200.0, 0.05)
    z_mm = 10.0 * np.sin(2 * np.pi * 0.2 * x)
    rows = "".join(f"{a:.6g},{b:.6g}\n" for a, b in zip(x, z_mm, strict=True))
    decorated = _write(tmp_path / "mm.csv", "Distance [m],Elevation [mm]\n" + rows)
    bare = _write(tmp_path / "bare.csv", "distance,elevation\n" + rows)
    inches = _write(tmp_path / "in.csv", "distance,elevation [in]\n" + rows)
    assert main(["iri", str(decorated), "--json"]) == 0
    right = json.loads(capsys.readouterr().out)["iri"]
    assert main(["iri", str(bare), "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["iri"] == pytest.approx(1000 * right, rel=1e-6)
    assert "is no road's" in captured.err and "elevation in mm" in captured.err
    assert main(["iri", str(inches)]) == 2
    assert "unit 'in' is not a length (m, mm)" in capsys.readouterr().err
