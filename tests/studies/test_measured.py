"""The "measured as it comes" scenario and the events table of ``compare``."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.constants import STANDARD_GRAVITY_M_S2 as G
from equiroad.studies.measured import (
    EVENT_SPEEDS_M_S,
    EVENTS,
    event_errors,
    measured_as_it_comes,
    measured_recording,
)


def test_the_recording_is_mid_drive_with_offset_noise_and_gravity():
    plain, truth, fs = measured_recording(20.0)
    heavy, _, _ = measured_recording(20.0, gravity=True)
    assert plain.size == truth.size == round(20 * fs) + 1
    assert abs(truth[0]) > 1e-4  # the cut: the road is not at rest at the start
    assert np.mean(plain) == pytest.approx(0.1, abs=0.05)
    assert np.mean(heavy - plain) == pytest.approx(G, rel=1e-9)


def test_the_default_meets_the_targets_on_a_short_record():
    """20 s instead of 5 min (the first seconds weigh more): in band within 3 %, the
    peak to peak within 1.3x, gravity changes nothing."""
    rows = measured_as_it_comes({"inverse": {}}, duration_s=20.0)
    row = rows["inverse"]
    assert row["in_band_error_pct"] < 3.0
    assert row["ptp_ratio"] < 1.3
    assert row["gravity_difference_m"] < 1e-9


def test_events_table_for_every_event_and_speed():
    table = event_errors({"inverse": {}})
    labels = [f"{kind} {speed:g} m/s" for kind in EVENTS for speed in EVENT_SPEEDS_M_S]
    assert all(label in table for label in labels)
    assert table["bump 10 m/s"]["inverse"]["peak_error_pct"] < 0.2
    try:
        import pyopencrg  # noqa: F401
    except ImportError:
        assert not any("belgian" in label for label in table)
    else:
        assert table["belgian block 10 m/s"]["inverse"]["peak_error_pct"] < 2.0
