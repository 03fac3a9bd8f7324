"""The input and output contract, over every command: a catalogue of bad and awkward
inputs and outputs. Each case must end with its exit code and exactly one line on
stderr, no traceback, and every file that was there before unchanged, none added.

A case is (command line, exit code, a text the error line holds). ``{name}`` in a
command line is a file of the fixture folder (made below); ``{tmp}`` is the folder.
"""

from __future__ import annotations

import hashlib
import os
import sys

import numpy as np
import pytest

from equiroad.cli.app import main

FS = 1000.0


def _files(folder):
    out = {}
    import stat

    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            if os.path.islink(path):
                out[path] = f"link to {os.readlink(path)}"  # perhaps to nowhere
                continue
            if not stat.S_ISREG(os.stat(path).st_mode):
                out[path] = "not a regular file"  # a FIFO: opening it would wait
                continue
            with open(path, "rb") as handle:
                out[path] = hashlib.sha256(handle.read()).hexdigest()
    return out


@pytest.fixture
def folder(tmp_path):
    """Good and bad inputs, and files a careless command would overwrite."""
    import equiroad
    from equiroad.io.csv import write_csv

    t = np.arange(3000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t / 0.5, 0, 1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    write_csv(tmp_path / "m.csv", {"time": t, "accel_unsprung": accel})
    write_csv(tmp_path / "road.csv", {"time": t, "excitation": h})
    write_csv(tmp_path / "speed.csv", {"time": t, "speed": np.full(t.size, 15.0)})
    both = equiroad.simulate(h, FS)
    write_csv(tmp_path / "both.csv", {"time": t, "accel_unsprung": both.accel_unsprung,
                                      "accel_sprung": both.accel_sprung})  # fmt: skip
    os.symlink(tmp_path / "speed.csv", tmp_path / "speed_link.csv")
    os.link(tmp_path / "road.csv", tmp_path / "road_hard.csv")
    x = np.arange(0.0, 200.0, 0.05)
    write_csv(tmp_path / "profile.csv", {"distance": x, "elevation": 0.01 * np.sin(x)})
    (tmp_path / "existing.csv").write_text("precious\n")
    (tmp_path / "existing.png").write_bytes(b"precious")
    (tmp_path / "text.csv").write_text("hello world\n")
    (tmp_path / "empty.csv").write_text("")
    (tmp_path / "header_only.csv").write_text("time,accel_unsprung\n")
    (tmp_path / "ragged.csv").write_text("time,a\n0,1\n0.001\n0.002,3\n" * 5)
    (tmp_path / "long_header.csv").write_text("a" * 2_000_000 + "\n1\n")
    (tmp_path / "big.toml").write_text("[quarter_car]\nunsprung_mass = " + "9" * 400 + "\n")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    (tmp_path / "nonsense.rsp").write_bytes(b"\x00" * 2048)
    (tmp_path / "broken.mat").write_bytes(b"MATLAB 5.0 MAT-file" + b"\x00" * 200)
    from equiroad.io.recording import Channel, Recording
    from equiroad.io.rpc3 import write_rpc3

    write_rpc3(tmp_path / "ok.rsp", Recording([Channel("FL", accel, FS, "m/s2")]))
    raw = bytearray((tmp_path / "ok.rsp").read_bytes())
    key = raw.find(b"DELTA_T")
    raw[key + 32 : key + 128] = b"1e-320".ljust(96, b"\x00")
    (tmp_path / "tiny_dt.rsp").write_bytes(bytes(raw))
    fifo = tmp_path / "fifo.csv"
    if hasattr(os, "mkfifo"):
        os.mkfifo(fifo)
    (tmp_path / "nonlinear.toml").write_text(
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
        "[nonlinear]\ntyre_lift_off = true\n"
    )
    (tmp_path / "d1").mkdir()
    (tmp_path / "d1" / "m.csv").write_bytes((tmp_path / "m.csv").read_bytes())
    (tmp_path / "notable.toml").write_text("reconstruct = 5\n")
    (tmp_path / "letters.toml").write_text('[reconstruct]\ncolumns = "accel_unsprung"\n')
    (tmp_path / "dt.toml").write_text('[reconstruct]\ndt = "x"\n')
    (tmp_path / "loop.toml").write_text('[reconstruct]\nloop = ["explicit"]\n')
    car = (
        "[quarter_car]\nunsprung_mass = {m}\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
    )
    (tmp_path / "tiny.toml").write_text(car.format(m="1e-300"))
    (tmp_path / "scalars.toml").write_text(
        car.format(m="50.0") + "[nonlinear]\nspring_table = [1.0, 2.0, 3.0]\n"
    )
    (tmp_path / "huge_kp.json").write_text('{"kp": ' + "9" * 5000 + ', "ki": 0, "kd": 0.1}')
    (tmp_path / "deep.toml").write_text(
        "[reconstruct]\ncolumns = " + "[" * 100_000 + "]" * 100_000 + "\n"
    )
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "verification.json").write_text("{}")
    return tmp_path


