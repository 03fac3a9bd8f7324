"""Virtual RPC on the channels of one record at once (lanes), against the per-channel
loop it must equal (the reference kernel), for other cars, gains, loops, block
boundaries, thread groupings and a diverging lane; both lane kernels (each sample as one
map, and every internal step)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import equiroad
import equiroad.methods.vrpc.lanes as lanes_module
from equiroad.errors import ReconstructionDiverged
from equiroad.methods.reconstruct import reconstruct_channels
from equiroad.methods.vrpc.lanes import KERNELS, sample_maps, virtual_rpc_lanes
from equiroad.methods.vrpc.loop import virtual_rpc
from equiroad.models.quarter_car import QuarterCar
from tests.conftest import OTHER_VEHICLES

FS = 1000.0


def _accels(count, n=6000, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        road = np.cumsum(rng.normal(size=n)) * 1e-5 * (1 + 0.2 * k)
        out.append(equiroad.simulate(road - road[0], FS).accel_unsprung)
    return out


CARS = [QuarterCar.paper(), *OTHER_VEHICLES.values()]
CARS.append(QuarterCar(unsprung_mass=45.0, sprung_mass=350.0, tyre_stiffness=200000.0,
                       tyre_damping=100.0, suspension_stiffness=25000.0,
                       suspension_damping=1800.0))  # fmt: skip
GAINS = [(25.0, 0.0, 0.194), (10.0, 30.0, 0.05), (60.0, 5.0, 0.0), (25.0, 1.0, 0.1)]


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("loop", ["explicit", "implicit"])
@pytest.mark.parametrize("highpass_hz", [None, 0.3])
def test_each_lane_is_its_channels_own_loop(loop, highpass_hz, kernel):
    accels = _accels(4)
    together = virtual_rpc_lanes(accels, FS, CARS, GAINS, 1e-5, loop, highpass_hz, kernel=kernel)
    for accel, car, gains, rec in zip(accels, CARS, GAINS, together, strict=True):
        alone = virtual_rpc(accel, FS, car, *gains, dt=1e-5, loop=loop, highpass_hz=highpass_hz)
        scale = np.max(np.abs(alone.excitation))
        assert_allclose(rec.excitation, alone.excitation, rtol=0, atol=1e-11 * scale)
        assert_allclose(rec.accel_simulated, alone.accel_simulated, rtol=0,
                        atol=1e-10 * np.max(np.abs(alone.accel_simulated)))  # fmt: skip
        assert {k: rec.parameters[k] for k in alone.parameters} == alone.parameters
        assert rec.parameters["kernel"] == kernel


def test_the_sample_map_is_the_loop_over_one_sample_from_any_state():
    """The map read off the basis, applied to a random state and input, gives what the
    stepping kernel gives from them (linearity, not only the zero state)."""
    from equiroad.methods.vrpc.kernels import MAP_MM, MAP_MN, MAP_OC, MAP_OD, vrpc_lanes

    rng = np.random.default_rng(4)
    params = lanes_module._lane_params(CARS[:2], GAINS[:2], 1e-4, FS, False)
    maps = sample_maps(params, 1 / FS, 10, False)
    for g in range(2):
        x = rng.normal(size=(1, 7))
        a0, slope, z0, v0 = rng.normal(size=4)
        h, acc = np.empty((1, 1)), np.empty((1, 1))
        stepped = x.copy()
        vrpc_lanes(params[g : g + 1], np.array([[a0]]), np.array([[z0]]), np.array([[v0]]),
                   np.array([a0 + slope / FS]), False, 1 / FS, 10, False, stepped, h, acc,
                   np.array([np.inf]), np.array([-1]), 0)  # fmt: skip
        m = maps[g]
        u = np.array([a0, slope, z0, v0])
        mm, mn = m[MAP_MM:MAP_MN].reshape(7, 7), m[MAP_MN:MAP_OC].reshape(7, 4)
        oc, od = m[MAP_OC:MAP_OD].reshape(2, 7), m[MAP_OD:].reshape(2, 4)
        assert_allclose(mm @ x[0] + mn @ u, stepped[0], rtol=1e-12, atol=1e-12)
        assert_allclose(oc @ x[0] + od @ u, [h[0, 0], acc[0, 0]], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_blocks_and_thread_groups_do_not_change_the_result(monkeypatch, kernel):
    """Blocks of 7 samples (the slope across a block's end) and one group or three give
    the same numbers, bit for bit."""
    accels = _accels(3, n=2003)
    cars, gains = CARS[:3], GAINS[:3]
    reference = virtual_rpc_lanes(accels, FS, cars, gains, 1e-4, threads=1, kernel=kernel)
    monkeypatch.setattr(lanes_module, "_STEPS_PER_BLOCK", 7 * (10 if kernel == "steps" else 100))
    for threads in (1, 3):
        again = virtual_rpc_lanes(accels, FS, cars, gains, 1e-4, threads=threads, kernel=kernel)
        for a, b in zip(reference, again, strict=True):
            assert np.array_equal(a.excitation, b.excitation)


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_diverging_lane_raises_as_its_channel_alone_does(kernel):
    accels = _accels(3)
    gains = [GAINS[0], (400.0, 0.0, 2.0), GAINS[0]]  # kd far beyond m/c_m: unstable
    with pytest.raises(ReconstructionDiverged) as alone:
        virtual_rpc(accels[1], FS, CARS[0], *gains[1], dt=1e-5)
    with pytest.raises(ReconstructionDiverged) as together:
        virtual_rpc_lanes(accels, FS, [CARS[0]] * 3, gains, 1e-5, kernel=kernel)
    assert str(together.value) == str(alone.value)


def test_reconstruct_channels_equals_reconstruct_per_channel():
    """Through the public entry point, conditioning and all: vrpc steps the channels
    together, inverse runs them one by one, and both equal reconstruct per channel."""
    accels = _accels(4)
    for method in ("vrpc", "inverse"):
        many = reconstruct_channels(accels, FS, CARS, method)
        for accel, car, rec in zip(accels, CARS, many, strict=True):
            one = equiroad.reconstruct(accel, FS, car, method)
            assert_allclose(rec.excitation, one.excitation, rtol=0,
                            atol=1e-10 * np.max(np.abs(one.excitation)))  # fmt: skip
            assert rec.conditioning == one.conditioning
        assert ("lanes" in many[0].parameters) == (method == "vrpc")


def test_four_wheels_as_a_logger_writes_them(tmp_path, capsys):
    """``reconstruct --all --method vrpc`` on a record as the field has it: cut 15 s into
    the drive, ending abruptly, 1 g of gravity and a 0.05 m/s² offset, in g, 1 % noise,
    RPC III, the rear axle a heavier car from the model file's tables. Judged over the
    whole record in 0.5-30 Hz against the true excitation (measured on 80 s: 4.1-4.7 %,
    3.2-3.5 % after the first 2 s; here 40 s), and each lane equal to its channel
    reconstructed alone."""
    import dataclasses

    from scipy import signal

    from equiroad.cli.app import main
    from equiroad.io.formats import read_recording, write_recording
    from equiroad.io.recording import Channel, Recording
    from equiroad.road.iso8608 import gd_of_class, road_excitation

    car = QuarterCar.paper()
    rear = dataclasses.replace(car, sprung_mass=1.3 * car.sprung_mass,
                               suspension_stiffness=1.2 * car.suspension_stiffness)  # fmt: skip
    cars = {"FL": car, "FR": car, "RL": rear, "RR": rear}
    rng = np.random.default_rng(7)
    start, stop = 15000, 40000 - 2300
    truth, measured = {}, []
    for k, (name, model) in enumerate(cars.items()):
        _, h = road_excitation(20.0, 40.0, FS, gd_of_class("C"), seed=10 + k)
        a = equiroad.simulate(h, FS, model).accel_unsprung[start:stop]
        truth[name] = h[start:stop]
        noisy = a + 9.80665 + 0.05 + 0.01 * np.std(a) * rng.standard_normal(a.size)
        measured.append(Channel(name, noisy / 9.80665, FS, "g"))
    source = write_recording(tmp_path / "drive.rsp", Recording(measured))
    keys = ("unsprung_mass", "sprung_mass", "tyre_stiffness", "tyre_damping",
            "suspension_stiffness", "suspension_damping")  # fmt: skip
    text = "[quarter_car]\n" + "".join(f"{k} = {float(getattr(car, k))}\n" for k in keys)
    for name in ("RL", "RR"):
        text += f"[quarter_car.{name}]\n" + "".join(f"{k} = {float(getattr(rear, k))}\n"
                                                    for k in keys)  # fmt: skip
    (tmp_path / "cars.toml").write_text(text)
    common = ["--method", "vrpc", "--model", str(tmp_path / "cars.toml")]
    assert main(["reconstruct", str(source), "-o", str(tmp_path / "all.csv"), "--all",
                 *common]) == 0  # fmt: skip
    together = read_recording(tmp_path / "all.csv")
    sos = signal.butter(4, [0.5, 30.0], btype="band", fs=FS, output="sos")
    for name in cars:
        estimate = together.channel(f"excitation_{name}").values
        error = signal.sosfiltfilt(sos, estimate - truth[name])
        band = signal.sosfiltfilt(sos, truth[name])
        assert np.sqrt(np.mean(error**2)) < 0.06 * np.sqrt(np.mean(band**2)), name
    for name in ("FL", "RL"):  # one of each car
        assert main(["reconstruct", str(source), "-o", str(tmp_path / f"{name}.csv"),
                     "--column", name, *common]) == 0  # fmt: skip
        alone = read_recording(tmp_path / f"{name}.csv").channel("excitation").values
        estimate = together.channel(f"excitation_{name}").values
        assert_allclose(estimate, alone, rtol=0, atol=1e-9 * np.max(np.abs(alone)))
    capsys.readouterr()
