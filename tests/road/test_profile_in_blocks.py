"""A long drive's profile and IRI made a block at a time on working files: the same
numbers as the whole record in memory, bit for bit, at any block edges; and what the
mapping holds in memory does not grow with the record."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import equiroad.road.iri as iri
import equiroad.road.profile_checks as profile_checks
import equiroad.road.speed as speed
from equiroad import working_arrays
from equiroad.road.grid_kernels import not_a_knot_slopes
from equiroad.road.iso8608 import classify_profiles


def _drives():
    """A rough road's excitation under speeds as drives give them: constant, a channel
    with a standing start and a stop, one ending standing, the speed at every sample."""
    rng = np.random.default_rng(1)
    fs, n = 1000.0, 60_000
    h = np.cumsum(rng.standard_normal(n)) * 1e-5
    t = np.arange(0.0, n / fs + 0.1, 0.1)
    v = (12 + 8 * np.sin(2 * np.pi * t / 30)) * np.clip(t / 5, 0, 1)
    v *= np.clip(np.abs(t - 30) / 4 - 1, 0, 1)  # a stop at 26-34 s
    ending = 15 * np.clip((t[-1] - 4 - t) / 4, 0, 1)  # stands for its last 4 s
    return {
        "constant": (h, fs, 20.0, 0.05),
        "no anti-alias": (h, fs, 40.0, 0.02),
        "stop": (h, fs, (t, v), 0.05),
        "standing end": (h, fs, (t, ending), 0.1),
        "per sample": (h, fs, np.interp(np.arange(n) / fs, t, v), 0.05),
        "no road's": (h * 300, fs, 20.0, 0.05),
    }


def _mapped(array: np.ndarray) -> bool:
    node = array
    while isinstance(node, np.ndarray):
        if isinstance(node, np.memmap):
            return True
        node = node.base
    return False


def _in_blocks(monkeypatch, samples: int, grid: int) -> None:
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)  # every series mapped
    monkeypatch.setattr(speed, "_SAMPLES", samples)
    monkeypatch.setattr(speed, "_BLOCK", grid)
    monkeypatch.setattr(profile_checks, "_BLOCK", samples)
    monkeypatch.setattr(iri, "_BLOCK", grid)


@pytest.mark.parametrize("name", list(_drives()))
@pytest.mark.parametrize(("samples", "grid"), [(997, 1009), (4096, 333), (60_000, 1 << 18)])
def test_the_profile_in_blocks_on_working_files_is_the_whole_ones(monkeypatch, name, samples,
                                                                  grid):  # fmt: skip
    h, fs, v, spacing = _drives()[name]
    whole = speed.to_profile(h, fs, v, spacing)
    whole_iri = iri.international_roughness_index(whole.distance, whole.elevation, 100.0)
    _in_blocks(monkeypatch, samples, grid)
    got = speed.to_profile(h, fs, v, spacing)
    assert _mapped(got.elevation) and _mapped(got.distance) and not _mapped(whole.elevation)
    assert np.array_equal(got.distance, whole.distance)
    assert np.array_equal(got.elevation, whole.elevation)
    assert got.standstills == whole.standstills
    assert (got.anti_aliased, got.notes, got.problems) == (whole.anti_aliased, whole.notes,
                                                           whole.problems)  # fmt: skip
    got_iri = iri.international_roughness_index(got.distance, got.elevation, 100.0)
    assert got_iri.iri == whole_iri.iri
    assert got_iri.segments == whole_iri.segments
    assert np.array_equal(got_iri.cumulative, whole_iri.cumulative)


def test_the_cases_fail_where_they_should():
    """The cases hold what they are there for: stops, a standing end, an alias filter
    and its absence, a profile that is no road's."""
    d = _drives()
    assert [s.kind for s in speed.to_profile(*d["stop"]).standstills] == ["start", "stop"]
    assert [s.kind for s in speed.to_profile(*d["standing end"]).standstills] == ["end"]
    assert speed.to_profile(*d["constant"]).anti_aliased
    assert not speed.to_profile(*d["no anti-alias"]).anti_aliased
    assert speed.to_profile(*d["no road's"]).problems


