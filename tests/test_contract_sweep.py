"""The input and output contract as a sweep: every command that reads a file over every
kind of bad file in every format, and every command that writes one over every kind of
bad output in every format it writes. Each case must end with exit code 2 and exactly
one line on stderr naming the file, no traceback, and every file that was there before
unchanged, none added (the hand-picked cases are in ``test_contract.py``).
"""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from equiroad.cli.app import main
from tests.test_contract import _files

#: The sweep runs hundreds of commands (47 s of the quick subset): a slow test as a
#: whole; the catalogue (tests/test_contract.py) stays in the quick subset.
pytestmark = pytest.mark.slow

FS = 500.0
#: Recording formats, by one extension each (the drive-file spellings of RPC III too).
RECORDING_EXTENSIONS = (".csv", ".rsp", ".tim", ".drv", ".mat", ".h5", ".mf4", ".tdms")
#: Kinds of bad input: what a user's file system holds instead of a good file.
BAD_INPUTS = ("missing", "empty", "garbage", "text", "truncated", "folder", "fifo", "dangling")

#: Commands that read a recording, with {IN} for it.
RECORDING_READERS = (
    "info {IN}",
    "convert {IN} {tmp}/new_out.csv",
    "reconstruct {IN} -o {tmp}/new_h.csv",
    "reconstruct {IN} -o {tmp}/new_h.csv --method kalman --all",
    "survey {IN} -o {tmp}/new_s.csv --speed 10",
    "simulate {IN} -o {tmp}/new_sim.csv",
    "identify {IN} --excitation {tmp}/good/road.csv -o {tmp}/new_id.toml",
    "identify {tmp}/good/m.csv --excitation {IN} -o {tmp}/new_id.toml",
    "tune --measured {IN} --excitation {tmp}/good/road.csv --duration 2",
    "reconstruct {tmp}/good/m.csv -o {tmp}/new_h.csv --speed-file {IN} --profile-out "
    "{tmp}/new_p.csv",
)
#: Commands that read a road profile (csv, and OpenCRG for those that take it).
PROFILE_READERS = (
    "iri {IN}",
    "classify {IN}",
    "drive {IN} -o {tmp}/new_d.csv --speed 10",
)
#: Commands that read a model or gains file.
MODEL_READERS = (
    "reconstruct {tmp}/good/m.csv -o {tmp}/new_h.csv --model {IN}",
    "simulate {tmp}/good/road.csv -o {tmp}/new_sim.csv --model {IN}",
    "verify --model {IN}",
)
GAINS_READERS = (
    "reconstruct {tmp}/good/m.csv -o {tmp}/new_h.csv --gains {IN}",
    "verify --gains {IN}",
)


#: The package each optional format needs (its extra's).
_EXTRA_PACKAGES = {".h5": ("h5py", "hdf5"), ".mf4": ("asammdf", "mdf"), ".tdms": ("nptdms", "tdms"),
                   ".crg": ("pyopencrg", "opencrg")}  # fmt: skip


def _available(ext: str) -> bool:
    import importlib.util

    package = _EXTRA_PACKAGES.get(ext)
    return package is None or importlib.util.find_spec(package[0]) is not None


def _skip_without_its_extra(ext: str) -> None:
    if not _available(ext):
        package, extra = _EXTRA_PACKAGES[ext]
        pytest.skip(f"{ext} needs the {extra} extra ({package}); CI installs it")


