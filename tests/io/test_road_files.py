"""Road files for simulation tools: OpenCRG surfaces written and read back, checked
against a second implementation (the OpenCRG C API's bindings), and Adams 2-D roads."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.cli.app import main
from equiroad.errors import InputError
from equiroad.io.rdf import read_rdf, write_rdf

pytest.importorskip("pyopencrg", reason="needs the opencrg extra (pip install equiroad[opencrg])")

from equiroad.io.opencrg import EDGE_MARGIN_M, read_crg_profile, write_crg

X = np.arange(0.0, 100.0, 0.05)
LEFT = 0.01 * np.sin(2 * np.pi * 0.2 * X)
RIGHT = 0.005 * np.cos(2 * np.pi * 0.3 * X)


def test_two_tracks_round_trip_with_the_lateral_interpolation(tmp_path):
    """At each track its profile (measured: to 1.4e-16 m, full precision); half way, the
    mean (the format is linear in v); beyond the outer tracks flat for the margin."""
    path = write_crg(tmp_path / "road.crg", 0.05, {0.75: LEFT, -0.75: RIGHT})
    for lateral, expected in ((0.75, LEFT), (-0.75, RIGHT), (0.0, 0.5 * (LEFT + RIGHT)),
                              (0.375, 0.75 * LEFT + 0.25 * RIGHT),
                              (0.75 + EDGE_MARGIN_M, LEFT)):  # fmt: skip
        u, z = read_crg_profile(path, lateral)
        assert_allclose(u, X - X[0], atol=1e-9)
        assert_allclose(z, expected, atol=1e-12)
    with pytest.raises(InputError, match="no section at v = 2"):
        read_crg_profile(path, 2.0)


def test_one_track_is_the_same_across(tmp_path):
    path = write_crg(tmp_path / "road.crg", 0.05, {0.0: LEFT})
    for lateral in (-0.5, 0.0, 0.5):
        assert_allclose(read_crg_profile(path, lateral)[1], LEFT, atol=1e-12)
    with pytest.raises(InputError, match="exists"):
        write_crg(path, 0.05, {0.0: LEFT})


def test_our_reading_and_writing_agree_with_the_c_api(tmp_path, reference_data):
    """pycrg (the OpenCRG C API) reads the Belgian block and our written surface as we
    do: the same shape to 1e-9 m (the C API puts the reference line's start at z = 0, a
    constant offset of 2.13 m on the Belgian block)."""
    pycrg = pytest.importorskip("pycrg", reason="needs the C API bindings (pip install pycrg)")
    belgian = reference_data / "opencrg-belgian-block" / "belgian_block.crg"
    ours = write_crg(tmp_path / "road.crg", 0.05, {0.75: LEFT, -0.75: RIGHT})
    for path, laterals in ((belgian, (-1.2, 0.0, 0.3, 1.0)), (ours, (-0.75, 0.0, 0.5))):
        surface = pycrg.RoadSurface.open(str(path))
        try:
            u_start = surface.u_range()[0]
            for lateral in laterals:
                u, z = read_crg_profile(path, lateral)
                theirs = np.asarray(surface.uv_to_z_many(u + u_start, np.full(u.size, lateral)))
                assert_allclose(theirs - theirs[0], z - z[0], atol=1e-9)
        finally:
            surface.close()


def test_an_adams_road_round_trip(tmp_path):
    path = write_rdf(tmp_path / "road.rdf", X, LEFT, RIGHT)
    text = path.read_text()
    assert "METHOD    = '2D'" in text and "ROAD_TYPE = 'poly_line'" in text
    x, left, right = read_rdf(path)
    assert_allclose(x, X)
    assert_allclose(left, LEFT, atol=1e-11)
    assert_allclose(right, RIGHT, atol=1e-11)
    millimetres = tmp_path / "mm.rdf"
    millimetres.write_text(text.replace("LENGTH = 'meter'", "LENGTH = 'millimeter'"))
    assert_allclose(read_rdf(millimetres)[1], 1e-3 * LEFT, atol=1e-14)
    flat = tmp_path / "flat.rdf"
    flat.write_text(text.replace("'poly_line'", "'flat'"))
    with pytest.raises(InputError, match="not a 2-D poly_line road"):
        read_rdf(flat)


def test_drive_reads_every_road_file_and_a_broken_one_is_one_line(tmp_path, capsys):
    crg = write_crg(tmp_path / "road.crg", 0.05, {0.75: LEFT, -0.75: RIGHT})
    rdf = write_rdf(tmp_path / "road.rdf", X, LEFT, RIGHT)
    for source, flags, expected in ((crg, ["--lateral", "0.75"], LEFT),
                                    (rdf, ["--track", "right"], RIGHT)):  # fmt: skip
        out = tmp_path / f"{source.suffix[1:]}.csv"
        assert main(["drive", str(source), "-o", str(out), "--speed", "20", *flags]) == 0
        from equiroad.io.csv import read_csv

        h = read_csv(out).column("excitation")
        assert_allclose(h, np.interp(20.0 * np.arange(h.size) / 1000.0, X, expected - expected[0]),
                        atol=1e-9)  # fmt: skip
    capsys.readouterr()
    broken = tmp_path / "broken.crg"
    broken.write_bytes(crg.read_bytes()[:300])
    assert main(["drive", str(broken), "-o", str(tmp_path / "x.csv"), "--speed", "20"]) == 2
    err = capsys.readouterr().err
    assert "broken.crg: not a readable OpenCRG file" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.csv").exists()


def test_profile_out_writes_road_files_for_left_and_right(tmp_path, capsys):
    """reconstruct --all with FL and FR writes them as the left and right tracks."""
    import equiroad
    from equiroad.io.csv import write_csv

    t = np.arange(20000) / 1000.0
    h = np.clip(t, 0, 1) * 0.003 * np.sin(2 * np.pi * 2.0 * t)
    accel = equiroad.simulate(h, 1000.0).accel_unsprung
    source = write_csv(tmp_path / "car.csv", {"time": t, "FL": accel, "FR": 0.5 * accel})
    for suffix in (".crg", ".rdf"):
        road = tmp_path / f"road{suffix}"
        args = ["reconstruct", str(source), "-o", str(tmp_path / f"h{suffix}.csv"), "--all",
                "--speed", "10", "--profile-out", str(road), "--record", "from-rest"]  # fmt: skip
        assert main(args) == 0, capsys.readouterr().err
        if suffix == ".crg":
            left, right = read_crg_profile(road, 0.75)[1], read_crg_profile(road, -0.75)[1]
        else:
            _, left, right = read_rdf(road)
        assert_allclose(right, 0.5 * left, atol=1e-9)
    assert main(["reconstruct", str(source), "-o", str(tmp_path / "h.csv"), "--speed", "10",
                 "--profile-out", str(tmp_path / "road.xyz")]) == 2  # fmt: skip
    assert "a profile is written as .csv, .crg, .rdf" in capsys.readouterr().err
