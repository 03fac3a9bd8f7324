"""The half and full cars against independent oracles: their state space against their
second-order equations, each against scipy.signal.lsim, the reductions to quarter cars
(the paper's closed-form one) where the physics has them, the warp that keeps one
corner coupled, and the anti-roll bar's energy."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from equiroad.errors import ConfigError, InputError
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.vehicle import Accelerometer, Corner, FullCar, HalfCar
from equiroad.models.vehicle_simulate import simulate_vehicle

FRONT = Corner(40.0, 250_000.0, 200.0, 30_000.0, 3000.0)
REAR = Corner(45.0, 260_000.0, 150.0, 26_000.0, 2600.0)
FREQS = np.geomspace(0.3, 60.0, 40)


def _full(dynamic_index=None, bars=(0.0, 0.0), **kw):
    mass, length, a = 1500.0, 2.7, 1.2
    pitch = 2400.0 if dynamic_index is None else dynamic_index * mass * a * (length - a)
    corners = {"FL": FRONT, "FR": FRONT, "RL": REAR, "RR": REAR}
    return FullCar(mass, pitch, 550.0, length, a, 1.55, 1.50, *bars, corners=corners,
                   accelerometers=(Accelerometer("body_FL", 1.0, 0.6),
                                   Accelerometer("seat", -0.3, 0.35)), **kw)  # fmt: skip


def _half(dynamic_index=None):
    mass, length, a = 750.0, 2.7, 1.2
    pitch = 1200.0 if dynamic_index is None else dynamic_index * mass * a * (length - a)
    return HalfCar(mass, pitch, length, a, {"F": FRONT, "R": REAR},
                   (Accelerometer("dash", 0.8),))  # fmt: skip


def _state_space_response(model, freqs):
    a, b, c, d = model.state_space()
    nc = len(model.corner_names)
    out = np.zeros((freqs.size, c.shape[0], nc), complex)
    for k, f in enumerate(freqs):
        s = 2j * np.pi * f
        g = c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d  # (outputs, 2 nc)
        out[k] = g[:, :nc] + s * g[:, nc:]  # h' = s h
    return out


@pytest.mark.parametrize("make", [lambda: _half(), lambda: _full(bars=(8000.0, 3000.0))],
                         ids=["half", "full"])  # fmt: skip
def test_the_state_space_is_the_second_order_equations(make):
    model = make()
    direct = model.frequency_response(FREQS)
    via = _state_space_response(model, FREQS)
    for k, name in enumerate(model.response_names()):
        assert_allclose(via[:, k], direct[name], rtol=1e-9, atol=1e-12, err_msg=name)


def test_a_half_car_of_dynamic_index_one_is_two_quarter_cars():
    car = _half(dynamic_index=1.0)
    response = car.frequency_response(FREQS)
    quarters = car.quarter_cars()
    for k, corner in enumerate(("F", "R")):
        qc = quarters[corner].frequency_response(FREQS)
        for name in ("accel_unsprung", "suspension_deflection", "tyre_force"):
            assert_allclose(response[f"{name}_{corner}"][:, k], qc[name], rtol=1e-9)
        # the body over the axle moves as the quarter car's sprung mass
        assert_allclose(response[f"accel_sprung_{corner}"][:, k], qc["accel_sprung"], rtol=1e-9)
        other = 1 - k  # and the other axle does not move at all
        assert np.max(np.abs(response[f"accel_unsprung_{corner}"][:, other])) < 1e-9


def test_a_half_car_of_another_index_couples_its_axles():
    car = _half(dynamic_index=0.8)
    response = car.frequency_response(FREQS)
    assert np.max(np.abs(response["accel_unsprung_R"][:, 0])) > 1e-3


def test_a_full_car_without_bars_is_two_quarter_cars_for_equal_roads_on_each_axle():
    car = _full(dynamic_index=1.0)
    response = car.frequency_response(FREQS)
    length, a = car.wheelbase, car.cg_to_front_axle
    load = {"F": car.sprung_mass * (length - a) / length / 2,
            "R": car.sprung_mass * a / length / 2}  # fmt: skip
    for axle, (left, right), corner in (("F", (0, 1), FRONT), ("R", (2, 3), REAR)):
        qc = QuarterCar(sprung_mass=load[axle], **vars(corner)).frequency_response(FREQS)
        for side in ("L", "R"):
            name = f"{axle}{side}"
            both = response[f"accel_unsprung_{name}"][:, left] + \
                response[f"accel_unsprung_{name}"][:, right]  # fmt: skip
            assert_allclose(both, qc["accel_unsprung"], rtol=1e-9)


def test_one_corner_alone_stays_coupled_through_the_warp():
    """Four corners on a rigid body of three degrees of freedom: a road under FL alone
    moves RR, whatever the inertias."""
    response = _full(dynamic_index=1.0).frequency_response(FREQS)
    assert np.max(np.abs(response["accel_unsprung_RR"][:, 0])) > 1e-3


def test_an_anti_roll_bar_stores_its_rate_times_the_relative_roll_squared():
    """Its energy, independent of how the matrices are assembled: k_b / 2 (d_L - d_R)^2
    / t^2 per axle, d a corner's compression."""
    bars = (8000.0, 3000.0)
    with_bars, without = _full(bars=bars), _full()
    k1, k0 = with_bars.second_order()[2], without.second_order()[2]
    rng = np.random.default_rng(0)
    q = rng.normal(size=7) * 0.01
    z, pitch, roll = q[:3]
    extra = 0.0
    axles = (((0, 1), bars[0], 1.2, 1.55), ((2, 3), bars[1], -1.5, 1.50))
    for (left, right), rate, x, track in axles:
        d_left = q[3 + left] - (z - x * pitch + track / 2 * roll)
        d_right = q[3 + right] - (z - x * pitch - track / 2 * roll)
        extra += 0.5 * rate * (d_left - d_right) ** 2 / track**2
    assert 0.5 * q @ (k1 - k0) @ q == pytest.approx(extra, rel=1e-12)