CASES = [
    # files lost or overwritten
    ("reconstruct {m.csv} -o {existing.csv}", 2, "output file exists"),
    ("reconstruct {m.csv} -o {m.csv} --force", 2, "refusing to overwrite the input file"),
    ("classify {profile.csv} --figure {existing.png}", 2, "output file exists"),
    ("classify {profile.csv} --figure {profile.csv} --force", 2, "refusing to overwrite the input"),
    ("simulate {road.csv} -o {road.csv} --force", 2, "refusing to overwrite the input file"),
    # every input, not only the measured file: the speed file, the excitation, the model
    (
        "reconstruct {m.csv} -o {speed.csv} --speed-file {speed.csv} --force",
        2,
        "refusing to overwrite the input file",
    ),
    (
        "reconstruct {m.csv} -o {tmp}/h.csv --speed-file {speed.csv} --profile-out {speed.csv} "
        "--force",
        2,
        "refusing to overwrite the input file",
    ),
    (
        "reconstruct {m.csv} -o {speed_link.csv} --speed-file {speed.csv} --force",
        2,
        "refusing to overwrite the input file (",
    ),
    (
        "survey {m.csv} -o {speed.csv} --speed-file {speed.csv} --force",
        2,
        "refusing to overwrite the input file",
    ),
    (
        "drive {profile.csv} -o {speed.csv} --speed-file {speed.csv} --force",
        2,
        "refusing to overwrite the input file",
    ),
    (
        "identify {both.csv} --excitation {road.csv} -o {road.csv} --force",
        2,
        "refusing to overwrite the input file",
    ),
    (
        "identify {both.csv} --excitation {road.csv} -o {road_hard.csv} --force",
        2,
        "refusing to overwrite the input file (",
    ),
    ("convert {m.csv} {existing.csv}", 2, "output file exists"),
    (
        "reconstruct {m.csv} -o {tmp}/h.csv --report {tmp}/h.csv",
        2,
        "--report is a folder of its own",
    ),
    ("drive {profile.csv} -o {existing.csv} --speed 10", 2, "output file exists"),
    ("verify --out {out}", 2, "holds files equiroad did not write (verification.json)"),
    ("tune --out {out} --duration 2", 2, "holds files equiroad did not write"),
    ("tune --model {nonlinear.toml} --duration 2", 2, "the gain grid runs the linear quarter"),
    ("batch {m.csv} {d1}/m.csv --out {tmp}/b", 2, "would both be written to"),
    ("batch {m.csv} --out {tmp}/b --config {notable.toml}", 2, "reconstruct must be a table"),
    ("batch {m.csv} --out {tmp}/b --config {letters.toml}", 2, "columns: must be a list of"),
    ("batch {m.csv} --out {tmp}/b --config {dt.toml}", 2, "dt: must be a number above 0"),
    ("batch {m.csv} --out {tmp}/b --config {loop.toml}", 2, "loop: must be explicit or implicit"),
    # bad numbers and nested structures, whatever the file (issue 31)
    ("simulate {road.csv} -o {tmp}/s.csv --model {tiny.toml}", 2, "no vehicle's"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --model {scalars.toml}", 2, "[x, force] pairs"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --gains {huge_kp.json}", 2, "not a JSON gains file"),
    ("batch {m.csv} --out {tmp}/b --config {deep.toml}", 2, "nested too deep"),
    # bad inputs: one line each
    ("reconstruct {tmp}/missing.csv -o {tmp}/h.csv", 2, "no such file"),
    ("reconstruct {text.csv} -o {tmp}/h.csv", 2, "text.csv"),
    ("reconstruct {empty.csv} -o {tmp}/h.csv", 2, "empty file"),
    ("reconstruct {header_only.csv} -o {tmp}/h.csv", 2, "no data rows"),
    ("reconstruct {ragged.csv} -o {tmp}/h.csv", 2, "ragged.csv"),
    ("info {long_header.csv}", 2, "longer than"),
    ("info {nonsense.rsp}", 2, "nonsense.rsp"),
    ("info {broken.mat}", 2, "broken.mat"),
    ("info {tiny_dt.rsp}", 2, "tiny_dt.rsp"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --model {big.toml}", 2, "too large a number"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --gains {deep.json}", 2, "nested too deep"),
    ("iri {road.csv}", 2, "the IRI needs a profile"),
    # option values out of range, for every command that takes them
    ("verify --fs 0", 2, "sample rate"),
    ("verify --fs 1e9", 2, "at most"),
    ("road --iso-class C --length 100 --spacing 0.05 --seed -1 -o {tmp}/r.csv", 2, "seed"),
    ("road --iso-class C --length 100 --spacing 0.05 --waviness nan -o {tmp}/r.csv", 2, "waviness"),
    ("tune --seed -1", 2, "seed"),
    ("tune --duration 1e9", 2, "--duration"),
    ("tune --kp-range 1:100:1000 --ki-range 0:10:100 --kd-range 0:0.2:1000", 2, "gain sets"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --resample 1e9", 2, "--resample"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --method vrpc --dt 1e-9", 2, "steps per"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --speed 10 --profile-out {tmp}/p.xyz", 2, ".csv, .crg"),
    ("survey {m.csv} -o {tmp}/s.csv", 2, "give one speed"),
    ("reconstruct {m.csv} -o {tmp}/h.csv --speed-file {road.csv}", 2, "give it too"),
    ("drive {profile.csv} -o {tmp}/d.csv", 2, "give one speed"),
    # writes the file system refuses
    ("reconstruct {m.csv} -o /proc/equiroad-test.csv", 2, "cannot write"),
]
if hasattr(os, "mkfifo"):
    CASES.append(("info {fifo.csv}", 2, "is a FIFO"))
try:  # the scheduler's address is checked with Dask's own parser (the dask extra)
    import distributed  # noqa: F401

    CASES.append(("tune --scheduler not-an-address --duration 2", 2, "cannot connect"))
except ImportError:
    CASES.append(("tune --scheduler not-an-address --duration 2", 2, "pip install"))


def _expand(text, folder):
    out = []
    for part in text.split():
        if part.startswith("{") and "}" in part:
            inner, _, rest = part[1:].partition("}")
            part = str(folder if inner == "tmp" else folder / inner) + rest
        elif "{tmp}" in part:
            part = part.replace("{tmp}", str(folder))
        out.append(part)
    return out


@pytest.mark.parametrize(("command", "code", "says"), CASES, ids=[c[0] for c in CASES])
def test_the_contract(folder, capsys, command, code, says):
    args = _expand(command, folder)
    before = _files(folder)
    result = main(args)
    _, err = capsys.readouterr()
    lines = err.strip().splitlines()
    errors = [line for line in lines if line.startswith("equiroad: error: ")]
    assert result == code, err
    assert "Traceback" not in err
    assert len(errors) == 1 and says in errors[0], err
    assert all(line.startswith("equiroad: warning: ") for line in lines if line not in errors)
    assert _files(folder) == before  # nothing changed, nothing half-written, nothing added


def test_a_json_never_holds_infinity(folder, capsys):
    """An RPC III DELTA_T of 1e-320 was an infinite rate that info --json printed as
    `Infinity`; now the file is refused, and JSON is standard everywhere."""
    import json

    from equiroad.cli.common import emit_json

    emit_json({"rate": float("inf"), "nested": [float("nan"), 1.0]})
    text = capsys.readouterr().out
    assert json.loads(text) == {"rate": None, "nested": [None, 1.0]}
    assert "Infinity" not in text and "NaN" not in text


@pytest.mark.skipif(sys.platform != "linux", reason="uses /proc")
def test_a_failed_write_leaves_no_temporary_file(folder):
    """The atomic writer removes its temporary file when the write fails."""
    from equiroad.errors import InputError
    from equiroad.io.atomic import atomic_write

    target = folder / "x.csv"
    with pytest.raises(InputError, match="cannot write"), atomic_write(target) as handle:
        handle.write("a")
        raise OSError(28, "No space left on device")
    assert not target.exists()
    assert not [p for p in folder.iterdir() if p.name.startswith(".x.csv")]


@pytest.fixture
def small_disk(tmp_path):
    """A 64 KB file system (tmpfs), mounted for the test; skipped where mounting is not
    allowed (not root, or a container that forbids it)."""
    import subprocess

    mount = tmp_path / "small"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)],
                          capture_output=True)  # fmt: skip
    if done.returncode != 0:
        pytest.skip(f"cannot mount a small file system here ({done.stderr.decode().strip()})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", str(mount)], capture_output=True)


