"""The error hierarchy: no bare builtin exception escapes to a user; messages say how."""

from __future__ import annotations

import ast
import builtins
from pathlib import Path

import pytest

from equiroad.errors import InputError, MissingDependency

SRC = Path(__file__).resolve().parents[1] / "src" / "equiroad"
BUILTIN_ERRORS = {
    name
    for name, value in vars(builtins).items()
    if isinstance(value, type) and issubclass(value, BaseException)
}
#: (file relative to src/equiroad, exception): raised on purpose, never reaching a user.
ALLOWED = {
    # module __getattr__ must raise AttributeError for names it does not have (PEP 562)
    ("_lazy.py", "AttributeError"),
}


def bare_raises(root: Path = SRC) -> list[tuple[str, int, str]]:
    """Every ``raise Name(...)`` of a builtin exception in the package's source."""
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        for node in ast.walk(ast.parse(path.read_text(), rel)):
            if not isinstance(node, ast.Raise) or node.exc is None:
                continue
            target = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            name = target.id if isinstance(target, ast.Name) else None
            if name in BUILTIN_ERRORS and (rel, name) not in ALLOWED:
                found.append((rel, node.lineno, name))
    return found


def test_no_bare_builtin_raise_in_the_package():
    assert bare_raises() == []


def test_the_walker_finds_a_bare_raise(tmp_path):
    # the check itself can fail: a module with a bare ValueError is reported
    (tmp_path / "bad.py").write_text("def f():\n    raise ValueError('x')\n")
    assert bare_raises(tmp_path) == [("bad.py", 2, "ValueError")]


def test_input_error_names_the_parameter():
    exc = InputError("must be positive, got -1.0", parameter="length_m")
    assert str(exc) == "length_m: must be positive, got -1.0"
    assert exc.parameter == "length_m" and exc.detail == "must be positive, got -1.0"
    assert exc.exit_code == 2 and isinstance(exc, ValueError)


def test_missing_dependency_gives_the_pip_line():
    exc = MissingDependency("h5py", "hdf5", "HDF5 files")
    assert str(exc) == 'HDF5 files: h5py is not installed (pip install "equiroad[hdf5]")'
    assert exc.exit_code == 2 and isinstance(exc, ImportError)


def test_optional_import_of_a_missing_package():
    from equiroad.dependencies import optional_import

    with pytest.raises(MissingDependency, match=r'pip install "equiroad\[nope\]"'):
        optional_import("equiroad_no_such_package", "nope", "Imaginary files")


def test_a_missing_reader_package_is_that_error(tmp_path, monkeypatch):
    import sys

    from equiroad.io.formats import read_recording

    monkeypatch.setitem(sys.modules, "nptdms", None)  # import fails as if not installed
    (tmp_path / "x.tdms").write_bytes(b"TDSm")
    with pytest.raises(MissingDependency, match=r"x\.tdms: TDMS files: nptdms is not installed"):
        read_recording(tmp_path / "x.tdms")


@pytest.mark.parametrize("suffix", [".h5", ".mf4", ".tdms"])
def test_a_missing_writer_package_names_the_file(tmp_path, monkeypatch, suffix):
    import sys

    import numpy as np

    from equiroad.io.formats import write_recording
    from equiroad.io.recording import Channel, Recording

    for package in ("h5py", "asammdf", "nptdms"):
        monkeypatch.setitem(sys.modules, package, None)
    with pytest.raises(MissingDependency, match=rf"out{suffix}: .* is not installed") as caught:
        write_recording(tmp_path / f"out{suffix}", Recording([Channel("a", np.zeros(10), 10.0)]))
    assert caught.value.install.startswith("pip install")
    assert not list(tmp_path.iterdir())


def test_a_missing_opencrg_names_the_road_file(tmp_path, monkeypatch):
    import sys

    from equiroad.io.opencrg import read_crg_profile

    monkeypatch.setitem(sys.modules, "pyopencrg", None)
    with pytest.raises(MissingDependency, match=r"road.crg: OpenCRG road surfaces: pyopencrg"):
        read_crg_profile(tmp_path / "road.crg")


def test_library_parameters_and_cli_flags(capsys):
    from equiroad.cli.app import main
    from equiroad.road.iso8608 import road_profile

    with pytest.raises(InputError, match=r"^spacing_m: must be a positive number"):
        road_profile(10.0, 0.0, 1e-4)
    code = main(["road", "--gd", "1e-4", "--length", "10", "--spacing", "0", "-o", "x.csv"])
    assert code == 2
    assert capsys.readouterr().err == (
        "equiroad: error: --spacing: must be a positive number, got 0.0\n"
    )


def test_the_library_says_overwrite_true_and_the_cli_says_force(tmp_path, capsys):
    import numpy as np

    import equiroad
    from equiroad.cli.app import main

    rec = equiroad.reconstruct(np.zeros(500), 500.0, method="inverse")
    path = rec.save(tmp_path / "r.csv")
    with pytest.raises(InputError, match=r"output file exists \(overwrite=True replaces it\)"):
        rec.save(path)
    rec.save(path, overwrite=True)
    code = main(["road", "--iso-class", "C", "--length", "10", "--spacing", "0.1", "-o", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and err.endswith("output file exists (--force replaces it)\n")
    assert "overwrite" not in err