@pytest.mark.parametrize("make", [lambda: _half(), lambda: _full(bars=(8000.0, 3000.0))],
                         ids=["half", "full"])  # fmt: skip
def test_simulate_vehicle_is_scipy_lsim(make):
    model = make()
    fs = 500.0
    n = 3000
    t = np.arange(n) / fs
    rng = np.random.default_rng(1)
    roads = {c: np.cumsum(rng.normal(size=n)) * 1e-4 * (1 + k)
             for k, c in enumerate(model.corner_names)}  # fmt: skip
    rates = {c: np.gradient(h, 1 / fs, edge_order=2) for c, h in roads.items()}
    ours = simulate_vehicle(roads, fs, model)
    a, b, c, d = model.state_space()
    u = np.column_stack([roads[k] for k in model.corner_names] +
                        [rates[k] for k in model.corner_names])  # fmt: skip
    _, y, _ = signal.lsim((a, b, c, d), u, t, interp=True)
    for k, name in enumerate(model.response_names()):
        scale = np.max(np.abs(y[:, k]))
        assert_allclose(ours[name], y[:, k], rtol=0, atol=1e-7 * scale, err_msg=name)


def test_a_full_car_from_its_table_with_shared_and_own_corner_keys():
    table = {
        "sprung_mass": 1500.0, "pitch_inertia": 2400.0, "roll_inertia": 550.0,
        "wheelbase": 2.7, "cg_to_front_axle": 1.2, "track_front": 1.55, "track_rear": 1.5,
        "antiroll_front": 8000.0,
        **vars(FRONT),
        "RL": vars(REAR), "RR": {**vars(REAR)},
        "accelerometer": [{"name": "body_FL", "x": 1.0, "y": 0.6}],
    }  # fmt: skip
    car = FullCar.from_mapping(table, "car.toml")
    assert car.corners["FR"] == FRONT and car.corners["RR"] == REAR
    assert car.antiroll_rear == 0.0 and car.accelerometers[0] == Accelerometer("body_FL", 1.0, 0.6)
    assert "body_FL" in car.response_names()


