"""Samples no sensor measured, found with their times; and as reconstruct says them."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import equiroad
from equiroad.analysis.sample_checks import bad_samples
from equiroad.cli.app import main
from equiroad.io.csv import write_csv

FS = 500.0


@pytest.fixture(scope="module")
def wheel():
    t = np.arange(int(60 * FS)) / FS
    h = 0.004 * np.sin(2 * np.pi * 1.3 * t) + 0.002 * np.sin(2 * np.pi * 7.1 * t)
    accel = equiroad.simulate(h, FS).accel_unsprung
    noise = 0.01 * np.std(accel) * np.random.default_rng(2).standard_normal(t.size)
    return t, accel + noise


def test_a_measured_channel_has_none(wheel):
    _, accel = wheel
    assert not bad_samples(accel, FS).found


def test_a_dropout_a_held_value_and_clipping_are_found_with_their_times(wheel):
    """The issue's cases: a 0.5 s dropout of zeros, a clip at 1.5x the RMS."""
    t, accel = wheel
    x = accel.copy()
    x[(t >= 20.0) & (t < 20.5)] = 0.0
    x[(t >= 31.0) & (t < 31.3)] = x[np.searchsorted(t, 31.0) - 1]
    found = bad_samples(x, FS, start_s=100.0)
    kinds = [(k, round(a, 3), round(b, 3)) for k, a, b, _ in found.held]
    # the held run starts at the sample whose value it holds
    assert ("zeros", 120.0, 120.498) in kinds and ("held", 130.998, 131.298) in kinds
    limit = 1.5 * np.std(accel)
    clipped = bad_samples(np.clip(accel, -limit, limit), FS)
    assert {round(v, 9) for v, _ in clipped.clipped} == {round(limit, 9), round(-limit, 9)}
    lines = found.lines("f.csv: channel 'a'")
    assert any("held at 0 (a dropout), 0.498 s in all: 120-120.498 s" in s for s in lines)
    assert bad_samples(np.zeros(100), FS).dead


