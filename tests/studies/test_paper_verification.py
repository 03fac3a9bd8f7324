import numpy as np
import pytest

from equiroad.studies.paper_verification import PAPER_REPORTED, run_verification


@pytest.fixture(scope="module")
def result():
    return run_verification()


def test_sines_follow_the_oracle(result):
    for case in result.sines:
        assert case.max_error_pct == pytest.approx(case.oracle_error_pct, abs=0.25)
    errors = [c.max_error_pct for c in result.sines]
    assert errors == sorted(errors)  # the error grows with frequency, as in the paper


def test_chirp_h1_follows_the_oracle(result):
    c = result.chirp
    band = (c.frequency_hz >= 1.0) & (c.frequency_hz <= 29.0)
    mag = (np.abs(c.h1[band]) - np.abs(c.oracle[band])) * 100
    phase = np.degrees(np.angle(c.h1[band] / c.oracle[band]))
    assert np.max(np.abs(mag)) < 0.6  # percentage points
    assert np.max(np.abs(phase)) < 0.6  # degrees
    assert np.all(c.coherence[band] > 0.99)


def test_summary_shape_matches_paper_shape(result):
    summary = result.summary()
    assert [s["frequency_hz"] for s in summary["sines"]] == [
        s["frequency_hz"] for s in PAPER_REPORTED["sines"]
    ]
    assert set(summary["chirp"]) == set(PAPER_REPORTED["chirp"])
    assert summary["paper"] is PAPER_REPORTED


def test_the_recommended_method_on_the_paper_suite():
    """The default (the causal inverse) on the paper's own records at 10 kHz, from rest,
    measured from the continuous car: 0.00002-0.0003 % of the amplitude over the whole
    record after 1 s (against simulate's own interpolation it was 0.001-0.034 %)."""
    from equiroad.studies.paper_verification import recommended_on_the_suite

    best = recommended_on_the_suite()
    assert best["method"] == "inverse"
    for case in best["sines"]:
        assert case["max_error_after_1s_pct"] < 0.005, case
        assert case["max_error_pct"] <= case["max_error_after_1s_pct"]
    assert abs(best["chirp"]["max_magnitude_error_pct"]) < 0.1
