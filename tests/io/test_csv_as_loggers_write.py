"""CSV files as loggers and other tools write them (issue 29): a clock's rounded stamps,
Excel's ``sep=`` line, a last line cut mid-write, one name with two units, low rates."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.cli.app import main
from equiroad.errors import InputError, InputWarning
from equiroad.io.csv import read_csv, read_recording


def test_a_clocks_rounded_stamps_read_at_its_rate_with_a_line(tmp_path):
    """Uniform samples at 104.7 Hz stamped to the millisecond (steps of 9 and 10 ms),
    the time column named time_offset: read at the clock's rate, said, no --resample."""
    true_t = 0.25 + np.arange(3000) / 104.7
    x = np.sin(2 * np.pi * 2.0 * true_t)
    path = tmp_path / "logger.csv"
    lines = [f"{t:.3f},{v:.6f}\n" for t, v in zip(true_t, x, strict=True)]
    path.write_text("time_offset,a\n" + "".join(lines))
    with pytest.warns(InputWarning, match=r"column 'time_offset': time stamps within 0.5 ms "
                                          r"of a uniform 104.7 Hz clock"):  # fmt: skip
        (channel,) = read_recording(path, time_column="time_offset").channels
    assert channel.fs == pytest.approx(104.7, rel=1e-5) and channel.values.size == 3000
    np.testing.assert_allclose(channel.time[0], 0.25, atol=1e-3)
    # stamps that are no clock's (a real irregularity) are still refused, naming the column
    irregular = true_t.copy()
    irregular[1000:] += 0.004  # a glitch: 2.3 ms off the line, a 1 ms clock rounds 0.5
    lines = [f"{t:.4f},{v:.6f}\n" for t, v in zip(irregular, x, strict=True)]
    path.write_text("time_offset,a\n" + "".join(lines))
    with pytest.raises(InputError, match=r"column 'time_offset': not uniformly sampled"):
        read_recording(path, time_column="time_offset")


def test_excels_sep_line_is_read_as_the_delimiter(tmp_path):
    path = tmp_path / "xsens.csv"
    rows = "".join(f"{k / 100};{k}\n" for k in range(200))
    path.write_text("sep=;\ntime;acc_z\n" + rows)
    table = read_csv(path)
    assert list(table.columns) == ["time", "acc_z"] and table.columns["acc_z"][5] == 5.0
    assert table.sample_rate() == pytest.approx(100.0)


def test_a_last_line_cut_mid_write_is_read_up_to_the_line_before(tmp_path):
    path = tmp_path / "cut.csv"
    rows = "".join(f"{k / 100},{k},{2 * k}\n" for k in range(300))
    path.write_text("time,a,b\n" + rows + "3.0,30")  # power lost mid-line
    with pytest.warns(InputWarning, match=r"line 302 is cut short \(2 of 3 values\) and is "
                                          r"the file's last.*read up to line 301"):  # fmt: skip
        table = read_csv(path)
    assert table.columns["a"].size == 300 and table.columns["b"][-1] == 598.0
    path.write_text("time,a,b\n" + rows + "3.0,30,6")  # a cut number (6 for 600) is a
    assert read_csv(path).columns["a"].size == 301  # number: no reader can tell
    # a short line that is not the last is still refused, naming it
    lines = rows.splitlines(keepends=True)
    path.write_text("time,a,b\n" + "".join(lines[:40]) + "0.5,1\n" + "".join(lines[40:]))
    with pytest.raises(InputError, match="line 42 has 2 values, the header has 3"):
        read_csv(path)


def test_one_name_with_two_units_keeps_them_apart(tmp_path):
    path = tmp_path / "gps.csv"
    rows = "".join(f"{k / 100},{k},{3.6 * k}\n" for k in range(100))
    path.write_text("time,speed (m/s),speed (km/h)\n" + rows)
    table = read_csv(path)
    assert list(table.columns) == ["time", "speed (m/s)", "speed (km/h)"]
    assert table.units == {"speed (m/s)": "m/s", "speed (km/h)": "km/h"}
    path.write_text("time,speed (m/s),speed (m/s)\n" + rows)
    with pytest.raises(InputError, match="duplicate column 'speed'"):
        read_csv(path)


def test_a_low_rate_csv_reads_and_only_a_reconstruction_refuses_it(tmp_path, capsys):
    """A 1 Hz channel (a TDMS temperature written to CSV) reads back for info and convert;
    reconstruct refuses the rate, naming the band."""
    path = tmp_path / "slow.csv"
    path.write_text("time,accel_unsprung\n" + "".join(f"{k},{np.sin(k)}\n" for k in range(60)))
    assert main(["info", str(path)]) == 0
    assert "1 Hz" in capsys.readouterr().out
    assert main(["convert", str(path), str(tmp_path / "slow.mat")]) == 0
    capsys.readouterr()
    assert main(["reconstruct", str(path), "-o", str(tmp_path / "h.csv")]) == 2
    assert "sample rate 1 Hz is too low" in capsys.readouterr().err


def test_a_channel_written_only_on_some_rows_is_a_channel_of_its_own(tmp_path):
    """A 2 kHz logger's CSV with a 10 Hz GPS speed written on every 200th row, its other
    cells empty: the speed is a 10 Hz channel, the rest as they were."""
    t = np.arange(4000) / 2000.0
    accel = np.sin(2 * np.pi * 3 * t)
    rows = [f"{a:.6f},{b:.6f},{(15 + k / 200) if k % 200 == 0 else ''}"
            for k, (a, b) in enumerate(zip(t, accel, strict=True))]  # fmt: skip
    path = tmp_path / "logger.csv"
    path.write_text("time,accel_unsprung,speed (m/s)\n" + "\n".join(rows) + "\n")
    with pytest.warns(InputWarning, match=r"column 'speed': written on 20 of 4000 rows: read as "
                                          r"a channel of its own at 10 Hz"):  # fmt: skip
        rec = read_recording(path)
    speed = rec.channel("speed")
    assert speed.fs == pytest.approx(10.0) and speed.unit == "m/s" and speed.values[3] == 18.0
    assert rec.channel("accel_unsprung").fs == pytest.approx(2000.0)
    # an empty time, or an empty cell with a real fault elsewhere, is still one line
    path.write_text("time,a\n0,1\n,2\n" + "".join(f"{k / 100},{k}\n" for k in range(2, 50)))
    with pytest.raises(InputError, match=r"line 3, column 'time': empty cell"):
        read_recording(path)
