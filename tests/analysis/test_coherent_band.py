"""The one band rule: the widest run, in octaves, of smoothed coherence >= 0.5."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.analysis.spectra import coherent_band


def test_the_band_ends_where_the_coherence_falls_and_a_single_dip_is_scatter():
    f = np.arange(0.0, 50.25, 0.25)
    gamma = np.where(f <= 8.0, 0.6 + 0.07 * np.cos(f), 0.08 + 0.2 * np.abs(np.sin(f)))
    gamma[np.searchsorted(f, 4.0)] = 0.1  # one bin's dip
    gamma[np.searchsorted(f, 30.0)] = 0.9  # one bin's spike above the band
    assert coherent_band(f, gamma, (0.5, 40.0)) == (0.5, 8.0)
    assert coherent_band(f, gamma, (1.0, 40.0)) == (1.0, 8.0)
    assert coherent_band(f, np.zeros_like(f)) is None


def test_the_widest_run_in_octaves_wins():
    """0.5-2 Hz is two octaves; 20-40 Hz, more bins, is one."""
    f = np.arange(0.0, 50.25, 0.25)
    gamma = np.where(((f >= 0.5) & (f <= 2.0)) | ((f >= 20.0) & (f <= 40.0)), 0.9, 0.1)
    assert coherent_band(f, gamma) == pytest.approx((0.5, 2.0))
