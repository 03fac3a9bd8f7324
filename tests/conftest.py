"""Shared fixtures: vehicles other than the paper's, for oracle tests."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

import equiroad
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.models.quarter_car import QuarterCar

#: The paper's method as the paper runs it: vrpc on the record as it is, from rest.
paper_reconstruct = functools.partial(
    equiroad.reconstruct, method="vrpc", conditioning=Conditioning.as_measured()
)

#: A heavy SUV corner and a light city car: parameters far from Table 1.
OTHER_VEHICLES = {
    "suv": QuarterCar(
        unsprung_mass=75.0,
        sprung_mass=650.0,
        tyre_stiffness=260000.0,
        tyre_damping=150.0,
        suspension_stiffness=42000.0,
        suspension_damping=4200.0,
    ),
    "city": QuarterCar(
        unsprung_mass=32.0,
        sprung_mass=260.0,
        tyre_stiffness=150000.0,
        tyre_damping=80.0,
        suspension_stiffness=13000.0,
        suspension_damping=1300.0,
    ),
}


@pytest.fixture(params=["paper", *OTHER_VEHICLES])
def vehicle(request) -> QuarterCar:
    """The paper's car and two others."""
    return QuarterCar.paper() if request.param == "paper" else OTHER_VEHICLES[request.param]


#: Reference data vendored with the tests (see tests/data/README.md).
VENDORED_DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """The vendored copy of the public reference data (tests/data), always present."""
    return VENDORED_DATA


#: The tests the quick subset leaves out, measured (tests/slow_tests.py writes it).
SLOW_TESTS = Path(__file__).resolve().parent / "slow_tests.txt"


def pytest_collection_modifyitems(config, items) -> None:
    """Mark ``slow`` the tests listed in :data:`SLOW_TESTS` (``pytest -m "not slow"`` is
    the quick subset)."""
    listed = {line.strip() for line in SLOW_TESTS.read_text().splitlines()
              if line.strip() and not line.startswith("#")}  # fmt: skip
    for item in items:
        if item.nodeid in listed:
            item.add_marker(pytest.mark.slow)
