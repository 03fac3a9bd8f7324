"""A rig's drive taper and error weight at any samples: the whole record's windows."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from equiroad.methods.rpc.iterative import TAPER_S, RigWindows, rig_windows


@pytest.mark.parametrize(("n", "fs"), [(100_000, 1000.0), (1500, 1000.0), (3001, 1000.0),
                                       (12_345, 200.0), (2, 1000.0)])  # fmt: skip
def test_any_blocks_give_scipys_tukey_and_the_weight_bit_for_bit(n, fs):
    """The taper is scipy's Tukey window (a Hann one for a record within two tapers),
    the weight zero at the ends, a cosine rise over TAPER_S and one; read in blocks of
    777 samples they are the whole record's, exactly."""
    windows = RigWindows(n, fs)
    blocks = [(a, min(n, a + 777)) for a in range(0, n, 777)]
    taper = np.concatenate([windows.taper(a, b) for a, b in blocks])
    assert np.array_equal(taper, signal.windows.tukey(n, alpha=min(1.0, 2 * TAPER_S * fs / n)))
    edge, ramp = min(round(2 * TAPER_S * fs), n // 4), min(round(TAPER_S * fs), n // 8)
    weight = np.zeros(n)
    weight[edge : n - edge] = 1.0
    rise = 0.5 - 0.5 * np.cos(np.pi * np.arange(ramp) / max(ramp, 1))
    weight[edge : edge + ramp] = rise
    weight[n - edge - ramp : n - edge] = rise[::-1]
    assert np.array_equal(np.concatenate([windows.weight(a, b) for a, b in blocks]), weight)
    whole_taper, whole_weight, judged = rig_windows(n, fs)
    assert np.array_equal(whole_taper, taper) and np.array_equal(whole_weight, weight)
    assert judged == slice(edge + ramp, n - edge - ramp)