@pytest.mark.parametrize(
    ("change", "message"),
    [({"sprung_mass": -1.0}, "car.toml: [full_car]: key 'sprung_mass' must be positive"),
     ({"wheelbase": "long"}, "key 'wheelbase' must be a number"),
     ({"mass": 1.0}, "unknown key 'mass'"),
     ({"FL": {"tyre_stiffness": 0.0}}, "[full_car.FL]: key 'tyre_stiffness' must be positive"),
     ({"cg_to_front_axle": 3.0}, "less than the wheelbase"),
     ({"accelerometer": [{"x": 1.0}]}, "needs a name"),
     ({"accelerometer": [{"name": "a", "x": 1.0, "z": 2.0}]}, "unknown key 'z'")],
)  # fmt: skip
def test_a_bad_table_names_the_file_table_and_key(change, message):
    table = {
        "sprung_mass": 1500.0, "pitch_inertia": 2400.0, "roll_inertia": 550.0,
        "wheelbase": 2.7, "cg_to_front_axle": 1.2, "track_front": 1.55, "track_rear": 1.5,
        **vars(FRONT),
    }  # fmt: skip
    for key, value in change.items():
        if isinstance(value, dict):
            table[key] = value
        else:
            table[key] = value
    with pytest.raises(ConfigError) as raised:
        FullCar.from_mapping(table, "car.toml")
    assert message in str(raised.value)


def test_a_missing_corner_key_is_named():
    with pytest.raises(ConfigError, match=r"\[half_car.R\]: missing key 'tyre_damping'"):
        HalfCar.from_mapping({"sprung_mass": 750.0, "pitch_inertia": 1200.0, "wheelbase": 2.7,
                              "cg_to_front_axle": 1.2, "F": vars(FRONT),
                              "R": {k: v for k, v in vars(REAR).items()
                                    if k != "tyre_damping"}}, "car.toml")  # fmt: skip


def test_simulate_vehicle_refuses_a_missing_corner():
    with pytest.raises(InputError, match="no road for 'RR'"):
        simulate_vehicle({c: np.zeros(100) for c in ("FL", "FR", "RL")}, 200.0, _full())


def test_the_modes_are_a_cars():
    """Body modes near 1-1.5 Hz, wheel hop near 12-14 Hz (these corners)."""
    modes = _full().natural_frequencies_hz()
    assert len(modes) == 7
    assert 0.8 < modes[0] < 2.0 and 10.0 < modes[-1] < 16.0


@pytest.mark.parametrize("block", [1, 7, 1000, 5000])
def test_simulate_vehicle_in_blocks_is_simulate_vehicle(block):
    """Any block, one sample too: the same numbers as the whole record's simulation (h'
    by the same differences, the state carried)."""
    from equiroad.models.vehicle_simulate import simulate_vehicle_in_blocks

    model = _full(bars=(8000.0, 3000.0))
    fs, n = 500.0, 3001
    rng = np.random.default_rng(2)
    roads = {c: np.cumsum(rng.normal(size=n)) * 1e-4 for c in model.corner_names}
    whole = simulate_vehicle(roads, fs, model)
    table = np.column_stack([roads[c] for c in model.corner_names])
    got = np.empty((n, len(model.response_names())))
    for start, y in simulate_vehicle_in_blocks(table, fs, model, block):
        got[start : start + y.shape[0]] = y
    for k, name in enumerate(model.response_names()):
        assert_allclose(got[:, k], whole[name], rtol=0, atol=1e-14 * np.max(np.abs(whole[name])))


def _whole_record_outputs(phi, gam0, gam1, c, d, u, state):
    """The outputs of the whole record in one kernel call: what the block loops must give."""
    from equiroad.models.kernels import propagate_foh_outputs

    out = np.empty((u.shape[0], c.shape[0]))
    propagate_foh_outputs(phi, gam0, gam1, c, d, np.ascontiguousarray(u), state, out)
    return out


