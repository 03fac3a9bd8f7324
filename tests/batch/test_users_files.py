"""A user's files are never lost: a batch with --force into a folder of theirs keeps their
own ``.tmp`` files and leaves the folder theirs; workers that run in another working
folder (or see other files) read and write the batch's files, or refuse, never others."""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import equiroad
from equiroad.batch.run import batch_to
from equiroad.cli.app import main
from equiroad.io.atomic import OUT_MARKER, is_our_temporary
from equiroad.io.csv import read_csv, write_csv

FS = 1000.0


def _drive(path: Path, freq_hz: float = 3.0, overwrite: bool = False) -> Path:
    t = np.arange(2000) / FS
    h = 0.003 * np.sin(2 * np.pi * freq_hz * t) * np.clip(t / 0.5, 0, 1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    return write_csv(path, {"time": t, "accel_unsprung": accel}, overwrite=overwrite)


def test_force_into_a_users_folder_keeps_their_tmp_files(tmp_path, capsys):
    source = _drive(tmp_path / "r.csv")
    mine = tmp_path / "thesis"
    (mine / "drafts").mkdir(parents=True)
    theirs = {
        mine / ".thesis.tex.tmp": "chapter 1",
        mine / "drafts" / ".notes.tmp.1": "notes",
        mine / ".r_excitation.csv.tmp": "a name like ours, but not ours",
        mine / "drafts" / ".x.equiroad-abcdef12.tmp": "in a subfolder of theirs",
    }
    for path, text in theirs.items():
        path.write_text(text)
    assert main(["batch", str(source), "--out", str(mine)]) == 2  # refused without --force
    assert main(["batch", str(source), "--out", str(mine), "--force"]) == 0, capsys.readouterr()
    for path, text in theirs.items():
        assert path.read_text() == text
    assert (mine / "r_excitation.csv").is_file()
    assert not (mine / OUT_MARKER).exists()  # still their folder
    assert main(["batch", str(source), "--out", str(mine)]) == 2
    assert "holds files equiroad did not write" in capsys.readouterr().err


def test_only_our_temporary_names_are_ours():
    assert is_our_temporary(".r_excitation.csv.equiroad-k2j4h5l6.tmp")
    assert is_our_temporary(".drive.mf4.equiroad-0a1b2c3d.tmp.mf4")
    for name in (".thesis.tex.tmp", ".notes.tmp.1", ".r.csv.abc123.tmp", "r.equiroad-x.tmp",
                 ".equiroad-lock", ".a.equiroad-ab.tmp"):  # fmt: skip
        assert not is_our_temporary(name), name


def _move_to(folder: str) -> None:
    os.chdir(folder)


def test_workers_in_another_working_folder_read_and_write_the_batchs_files(tmp_path):
    """The same layout in the workers' folder, with other data: the batch's files are read
    and written all the same (the jobs carry absolute paths)."""
    here, there = tmp_path / "here", tmp_path / "there"
    for folder, freq in ((here, 3.0), (there, 7.0)):
        (folder / "data").mkdir(parents=True)
        _drive(folder / "data" / "r.csv", freq)
    os.chdir(here)
    try:
        with ProcessPoolExecutor(1, initializer=_move_to, initargs=(str(there),)) as pool:
            done = batch_to([Path("data/r.csv")], Path("out"), executor=pool)
    finally:
        os.chdir(tmp_path)
    assert done["failed"] == 0
    assert (here / "out" / "r_excitation.csv").is_file()
    assert not (there / "out").exists()
    local = batch_to([here / "data" / "r.csv"], tmp_path / "local")
    assert local["failed"] == 0
    ours = read_csv(here / "out" / "r_excitation.csv")
    again = read_csv(tmp_path / "local" / "r_excitation.csv")
    assert list(ours.columns) == list(again.columns)
    for name, values in ours.columns.items():
        np.testing.assert_array_equal(values, again.columns[name])


class _OtherDisk(ProcessPoolExecutor):
    """Workers that see another file at the batch's path (another host's disk): the
    file is replaced between the batch making its jobs and a worker running one."""

    def submit(self, fn, /, *args, **kwargs):
        job = args[0]
        _drive(Path(job["where"]["input"]), 9.0, overwrite=True)
        return super().submit(fn, *args, **kwargs)


def test_a_worker_that_sees_other_files_refuses(tmp_path):
    source = _drive(tmp_path / "r.csv")
    with _OtherDisk(1) as pool:
        done = batch_to([source], tmp_path / "out", executor=pool)
    assert done["failed"] == 1
    status = done["files"][0]["status"]
    assert status.startswith("error: the worker on ") and "sees another file" in status
    assert not (tmp_path / "out" / "r_excitation.csv").exists()


def test_an_input_whose_name_is_not_utf8_is_listed_as_it_is_and_resumes(tmp_path, capsys):
    """summary.csv raised UnicodeEncodeError (a traceback, no summary); read back, the
    resume refused the summary it had written."""
    folder = tmp_path / "in"
    folder.mkdir()
    name = os.fsdecode(b"r\xe9cord.csv")
    source = _drive(folder / name)
    out = tmp_path / "out"
    assert main(["batch", str(source), "--out", str(out)]) == 0, capsys.readouterr().err
    summary = (out / "summary.csv").read_bytes()
    assert b"r\xe9cord.csv" in summary
    assert main(["batch", str(source), "--out", str(out)]) == 0, capsys.readouterr().err
    assert (out / "summary.csv").read_bytes().count(b"r\xe9cord.csv") == 1


def test_a_resume_redoes_an_output_cut_short(tmp_path, capsys):
    """A truncated output was kept as up to date (its record matched the input)."""
    source = _drive(tmp_path / "r.csv")
    out = tmp_path / "out"
    assert main(["batch", str(source), "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    written = out / "r_excitation.csv"
    whole = written.read_bytes()
    written.write_bytes(whole[: len(whole) // 2])
    assert main(["batch", str(source), "--out", str(out), "--json"]) == 0
    import json

    (row,) = json.loads(capsys.readouterr().out)["files"]
    assert row["status"] == "ok" and written.read_bytes() == whole
    assert main(["batch", str(source), "--out", str(out), "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["files"]
    assert row["status"] == "skipped (up to date)"


def test_a_config_reads_a_loggers_csv_by_its_own_time_column(tmp_path, capsys):
    """A German logger's CSV (semicolons, decimal commas, the time column ``Zeit``): the
    config's time_column, delimiter and decimal read it, as the command line's flags do;
    a misspelt key is refused by its name."""
    t = np.arange(2000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3.0 * t) * np.clip(t / 0.5, 0, 1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    rows = [f"{a:.6f};{b:.8f}".replace(".", ",") for a, b in zip(t, accel, strict=True)]
    source = tmp_path / "fahrt.csv"
    source.write_text("Zeit;accel_unsprung\n" + "\n".join(rows) + "\n")
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\ntime_column = "Zeit"\ndelimiter = ";"\ndecimal = ","\n')
    out = tmp_path / "out"
    assert main(["batch", str(source), "-o", str(out), "--config", str(config)]) == 0, (
        capsys.readouterr().err
    )
    written = read_csv(out / "fahrt_excitation.csv")
    assert written.columns["excitation_accel_unsprung"].size == 2000
    config.write_text('[reconstruct]\ntime_colum = "Zeit"\n')
    assert main(["batch", str(source), "-o", str(tmp_path / "o2"), "--config", str(config)]) == 2
    assert "time_colum" in capsys.readouterr().err


def test_a_config_gives_the_files_format(tmp_path, capsys):
    """A logger's CSV named .txt: the config's input_format reads it, as --format does;
    a format no reader has is refused by its name."""
    t = np.arange(2000) / FS
    h = 0.003 * np.sin(2 * np.pi * 3.0 * t) * np.clip(t / 0.5, 0, 1)
    accel = equiroad.simulate(h, FS).accel_unsprung
    source = tmp_path / "drive.txt"
    source.write_text("time,accel_unsprung\n" + "\n".join(
        f"{a:.6f},{b:.8f}" for a, b in zip(t, accel, strict=True)) + "\n")  # fmt: skip
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\ninput_format = "csv"\nrecord = "from-rest"\n')
    out = tmp_path / "out"
    assert main(["batch", str(source), "-o", str(out), "--config", str(config)]) == 0, (
        capsys.readouterr().err
    )
    assert read_csv(out / "drive_excitation.csv").columns["excitation_accel_unsprung"].size == 2000
    config.write_text('[reconstruct]\ninput_format = "xls"\n')
    assert main(["batch", str(source), "-o", str(tmp_path / "o2"), "--config", str(config)]) == 2
    assert "input_format 'xls'" in capsys.readouterr().err
