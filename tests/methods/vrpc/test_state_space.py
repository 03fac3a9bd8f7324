"""Virtual RPC through a model from data: the loop solved in continuous time, exactly at
the sample rate, against the compiled loop on the same car; its stability shown by its
poles, the modes no input reaches left out."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from equiroad.errors import InputError
from equiroad.methods.vrpc.loop import virtual_rpc
from equiroad.methods.vrpc.state_space import (
    loop_poles,
    stable_gains,
    virtual_rpc_state_space,
)
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar
from equiroad.models.simulate import simulate
from equiroad.models.state_space import StateSpaceModel
from equiroad.road.iso8608 import gd_of_class
from equiroad.studies.model_check import gaussian_road

FS = 1000.0


def _as_model_from_data(car):
    """A quarter car without tyre damping (no h' into its states) as a [state_space]."""
    a, b, c, d = car.state_space()
    rows = [RESPONSE_NAMES.index(n) for n in ("accel_unsprung", "accel_sprung")]
    return StateSpaceModel(a, b[:, 0], c[rows], d[rows, 0], ("accel_unsprung", "accel_sprung"),
                           (0.1, 100.0))  # fmt: skip


CAR = dataclasses.replace(QuarterCar.paper(), tyre_damping=0.0)


@pytest.mark.parametrize(("target", "gains"), [("accel_unsprung", (25.0, 0.0, 0.194)),
                                               ("accel_sprung", (6.25, 0.0, 0.0485)),
                                               ("accel_unsprung", (25.0, 4.0, 0.194))])  # fmt: skip
def test_the_loop_is_the_compiled_loop_in_continuous_time(target, gains):
    """The same car as a model from data: the road within 2e-4 of the compiled loop's
    (implicit, internal step 1e-5 s) largest, measured 1.1e-4 for the wheel and the
    body."""
    road = gaussian_road(15.0, 20.0, FS, gd_of_class("C"), 2.0, 3)
    road = road - road[0]
    measured = getattr(simulate(road, FS, CAR), target)
    ours = virtual_rpc_state_space(measured, FS, _as_model_from_data(CAR), target, gains)
    compiled = virtual_rpc(measured, FS, CAR, *gains, dt=1e-5, loop="implicit", target=target)
    scale = np.max(np.abs(compiled.excitation))
    assert np.max(np.abs(ours.excitation - compiled.excitation)) < 2e-4 * scale
    assert np.max(np.abs(ours.accel_simulated - compiled.accel_simulated)) < 2e-3 * np.max(
        np.abs(measured)
    )


def test_stability_is_shown_by_the_poles_and_a_loop_that_has_none_is_refused():
    model = _as_model_from_data(CAR)
    # a physical car's response has its double zero at 0: the copy of the wheel's
    # position the loop integrates is a mode no input reaches, left out
    poles = loop_poles(model, "accel_unsprung", 25.0, 0.0, 0.194)
    assert np.all(poles.real < -0.1) and poles.size == 4
    # the body with Table 2's wheel gains: the quarter car's unstable body loop
    body = loop_poles(model, "accel_sprung", 25.0, 0.0, 0.194)
    assert np.max(body.real) > 0
    gains, halvings = stable_gains(model, "accel_sprung", 25.0, 0.0, 0.194, 2.0)
    assert halvings == 2 and gains == (6.25, 0.0, 0.0485)
    with pytest.raises(InputError, match=r"not stable \(a pole at"):
        virtual_rpc_state_space(np.zeros(4000), FS, model, "accel_sprung", (25.0, 0.0, 0.194))
    with pytest.raises(InputError, match="tracks an acceleration"):
        virtual_rpc_state_space(np.zeros(4000), FS, model, "tyre_force", (1.0, 0.0, 0.0))
