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

Run: ``python benchmarks/figures_issue13.py``.
"""

from __future__ import annotations

import numpy as np

import equiroad
from equiroad.analysis.excitations import event_excitation, fade_ends, sine
from equiroad.analysis.metrics import band_rms
from equiroad.methods.conditioning import Conditioning
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.measured import OTHER_CAR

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
    t, h, rate = sine(amplitude, 7.0, 8.0, fs)
    accel = equiroad.simulate(h, fs, SUV, excitation_rate=rate).accel_unsprung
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
    _, bump, bump_rate = event_excitation("bump", 0.03, 0.5, 10.0, fs, 4.0, start_s=1.0)
    _, hole, hole_rate = event_excitation("pothole", 0.02, 0.6, 10.0, fs, 4.0, start_s=2.5,
                                          rounding_m=0.05)  # fmt: skip
    h, rate = bump + hole, bump_rate + hole_rate
    accel = equiroad.simulate(h, fs, excitation_rate=rate).accel_unsprung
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


if __name__ == "__main__":
    per_second()
    bump_and_pothole()
    clean_mid_drive()