def _recording(folder):
    import equiroad
    from equiroad.io.recording import Channel, Recording

    t = np.arange(1500) / FS
    h = 0.002 * np.sin(2 * np.pi * 3 * t) * np.clip(t / 0.5, 0, 1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    return h, Recording([Channel("accel_unsprung", accel, FS, "m/s2")])


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """Good files of every format (the truncated ones are cut from them), bad ones made
    per case."""
    from equiroad.io.csv import write_csv
    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    root = tmp_path_factory.mktemp("sweep")
    good = root / "good"
    good.mkdir()
    h, recording = _recording(root)
    for ext in filter(_available, RECORDING_EXTENSIONS):
        write_recording(good / f"m{ext}", recording)
    for ext in filter(_available, RECORDING_EXTENSIONS):
        write_recording(good / f"road{ext}", Recording([Channel("excitation", h, FS, "m")]))
    x = np.arange(0.0, 100.0, 0.05)
    write_csv(good / "profile.csv", {"distance": x, "elevation": 0.01 * np.sin(x)})
    (good / "model.toml").write_text(
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
    )
    (good / "gains.json").write_text('{"kp": 25.0, "ki": 0.0, "kd": 0.194}')
    # identify needs 30 s: a broadband drive, so that its write is reached
    import equiroad

    t = np.arange(int(31 * FS)) / FS
    walk = np.cumsum(np.random.default_rng(1).normal(size=t.size)) * 1e-4
    walk -= np.linspace(walk[0], walk[-1], t.size)
    write_csv(
        good / "long.csv", {"time": t, "accel_unsprung": equiroad.simulate(walk, FS).accel_unsprung}
    )
    write_csv(good / "long_road.csv", {"time": t, "excitation": walk})
    return root


def _make_bad(folder, kind, ext):
    """A bad input of ``kind`` named with ``ext``, in a case folder of its own."""
    case = folder / f"case_{kind}{ext.replace('.', '_')}"
    if case.exists():
        shutil.rmtree(case)
    case.mkdir()
    path = case / f"bad_{kind}{ext}"
    good = folder / "good" / f"m{ext}"
    if not good.exists():
        good = folder / "good" / {".toml": "model.toml", ".json": "gains.json"}.get(ext, "m.csv")
    rng = np.random.default_rng(abs(hash((kind, ext))) % 2**32)
    if kind == "empty":
        path.write_bytes(b"")
    elif kind == "garbage":
        path.write_bytes(rng.integers(0, 256, 3000, dtype=np.uint8).tobytes())
    elif kind == "text":
        path.write_text("hello world\nthis is not data\n")
    elif kind == "truncated":
        data = good.read_bytes()
        path.write_bytes(data[: int(0.6 * len(data))])
    elif kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs here")
        os.mkfifo(path)
    elif kind == "dangling":
        path.symlink_to(case / "nowhere")
    return path


def _expand(command, folder, bad):
    return [
        part.replace("{IN}", str(bad)).replace("{tmp}", str(folder)) for part in command.split()
    ]


def _run(folder, capsys, args, names):
    """Run one case; its assertions. ``names``: what the one error line must mention
    (any one of them)."""
    before = _files(folder)
    try:
        code = main(args)
        after = _files(folder)
    finally:  # a case that fails must not leave its output to the next
        for path in set(_files(folder)) - set(before):
            os.unlink(path)
    _, err = capsys.readouterr()
    lines = err.strip().splitlines()
    errors = [line for line in lines if line.startswith("equiroad: error: ")]
    assert code == 2, err
    assert "Traceback" not in err
    assert len(errors) == 1, err
    assert any(name in errors[0] for name in names), err
    assert all(line.startswith("equiroad: warning: ") for line in lines if line not in errors)
    assert after == before  # nothing changed, nothing half-written, nothing added


def _cases(commands, extensions, kinds=BAD_INPUTS):
    # a CSV or TDMS file cut short is a drive that ended abruptly (a logger stopped):
    # read as far as it goes, TDMS with a warning (tests/io/test_loggers.py); in the
    # other formats it is a broken file
    return [(c, ext, kind) for c in commands for ext in extensions for kind in kinds
            if not (kind == "truncated" and ext in (".csv", ".tdms"))]  # fmt: skip


READ_CASES = (
    _cases(RECORDING_READERS, RECORDING_EXTENSIONS)
    + _cases(PROFILE_READERS, (".csv", ".crg"))
    + _cases(MODEL_READERS, (".toml",))
    + _cases(GAINS_READERS, (".json",))
)


@pytest.mark.parametrize(
    ("command", "ext", "kind"), READ_CASES, ids=[f"{c} <{k}{e}>" for c, e, k in READ_CASES]
)
def test_a_bad_input_is_one_line_naming_it(folder, capsys, command, ext, kind):
    _skip_without_its_extra(ext)
    bad = _make_bad(folder, kind, ext)
    # the file is named by its path, or by its name where the path is long
    _run(folder, capsys, _expand(command, folder, bad), (str(bad), bad.name))


#: Commands that write a file, with {OUT} for it, and the extensions they write.
WRITERS = (
    ("reconstruct {tmp}/good/m.csv -o {OUT}", RECORDING_EXTENSIONS),
    ("convert {tmp}/good/m.csv {OUT}", RECORDING_EXTENSIONS),
    ("simulate {tmp}/good/road.csv -o {OUT}", RECORDING_EXTENSIONS),
    ("drive {tmp}/good/profile.csv -o {OUT} --speed 10", RECORDING_EXTENSIONS),
    ("road --iso-class C --length 50 --spacing 0.1 -o {OUT}", (".csv", ".crg", ".rdf")),
    ("survey {tmp}/good/m.csv -o {OUT} --speed 10", (".csv",)),
    ("identify {tmp}/good/long.csv --excitation {tmp}/good/long_road.csv -o {OUT}", (".toml",)),
    ("classify {tmp}/good/profile.csv --figure {OUT}", (".png",)),
)
#: Kinds of bad output, and what the one error line says for each.
BAD_OUTPUTS = {
    "exists": "exists",  # a file of someone else's, no --force
    "is-input": "input",  # the command's own input, even with --force
    "no-parent": "does not exist",
    "is-folder": "folder",
    "unwritable": "cannot write",  # under /proc
}


def _make_output(folder, kind, ext, command):
    case = folder / f"out_{kind}{ext.replace('.', '_')}"
    if case.exists():
        shutil.rmtree(case)
    case.mkdir()
    path = case / f"out{ext}"
    if kind == "exists":
        path.write_bytes(b"precious\n")
    elif kind == "is-folder":
        path.mkdir()
    elif kind == "no-parent":
        path = case / "missing" / f"out{ext}"
    elif kind == "unwritable":
        path = f"/proc/equiroad-sweep{ext}"
    elif kind == "is-input":
        source = command.split()[1].replace("{tmp}", str(folder))
        if not source.startswith("/"):  # road: no input file
            pytest.skip("this command reads no file")
        source = os.path.splitext(source)[0] + ext  # the same input in the output's format
        if not os.path.exists(source):
            pytest.skip("the command reads no file of this format")
        copied = case / f"input{ext}"
        shutil.copy(source, copied)
        return copied, command.replace(command.split()[1], str(copied)) + " --force"
    return path, command


#: Commands whose input can be their output (the same format): the others read no file,
#: or none of the output's format.
READS_ITS_OUTPUT_FORMAT = ("reconstruct", "convert", "simulate", "drive", "survey")


def _is_input_case(command: str, ext: str) -> bool:
    name = command.split()[0]
    return name in READS_ITS_OUTPUT_FORMAT and (name not in ("drive", "survey") or ext == ".csv")


WRITE_CASES = [(c, ext, kind) for c, exts in WRITERS for ext in exts for kind in BAD_OUTPUTS
               if kind != "is-input" or _is_input_case(c, ext)]  # fmt: skip


@pytest.mark.parametrize(
    ("command", "ext", "kind"), WRITE_CASES, ids=[f"{c} <{k}{e}>" for c, e, k in WRITE_CASES]
)
def test_a_bad_output_is_one_line_and_touches_nothing(folder, capsys, command, ext, kind):
    _skip_without_its_extra(ext)
    out, command = _make_output(folder, kind, ext, command)
    args = [part.replace("{OUT}", str(out)).replace("{tmp}", str(folder))
            for part in command.split()]  # fmt: skip
    if sys_platform_has_no_proc() and kind == "unwritable":
        pytest.skip("no /proc here")
    _run(folder, capsys, args, (BAD_OUTPUTS[kind],))


def sys_platform_has_no_proc() -> bool:
    return not os.path.isdir("/proc/self")


GOOD_MODEL = {
    "unsprung_mass": "50.0", "sprung_mass": "400.0", "tyre_stiffness": "138200.0",
    "tyre_damping": "220.0", "suspension_stiffness": "19300.0", "suspension_damping": "2500.0",
}  # fmt: skip


def _model_text(**changes):
    values = GOOD_MODEL | changes
    return "[quarter_car]\n" + "".join(f"{k} = {v}\n" for k, v in values.items() if v is not None)


#: Model files a user could write: wrong values, wrong types, typos, wrong tables.
BAD_MODELS = {
    "negative-mass": _model_text(unsprung_mass="-50.0"),
    "zero-stiffness": _model_text(tyre_stiffness="0.0"),
    "nan": _model_text(sprung_mass="nan"),
    "inf": _model_text(sprung_mass="inf"),
    "text-value": _model_text(tyre_damping='"lots"'),
    "bool-value": _model_text(tyre_damping="true"),
    "missing-key": _model_text(tyre_damping=None),
    "typo-key": _model_text(tyre_damping=None) + "tyre_dampin = 220.0\n",
    "not-a-table": "quarter_car = 5\n",
    "no-table": "[quater_car]\nunsprung_mass = 50.0\n",
    "bad-toml": "[quarter_car\nunsprung_mass = 50.0\n",
    "override-not-table": _model_text() + "FL = 5\n",
    "bad-override": _model_text() + "[quarter_car.FL]\nsprung_mass = -1.0\n",
    "bad-nonlinear": _model_text() + "[nonlinear]\nbump_stop_gap = -0.01\n",
    "unknown-nonlinear": _model_text() + "[nonlinear]\nbumpstop = 1.0\n",
    "array-value": _model_text(sprung_mass="[400.0, 410.0]"),
    "binary": "\x00\x01\x02 not toml",
}
#: Gains files: wrong values and types.
BAD_GAINS = {
    "text-gain": '{"kp": "x", "ki": 0.0, "kd": 0.194}',
    "null-gain": '{"kp": null, "ki": 0.0, "kd": 0.194}',
    "nan-gain": '{"kp": NaN, "ki": 0.0, "kd": 0.194}',
    "inf-gain": '{"kp": 1e400, "ki": 0.0, "kd": 0.194}',
    "bool-gain": '{"kp": true, "ki": 0.0, "kd": 0.194}',
    "list": "[25.0, 0.0, 0.194]",
    "text": '"gains"',
    "typo": '{"kq": 25.0, "ki": 0.0, "kd": 0.194}',
    "bad-json": '{"kp": 25.0,',
    "bad-dt": '{"kp": 25.0, "ki": 0.0, "kd": 0.194, "dt": -1e-5}',
}

CONTENT_CASES = [(c, "model", k) for c in MODEL_READERS for k in BAD_MODELS] + [
    (c, "gains", k) for c in GAINS_READERS for k in BAD_GAINS
]


@pytest.mark.parametrize(
    ("command", "what", "kind"), CONTENT_CASES, ids=[f"{c} <{k}>" for c, _, k in CONTENT_CASES]
)
def test_a_bad_model_or_gains_file_is_one_line_naming_it(folder, capsys, command, what, kind):
    case = folder / f"content_{what}_{kind}"
    case.mkdir(exist_ok=True)
    if what == "model":
        bad = case / "model.toml"
        bad.write_text(BAD_MODELS[kind])
    else:
        bad = case / "gains.json"
        bad.write_text(BAD_GAINS[kind])
    _run(folder, capsys, _expand(command, folder, bad), (str(bad), bad.name))
