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

import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Literal

import numpy as np
from scipy import signal

from equiroad.analysis.checks import check_signal
from equiroad.analysis.integration import double_integrate
from equiroad.constants import FADE_S, LOOPS, PAPER_DT_S, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import InputError, ReconstructionDiverged
from equiroad.methods.regularisation import check_highpass
from equiroad.methods.result import Reconstruction
from equiroad.methods.vrpc_response import derivative_gain_bound
from equiroad.models.discretize import zoh
from equiroad.models.kernels import VRPC_STATE_SIZE, vrpc_batch, vrpc_chunk
from equiroad.models.nonlinear import NonlinearQuarterCar, nonlinear_vrpc_chunk
from equiroad.models.quarter_car import QuarterCar

#: The paper's Table 2 gains (read-only).
PAPER_GAINS: Mapping[str, float] = MappingProxyType(
    {"kp": PAPER_KP, "ki": PAPER_KI, "kd": PAPER_KD}
)
#: The paper's internal step (s).
PAPER_DT = PAPER_DT_S
#: Internal steps per kernel call, so progress can be reported on long records.
_STEPS_PER_CHUNK = 250_000
#: A loop whose acceleration error exceeds this many times the measured peak diverged.
_DIVERGENCE_FACTOR = 1e3

ProgressCallback = Callable[[int, int], None]
Loop = Literal["explicit", "implicit"]


def internal_steps_per_sample(fs: float, dt: float) -> int:
    """Number of internal steps per sample interval: the smallest with step <= ``dt``."""
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"internal step dt must be a positive number of seconds, got {dt!r}")
    ratio = 1.0 / (fs * dt)
    n_sub = max(1, math.ceil(ratio - 1e-9 * ratio))
    if n_sub > 10_000_000:
        raise InputError(f"internal step dt={dt:g} s is too small for a {fs:g} Hz signal")
    return n_sub


def check_gains(kp: float, ki: float, kd: float) -> tuple[float, float, float]:
    """Validate PID gains (finite numbers) and return them as floats."""
    out = []
    for name, value in (("kp", kp), ("ki", ki), ("kd", kd)):
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(f"gain {name} must be a number, got {value!r}") from None
        if not math.isfinite(number):
            raise InputError(f"gain {name} must be finite, got {value!r}")
        out.append(number)
    return out[0], out[1], out[2]