@pytest.mark.parametrize("n", [8, 9, 65_536, 65_537, 65_538, 140_003])
@pytest.mark.parametrize("make", [_full, _half])
def test_a_few_responses_are_all_responses_numbers_bit_for_bit(make, n):
    """The simulation a block at a time, its rates by np.gradient a block at a time, and
    only the responses asked for: the whole record's one kernel call, exactly (at block
    edges 2^16 apart and on the shortest record)."""
    from equiroad.models.discretize import foh

    car, fs = make(), 500.0
    rng = np.random.default_rng(n)
    roads = {c: np.cumsum(rng.normal(size=n)) * 1e-4 for c in car.corner_names}
    columns = np.column_stack([roads[c] for c in car.corner_names])
    rates = np.gradient(columns, 1.0 / fs, axis=0, edge_order=2)
    a, b, c, d = car.state_space()
    phi, gam0, gam1 = foh(a, b, 1.0 / fs)
    expected = _whole_record_outputs(phi, gam0, gam1, c, d, np.hstack([columns, rates]),
                                     np.zeros(a.shape[0]))  # fmt: skip
    names = car.response_names()
    every = simulate_vehicle(roads, fs, car)
    assert list(every) == list(names)
    for k, name in enumerate(names):
        assert_allclose(every[name], expected[:, k], rtol=0, atol=0, err_msg=name)
    some = [names[-1], names[0]]
    chosen = simulate_vehicle(roads, fs, car, responses=some)
    assert list(chosen) == some
    for name in some:
        assert_allclose(chosen[name], every[name], rtol=0, atol=0)


@pytest.mark.parametrize("n", [9, 65_536 - 250, 65_537, 140_003])
@pytest.mark.parametrize("given_rates", [False, True], ids=["differences", "rates"])
@pytest.mark.parametrize("mapped", [False, True], ids=["memory", "mapped"])
def test_a_lead_in_is_the_joined_records_numbers_bit_for_bit(monkeypatch, n, given_rates,
                                                             mapped):  # fmt: skip
    """A lead-in (its samples, rates and offsets) read through, never joined: the
    responses after it are those of the lead-in and the shifted roads joined into one
    record, exactly, h' by differences across the join or given; the lead-in's 250
    samples put the join off the blocks' edges and onto them; a long record's outputs
    mapped from working files give the same numbers."""
    from equiroad import working_arrays
    from equiroad.models.vehicle_simulate import LeadIn

    if mapped:
        monkeypatch.setattr(working_arrays, "MAPPED_FROM_VALUES", 16)
    car, fs, lead = _full(), 500.0, 250
    rng = np.random.default_rng(n)
    roads = {c: 0.01 + np.cumsum(rng.normal(size=n)) * 1e-4 for c in car.corner_names}
    rates = {c: rng.normal(size=n) * 1e-2 for c in car.corner_names} if given_rates else None
    lines = {c: np.linspace(-3e-3, 0.0, lead) * (k + 1) for k, c in enumerate(car.corner_names)}
    offsets = {c: 0.01 + 0.001 * k for k, c in enumerate(car.corner_names)}
    line_rates = {c: np.full(lead, 0.02 * k) for k, c in enumerate(car.corner_names)}
    joined = {c: np.concatenate([lines[c], roads[c] - offsets[c]]) for c in car.corner_names}
    joined_rates = None if rates is None else {
        c: np.concatenate([line_rates[c], rates[c]]) for c in car.corner_names}  # fmt: skip
    expected = simulate_vehicle(joined, fs, car, joined_rates)
    given = {c: roads[c].copy() for c in car.corner_names}
    got = simulate_vehicle(given, fs, car, rates, lead_in=LeadIn(
        lines, line_rates if given_rates else None, offsets))  # fmt: skip
    assert list(got) == list(expected)
    for name, values in got.items():
        assert values.size == n
        assert_allclose(values, expected[name][lead:], rtol=0, atol=0, err_msg=name)
    for c in car.corner_names:  # the roads given are not shifted in place
        assert np.array_equal(given[c], roads[c])


def test_an_unknown_response_is_one_line_naming_the_cars_responses():
    car = _full()
    roads = {c: np.zeros(64) for c in car.corner_names}
    with pytest.raises(InputError, match=r"no response 'pitch_rate'.*accel_unsprung_FL"):
        simulate_vehicle(roads, 500.0, car, responses=["pitch_rate"])
