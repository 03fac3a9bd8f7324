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


if __name__ == "__main__":
    main()
