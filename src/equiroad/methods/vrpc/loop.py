"""The paper's "Virtual RPC" estimator (Section 2), compiled.

1. z_TE = measured unsprung acceleration integrated twice (preliminary excitation).
2. The model, driven by the corrected excitation, gives the simulated acceleration a_S.
3. e'' = a_T - a_S is integrated twice and passed through a PID (kp, ki, kd): z_C.
4. h = z_TE + z_C drives the model at the next internal step.

The loop runs at a fixed internal step (1e-5 s by default, as in the paper) with the
measurement linearly interpolated onto it; results are kept at the measured samples
only, so memory scales with the number of samples.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from equiroad.analysis.checks import check_signal
from equiroad.constants import PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.methods.registry import Estimator, ProgressCallback
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc.common import (
    LOOPS,
    PAPER_DT,
    PAPER_GAINS,
    Loop,
    check_gains,
    check_loop,
    divergence_limit,
    internal_steps_per_sample,
    loop_parameters,
    loop_result,
    preliminary_excitation,
)
from equiroad.methods.vrpc.kernels import VRPC_STATE_SIZE, vrpc_batch, vrpc_chunk
from equiroad.methods.vrpc.options import VrpcOptions
from equiroad.methods.vrpc.response import stability_hint
from equiroad.models.discretize import zoh
from equiroad.models.nonlinear import NonlinearQuarterCar, nonlinear_vrpc_chunk
from equiroad.models.quarter_car import RESPONSE_NAMES, QuarterCar

__all__ = [
    "ESTIMATOR",
    "LOOPS",
    "PAPER_DT",
    "PAPER_GAINS",
    "LoopStepper",
    "VrpcOptions",
    "check_loop",
    "compiled_loop",
    "preliminary_excitation",
    "virtual_rpc",
    "virtual_rpc_batch",
]

#: Internal steps per kernel call, so progress can be reported on long records.
_STEPS_PER_CHUNK = 250_000


def virtual_rpc(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    loop: str = "explicit",
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
    target: str = "accel_unsprung",
) -> Reconstruction:
    """Reconstruct the excitation with the paper's Virtual RPC loop.

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung (wheel) vertical acceleration (m/s^2), uniformly sampled,
        starting at t = 0 from rest.
    fs : float
        Sample rate (Hz).
    model : QuarterCar, optional
        Vehicle model (paper Table 1 by default).
    kp, ki, kd : float
        PID gains acting on the twice-integrated acceleration error (paper: 25, 0, 0.194).
    dt : float
        Largest internal step (s). The step used divides the sample interval evenly:
        ``1 / (fs * ceil(1 / (fs * dt)))``; it is reported in ``parameters["dt"]``.
    loop : {"explicit", "implicit"}
        ``"explicit"`` is the paper's loop: the derivative term reaches h' (and the tyre
        damper) one internal step late, which bounds kd below about m/c_m.
        ``"implicit"`` solves that algebraic loop exactly at each step (no such bound).
    highpass_hz : float, optional
        Cut-off (Hz) of the drift-removal step, off by default (the paper has none).
        See :func:`preliminary_excitation`.
    progress : callable, optional
        Called as ``progress(samples_done, samples_total)`` while the loop runs.
    target : str
        What ``accel`` is: the wheel acceleration (the paper's), or ``accel_sprung``
        (m/s^2), ``suspension_deflection`` (m) or ``tyre_force`` (N) for the linear
        quarter car (:mod:`equiroad.methods.vrpc.targets`).

    Returns
    -------
    Reconstruction
        ``accel_simulated`` and ``accel_measured`` in the target's unit.

    Raises
    ------
    ReconstructionDiverged
        When the loop becomes unstable (the acceleration error grows beyond 1000 times
        the measured peak); the error names the gains and the time.
    """
    model = QuarterCar.paper() if model is None else model
    if target != "accel_unsprung":
        return _target_loop(accel, fs, model, (kp, ki, kd), dt, loop, highpass_hz, progress,
                            target)  # fmt: skip
    if not isinstance(model, (QuarterCar, NonlinearQuarterCar)):
        from equiroad.methods.vrpc.protocol import virtual_rpc_model

        return virtual_rpc_model(
            accel, fs, model, kp=kp, ki=ki, kd=kd, dt=dt, loop=loop, highpass_hz=highpass_hz,
            progress=progress,
        )  # fmt: skip
    a_meas, z_pre, v_pre = preliminary_excitation(
        check_signal(accel, fs, "measured acceleration"), fs, highpass_hz
    )
    kp, ki, kd = check_gains(kp, ki, kd)
    implicit = check_loop(loop) == "implicit"
    n_sub = internal_steps_per_sample(fs, dt)
    step = 1.0 / (fs * n_sub)
    if isinstance(model, NonlinearQuarterCar) and highpass_hz is not None:
        raise InputError(
            "not supported with a nonlinear model yet: in our tests the "
            "loop ran away (errors of metres) on the conditioned signal",
            "highpass_hz",
        )
    kernel, leading, linear = compiled_loop(model, step)
    out_h, out_a = _loop(kernel, leading, a_meas, z_pre, v_pre, fs, n_sub, (kp, ki, kd),
                         implicit, linear, progress)  # fmt: skip
    return loop_result(
        out_h, out_a, a_meas, z_pre, fs, (kp, ki, kd), step, n_sub, loop, highpass_hz, model
    )


def compiled_loop(model: QuarterCar | NonlinearQuarterCar, step: float) -> tuple:
    """The compiled loop of a quarter car and its leading arguments: the linear car's
    (:func:`~equiroad.methods.vrpc.kernels.vrpc_chunk`, its discrete matrices at the
    internal ``step`` in s) or the nonlinear car's
    (:func:`~equiroad.models.nonlinear.nonlinear_vrpc_chunk`, its tables); and the
    linear car behind it (for the stability hint).

    Parameters
    ----------
    model : QuarterCar or NonlinearQuarterCar
        The car.
    step : float
        The internal step (s).
    """
    if isinstance(model, NonlinearQuarterCar):
        arr = model.arrays
        assert arr is not None  # made on construction
        leading = (arr["params"], arr["spring_x"], arr["spring_f"], arr["poly"],
                   arr["damper_v"], arr["damper_f"])  # fmt: skip
        return nonlinear_vrpc_chunk, leading, model.base
    a, b, c, d = model.state_space()
    phi, gam = zoh(a, b, step)
    return vrpc_chunk, (phi, gam, c[0], d[0]), model


class LoopStepper:
    """Each lane's own compiled loop (:func:`compiled_loop`: a nonlinear car's too) over a
    record given block by block, its state carried: :func:`virtual_rpc`'s numbers for a
    record read in blocks, with the interface of
    :class:`~equiroad.methods.vrpc.lanes.LaneStepper` (whose mapped kernel takes linear
    cars only).

    Parameters
    ----------
    models : sequence of QuarterCar or NonlinearQuarterCar
        Each lane's model.
    gains, fs, dt, loop, limits
        As :class:`~equiroad.methods.vrpc.lanes.LaneStepper` takes them.
    """

    def __init__(self, models, gains, fs: float, dt: float, loop: str, limits) -> None:
        self.gains = [check_gains(*g) for g in gains]
        self.loop = check_loop(loop)
        self.implicit = self.loop == "implicit"
        self.fs = fs
        self.n_sub = internal_steps_per_sample(fs, dt)
        self.step_s = 1.0 / (fs * self.n_sub)
        self._loops = [compiled_loop(m, self.step_s) for m in models]
        self._state = np.zeros((len(self._loops), VRPC_STATE_SIZE))
        self._limits = [float(limit) for limit in limits]
        self.done = 0

    def parameters(self, lane: int) -> dict:
        """A lane's ``Reconstruction.parameters`` (:func:`virtual_rpc`'s).

        Parameters
        ----------
        lane : int
            The lane.
        """
        return loop_parameters(self.gains[lane], self.step_s, self.n_sub, self.loop, None)

    def step(self, accel, z_pre, v_pre, after, ends: bool) -> tuple[np.ndarray, np.ndarray]:
        """The excitation and the in-loop acceleration of the block's samples, (M, L)
        each.

        Parameters
        ----------
        accel, z_pre, v_pre, after, ends
            As :meth:`~equiroad.methods.vrpc.lanes.LaneStepper.step` takes them.

        Raises
        ------
        ReconstructionDiverged
            When a lane's loop became unstable.
        """
        m = accel.shape[0]
        h, sim = np.empty_like(accel), np.empty_like(accel)
        for lane, (kernel, leading, linear) in enumerate(self._loops):
            # the sample after the block: the measurement's slope over the last one
            a = accel[:, lane] if ends else np.append(accel[:, lane], after[lane])
            out_h, out_a = np.empty(m), np.empty(m)
            kp, ki, kd = self.gains[lane]
            k = kernel(*leading, np.ascontiguousarray(a), np.ascontiguousarray(z_pre[:, lane]),
                       np.ascontiguousarray(v_pre[:, lane]), 1.0 / self.fs, self.n_sub, kp, ki,
                       kd, self.implicit, self._state[lane], 0, m, out_h, out_a,
                       self._limits[lane])  # fmt: skip
            if k >= 0:
                hint = stability_hint(linear, kd, self.implicit)
                at = (self.done + k) / self.fs
                raise ReconstructionDiverged(kp, ki, kd, at, self.step_s, hint=hint)
            h[:, lane], sim[:, lane] = out_h, out_a
        self.done += m
        return h, sim


def _loop(kernel, leading, a_meas, z_pre, v_pre, fs, n_sub, gains, implicit, linear,
          progress):  # fmt: skip
    """Run a compiled loop over the record in chunks; the excitation and P'' sampled."""
    kp, ki, kd = gains
    n = a_meas.size
    out_h = np.empty(n)
    out_a = np.empty(n)
    state = np.zeros(VRPC_STATE_SIZE)
    limit = divergence_limit(a_meas)
    chunk = max(1, _STEPS_PER_CHUNK // n_sub)
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        k = kernel(
            *leading, a_meas, z_pre, v_pre, 1.0 / fs, n_sub,
            kp, ki, kd, implicit, state, start, stop, out_h, out_a, limit,
        )  # fmt: skip
        if k >= 0:
            hint = stability_hint(linear, kd, implicit)
            raise ReconstructionDiverged(kp, ki, kd, k / fs, 1.0 / (fs * n_sub), hint=hint)
        if progress is not None:
            progress(stop, n)
    return out_h, out_a


def _target_loop(accel, fs, model, gains, dt, loop, highpass_hz, progress, target):
    """The loop on another target than the wheel acceleration (module
    :mod:`equiroad.methods.vrpc.targets`)."""
    from equiroad.methods.vrpc.targets import target_coordinates, tracked_measurement
    from equiroad.models.simulate import simulate

    if not isinstance(model, QuarterCar):
        raise InputError(
            f"method 'vrpc' tracks {target!r} for the linear quarter car only, not a "
            f"{type(model).__name__}; use rpc for this model", "target",
        )  # fmt: skip
    measured = check_signal(accel, fs, f"measured {target}")
    kind, values = tracked_measurement(measured, model, target)
    if kind == "acceleration":
        a_meas, z_pre, v_pre = preliminary_excitation(values, fs, highpass_hz)
    else:
        if highpass_hz is not None:
            raise InputError("applies to acceleration targets only", "highpass_hz")
        # the measured travel is the position itself; its derivatives by differences
        z_pre = values
        v_pre = np.gradient(z_pre, 1.0 / fs)
        a_meas = np.gradient(v_pre, 1.0 / fs)
    kp, ki, kd = check_gains(*gains)
    implicit = check_loop(loop) == "implicit"
    n_sub = internal_steps_per_sample(fs, dt)
    a, b, c, d = model.state_space()
    leading = target_coordinates(*zoh(a, b, 1.0 / (fs * n_sub)), c, d, model, target)
    out_h, out_p = _loop(vrpc_chunk, leading, a_meas, z_pre, v_pre, fs, n_sub, (kp, ki, kd),
                         implicit, model, progress)  # fmt: skip
    if target == "tyre_force":
        simulated = out_p * (model.sprung_mass + model.unsprung_mass)
    elif target == "suspension_deflection":
        # the loop's own variable is P'' = -(travel)''; the travel is the estimate's
        simulated = simulate(out_h, fs, model).suspension_deflection
    else:
        simulated = out_p
    return loop_result(
        out_h,
        simulated,
        measured,
        z_pre,
        fs,
        (kp, ki, kd),
        1.0 / (fs * n_sub),
        n_sub,
        loop,
        highpass_hz,
        model,
        targets=[target],
    )


def virtual_rpc_batch(
    accel: np.ndarray,
    fs: float,
    gains: np.ndarray,
    model: QuarterCar | None = None,
    dt: float = PAPER_DT,
    loop: Loop = "explicit",
    highpass_hz: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Run Virtual RPC for many gain sets at once (compiled, vectorised over the sets).

    Parameters
    ----------
    accel : array_like, shape (N,)
        Measured unsprung acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    gains : array_like, shape (G, 3)
        Rows of (kp, ki, kd).
    model : QuarterCar, optional
    dt : float
        Largest internal step (s).
    loop : {"explicit", "implicit"}
    highpass_hz : float, optional
        Drift removal, as in :func:`virtual_rpc`.

    Returns
    -------
    excitation : ndarray, shape (G, N)
        Estimated excitation (m) per gain set; meaningless from ``diverged_at`` on.
    diverged_at : ndarray of int, shape (G,)
        Sample index at which a set diverged, -1 for a stable one.
    """
    model = QuarterCar.paper() if model is None else model
    if not isinstance(model, QuarterCar):
        raise InputError(
            "batch (grid) Virtual RPC runs the linear quarter car only in this version; "
            "use virtual_rpc per gain set for other models"
        )
    a_meas, z_pre, v_pre = preliminary_excitation(
        check_signal(accel, fs, "measured acceleration"), fs, highpass_hz
    )
    table = np.asarray(gains, dtype=float)
    if table.ndim != 2 or table.shape[1] != 3 or not np.all(np.isfinite(table)):
        raise InputError("gains must be a finite array of shape (G, 3): rows of kp, ki, kd")
    implicit = check_loop(loop) == "implicit"
    n_sub = internal_steps_per_sample(fs, dt)
    a, b, c, d = model.state_space()
    phi, gam = zoh(a, b, 1.0 / (fs * n_sub))
    out = np.empty((table.shape[0], a_meas.size))
    diverged_at = np.empty(table.shape[0], dtype=np.int64)
    limit = divergence_limit(a_meas)
    kp, ki, kd = (np.ascontiguousarray(table[:, i]) for i in range(3))
    vrpc_batch(
        phi, gam, c[0], d[0], a_meas, z_pre, v_pre, 1.0 / fs, n_sub,
        kp, ki, kd, implicit, out, limit, diverged_at,
    )  # fmt: skip
    return out, diverged_at


