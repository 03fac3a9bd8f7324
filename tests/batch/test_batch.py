import json

import numpy as np
import pytest

import equiroad
from equiroad.batch.run import run_batch
from equiroad.cli.app import main
from equiroad.io.csv import write_csv
from equiroad.io.formats import read_recording

CONFIG = """[quarter_car]
unsprung_mass = 50
sprung_mass = 400
tyre_stiffness = 138200
tyre_damping = 220
suspension_stiffness = 19300
suspension_damping = 2500
[reconstruct]
columns = ["FL", "FR"]
kp = 40.0
output_format = "{fmt}"
"""


@pytest.fixture
def files(tmp_path):
    fs = 500.0
    t = np.arange(1500) / fs
    paths = []
    for i in range(3):
        cols = {"time": t}
        for j, name in enumerate(("FL", "FR")):
            h = 0.002 * np.sin(2 * np.pi * (2 + i + j) * t)
            cols[name] = equiroad.simulate(h, fs).accel_unsprung
        paths.append(write_csv(tmp_path / f"run{i}.csv", cols))
    bad = tmp_path / "broken.csv"
    bad.write_text("time,FL,FR\n0,1\n")
    return [*paths, bad]


def test_batch_runs_resumes_and_skips_bad_files(capsys, files, tmp_path):
    config = tmp_path / "batch.toml"
    config.write_text(CONFIG.format(fmt="csv"))
    out = tmp_path / "out"
    args = ["batch", *map(str, files), "-o", str(out), "--config", str(config), "--json"]
    assert main(args) == 1  # one file failed: every file tried, the exit code says it
    first = json.loads(capsys.readouterr().out)
    statuses = [f["status"] for f in first["files"]]
    assert statuses[:3] == ["ok", "ok", "ok"] and statuses[3].startswith("error:")
    assert "broken.csv" in statuses[3] and first["failed"] == 1
    result = read_recording(out / "run0_excitation.csv")
    assert "excitation_FL" in result.names() and "excitation_FR" in result.names()
    summary = (out / "summary.csv").read_text().splitlines()
    assert summary[0] == (
        "file,config,config_digest,channel,evidence,duration_s,rms_accel_error_m_s2,rms_excitation_m,"
        "resimulated_accel_error_pct,excitation_ptp_m,drift,status"
    )
    assert len(summary) == 1 + 3 * 2 + 1
    # second run: finished outputs are skipped, and the summary keeps their statuses
    assert main(args) == 1
    second = json.loads(capsys.readouterr().out)
    assert [f["status"] for f in second["files"]][:3] == ["skipped (up to date)"] * 3
    assert (out / "summary.csv").read_text().splitlines() == summary
    # a changed config is new work, and its rows join the first config's
    config.write_text(CONFIG.format(fmt="csv").replace("kp = 40.0", "kp = 30.0"))
    assert main(args) == 1
    third = json.loads(capsys.readouterr().out)
    assert [f["status"] for f in third["files"]][:3] == ["ok", "ok", "ok"]
    accumulated = (out / "summary.csv").read_text().splitlines()
    assert len(accumulated) == 1 + 2 * (3 * 2 + 1)
    assert len({line.split(",")[2] for line in accumulated[1:]}) == 2  # two config digests


def test_batch_on_dask_equals_local(files, tmp_path):
    distributed = pytest.importorskip("distributed", reason="needs the dask extra")
    config = tmp_path / "batch.toml"
    config.write_text(CONFIG.format(fmt="rpc3"))
    from equiroad.executors import open_executor

    with open_executor(max_workers=2) as pool:
        local = (
            run_batch(files[:2], tmp_path / "local", config, executor=pool)
            if (tmp_path / "local").mkdir() is None
            else None
        )
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        with open_executor(cluster.scheduler_address) as executor:
            (tmp_path / "dask").mkdir()
            remote = run_batch(files[:2], tmp_path / "dask", config, executor=executor)
    for a, b in zip(local, remote, strict=True):
        assert a["channels"] == b["channels"]
    drive = read_recording(tmp_path / "dask" / "run0_excitation.drv")
    assert drive.metadata["TIME_TYPE"] == "DRIVE" and drive.names() == ["FL", "FR"]


def test_bad_config_is_a_clear_error(capsys, files, tmp_path):
    config = tmp_path / "batch.toml"
    config.write_text("[reconstruct]\nspeed = 3\n")
    code = main(["batch", str(files[0]), "-o", str(tmp_path / "o"), "--config", str(config)])
    assert code == 2 and "[reconstruct]: unknown key 'speed'" in capsys.readouterr().err


