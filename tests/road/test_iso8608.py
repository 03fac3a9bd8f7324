import csv
import itertools

import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.analysis.spectra import welch_psd
from equiroad.errors import InputError
from equiroad.road.iso8608 import (
    ISO_CLASSES,
    N0,
    classify_profile,
    displacement_psd,
    gd_of_class,
    iso_class_of,
    road_excitation,
    road_profile,
)


def test_class_table_matches_reference(reference_data):
    # shared/reference-data/iso8608-classes (compiled from public code, see its SOURCE.md)
    with open(reference_data / "iso8608-classes" / "iso8608_classes.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["class"] for r in rows] == list("ABCDEFGH")
    for row in rows:
        mean = float(row["gd_n0_geometric_mean_1e-6_m3"]) * 1e-6
        assert gd_of_class(row["class"]) == pytest.approx(mean)
        if row["gd_n0_lower_1e-6_m3"]:
            lower = float(row["gd_n0_lower_1e-6_m3"]) * 1e-6
            assert iso_class_of(lower * 1.001) == row["class"]
        if row["gd_n0_upper_1e-6_m3"]:
            upper = float(row["gd_n0_upper_1e-6_m3"]) * 1e-6
            assert iso_class_of(upper * 0.999) == row["class"]


def test_variance_is_the_psd_integral():
    gd, length, spacing = gd_of_class("C"), 2000.0, 0.05
    _, z = road_profile(length, spacing, gd, seed=4)
    low, high = 0.011, 2.83
    # on the record's frequency grid the variance is the Riemann sum of the PSD exactly
    n = np.fft.rfftfreq(z.size, spacing)
    band = (n >= low) & (n <= high)
    riemann = np.sum(displacement_psd(n[band], gd)) / (z.size * spacing)
    assert_allclose(np.mean(z**2), riemann, rtol=1e-9)
    integral = gd * N0**2 * (1 / low - 1 / high)  # of Gd (n/n0)^-2 over the band
    assert_allclose(np.var(z), integral, rtol=0.05)


@pytest.mark.parametrize("waviness", [2.0, 2.5])
def test_profile_psd_follows_the_target(waviness):
    gd = gd_of_class("D")
    _, z = road_profile(4000.0, 0.1, gd, waviness=waviness, seed=2)
    n, g = welch_psd(z, 10.0, segment_s=200.0)
    band = (n > 0.05) & (n < 2.5)
    ratio = g[band] / displacement_psd(n[band], gd, waviness)
    assert_allclose(np.exp(np.mean(np.log(ratio))), 1.0, rtol=0.1)
    assert np.percentile(np.abs(np.log(ratio)), 90) < np.log(3.0)


def test_temporal_psd_is_spatial_over_speed():
    gd, v, fs = gd_of_class("C"), 20.0, 500.0
    t, h = road_excitation(v, 200.0, fs, gd, seed=3)
    assert_allclose(np.diff(t), 1 / fs)
    f, g = welch_psd(h, fs, segment_s=10.0)
    band = (f > 1.0) & (f < 50.0)
    expected = displacement_psd(f[band] / v, gd) / v
    assert_allclose(np.exp(np.mean(np.log(g[band] / expected))), 1.0, rtol=0.1)


@pytest.mark.parametrize("letter", list("ABCDEFGH"))
def test_classification_recovers_the_class(letter):
    x, z = road_profile(1000.0, 0.05, ISO_CLASSES[letter], seed=7)
    result = classify_profile(x, z)
    assert result.iso_class == letter
    assert_allclose(result.gd_n0, ISO_CLASSES[letter], rtol=0.15)
    assert_allclose(result.waviness, 2.0, atol=0.15)
    assert len(result.bands) >= 6 and all(b["class"] == letter for b in result.bands[1:])


def test_classification_sees_a_road_in_several_classes():
    # long waves of class B, short waves of class E: the bands disagree, as in Figure 1
    x, rough = road_profile(1000.0, 0.05, ISO_CLASSES["E"], band=(0.2, 2.83), seed=1)
    _, smooth = road_profile(1000.0, 0.05, ISO_CLASSES["B"], band=(0.011, 0.2), seed=2)
    result = classify_profile(x, rough + smooth)
    classes = [b["class"] for b in result.bands]
    assert classes[0] == "B" and classes[-1] == "E"
    assert result.waviness < 1.5  # a free fit sees the flatter PSD


def test_free_waviness_fit():
    x, z = road_profile(2000.0, 0.05, ISO_CLASSES["C"], waviness=2.6, seed=5)
    assert_allclose(classify_profile(x, z).waviness, 2.6, atol=0.1)


def test_seed_reproducible():
    a = road_profile(100.0, 0.1, 1e-4, seed=11)[1]
    assert np.array_equal(a, road_profile(100.0, 0.1, 1e-4, seed=11)[1])
    assert not np.array_equal(a, road_profile(100.0, 0.1, 1e-4, seed=12)[1])


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: gd_of_class("Z"), "unknown class 'Z'"),
        (lambda: road_profile(-1.0, 0.1, 1e-4), "length_m: must be a positive number"),
        (lambda: road_profile(10.0, 0.0, 1e-4), "spacing_m: must be a positive number"),
        (lambda: road_excitation(0.0, 10.0, 100.0, 1e-4), "speed_m_s: must be a positive"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(InputError, match=message):
        call()


@pytest.mark.parametrize(("length_m", "seed"), [(100.0, 1), (250.0, 2), (1000.0, 3)])
def test_the_band_fits_are_the_masked_means_and_numpys_line(length_m, seed):
    """The fits from prefix sums are those of masks over the PSD per band and of
    np.polyfit, to rounding."""
    from equiroad.analysis.spectra import octave_bands as bands_of
    from equiroad.road.iso8608 import N0, SPATIAL_BAND, WAVINESS, classify_profile, gd_of_class

    x, z = road_profile(length_m, 0.05, gd_of_class("C"), seed=seed)
    fit = classify_profile(x, z)
    n, g = fit.frequency, fit.psd
    low, high = fit.fit_band
    centres, means = [], []
    for lo, hi in bands_of(low, high, fraction=3):
        sel = (n >= lo) & (n < hi) & (g > 0)
        if np.any(sel):
            centres.append(np.sqrt(lo * hi))
            means.append(np.mean(g[sel]))
    centres, means = np.array(centres), np.array(means)
    slope, intercept = np.polyfit(np.log(centres / N0), np.log(means), 1)
    assert_allclose(fit.gd_n0, np.exp(np.mean(np.log(means * (centres / N0) ** WAVINESS))),
                    rtol=1e-12)  # fmt: skip
    assert_allclose([fit.waviness, fit.gd_n0_free], [-slope, np.exp(intercept)], rtol=1e-10)
    expected = []
    for lo, hi in bands_of(SPATIAL_BAND[0], SPATIAL_BAND[1], fraction=1):
        sel = (n >= max(lo, low)) & (n < min(hi, high)) & (g > 0)
        if np.any(sel):
            expected.append(np.exp(np.mean(np.log(g[sel] * (n[sel] / N0) ** WAVINESS))))
    assert_allclose([b["gd_n0"] for b in fit.bands], expected, rtol=1e-12)


@pytest.mark.parametrize(
    ("spacing", "segment_m", "seed"),
    [(0.05, 100.0, 0), (0.1, 20.0, 1), (0.25, 250.0, 2), (0.05, 7.0, 3)],
)
def test_many_stretches_at_once_are_each_classified_alone(spacing, segment_m, seed):
    """classify_profiles (a survey's segments, those of one length fitted together)
    against classify_profile of each segment alone: every figure, every band; a last
    segment too short for the ISO band is None where classify_profile refuses it."""
    from equiroad.road.iso8608 import classify_profiles, road_profile

    x, z = road_profile(3000.0 + 0.37 * segment_m, spacing, gd_of_class("C"), seed=seed)
    edges = [*np.arange(0.0, x[-1], segment_m).tolist(), float(x[-1])]
    spans = [(int(np.searchsorted(x, a - 1e-9)), int(np.searchsorted(x, b + 1e-9, "right")))
             for a, b in itertools.pairwise(edges)]  # fmt: skip
    spans.append((spans[-1][1] - 3, spans[-1][1]))  # three samples: nothing to resolve
    flat = z.copy()
    flat[spans[1][0] : spans[1][1]] = 0.01  # no PSD there: its group's rows fitted alone
    for profile in (z, flat):
        together = classify_profiles(x, profile, spans)
        assert sum(fit is not None for fit in together) >= len(spans) - 3
        for (a, b), fit in zip(spans, together, strict=True):
            _same_fit(fit, x[a:b], profile[a:b])
    assert classify_profiles(x, flat, spans)[1] is None


def _same_fit(fit, x, z):
    from equiroad.road.iso8608 import classify_profile

    try:
        alone = classify_profile(x, z)
    except InputError:
        assert fit is None
        return
    assert fit is not None
    assert fit.iso_class == alone.iso_class
    assert_allclose([fit.gd_n0, fit.gd_n0_free, fit.waviness],
                    [alone.gd_n0, alone.gd_n0_free, alone.waviness], rtol=1e-12)  # fmt: skip
    assert_allclose(fit.psd, alone.psd, rtol=1e-12, atol=1e-30)
    assert fit.fit_band == alone.fit_band
    assert [b["class"] for b in fit.bands] == [b["class"] for b in alone.bands]
    assert_allclose([b["gd_n0"] for b in fit.bands], [b["gd_n0"] for b in alone.bands],
                    rtol=1e-12)  # fmt: skip