@pytest.mark.parametrize("suffix", [".csv", ".rsp", ".mat", ".h5"])
def test_a_full_disk_is_one_line_and_leaves_nothing(folder, small_disk, capsys, suffix):
    """60 s at 1 kHz does not fit in 64 KB, in any format."""
    if suffix == ".h5":
        pytest.importorskip("h5py", reason="needs the hdf5 extra")
    import equiroad
    from equiroad.io.csv import write_csv

    t = np.arange(60_000) / FS
    accel = equiroad.simulate(0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t, 0, 1), FS)
    source = write_csv(folder / "long.csv", {"time": t, "accel_unsprung": accel.accel_unsprung})
    code = main(["reconstruct", str(source), "-o", str(small_disk / f"h{suffix}"), "--record",
                 "from-rest"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("equiroad: error: ")]
    assert code == 2 and len(errors) == 1 and "cannot write" in errors[0], err
    assert list(small_disk.iterdir()) == []  # nothing partial left behind


def test_a_read_only_file_system_is_one_line(folder, small_disk, capsys):
    import subprocess

    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    code = main(["reconstruct", str(folder / "m.csv"), "-o", str(small_disk / "h.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("equiroad: error: ")]
    assert code == 2 and len(errors) == 1, err
    assert "Read-only file system" in errors[0] or "cannot write" in errors[0]


def test_a_record_of_eight_samples_is_reconstructed_not_a_traceback(folder, capsys):
    from equiroad.io.csv import write_csv

    t = np.arange(8) / FS
    short = write_csv(folder / "eight.csv", {"time": t, "accel_unsprung": np.sin(t)})
    code = main(["reconstruct", str(short), "-o", str(folder / "e.csv")])
    out, err = capsys.readouterr()
    assert code == 0 and "Traceback" not in err, err
    assert "evidence: unchecked" in out  # 8 ms say nothing of the model


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_batch_with_a_fifo_does_not_wait_for_it(folder, capsys):
    """The FIFO is that file's error; the other file is reconstructed; exit 1."""
    import threading

    done = {}
    worker = threading.Thread(target=lambda: done.setdefault("code", main(
        ["batch", str(folder / "m.csv"), str(folder / "fifo.csv"), "--out",
         str(folder / "b")])), daemon=True)  # fmt: skip
    worker.start()
    worker.join(120)
    assert not worker.is_alive(), "the batch waited on the FIFO"
    assert done["code"] == 1
    assert "is a FIFO" in capsys.readouterr().out


def test_tune_on_a_full_disk_leaves_no_half_folder(small_disk, capsys):
    """The grid's errors fit in 64 KB and its heat maps do not: one line, and neither
    errors.csv nor errors.npz is left in a half-written folder."""
    pytest.importorskip("matplotlib")
    out = small_disk / "tuned"
    code = main(["tune", "--out", str(out), "--duration", "2", "--kp-range", "10:30:3",
                 "--ki-range", "0:0:1", "--kd-range", "0.1:0.19:3"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("equiroad: error: ")]
    assert code == 2 and len(errors) == 1 and "cannot write" in errors[0], err
    assert list(small_disk.iterdir()) == []


def test_a_read_only_report_folder_is_refused_before_the_output_is_written(
    folder, small_disk, capsys
):
    """--report on a read-only file system: a traceback, and -o was written by the
    command that then failed."""
    import subprocess

    report = small_disk / "rep"
    report.mkdir()
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    out = folder / "h_ro.csv"
    code = main(["reconstruct", str(folder / "m.csv"), "-o", str(out), "--report", str(report)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--report: cannot write there" in err[0], err
    assert not out.exists()


def test_a_full_disk_when_the_batch_takes_its_lock_is_one_line(folder, small_disk, capsys):
    """The lock could not be written: a traceback, and an empty lock file left."""
    fd = os.open(small_disk / "filler", os.O_WRONLY | os.O_CREAT)
    try:  # fill the 64 KB
        while os.write(fd, b"\0" * 4096):
            pass
    except OSError:
        pass
    finally:
        os.close(fd)
    out = small_disk / "out"
    code = main(["batch", str(folder / "m.csv"), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    errors = [line for line in err if line.startswith("equiroad: error: ")]
    assert code == 2 and len(errors) == 1, err
    assert "Traceback" not in "\n".join(err)
    left = [p.name for p in out.rglob("*")] if out.exists() else []
    assert not [n for n in left if "lock" in n], left
