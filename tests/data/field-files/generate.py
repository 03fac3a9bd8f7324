"""Writes the field-file catalogue's files (issue 29): each in the layout a logger or tool
writes, as its public description gives it, small and deterministic. Run from this folder:
``python generate.py``; ``catalogue.toml`` says what each must read as."""

from __future__ import annotations

from pathlib import Path

import numpy as np

HERE = Path(__file__).parent


def _write(name: str, text: str) -> None:
    (HERE / name).write_text(text, encoding="utf-8", newline="\n")


def main() -> None:
    t = np.arange(400) / 100.0
    a = np.round(np.sin(2 * np.pi * 2 * t), 6)
    # Excel's first line naming the delimiter (Xsens DOT exports carry one)
    _write(
        "excel_sep_line.csv",
        "sep=;\ntime;acc_z\n" + "".join(f"{x:g};{y:g}\n" for x, y in zip(t, a, strict=True)),
    )
    # a logger that lost power mid-line
    _write(
        "logger_cut_mid_line.csv",
        "time,FL,FR\n"
        + "".join(f"{x:g},{y:g},{-y:g}\n" for x, y in zip(t, a, strict=True))
        + "4.0,0.12",
    )
    # uniform samples at 104.7 Hz, stamped by a millisecond clock (steps of 9 and 10 ms)
    true_t = 0.5 + np.arange(600) / 104.7
    _write(
        "logger_stamps_rounded_to_1ms.csv",
        "time_offset,acc\n" + "".join(f"{x:.3f},{np.sin(x):.6f}\n" for x in true_t),
    )
    # a 10 Hz GPS speed written only on the rows it has a sample, among 1 kHz rows
    fast = np.arange(3000) / 1000.0
    rows = [
        f"{x:g},{np.sin(20 * x):.6f},{f'{12 + k / 100:g}' if k % 100 == 0 else ''}"
        for k, x in enumerate(fast)
    ]
    _write(
        "gps_on_every_100th_row.csv", "time,accel_unsprung,speed (m/s)\n" + "\n".join(rows) + "\n"
    )
    # a German logger: semicolons, decimal commas, the time column Zeit with its unit
    german = [f"{x:.3f};{y:.6f}".replace(".", ",") for x, y in zip(t, a, strict=True)]
    _write("german_zeit_decimal_comma.csv", "Zeit [s];Rad VL [g]\n" + "\n".join(german) + "\n")
    # one quantity under two units
    _write(
        "speed_in_two_units.csv",
        "time,speed (m/s),speed (km/h)\n"
        + "".join(f"{x:g},{10 + x:g},{3.6 * (10 + x):g}\n" for x in t),
    )
    # phyphox's "Linear Acceleration" export: quoted headers with units, E notation, a
    # phone's own clock jittering about 0.46 % (not a rounding: resampled on request)
    jitter = np.random.default_rng(1).uniform(-1.0, 1.0, 500)
    phone_t = np.concatenate([[0.0], np.cumsum(0.01 * (1 + 0.0046 * jitter[1:]))])
    header = ",".join(f'"{n}"' for n in ("Time (s)", "Linear Acceleration x (m/s^2)",
                                          "Linear Acceleration z (m/s^2)"))  # fmt: skip
    _write("phyphox_linear_acceleration.csv", header + "\n" + "".join(
        f"{x:.9E},{np.sin(x):.9E},{0.5 * np.cos(x):.9E}\n" for x in phone_t))  # fmt: skip
    # a row of units under the header (nCode's and Dewesoft's exports)
    _write("units_row_under_header.csv", "time,FL,FR\ns,g,m/s^2\n" + "".join(
        f"{x:g},{y:g},{-y:g}\n" for x, y in zip(t, a, strict=True)))  # fmt: skip
    # Excel's "Unicode text": UTF-16 with its byte-order mark, tabs, CRLF
    text = "time\tacc_z\r\n" + "".join(f"{x:g}\t{y:g}\r\n" for x, y in zip(t, a, strict=True))
    (HERE / "excel_unicode_text.csv").write_bytes(b"\xff\xfe" + text.encode("utf-16-le"))
    # Excel's "CSV" in Germany: Windows-1252 (the ² of m/s² one byte), ; and decimal commas
    rows = "".join(f"{x:g};{y:g}\r\n".replace(".", ",") for x, y in zip(t, a, strict=True))
    (HERE / "excel_windows_1252.csv").write_bytes(
        ("time [s];Beschleunigung [m/s²]\r\n" + rows).encode("cp1252")
    )


if __name__ == "__main__":
    main()