def _run(accel, fs, model, options: VrpcOptions, progress, target=("accel_unsprung",)):
    (name,) = tuple(target)
    gains = (options.kp, options.ki, options.kd)
    note = None
    if hasattr(model, "responses"):  # a model from data: where its loop is stable
        from equiroad.methods.vrpc.state_space import virtual_rpc_state_space

        chosen, note = _state_space_gains(model, name, gains)
        return virtual_rpc_state_space(accel, fs, model, name, chosen, options.highpass_hz,
                                       note)  # fmt: skip
    if name != "accel_unsprung" and gains == (PAPER_KP, PAPER_KI, PAPER_KD):
        # Table 2's gains are the wheel's: for another target they are scaled to a
        # stable loop (module equiroad.methods.vrpc.targets)
        from equiroad.methods.vrpc.targets import GAIN_MARGIN, target_gains

        car = QuarterCar.paper() if model is None else model
        if isinstance(car, QuarterCar):
            gains, halvings = target_gains(car, name, *gains)
            note = (f"Table 2's gains halved {halvings} times for {name}: a stable loop "
                    f"with {GAIN_MARGIN:g} times them")  # fmt: skip
    rec = virtual_rpc(
        accel, fs, model, kp=gains[0], ki=gains[1], kd=gains[2], dt=options.dt,
        loop=options.loop, highpass_hz=options.highpass_hz, progress=progress, target=name,
    )  # fmt: skip
    if note is None:
        return rec
    return dataclasses.replace(rec, parameters={**rec.parameters, "gains_from": note})


