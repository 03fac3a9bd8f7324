"""The figures quoted in issue 13 ("right on measured data as it comes"), re-measured.

Accuracy, not speed: what each estimator gives on the issue's own cases.

- a heavy car (``studies.measured.OTHER_CAR``), an 8 s, 4 mm sine at 7 Hz sampled at
  2 kHz, starting with h' != 0: the maximum error in each second, % of the amplitude,
  taken from rest and taken as mid-drive;
- a 4 s record on Table 1 at 2 kHz with a 30 mm, 50 ms bump (0.5 m at 10 m/s) and a
  20 mm pothole (0.6 m, 50 mm rounded edges): the peak error in % of the bump height,
  record="event";
- a clean record that starts mid-drive (Table 1, 2 kHz, 50 s of class C at 20 m/s, the
  first 20 s cut): maximum and in-band error.

The sine and the events are measured from the continuous car as a sensor samples it
(``equiroad.studies.sampling``). Run: ``python benchmarks/figures_issue13.py``.
"""

from __future__ import annotations

from functools import partial

import numpy as np

import equiroad
from equiroad.analysis.excitations import event_excitation, fade_ends, sine
from equiroad.analysis.metrics import band_rms
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.measured import OTHER_CAR
from equiroad.studies.sampling import sampled_measurement

SUV = OTHER_CAR  # a heavy SUV corner, far from Table 1
METHODS = {
    "inverse": {"method": "inverse"},
    "rpc": {"method": "rpc"},
    "rpc, FRF update": {"method": "rpc", "update": "frf"},
    "kalman": {"method": "kalman", "noise": 0.0},
    "vrpc": {"method": "vrpc"},
}


def per_second() -> None:
    fs, amplitude = 2000.0, 0.004
    t, h, accel = sampled_measurement(partial(sine, amplitude, 7.0, 8.0), fs, SUV)
    for record in ("from-rest", "mid-drive"):
        print(f"\nper second, SUV, 8 s, 4 mm at 7 Hz, 2 kHz, record={record} (% of amplitude)")
        for name, settings in METHODS.items():
            rec = equiroad.reconstruct(accel, fs, SUV, conditioning=Conditioning(record=record),
                                       **settings)  # fmt: skip
            error = np.abs(rec.excitation - h)
            cells = [100 * np.max(error[(t >= s) & (t < s + 1)]) / amplitude for s in range(8)]
            print(f"  {name:16s}" + " ".join(f"{c:7.3g}" for c in cells))


def bump_and_pothole() -> None:
    fs = 2000.0

    def both(rate_hz):
        t, bump, bump_rate = event_excitation("bump", 0.03, 0.5, 10.0, rate_hz, 4.0, start_s=1.0)
        _, hole, hole_rate = event_excitation("pothole", 0.02, 0.6, 10.0, rate_hz, 4.0,
                                              start_s=2.5, rounding_m=0.05)  # fmt: skip
        return t, bump + hole, bump_rate + hole_rate

    _, h, accel = sampled_measurement(both, fs)
    print("\n4 s, 30 mm bump + 20 mm pothole, Table 1, 2 kHz, record=event: peak error % of 30 mm")
    for name, settings in METHODS.items():
        rec = equiroad.reconstruct(accel, fs, conditioning=Conditioning(record="event"),
                                   **settings)  # fmt: skip
        print(f"  {name:16s}{100 * np.max(np.abs(rec.excitation - h)) / 0.03:8.3g}")


def clean_mid_drive() -> None:
    fs = 2000.0
    t, h = road_excitation(20.0, 50.0, fs, gd_of_class("C"), seed=1)
    h = fade_ends(t, h)
    accel = equiroad.simulate(h, fs, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    cut = round(20 * fs)
    accel, h = accel[cut:], h[cut:]
    print("\nclean, mid-drive (Table 1, 2 kHz, 30 s after a 20 s cut), default conditioning")
    for name, settings in METHODS.items():
        rec = equiroad.reconstruct(accel, fs, **settings)
        error = rec.excitation - h
        in_band = 100 * band_rms(error, fs) / band_rms(h, fs)
        print(f"  {name:16s} max {1e3 * np.max(np.abs(error)):6.1f} mm   in band {in_band:6.2f} %")


def logger_case() -> None:
    """The README's logger case through the command line: the SUV, 5 min at 2 kHz written
    in g, mid-drive, 0.5 % noise, 0.1 m/s^2 offset (and again with +1 g)."""
    import contextlib
    import io
    import json
    import tempfile
    from pathlib import Path

    from equiroad.cli.app import main
    from equiroad.io.csv import read_csv, write_csv
    from equiroad.io.formats import read_recording
    from equiroad.studies.measured import measured_recording

    accel, truth, fs = measured_recording(300.0)
    t = np.arange(accel.size) / fs
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        car = folder / "suv.toml"
        car.write_text("[quarter_car]\n" + "".join(
            f"{k} = {v!r}\n" for k, v in SUV.to_dict().items()))  # fmt: skip
        print("\nthe logger case (CLI, --units g, the SUV's model file)")
        for label, offset_g in (("as it comes", 0.0), ("with +1 g", 1.0)):
            src = write_csv(folder / f"logger{offset_g:g}.csv", {"time": t, "accel_unsprung":
                                                    accel / 9.80665 + offset_g})  # fmt: skip
            out = folder / "h.csv"
            stdout, stderr = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                code = main(["reconstruct", str(src), "-o", str(out), "--units", "g",
                             "--model", str(car), "--json", "--force"])  # fmt: skip
            channel = json.loads(stdout.getvalue())["channels"][0]
            h = read_csv(out).column("excitation")
            e = h - truth
            print(f"  {label:12s} exit {code}, RMS error {1e3 * np.sqrt(np.mean(e**2)):.3g} mm, "
                  f"in band {100 * band_rms(e, fs) / band_rms(truth, fs):.3g} %, peak to peak "
                  f"{1e3 * np.ptp(h):.4g} mm (true {1e3 * np.ptp(truth):.4g}), re-simulated "
                  f"{channel['resimulated_accel_error_pct']:.3g} %")  # fmt: skip
            if stderr.getvalue():
                print("   ", stderr.getvalue().strip())
        drive = folder / "drive.rsp"
        with contextlib.redirect_stdout(io.StringIO()):
            main(["reconstruct", str(src), "-o", str(drive), "--units", "g", "--model",
                  str(car), "--force"])  # fmt: skip
        largest = float(np.max(np.abs(read_recording(drive).channels[0].values)))
        print(f"  drive file: largest |h| {largest:.3g} m")


if __name__ == "__main__":
    logger_case()
    per_second()
    bump_and_pothole()
    clean_mid_drive()
