import numpy as np
import pytest
from numpy.testing import assert_allclose

from equiroad.errors import InputError
from equiroad.road.iri import golden_car_transition, international_roughness_index


def test_wtp46_bump_all_120_values(reference_data):
    folder = reference_data / "wtp46-iri-bump-test"
    profile = np.loadtxt(folder / "bump_profile_dx0.25m.csv", delimiter=",", skiprows=1)
    expected = np.loadtxt(folder / "expected_cumulative_iri.csv", delimiter=",", skiprows=1)
    result = international_roughness_index(profile[:, 0], profile[:, 1] * 1e-3)
    assert_allclose(result.distance, expected[:, 0])
    assert_allclose(result.cumulative, expected[:, 1], rtol=0, atol=1e-4)
    assert result.iri == pytest.approx(2.04955, abs=1e-4)


def test_transition_matches_published_coefficients():
    # WTP-46 coefficients at dx = 0.25 m, as quoted in reference-data SOURCE.md
    st, pr = golden_car_transition(0.25)
    published_st = [
        [0.9966071, 1.091514e-02, -2.083274e-03, 3.190145e-04],
        [-0.5563044, 0.9438768, -0.8324718, 5.064701e-02],
        [2.153176e-02, 2.126763e-03, 0.7508714, 8.221888e-03],
        [3.335013, 0.3376467, -39.12762, 0.4347564],
    ]
    assert_allclose(st, published_st, rtol=1e-5, atol=1e-8)
    assert_allclose(pr, [5.476107e-03, 1.388776, 0.2275968, 35.79262], rtol=1e-3)


def test_regular_and_irregular_profiles_agree(reference_data):
    folder = reference_data / "sroubek-iri-profiles"
    p1 = np.loadtxt(folder / "profile_1.txt")
    p2 = np.loadtxt(folder / "profile_2.txt")
    regular = international_roughness_index(p1[:, 0], p1[:, 1])
    with pytest.warns(UserWarning, match="irregular spacing"):
        irregular = international_roughness_index(p2[:, 0], p2[:, 1])
    assert irregular.resampled and not regular.resampled
    # profile_2 was interpolated from profile_1 at irregular points up to 0.49 m apart,
    # which loses short waves: measured 3.11 against 3.34 m/km
    assert_allclose(irregular.iri, regular.iri, rtol=0.08)
    assert 1.5 < regular.iri < 5.0


def test_iri737b_is_near_its_name(reference_data):
    data = np.loadtxt(
        reference_data / "mo-asmo-profile-iri737b" / "IRI_737b.csv", delimiter=",", skiprows=1
    )
    result = international_roughness_index(data[:, 0], data[:, 1])
    assert 6.5 < result.iri < 8.0  # the file name suggests 7.37 m/km (no documented value)


def test_segments_average_to_the_whole():
    x = np.arange(0, 300.0, 0.25)
    y = 0.003 * np.sin(2 * np.pi * x / 7.0) + 0.001 * np.sin(2 * np.pi * x / 1.3)
    result = international_roughness_index(x, y, segment_m=100.0)
    assert [s["start_m"] for s in result.segments] == [0.0, 100.0, 200.0]
    lengths = np.array([s["end_m"] - s["start_m"] for s in result.segments])
    weighted = np.sum([s["iri"] for s in result.segments] * lengths) / np.sum(lengths)
    assert_allclose(weighted, result.iri, rtol=0.01)


def test_smoothing_base_length_makes_spacing_irrelevant():
    x_fine = np.arange(0, 200.0, 0.05)
    y_fine = 0.004 * np.sin(2 * np.pi * x_fine / 9.0)
    fine = international_roughness_index(x_fine, y_fine).iri
    coarse = international_roughness_index(x_fine[::5], y_fine[::5]).iri
    assert_allclose(fine, coarse, rtol=0.01)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (
            lambda x, y: (x, np.where(np.arange(x.size) == 40, np.nan, y)),
            "elevation is nan at point 40 \\(distance 10 m\\)",
        ),
        (
            lambda x, y: (np.where(np.arange(x.size) == 40, np.nan, x), y),
            "distance is nan at point 40",
        ),
        (
            lambda x, y: (np.concatenate([x[:50], x[60:]]), np.concatenate([y[:50], y[60:]])),
            "gap of 2.75 m between 12.25 m and 15 m",
        ),
        (lambda x, y: (x[::-1], y), "distance not increasing"),
    ],
)
def test_bad_profiles_name_the_position(mutate, message):
    x = np.arange(0, 50.0, 0.25)
    y = np.zeros_like(x)
    with pytest.raises(InputError, match=message):
        international_roughness_index(*mutate(x, y))


def test_per_segment_iri_is_the_mean_of_its_rectified_slopes():
    """The segments by cumulative sums and bisection against their definition, a mask
    and a mean per segment (the quadratic way it was done), on 2 km at 0.05 m."""
    from equiroad.road.iri import international_roughness_index
    from equiroad.road.iso8608 import gd_of_class, road_profile

    x, z = road_profile(2000.0, 0.05, gd_of_class("C"), seed=8)
    result = international_roughness_index(x, z, 30.0)
    # the rectified slopes back from the cumulative mean
    n = np.arange(1, result.cumulative.size + 1)
    rectified = np.diff(np.concatenate([[0.0], result.cumulative * n / 1e3]))
    start = x[0]
    expected = []
    while start < x[-1] - 1e-9:
        sel = (result.distance > start + 1e-9) & (result.distance <= start + 30.0 + 1e-9)
        if np.any(sel):
            expected.append(float(np.mean(rectified[sel]) * 1e3))
        start += 30.0
    got = [s["iri"] for s in result.segments]
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    assert len(got) == 67 and result.segments[-1]["end_m"] == pytest.approx(x[-1])