def test_batch_config_names_a_separate_model_file(capsys, files, tmp_path):
    models = tmp_path / "cars"
    models.mkdir()
    car = models / "heavy.toml"
    car.write_text(
        CONFIG.split("[reconstruct]")[0].replace("sprung_mass = 400", "sprung_mass = 600")
    )
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\ncolumns = ["FL"]\nmodel = "cars/heavy.toml"\n')
    out = tmp_path / "out"
    args = ["batch", str(files[0]), "-o", str(out), "--config", str(config), "--json"]
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)["files"][0]
    # the same run with the model tables inside the config gives the same numbers
    inline = tmp_path / "inline.toml"
    inline.write_text(car.read_text() + '[reconstruct]\ncolumns = ["FL"]\n')
    args2 = ["batch", str(files[0]), "-o", str(tmp_path / "out2"), "--config", str(inline)]
    assert main([*args2, "--json"]) == 0
    same = json.loads(capsys.readouterr().out)["files"][0]
    assert first["channels"] == same["channels"]
    # the paper's car gives other numbers: the model file was used
    plain = tmp_path / "plain.toml"
    plain.write_text('[reconstruct]\ncolumns = ["FL"]\n')
    args3 = ["batch", str(files[0]), "-o", str(tmp_path / "out3"), "--config", str(plain)]
    assert main([*args3, "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)["files"][0]
    assert paper["channels"][0]["rms_accel_error"] != first["channels"][0]["rms_accel_error"]
    # editing the model file is new work, not "up to date"
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["files"][0]["status"].startswith("skipped")
    car.write_text(car.read_text().replace("sprung_mass = 600", "sprung_mass = 650"))
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["files"][0]["status"] == "ok"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[reconstruct]\nmodel = "nowhere.toml"\n', "model file 'nowhere.toml' not found"),
        ("[reconstruct]\nmodel = 3\n", "model: must be a file name"),
        (CONFIG.format(fmt="csv") + 'model = "x.toml"\n', "give one"),
    ],
)
def test_batch_model_key_errors(capsys, files, tmp_path, text, message):
    config = tmp_path / "batch.toml"
    config.write_text(text)
    code = main(["batch", str(files[0]), "-o", str(tmp_path / "out"), "--config", str(config)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "batch.toml" in err


@pytest.mark.parametrize("fmt", ["csv", "rpc3", "mat", "mat73", "hdf5", "mdf", "tdms"])
def test_batch_writes_every_writable_format(files, tmp_path, fmt):
    """The config's output_format takes every format the registry can write."""
    import importlib.util

    from equiroad.io.registry import file_format, writable_format_names

    assert fmt in writable_format_names()
    extra_package = {"hdf5": "h5py", "mdf": "asammdf", "tdms": "nptdms"}.get(file_format(fmt).extra)
    if extra_package and importlib.util.find_spec(extra_package) is None:
        pytest.skip(f"needs {extra_package} (equiroad[{file_format(fmt).extra}])")
    config = tmp_path / "batch.toml"
    config.write_text(CONFIG.format(fmt=fmt))
    out = tmp_path / "out"
    out.mkdir()
    (result,) = run_batch(files[:1], out, config)
    assert result["status"] == "ok", result
    written = read_recording(result["output"], fmt)
    expected = ["FL", "FR"] if fmt == "rpc3" else ["excitation_FL", "excitation_FR"]
    assert [n for n in written.names() if n.startswith("excitation") or fmt == "rpc3"] == expected


def test_batch_config_refuses_an_option_of_another_method(files, tmp_path, capsys):
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\nmethod = "inverse"\nkp = 40.0\n')
    code = main(["batch", str(files[0]), "--out", str(tmp_path / "o"), "--config", str(config)])
    err = capsys.readouterr().err
    assert code == 2 and "unknown key 'kp' for method 'inverse'" in err and "highpass_hz" in err
    assert not (tmp_path / "o").exists()  # refused before any folder is made


def test_the_default_method_follows_the_model(tmp_path):
    """Without a method: the causal inverse for a linear car, vrpc for a nonlinear one or
    when vrpc's gains are given (issue 13)."""
    from equiroad.batch.run import load_config
    from equiroad.errors import ConfigError

    car = (
        "[quarter_car]\nunsprung_mass = 50.0\nsprung_mass = 400.0\ntyre_stiffness = 138200.0\n"
        "tyre_damping = 220.0\nsuspension_stiffness = 19300.0\nsuspension_damping = 2500.0\n"
    )
    linear = tmp_path / "linear.toml"
    linear.write_text(car + '[reconstruct]\nrecord = "from-rest"\n')
    assert load_config(linear)[0]["method"] == "inverse"
    gains = tmp_path / "gains.toml"
    gains.write_text(car + "[reconstruct]\nkp = 40.0\n")
    assert load_config(gains)[0]["method"] == "vrpc"
    nonlinear = tmp_path / "nonlinear.toml"
    nonlinear.write_text(car + "[nonlinear]\ntyre_lift_off = true\n")
    assert load_config(nonlinear)[0]["method"] == "vrpc"
    bad = tmp_path / "bad.toml"
    bad.write_text('[reconstruct]\nrecord = "parked"\n')
    with pytest.raises(ConfigError, match=r"bad\.toml: \[reconstruct\]: record: must be"):
        load_config(bad)


def test_batch_carries_the_held_out_check_into_the_summary(tmp_path):
    """``validate`` in the config: each file's first channel re-simulated against its body
    channel, the figures as columns of summary.csv (validate_<response>_<figure>)."""
    fs = 500.0
    t = np.arange(6000) / fs
    h = 0.003 * np.sin(2 * np.pi * 3 * t) * np.clip(t, 0, 1) * np.clip(t[-1] - t, 0, 1)
    r = equiroad.simulate(h, fs)
    src = write_csv(tmp_path / "drive.csv", {"time": t, "accel_unsprung": r.accel_unsprung,
                                             "body": r.accel_sprung})  # fmt: skip
    config = tmp_path / "batch.toml"
    config.write_text('[reconstruct]\nrecord = "from-rest"\nvalidate = ["accel_sprung=body"]\n'
                      "damage_slope = 4\n")  # fmt: skip
    assert main(["batch", str(src), "-o", str(tmp_path / "out"), "--config", str(config)]) == 0
    lines = (tmp_path / "out" / "summary.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert "validate_accel_sprung_in_band_error_pct" in header
    row = dict(zip(header, lines[1].split(","), strict=True))
    assert float(row["validate_accel_sprung_correlation"]) > 0.9999
    assert float(row["validate_accel_sprung_damage_ratio"]) == pytest.approx(1.0, abs=0.01)
    config.write_text('[reconstruct]\nvalidate = ["body"]\n')
    with pytest.raises(equiroad.ConfigError, match="validate: unknown response 'body'"):
        run_batch([src], tmp_path / "out2", config)


def test_a_foreign_file_with_an_outputs_name_is_kept(capsys, files, tmp_path):
    """In a folder of ours, a file with an output's name that equiroad did not write
    (no record beside it) is that job's error and stays as it was; --force replaces it."""
    out, config = tmp_path / "out", tmp_path / "batch.toml"
    config.write_text(CONFIG.format(fmt="csv"))
    args = ["batch", str(files[0]), str(files[1]), "--out", str(out), "--json", "--config",
            str(config)]  # fmt: skip
    assert main(args) == 0
    capsys.readouterr()
    foreign = out / "run1_excitation.csv"
    (out / "run1_excitation.csv.json").unlink()
    foreign.write_text("someone else's\n")
    assert main(args) == 1  # one of two failed
    statuses = [f["status"] for f in json.loads(capsys.readouterr().out)["files"]]
    assert statuses[0] == "skipped (up to date)"
    assert statuses[1].startswith("error:") and "did not write" in statuses[1]
    assert "--force" in statuses[1]
    assert foreign.read_text() == "someone else's\n"
    assert main([*args, "--force"]) == 0
    statuses = [f["status"] for f in json.loads(capsys.readouterr().out)["files"]]
    assert statuses == ["skipped (up to date)", "ok"]
    assert "excitation_FL" in read_recording(foreign).names()


def test_an_output_killed_before_its_final_record_is_still_ours(capsys, files, tmp_path):
    """The record is written, marked pending, before the output: a kill between the
    output's rename and the final record leaves an output that is known as ours, and
    the next run redoes that job instead of refusing or skipping it."""
    out, config = tmp_path / "out", tmp_path / "batch.toml"
    config.write_text(CONFIG.format(fmt="csv"))
    args = ["batch", str(files[0]), "--out", str(out), "--json", "--config", str(config)]
    assert main(args) == 0
    capsys.readouterr()
    record = out / "run0_excitation.csv.json"
    done = json.loads(record.read_text())
    record.write_text(json.dumps({k: done[k] for k in ("input_digest", "config_digest")}
                                 | {"pending": True}))  # fmt: skip
    assert main(args) == 0
    statuses = [f["status"] for f in json.loads(capsys.readouterr().out)["files"]]
    assert statuses == ["ok"]
    assert "pending" not in json.loads(record.read_text())