def virtual_rpc(
    accel: np.ndarray,
    fs: float,
    model: QuarterCar | None = None,
    kp: float = PAPER_GAINS["kp"],
    ki: float = PAPER_GAINS["ki"],
    kd: float = PAPER_GAINS["kd"],
    dt: float = PAPER_DT,
    loop: Loop = "explicit",
    highpass_hz: float | None = None,
    progress: ProgressCallback | None = None,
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

    Returns
    -------
    Reconstruction

    Raises
    ------
    ReconstructionDiverged
        When the loop becomes unstable (the acceleration error grows beyond 1000 times
        the measured peak); the error names the gains and the time.
    """
    model = QuarterCar.paper() if model is None else model
    if not isinstance(model, (QuarterCar, NonlinearQuarterCar)):
        from equiroad.methods.vrpc_protocol import virtual_rpc_model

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
    if isinstance(model, NonlinearQuarterCar):
        if highpass_hz is not None:
            raise InputError(
                "--highpass with a nonlinear model is not supported yet: in our tests the "
                "loop ran away (errors of metres) on the conditioned signal"
            )
        arr = model.arrays
        kernel = nonlinear_vrpc_chunk
        leading = (
            arr["params"], arr["spring_x"], arr["spring_f"], arr["poly"], arr["damper_v"],
            arr["damper_f"],
        )  # fmt: skip
        linear = model.base
    else:
        kernel = vrpc_chunk
        linear = model
    a, b, c, d = linear.state_space()
    phi, gam = zoh(a, b, step)
    if kernel is vrpc_chunk:
        leading = (phi, gam, c[0], d[0])
    n = a_meas.size
    out_h = np.empty(n)
    out_a = np.empty(n)
    state = np.zeros(VRPC_STATE_SIZE)
    limit = _DIVERGENCE_FACTOR * max(float(np.max(np.abs(a_meas))), 1.0)
    chunk = max(1, _STEPS_PER_CHUNK // n_sub)
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        k = kernel(
            *leading, a_meas, z_pre, v_pre, 1.0 / fs, n_sub,
            kp, ki, kd, implicit, state, start, stop, out_h, out_a, limit,
        )  # fmt: skip
        if k >= 0:
            hint = _stability_hint(linear, kd, implicit)
            raise ReconstructionDiverged(kp, ki, kd, k / fs, step, hint=hint)
        if progress is not None:
            progress(stop, n)
    return Reconstruction(
        time=np.arange(n) / fs,
        excitation=out_h,
        accel_simulated=out_a,
        accel_measured=a_meas,
        preliminary_excitation=z_pre,
        method="vrpc",
        parameters={
            "kp": kp,
            "ki": ki,
            "kd": kd,
            "dt": step,
            "steps_per_sample": n_sub,
            "loop": loop,
            "highpass_hz": highpass_hz,
        },
        model=model,
    )


def preliminary_excitation(
    accel: np.ndarray, fs: float, highpass_hz: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The loop's measurement and first guess: ``(accel_used, z_TE, z_TE')``.

    Without ``highpass_hz`` (the paper's method) z_TE is the measurement integrated twice
    from rest. A measured acceleration carries an offset and a slow drift that this turns
    into parabolas, which the loop then reproduces (its response is 1 at low frequency).
    With ``highpass_hz`` (drift removal):

    1. the measurement is high-passed by a Butterworth of order 2 run forwards and
       backwards (zero phase; magnitude falling as f^4 below the cut-off, so the twice-
       integrated result stays bounded);
    2. it is integrated twice from rest;
    3. the least-squares line is removed from z_TE (and its slope from z_TE'): the zero-
       phase filter leaves the signal not at rest at t = 0, and the integration
       constants that follow would otherwise grow into a ramp;
    4. z_TE is faded in over the first ``FADE_S`` seconds with a half cosine w(t),
       so the loop starts at rest (its model does), and z_TE', a_T become the exact
       derivatives of w z_TE (w z' + w' z and w a + 2 w' z' + w'' z).

    The loop then tracks this conditioned acceleration (the reconstruction's
    ``accel_measured``), consistently with z_TE. The faded-in start is not a
    reconstruction of the road and belongs to the settling time.
    """
    if highpass_hz is None:
        z_pre, v_pre = double_integrate(accel, fs)
        return accel, z_pre, v_pre
    check_highpass(highpass_hz, fs)
    sos = signal.butter(2, highpass_hz, btype="highpass", fs=fs, output="sos")
    filtered = signal.sosfiltfilt(sos, accel)
    z_pre, v_pre = double_integrate(filtered, fs)
    t = np.arange(accel.size) / fs
    slope, offset = np.polyfit(t, z_pre, 1)
    z_pre -= offset + slope * t
    v_pre -= slope
    fade = min(FADE_S, 0.25 * t[-1])
    phase = np.pi * np.minimum(t / fade, 1.0)
    w = 0.5 - 0.5 * np.cos(phase)
    w1 = np.where(t < fade, 0.5 * np.pi / fade * np.sin(phase), 0.0)
    w2 = np.where(t < fade, 0.5 * (np.pi / fade) ** 2 * np.cos(phase), 0.0)
    a_used = w * filtered + 2 * w1 * v_pre + w2 * z_pre
    return a_used, w * z_pre, w * v_pre + w1 * z_pre


def check_loop(loop: str) -> str:
    """Validate the loop variant name."""
    if loop not in LOOPS:
        raise InputError(f"unknown loop {loop!r}; use one of: {', '.join(LOOPS)}")
    return loop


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
    limit = _DIVERGENCE_FACTOR * max(float(np.max(np.abs(a_meas))), 1.0)
    kp, ki, kd = (np.ascontiguousarray(table[:, i]) for i in range(3))
    vrpc_batch(
        phi, gam, c[0], d[0], a_meas, z_pre, v_pre, 1.0 / fs, n_sub,
        kp, ki, kd, implicit, out, limit, diverged_at,
    )  # fmt: skip
    return out, diverged_at


def _stability_hint(model: QuarterCar, kd: float, implicit: bool) -> str:
    bound = derivative_gain_bound(model)
    if not implicit and kd >= 0.9 * bound:
        return (
            f"the derivative term reaches the tyre damper one step late, which bounds kd below "
            f"about m/c_m = {bound:.3g} for this model (loop='implicit' removes this bound)"
        )
    return "try smaller gains"
