"""Benchmark: the peak memory of each command on long records (issue 31, "memory that does
not grow with the record for every command ... stated per command in the README").

Each command runs in a child process that reads its own peak resident memory (VmHWM)
as it ends (``bench_scale.py``'s child). The records: four wheels and a speed channel
at 1 kHz, as RPC III and as CSV; the four wheels as CSV with a logger's jittered stamps;
a wheel with its deflection and body acceleration (held out); a one-wheel excitation as
CSV; a 100 km profile.

    python benchmarks/bench_memory.py [--hours 1] [--fs 1000] [--only reconstruct,survey,...]

Run it at two lengths (``--hours 1`` and ``--hours 3``): a command whose peak does not
grow with the record gives the same figure at both.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_scale import _CHILD
from timing import band_limited_road

import equiroad
from equiroad.io.csv import write_csv
from equiroad.io.formats import write_recording
from equiroad.io.recording import Channel, Recording


def _inputs(folder: Path, hours: float, fs: float) -> dict[str, Path]:
    n = int(hours * 3600 * fs)
    rng = np.random.default_rng(3)
    channels, road, responses, front_left = [], None, None, None
    for name in ("FL", "FR", "RL", "RR"):
        road = band_limited_road(n, fs, rng)
        front_left = road if front_left is None else front_left
        responses = responses or equiroad.simulate(road, fs)
        channels.append(Channel(name, equiroad.simulate(road, fs).accel_unsprung, fs, "m/s2"))
    channels.append(Channel("speed", np.full(n, 20.0), fs, "m/s"))
    drive = Recording(channels)
    out = {"rsp": write_recording(folder / "drive.rsp", drive),
           "csv": write_recording(folder / "drive.csv", drive),
           "mat": write_recording(folder / "drive.mat", drive),
           "matz": folder / "drive_compressed.mat",
           # a wheel and its held-out responses (--validate)
           "responses": write_recording(folder / "responses.rsp", Recording([
               Channel("FL", responses.accel_unsprung, fs, "m/s2"),
               Channel("FL_defl", responses.suspension_deflection, fs, "m"),
               Channel("FL_body", responses.accel_sprung, fs, "m/s2")]))}  # fmt: skip
    from scipy.io import savemat  # MATLAB's own default: each variable deflated

    savemat(out["matz"], {"time": channels[0].time, **{c.name: c.values for c in channels},
                          "units": {c.name: c.unit for c in channels}},
            do_compression=True)  # fmt: skip
    for kind, module in (("h5", "h5py"), ("tdms", "nptdms"), ("mf4", "asammdf")):  # extras
        try:
            __import__(module)
        except ImportError:
            continue
        out[kind] = write_recording(folder / f"drive.{kind}", drive)
    # a rig's iteration (no flag: a job file), to 10 %: its tolerance's 0.02 % is not
    # reached in 20 iterations on these roads (3.98 % at the 20th), and that exits 1
    out["rpc_frf"] = folder / "rpc_frf.toml"
    out["rpc_frf"].write_text(
        '[reconstruct]\nmethod = "rpc"\nupdate = "frf"\ntolerance_pct = 10.0\n'
    )
    # the frf's update on the nonlinear car: at its full gain it diverges after its second
    # iteration on these roads (13.7 % at 2, 321 % at 4: exit 1), so half the gain, to 20 %
    out["rpc_frf_nonlinear"] = folder / "rpc_frf_nonlinear.toml"
    out["rpc_frf_nonlinear"].write_text(
        '[reconstruct]\nmethod = "rpc"\nupdate = "frf"\ngain = 0.5\nmax_iterations = 4\n'
        "tolerance_pct = 20.0\n"
    )
    # rpc on the nonlinear car: to 1 % (its default 0.02 % is not reached in 20
    # iterations here, and that exits 1)
    out["rpc_loose"] = folder / "rpc_loose.toml"
    out["rpc_loose"].write_text('[reconstruct]\nmethod = "rpc"\ntolerance_pct = 1.0\n')
    out["nonlinear"] = folder / "nonlinear.toml"  # the guide's [nonlinear] example
    out["nonlinear"].write_text(
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
        "[nonlinear]\n"
        "spring_table = [[-0.1, -2500.0], [0.0, 0.0], [0.1, 2600.0]]\n"
        "damper_table = [[-1.0, -900.0], [0.0, 0.0], [1.0, 3000.0]]\n"
        "bump_stop_clearance = 0.05\nbump_stop_stiffness = 2.0e5\n"
        "rebound_stop_clearance = 0.08\nrebound_stop_stiffness = 2.0e5\ntyre_lift_off = true\n"
    )
    out["full_car"] = folder / "full_car.toml"  # the guide's [full_car] example
    out["full_car"].write_text(
        "[full_car]\nsprung_mass = 1500.0\npitch_inertia = 2400.0\nroll_inertia = 550.0\n"
        "wheelbase = 2.70\ncg_to_front_axle = 1.20\ntrack_front = 1.55\ntrack_rear = 1.55\n"
        "unsprung_mass = 40.0\ntyre_stiffness = 250000.0\ntyre_damping = 200.0\n"
        "suspension_stiffness = 30000.0\nsuspension_damping = 3000.0\n"
    )
    t = np.arange(n) / fs
    out["excitation"] = write_csv(folder / "h.csv", {"time": t, "excitation": road})
    # the front left wheel's road, beside its responses (identify with a known excitation)
    out["road"] = write_recording(
        folder / "road.rsp", Recording([Channel("excitation", front_left, fs, "m")])
    )
    # a logger's stamps: each up to 0.4 of a step off its sample's time (beyond a clock's
    # rounding, so --resample interpolates at the stamps)
    stamps = t + rng.uniform(-0.4, 0.4, n) / fs
    out["jittered"] = write_csv(folder / "jittered.csv", {"time": stamps} | {
        c.name: c.values for c in channels[:4]})  # fmt: skip
    x = np.arange(0.0, 100_000.0, 0.05)
    elevation = np.cumsum(rng.standard_normal(x.size)) * 2e-4  # a rough road's random walk
    out["profile"] = write_csv(folder / "profile.csv", {"distance": x, "elevation": elevation})
    return out


#: Each case: a name and the command's arguments ({rsp}, {csv}, ... the inputs; {out} a
#: folder of its own).
CASES = (
    ("reconstruct rsp (inverse)", "reconstruct {rsp} --all -o {out}/h.drv"),
    ("reconstruct rsp --report (inverse)", "reconstruct {rsp} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct csv --report (inverse)", "reconstruct {csv} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct h5 --report (inverse)", "reconstruct {h5} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct tdms --report (inverse)", "reconstruct {tdms} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct mat --report (inverse)", "reconstruct {mat} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct mat compressed --report (inverse)", "reconstruct {matz} --all -o "
     "{out}/h.drv --report {out}/r"),
    ("reconstruct mf4 --report (inverse)", "reconstruct {mf4} --all -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct rsp --report (kalman)", "reconstruct {rsp} --all --method kalman -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct csv --report (kalman)", "reconstruct {csv} --all --method kalman -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct rsp --report (inverse --lowpass 30)", "reconstruct {rsp} --all --lowpass 30 "
     "-o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (inverse --lowpass 30 causal)", "reconstruct {rsp} --all "
     "--lowpass 30 --lowpass-form causal -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (inverse --lowpass 150, near Nyquist)", "reconstruct {rsp} "
     "--all --lowpass 150 -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --model full_car.toml (the whole car's inverse)", "reconstruct {rsp} "
     "--model {full_car} -o {out}/h.drv"),
    ("reconstruct rsp --model full_car.toml --report (the whole car's inverse)",
     "reconstruct {rsp} --model {full_car} -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --model full_car.toml --report (the whole car's kalman)",
     "reconstruct {rsp} --model {full_car} --method kalman -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --model full_car.toml --report (the whole car's vrpc)",
     "reconstruct {rsp} --model {full_car} --method vrpc -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (kalman on two targets: wheel and travel)",
     "reconstruct {responses} --target accel_unsprung --target suspension_deflection "
     "--column accel_unsprung=FL --column suspension_deflection=FL_defl -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct rsp --report (inverse --form spectral)", "reconstruct {rsp} --all --form "
     "spectral -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (vrpc --highpass 0.3)", "reconstruct {rsp} --all --method vrpc "
     "--highpass 0.3 -o {out}/h.drv --report {out}/r"),
    ("reconstruct jittered csv --resample --report (inverse)", "reconstruct {jittered} --all "
     "--resample 1000 -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --resample 500 --report (inverse)", "reconstruct {rsp} --all "
     "--resample 500 -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --validate --report (inverse)", "reconstruct {responses} --column FL "
     "--validate suspension_deflection=FL_defl --validate accel_sprung=FL_body "
     "-o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (rpc on the nonlinear model)", "reconstruct {rsp} --all "
     "--method rpc "
     "--model {nonlinear} --config {rpc_loose} -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (vrpc, nonlinear model)", "reconstruct {rsp} --all --method vrpc "
     "--model {nonlinear} -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (rpc)", "reconstruct {rsp} --all --method rpc -o {out}/h.drv "
     "--report {out}/r"),
    ("reconstruct rsp --report (rpc, update frf)", "reconstruct {rsp} --all --method rpc "
     "--config {rpc_frf} -o {out}/h.drv --report {out}/r"),
    ("reconstruct rsp --report (rpc frf on the nonlinear model)", "reconstruct {rsp} --all "
     "--method rpc --model {nonlinear} --config {rpc_frf_nonlinear} -o {out}/h.drv --report "
     "{out}/r"),
    ("reconstruct csv --report (rpc)", "reconstruct {csv} --all --method rpc -o {out}/h.drv "
     "--report {out}/r"),
    ("identify rsp (wheel and body, no road)", "identify {responses} --column "
     "accel_unsprung=FL --column accel_sprung=FL_body -o {out}/car.toml"),
    ("identify rsp --report (wheel and body, no road)", "identify {responses} --column "
     "accel_unsprung=FL --column accel_sprung=FL_body -o {out}/car.toml --report {out}/r"),
    ("identify rsp --excitation (three responses)", "identify {responses} --excitation "
     "{road} --column accel_unsprung=FL --column accel_sprung=FL_body --column "
     "suspension_deflection=FL_defl -o {out}/car.toml"),
    ("identify rsp --excitation --form black-box (two responses)", "identify {responses} "
     "--excitation {road} --column accel_unsprung=FL --column accel_sprung=FL_body --form "
     "black-box -o {out}/car.toml"),
    ("survey rsp --report", "survey {rsp} --all --speed-channel speed -o {out}/s.csv "
     "--report {out}/r"),
    ("survey rsp --deenvelope 0.2 --report", "survey {rsp} --all --speed-channel speed "
     "--deenvelope 0.2 -o {out}/s.csv --report {out}/r"),
    ("simulate csv -> csv", "simulate {excitation} -o {out}/y.csv"),
    ("convert rsp -> csv", "convert {rsp} {out}/d.csv"),
    ("convert csv -> rsp", "convert {csv} {out}/d.rsp"),
    ("drive 100 km at 20 m/s -> csv", "drive {profile} --speed 20 -o {out}/e.csv"),
    ("iri 100 km per 100 m", "iri {profile} --segment 100"),
)  # fmt: skip


def _peak(command: str, inputs: dict[str, Path], folder: Path) -> tuple[float, float]:
    import time

    out = folder / "out"
    out.mkdir(exist_ok=True)
    args = command.format(out=out, **inputs).split()
    peak_file = folder / "peak.txt"
    env = {**os.environ, "EQUIROAD_BENCH_PEAK": str(peak_file)}
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _CHILD, *args, "--force"] if args[0] not in
                          ("iri",) else [sys.executable, "-c", _CHILD, *args],
                          capture_output=True, text=True, env=env)  # fmt: skip
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{command} failed: {done.stderr[-1500:]}")
    return int(peak_file.read_text()) / 1024, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--fs", type=float, default=1000.0, help="the records' rate (Hz)")
    parser.add_argument("--only", default="", help="comma-separated words a case's name has")
    args = parser.parse_args()
    wanted = [w.strip() for w in args.only.split(",") if w.strip()]
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        inputs = _inputs(folder, args.hours, args.fs)
        sizes = {k: p.stat().st_size / 1e6 for k, p in inputs.items()}
        listed = ", ".join(f"{k} {v:.0f} MB" for k, v in sizes.items())
        print(f"{args.hours:g} h at {args.fs:g} Hz: inputs {listed}")
        for label, command in CASES:
            if wanted and not any(w in label for w in wanted):
                continue
            if any(f"{{{k}}}" in command and k not in inputs for k in ("h5", "tdms", "mf4")):
                continue  # its extra is not installed
            peak, wall = _peak(command, inputs, folder)
            print(f"  {label:<56} peak RSS {peak:7.0f} MB  {wall:6.1f} s")


if __name__ == "__main__":
    main()
