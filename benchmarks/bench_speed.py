"""Benchmark: every ratio of issue 30 ("fast around the kernels"), in one run.

Each figure is a ratio against a reference timed in the same run (a shared 2-core
machine: read the ratios, not the seconds). Sections:

- ``api``: ``equiroad.reconstruct(a, fs)`` with the defaults, and kalman and rpc, against
  the floor, a bare numba pass of the quarter car's 4-state update over the same
  samples (targets: defaults at most 4x on 30 min and 1 h; kalman and rpc at most 8x).
- ``stages``: the default call's stages, each against the same floor (where the time
  goes; their sum is the call less its glue).
- ``cli``: ``equiroad reconstruct rec.csv -o out.csv`` (and ``-o out.rsp``) against the
  API call on the same samples (targets: 5x and 2x).
- ``simulate``: ``equiroad.simulate`` (all four responses) against ``scipy.signal.lfilter``
  of the same discrete system, output by output.
- ``iri``: per-segment IRI (20 m on 100 km) against the whole profile's, and the cost of
  10 m segments against 20 m ones (linear in the number of segments: about 1).
- ``survey``: the segment tables' share of a four-wheel survey (target: at most 5 %).
- ``damage``: the compiled rainflow damage against ``rainflow.count_cycles`` and a
  Python sum (where the package is installed).
- ``startup``: ``import equiroad.cli.app`` and ``info FILE`` against ``import numpy``,
  and whether ``scipy.signal`` is imported by commands that do not need it.
- ``tune``: ``tune --analytic`` against the paper's grid on the default training road.
- ``memory`` (only when asked: it takes minutes): peak RSS of ``reconstruct`` from the
  CLI on 1 h x 4 channels with ``--report``, each estimator (target: 600 MB).

    python benchmarks/bench_speed.py [--minutes 30] [--only api,cli] [--memory]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit
from timing import band_limited_road, median_time

import equiroad

FS = 1000.0
SECTIONS = ("api", "stages", "cli", "simulate", "iri", "survey", "damage", "startup", "tune")


@njit(cache=True, nogil=True)
def _four_state_pass(phi, gamma, c, d, u, out):  # pragma: no cover - compiled
    """The floor: x <- phi x + gamma u, y = c x + d u, per sample, nothing else."""
    x0 = x1 = x2 = x3 = 0.0
    for k in range(u.size):
        v = u[k]
        out[k] = c[0] * x0 + c[1] * x1 + c[2] * x2 + c[3] * x3 + d * v
        y0 = phi[0, 0] * x0 + phi[0, 1] * x1 + phi[0, 2] * x2 + phi[0, 3] * x3 + gamma[0] * v
        y1 = phi[1, 0] * x0 + phi[1, 1] * x1 + phi[1, 2] * x2 + phi[1, 3] * x3 + gamma[1] * v
        y2 = phi[2, 0] * x0 + phi[2, 1] * x1 + phi[2, 2] * x2 + phi[2, 3] * x3 + gamma[2] * v
        y3 = phi[3, 0] * x0 + phi[3, 1] * x1 + phi[3, 2] * x2 + phi[3, 3] * x3 + gamma[3] * v
        x0, x1, x2, x3 = y0, y1, y2, y3


@njit(cache=True, nogil=True)
def _four_state_loops(phi, gamma, c, d, u, out):  # pragma: no cover - compiled
    """The floor as the issue timed it: the same update written as loops over the
    matrix, the state in an array."""
    x = np.zeros(4)
    nxt = np.zeros(4)
    for k in range(u.size):
        v = u[k]
        acc = d * v
        for j in range(4):
            acc += c[j] * x[j]
        out[k] = acc
        for i in range(4):
            s = gamma[i] * v
            for j in range(4):
                s += phi[i, j] * x[j]
            nxt[i] = s
        for i in range(4):
            x[i] = nxt[i]


def _discrete_car():
    from scipy.signal import cont2discrete

    a, b, c, d = equiroad.QuarterCar.paper().state_space()
    phi, gamma, *_ = cont2discrete((a, b[:, :1], c, d[:, :1]), 1 / FS, method="zoh")
    return np.ascontiguousarray(phi), np.ascontiguousarray(gamma[:, 0]), c[0].copy(), d[0, 0]


def _floor(u: np.ndarray, repeats: int, kernel=_four_state_pass) -> float:
    phi, gamma, c, d = _discrete_car()
    out = np.empty_like(u)
    kernel(phi, gamma, c, d, u[:100], out[:100])
    return median_time(lambda: kernel(phi, gamma, c, d, u, out), repeats)


def _record(minutes: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    h = band_limited_road(round(minutes * 60 * FS), FS, np.random.default_rng(seed))
    return h, equiroad.simulate(h, FS).accel_unsprung


def _line(name: str, seconds: float, reference: float, target: str = "") -> None:
    ratio = seconds / reference
    print(f"  {name:<44} {seconds:8.3f} s {ratio:8.2f}x  {target}")


def api(args) -> None:
    for minutes in sorted({args.minutes, 2 * args.minutes}):
        _, accel = _record(minutes)
        equiroad.reconstruct(accel[:20_000], FS)  # compile
        floor = _floor(accel, args.repeats, _four_state_loops)
        tight = _floor(accel, args.repeats)
        print(f"api, {minutes:g} min at {FS:g} Hz: floor (4-state numba pass, loops) "
              f"{floor:.3f} s; written out in locals {tight:.3f} s ({floor / tight:.2f}x "
              f"faster)")  # fmt: skip
        _line("reconstruct, the defaults (inverse)",
              median_time(lambda a=accel: equiroad.reconstruct(a, FS), args.repeats), floor,
              "target <= 4x")  # fmt: skip
        if minutes == args.minutes:
            for method in ("kalman", "rpc"):
                equiroad.reconstruct(accel[:20_000], FS, method=method)
                _line(f"reconstruct, method={method}",
                      median_time(lambda a=accel, m=method: equiroad.reconstruct(a, FS, method=m),
                                  1), floor, "target <= 8x")  # fmt: skip


#: The default call's stages: (label, module, attribute), wrapped in a timer in turn.
_STAGES = (
    ("measurement conditioned (mean, trend)", "equiroad.methods.reconstruct", "_prepare"),
    ("estimator (the causal inverse)", "equiroad.methods.reconstruct", "_estimate"),
    ("measured PSD (band and model check)", "equiroad.analysis.spectra", "welch_psd"),
    ("trusted band (with the noise floor)", "equiroad.methods.reconstruct",
     "_with_trusted_band"),
    ("excitation conditioned (trend, low band)", "equiroad.methods.conditioning.steps",
     "Conditioning.condition_excitation_parts"),
    ("re-simulation (open loop)", "equiroad.methods.evidence.assessment", "open_loop_accel"),
    ("model check (resonance)", "equiroad.methods.reconstruct", "_with_model_check"),
)  # fmt: skip


def stages(args) -> None:
    import importlib

    minutes = 2 * args.minutes
    _, accel = _record(minutes)
    equiroad.reconstruct(accel[:20_000], FS)
    floor = _floor(accel, args.repeats, _four_state_loops)
    spent: dict[str, float] = {}
    patched = []
    for label, module_name, attribute in _STAGES:
        owner = importlib.import_module(module_name)
        if "." in attribute:
            cls, attribute = attribute.split(".")
            owner = getattr(owner, cls)
        original = getattr(owner, attribute)

        def timed(*a, _f=original, _label=label, **k):
            start = time.perf_counter()
            try:
                return _f(*a, **k)
            finally:
                spent[_label] = spent.get(_label, 0.0) + time.perf_counter() - start

        setattr(owner, attribute, timed)
        patched.append((owner, attribute, original))
    try:
        runs = max(1, args.repeats)
        start = time.perf_counter()
        for _ in range(runs):
            equiroad.reconstruct(accel, FS)
        whole = (time.perf_counter() - start) / runs
    finally:
        for owner, attribute, original in patched:
            setattr(owner, attribute, original)
    print(f"stages, the default call on {minutes:g} min: {whole:.3f} s, "
          f"{whole / floor:.2f}x the floor ({floor:.3f} s)")  # fmt: skip
    for label, _, _ in _STAGES:
        _line(label, spent.get(label, 0.0) / runs, floor)
    glue = whole - sum(spent.values()) / runs
    _line("the rest (checks, glue)", glue, floor)


def _cli(*command: str) -> float:
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _RUN, *command], capture_output=True,
                          text=True, env=_AS_INSTALLED)  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"equiroad {' '.join(command)} failed: {done.stderr[-800:]}")
    return time.perf_counter() - start


#: A child's environment as an installed package runs: with its modules' bytecode
#: (``PYTHONDONTWRITEBYTECODE``, set on some machines, recompiled every module of an
#: editable install at each start: 0.12 s of a command).
_AS_INSTALLED = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

#: What any computing command's process costs before its work: the interpreter,
#: numpy, numba with one cached kernel loaded, scipy.fft and scipy.linalg.
_PROCESS_FLOOR = (
    "import numpy, scipy.fft, scipy.linalg\n"
    "from equiroad.analysis.sample_checks import bad_samples\n"
    "bad_samples(numpy.zeros(10), 100.0)\n"
)


def _child(code: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=_AS_INSTALLED)
    return time.perf_counter() - start


#: The command line as its console script starts it.
_RUN = "from equiroad.cli.app import run; run()"


def cli(args) -> None:
    from equiroad.io.csv import write_csv

    _, accel = _record(args.minutes)
    with tempfile.TemporaryDirectory() as folder:
        source = write_csv(
            Path(folder) / "rec.csv", {"time": np.arange(accel.size) / FS, "accel_unsprung": accel}
        )
        equiroad.reconstruct(accel[:20_000], FS)
        call = median_time(lambda: equiroad.reconstruct(accel, FS), args.repeats)
        floor = min(_child(_PROCESS_FLOOR) for _ in range(3))
        print(f"cli, {args.minutes:g} min: the API call {call:.3f} s; a process's floor "
              f"(Python, numpy, numba and one cached kernel, scipy.fft and .linalg) "
              f"{floor:.3f} s")  # fmt: skip
        for out, target in (("out.csv", "target <= 5x"), ("out.rsp", "target <= 2x")):
            wall = min(_cli("reconstruct", str(source), "-o", str(Path(folder) / out),
                            "--force") for _ in range(max(1, args.repeats // 2)))  # fmt: skip
            _line(f"reconstruct rec.csv -o {out}", wall, call, target)
            _line("  less the process's floor", wall - floor, call)


def simulate(args) -> None:
    from scipy import signal

    h, _ = _record(args.minutes)
    car = equiroad.QuarterCar.paper()
    equiroad.simulate(h[:1000], FS, car)
    a, b, c, d = car.state_space()
    discrete = signal.cont2discrete((a, b[:, :1], c, d[:, :1]), 1 / FS, method="zoh")
    filters = [signal.ss2tf(discrete[0], discrete[1], discrete[2][k:k + 1],
                            discrete[3][k:k + 1]) for k in range(4)]  # fmt: skip

    def lfilter_all():
        for num, den in filters:
            signal.lfilter(num[0], den, h)

    reference = median_time(lfilter_all, args.repeats)
    print(f"simulate, {args.minutes:g} min: scipy.signal.lfilter, 4 outputs {reference:.3f} s")
    _line(
        "equiroad.simulate (all four responses)",
        median_time(lambda: equiroad.simulate(h, FS, car), args.repeats),
        reference,
    )


def iri(args) -> None:
    from equiroad.road.iri import international_roughness_index
    from equiroad.road.iso8608 import gd_of_class, road_profile

    x, z = road_profile(100_000.0, 0.25, gd_of_class("C"), seed=1)
    international_roughness_index(x[:1000], z[:1000], 20.0)
    whole = median_time(lambda: international_roughness_index(x, z), args.repeats)
    print(f"iri, 100 km at 0.25 m: the whole profile's IRI {whole:.3f} s")
    per_20 = median_time(lambda: international_roughness_index(x, z, 20.0), args.repeats)
    _line("per 20 m segment (5000 segments)", per_20, whole)
    per_10 = median_time(lambda: international_roughness_index(x, z, 10.0), args.repeats)
    _line("per 10 m against per 20 m (linear: about 1)", per_10, per_20)


def survey(args) -> None:
    import equiroad.workflows.survey as module
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    n = round(args.minutes * 60 * FS)
    rng = np.random.default_rng(2)
    t = np.arange(n) / FS
    speed = 20.0 + 5.0 * np.sin(2 * np.pi * t / 600.0)
    channels = [
        Channel(
            name, equiroad.simulate(band_limited_road(n, FS, rng), FS).accel_unsprung, FS, "m/s2"
        )
        for name in ("FL", "FR", "RL", "RR")
    ]
    channels.append(Channel("speed", speed, FS, "m/s"))
    spent = [0.0]
    own = module.segment_table

    def timed(*a, **k):
        start = time.perf_counter()
        try:
            return own(*a, **k)
        finally:
            spent[0] += time.perf_counter() - start

    with tempfile.TemporaryDirectory() as folder:
        path = write_recording(Path(folder) / "drive.rsp", Recording(channels))
        module.segment_table = timed
        try:
            start = time.perf_counter()
            module.survey(path, speed_channel="speed", all_channels=True)
            total = time.perf_counter() - start
        finally:
            module.segment_table = own
    print(f"survey, {args.minutes:g} min x 4 wheels: {total:.3f} s in all")
    _line("of which the segment tables", spent[0], total, "target <= 0.05x")


def damage(args) -> None:
    from equiroad.analysis.fatigue import pseudo_damage

    x = np.random.default_rng(4).standard_normal(3_600_000).cumsum()
    pseudo_damage(x[:1000])
    ours = median_time(lambda: pseudo_damage(x), args.repeats)
    try:
        import rainflow
    except ImportError:
        print("damage: the rainflow package is not installed (pip install rainflow)")
        return
    slope = 5.0

    def reference():
        return sum(count * rng**slope for rng, count in rainflow.count_cycles(x))

    theirs = median_time(reference, 1)
    print(f"damage, 3.6 M points: rainflow.count_cycles and a Python sum {theirs:.3f} s")
    _line("equiroad's compiled rainflow damage", ours, theirs)


def startup(args) -> None:
    from equiroad.io.csv import write_csv

    def child(code: str) -> float:
        return median_time(lambda: subprocess.run([sys.executable, "-c", code], check=True,
                                                  capture_output=True), args.repeats)  # fmt: skip

    numpy_s = child("import numpy")
    print(f"startup: python -c 'import numpy' {numpy_s:.3f} s")
    _line("import equiroad.cli.app", child("import equiroad.cli.app"), numpy_s)
    with tempfile.TemporaryDirectory() as folder:
        path = write_csv(
            Path(folder) / "r.csv", {"time": np.arange(2000) / FS, "accel_unsprung": np.zeros(2000)}
        )
        probe = (
            "import sys; from equiroad.cli.app import main; main({args}); "
            "print('scipy.signal' in sys.modules)"
        )
        for command in (["info", str(path)], ["convert", str(path), str(Path(folder) / "o.rsp"),
                                              "--force"]):  # fmt: skip
            _line(f"{command[0]} FILE", child(probe.format(args=command)), numpy_s)
            done = subprocess.run([sys.executable, "-c", probe.format(args=command)],
                                  capture_output=True, text=True)  # fmt: skip
            print(f"    {command[0]} imports scipy.signal: {done.stdout.strip().splitlines()[-1]}")


def tune(args) -> None:
    from equiroad.cli.tune import ANALYTIC_BOX, GRID_BOX
    from equiroad.tuning import analytic_tune, default_training_case, grid_tune

    car = equiroad.QuarterCar.paper()
    case = default_training_case(car, duration_s=30.0, seed=0)
    grid = median_time(lambda: grid_tune(case, car, *GRID_BOX), 1)
    print(f"tune, the default 30 s training road: the paper's grid {grid:.3f} s")
    _line("tune --analytic (its own box)",
          median_time(lambda: analytic_tune(case, car, *ANALYTIC_BOX), 1), grid,
          "faster than the grid: < 1x")  # fmt: skip


def memory(args) -> None:
    scale = Path(__file__).with_name("bench_scale.py")
    for method in ("inverse", "vrpc", "kalman", "rpc"):
        done = subprocess.run([sys.executable, str(scale), "--minutes", "60", "--report",
                               "--method", method, "--json"], capture_output=True, text=True,
                              cwd=scale.parent)  # fmt: skip
        said = done.stdout.strip().splitlines()[-1] if done.stdout else done.stderr[-300:]
        print(f"memory, {method}: {said}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", default=",".join(SECTIONS))
    parser.add_argument("--memory", action="store_true", help="also the peak RSS (minutes)")
    args = parser.parse_args()
    os.environ.setdefault("PYTHONWARNINGS", "ignore")
    for name in args.only.split(","):
        globals()[name.strip()](args)
    if args.memory:
        memory(args)


if __name__ == "__main__":
    main()