def test_reconstruct_says_them_and_refuses_a_dead_channel(tmp_path, wheel, capsys, monkeypatch):
    import equiroad.report.figures as figures

    t, accel = wheel
    x = accel.copy()
    x[(t >= 20.0) & (t < 20.5)] = 0.0
    cut = write_csv(tmp_path / "cut.csv", {"time": t, "accel_unsprung": x})
    shaded = []
    drawn = figures.acceleration_figure

    def recording(assessment, path, unmeasured=()):
        shaded.append(list(unmeasured))
        return drawn(assessment, path, unmeasured)

    monkeypatch.setattr(figures, "acceleration_figure", recording)
    assert main(["reconstruct", str(cut), "-o", str(tmp_path / "h.csv"), "--json",
                 "--report", str(tmp_path / "report")]) == 0  # fmt: skip
    captured = capsys.readouterr()
    assert "held at 0 (a dropout)" in captured.err
    # in the JSON, with the stretch's times, and on the report's first page
    import json

    summary = json.loads(captured.out)
    last = float(t[t < 20.5][-1])
    assert summary["bad_stretches_s"] == [["zeros", 20.0, last]]
    assert "held at 0 (a dropout)" in summary["bad_samples"][0]
    page = (tmp_path / "report" / "index.html").read_text()
    assert f"20-{last:.6g} s: shaded in the figures and left out of the plotted error RMS" in page
    assert shaded == [[(20.0, last)]]  # the figure was given the stretch to shade
    dead = write_csv(tmp_path / "dead.csv", {"time": t, "accel_unsprung": np.zeros(t.size)})
    assert main(["reconstruct", str(dead), "-o", str(tmp_path / "d.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a dead channel" in err
    assert not (tmp_path / "d.csv").exists()


def _reference(x, fs, start_s=0.0):
    """The check written with numpy's whole-array operations (the former implementation):
    the oracle of the compiled pass."""
    from equiroad.analysis.sample_checks import CLIP_RUNS, CLIP_SHARE, MIN_HELD_S, MIN_HELD_SAMPLES

    if np.all(x == x[0]):  # a dead channel: one run, all along
        return [("held", start_s, start_s + (x.size - 1) / fs, float(x[0]))], []
    same = np.concatenate([[False], x[1:] == x[:-1]])
    change = np.flatnonzero(~same)
    lengths = np.diff(np.concatenate([change, [x.size]]))
    high, low = float(np.max(x)), float(np.min(x))
    longest = max(MIN_HELD_SAMPLES, int(np.ceil(MIN_HELD_S * fs)))
    held = []
    for first, length in zip(change, lengths, strict=True):
        if length >= longest:
            value = float(x[first])
            kind = "zeros" if value == 0.0 else "clipped" if value in (high, low) else "held"
            held.append((kind, start_s + first / fs, start_s + (first + length - 1) / fs, value))
    clipped = []
    for extreme in (high, low):
        count = int(np.count_nonzero(x == extreme))
        runs = int(np.count_nonzero((lengths >= 2) & (x[change] == extreme)))
        if count >= max(CLIP_SHARE * x.size, 2 * CLIP_RUNS) and runs >= CLIP_RUNS:
            clipped.append((extreme, count))
    return held, clipped


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(50, 5000), clip=st.booleans(),
       holds=st.integers(0, 4))  # fmt: skip
def test_the_compiled_pass_is_the_array_check(seed, n, clip, holds):
    from equiroad.analysis.sample_checks import bad_samples

    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    if clip:
        x = np.clip(x, -1.2, 1.5)
    for _ in range(holds):
        at, length = int(rng.integers(0, n)), int(rng.integers(5, 200))
        x[at : at + length] = rng.choice([0.0, x[at], 1.5])
    found = bad_samples(x, 100.0, 2.5)
    held, clipped = _reference(x, 100.0, 2.5)
    assert found.held == held and found.clipped == clipped


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(50, 5000), clip=st.booleans(),
       holds=st.integers(0, 4), cuts=st.lists(st.integers(0, 5000), max_size=6),
       dead=st.booleans())  # fmt: skip
def test_a_channel_scanned_block_by_block_is_the_array_check(seed, n, clip, holds, cuts, dead):
    """Runs across the blocks' edges, an extreme that first appears in a later block, a
    dead channel: the blocks find what the whole channel at once does."""
    from equiroad.analysis.sample_checks import BadSampleScan

    rng = np.random.default_rng(seed)
    x = np.full(n, 0.25) if dead else rng.standard_normal(n)
    if clip:
        x = np.clip(x, -1.2, 1.5)
    for _ in range(holds):
        at, length = int(rng.integers(0, n)), int(rng.integers(5, 200))
        x[at : at + length] = rng.choice([0.0, x[at], 1.5])
    scan = BadSampleScan(100.0, 2.5)
    edges = [0, *sorted(c for c in cuts if c < n), n]
    for a, b in itertools.pairwise(edges):
        scan.add(x[a:b])
    found = scan.result()
    held, clipped = _reference(x, 100.0, 2.5)
    assert found.held == held and found.clipped == clipped
    assert found.dead == bool(np.all(x == x[0]))


@pytest.mark.parametrize("stream", [False, True])
def test_the_resimulated_error_leaves_the_stretches_out(tmp_path, wheel, stream):
    """A 0.5 s dropout of zeros: the summary's re-simulated error is the RMS of measured
    minus re-simulated outside it (a numpy oracle on the result's own series, from the
    sample the error is judged from), in
    memory and streamed; with the dropout counted it would be larger (the figure can
    fail)."""
    from equiroad.methods.evidence.assessment import resimulate
    from equiroad.workflows.reconstruction import reconstruct_recording, resimulation_judged_from

    t, accel = wheel
    x = accel.copy()
    x[(t >= 20.0) & (t < 20.5)] = 0.0
    cut = write_csv(tmp_path / "cut.csv", {"time": t, "accel_unsprung": x})
    result = reconstruct_recording(cut, stream=stream)
    channel = result.channels[0]
    rec = channel.reconstruction
    simulated = rec.resimulated if stream else resimulate(rec)
    error = np.asarray(rec.accel_measured) - np.asarray(simulated)
    time = np.asarray(rec.time)
    ((_, a, b),) = channel.bad_stretches
    # judged after a mid-drive record's first 2 s, as without a dropout
    kept = ((time < a) | (time > b)) & (np.arange(time.size) >= resimulation_judged_from(rec))
    want = np.sqrt(np.mean(error[kept] ** 2))
    np.testing.assert_allclose(channel.resimulated_error_m_s2, want, rtol=1e-12)
    assert np.sqrt(np.mean(error**2)) > 1.5 * want


def test_the_stretches_no_sensor_measured_are_left_out_of_a_figures_error():
    """measured_samples against a per-sample oracle; the report's acceleration figure
    with a stretch shaded is another picture than without (it is drawn)."""
    from equiroad.report.figures import measured_samples

    t = np.arange(1000) / 100.0
    stretches = [(2.0, 2.5), (7.305, 7.4), (9.99, 12.0)]
    kept = measured_samples(t, stretches)
    oracle = ~np.any([(t >= a) & (t <= b) for a, b in stretches], axis=0)
    assert np.array_equal(kept, oracle)
    assert np.array_equal(measured_samples(t, []), np.ones(t.size, dtype=bool))
