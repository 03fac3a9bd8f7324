"""The whole car against four independent quarter cars (compare's table), on a 40 s
version of its noisy drive: the issue's targets, measured."""

from __future__ import annotations

import pytest

from equiroad.studies.whole_car import (
    COMPARE_CAR,
    corner_quarter_cars,
    whole_car_comparison,
    whole_car_tables,
)


@pytest.fixture(scope="module")
def result():
    return whole_car_comparison(duration_s=40.0)


def test_the_coupled_kalman_beats_four_quarter_cars_on_roads_and_body(result):
    """Targets: roads at most 0.8 times the quarter cars' Kalman error in band, the
    re-simulated body at most 0.5 times (measured at 40 s: 0.34 and 0.066; compare's
    120 s: 0.29 and 0.12)."""
    ratios = result["ratios"]
    assert ratios["kalman_road_error_over_independent"] <= 0.8
    assert ratios["kalman_body_error_over_independent"] <= 0.5
    rows = {r["label"]: r for r in result["coupled"]}
    # the wheelbase prior helps further (measured 0.77 % against 1.78 %)
    assert (rows["kalman, wheels + body + speed"]["mean_road_error_pct"]
            < rows["kalman, wheels + body"]["mean_road_error_pct"])  # fmt: skip


def test_noise_free_every_offline_estimator_is_within_a_tenth_of_a_percent(result):
    """The inverse, Kalman and RPC (its default update) within 0.1 % of each road's
    RMS over the whole record (measured 0.048-0.053 %); the rig's tapered RPC is not,
    over the whole record, and is listed beside them."""
    rows = {r["label"]: r for r in result["noise_free"]}
    for label in ("inverse", "kalman", "rpc"):
        assert rows[label]["max_road_error_pct"] < 0.1, label
    assert rows["rpc (frf)"]["max_road_error_pct"] > 1.0


def test_the_quarter_cars_carry_the_static_axle_loads():
    quarters = corner_quarter_cars(COMPARE_CAR)
    total = sum(q.sprung_mass for q in quarters.values())
    assert total == pytest.approx(COMPARE_CAR.sprung_mass)
    front = quarters["FL"].sprung_mass + quarters["FR"].sprung_mass
    assert front == pytest.approx(1800.0 * 1.5 / 2.85)


def test_the_tables_hold_every_row(result):
    (title, header, rows), (_, noise_header, noise_rows) = whole_car_tables(result)
    assert "class C" in title and len(header) == 5
    assert len(rows) == len(result["coupled"]) + len(result["independent"]) + 1
    assert noise_header[1:5] == ["FL", "FR", "RL", "RR"] and len(noise_rows) == 6