def _state_space_gains(model, target: str, gains: tuple[float, float, float]):
    """The gains for a model from data and where they came from: Table 2's halved to a
    stable loop with a margin when not given (:mod:`equiroad.methods.vrpc.state_space`)."""
    if gains != (PAPER_KP, PAPER_KI, PAPER_KD):
        return gains, "given"
    from equiroad.methods.vrpc.state_space import stable_gains
    from equiroad.methods.vrpc.targets import GAIN_MARGIN

    found, halvings = stable_gains(model, target, *gains, GAIN_MARGIN)
    return found, (f"Table 2's gains halved {halvings} times for {target}: a stable loop "
                   f"through the model from data with {GAIN_MARGIN:g} times them")  # fmt: skip


def _run_many(accels, fs, models, options: VrpcOptions, progress):
    """The wheels of one record stepped together (:mod:`equiroad.methods.vrpc.lanes`):
    linear quarter cars only, else None (each channel then runs alone)."""
    cars = [QuarterCar.paper() if m is None else m for m in models]
    if not all(type(car) is QuarterCar for car in cars):
        return None
    from equiroad.methods.vrpc.lanes import virtual_rpc_lanes

    gains = [(options.kp, options.ki, options.kd)] * len(cars)
    return virtual_rpc_lanes(accels, fs, cars, gains, options.dt, options.loop,
                             options.highpass_hz, progress)  # fmt: skip


ESTIMATOR = Estimator(
    name="vrpc",
    summary="the paper's Virtual RPC: a quarter car in closed loop with a PID controller",
    options=VrpcOptions,
    run=_run,
    models="any vehicle model (linear, nonlinear or a protocol model)",
    targets=RESPONSE_NAMES,
    in_loop=True,
    run_many=_run_many,
)