def test_the_iri_in_blocks_is_the_slope_arrays():
    """The running sum with the slope made as it goes against the reference's own
    steps written out: the slope series, the car stepped, numpy's cumulative sum."""
    rng = np.random.default_rng(4)
    x = np.arange(30_000) * 0.05
    y = np.cumsum(rng.standard_normal(x.size)) * 1e-4
    got = iri.international_roughness_index(x, y)
    k = round(iri.BASE_LENGTH_M / 0.05)
    slope = (y[k:] - y[:-k]) / (k * 0.05)
    st_, pr = iri.golden_car_transition(0.05)
    init = round(iri.INIT_LENGTH_M / 0.05)
    z = np.array([(y[init] - y[0]) / (x[init] - x[0]), 0.0] * 2)
    rectified = np.empty(slope.size)
    for i, s in enumerate(slope):
        z = st_ @ z + pr * s
        rectified[i] = abs(z[0] - z[2])
    want = np.cumsum(rectified) / np.arange(1, slope.size + 1) * 1e3
    assert_allclose(got.cumulative, want, rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), m=st.integers(4, 300), block=st.integers(1, 64))
def test_the_slopes_in_blocks_are_the_whole_sweeps(seed, m, block):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.random(m) + 0.1)
    y = rng.standard_normal(m)
    calls = []
    got = not_a_knot_slopes(x, y, block=block, give_back=lambda: calls.append(1))
    assert np.array_equal(got, not_a_knot_slopes(x, y))
    assert len(calls) >= 2 * (-(-m // block)) - 1


@settings(max_examples=60, deadline=None)
@given(still=st.lists(st.booleans(), min_size=1, max_size=200), block=st.integers(1, 50))
def test_the_standstills_in_blocks_are_the_whole_runs(still, block):
    """The runs found a block at a time against the runs of the whole mask."""
    mask = np.array(still)
    v = np.where(mask, 0.5, 2.0)
    distance = np.cumsum(v)
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    want = list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(),
                    strict=True))  # fmt: skip
    was = speed._SAMPLES
    speed._SAMPLES = block
    try:
        got = speed._standstills(v, 1.0, 1.0, distance)
    finally:
        speed._SAMPLES = was
    assert [(round(s.start_s), round(s.end_s) + 1) for s in got] == want


def test_the_stretches_fitted_a_chunk_at_a_time_are_the_whole_groups(monkeypatch):
    import equiroad.road.iso8608 as iso8608

    rng = np.random.default_rng(2)
    x = np.arange(40_000) * 0.05
    z = np.cumsum(rng.standard_normal(x.size)) * 1e-4
    spans = [(a, min(x.size, a + 2000)) for a in range(0, x.size, 2000)]
    whole = classify_profiles(x, z, spans)
    monkeypatch.setattr(iso8608, "_ROWS_VALUES", 4001)  # two stretches a chunk
    got = classify_profiles(x, z, spans)
    for a, b in zip(got, whole, strict=True):
        assert a.iso_class == b.iso_class
        assert_allclose(a.gd_n0, b.gd_n0, rtol=1e-12)
        assert_allclose(a.psd, b.psd, rtol=1e-12)


@pytest.mark.slow
def test_what_the_mapping_holds_in_memory_does_not_grow_with_the_record(monkeypatch):
    """numpy's allocations (traced) while a drive is mapped onto distance: with its
    series on working files (not traced) and blocks of 16 k samples, the peak is a few
    blocks whatever the record's length; the whole-record mapping held about ten copies
    of it."""
    monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 1000)
    monkeypatch.setattr(speed, "_SAMPLES", 1 << 14)
    monkeypatch.setattr(speed, "_BLOCK", 1 << 14)
    monkeypatch.setattr(profile_checks, "_BLOCK", 1 << 14)
    rng = np.random.default_rng(5)
    peaks = {}
    for n in (200_000, 800_000):
        h = np.cumsum(rng.standard_normal(n)) * 1e-5
        t = np.arange(0.0, n / 1000.0 + 0.1, 0.1)
        v = (t, 15 + 5 * np.sin(t / 10))
        speed.to_profile(h, 1000.0, v, 0.05)  # compiled before tracing
        tracemalloc.start()
        speed.to_profile(h, 1000.0, v, 0.05)
        peaks[n] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    record = 800_000 * 8
    assert peaks[800_000] < 0.25 * record, peaks  # the old mapping: about 10 records
    assert peaks[800_000] < 1.5 * peaks[200_000] + 1e6, peaks
