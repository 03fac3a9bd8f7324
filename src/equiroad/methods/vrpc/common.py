"""What the two Virtual RPC loops share: settings checks and the preliminary excitation.

The compiled loop (:mod:`equiroad.methods.vrpc.loop`) and the protocol-model loop
(:mod:`equiroad.methods.vrpc.protocol`) both take their gains, loop variant and internal
step through these checks and start from the same first guess.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Literal

import numpy as np

from equiroad.analysis.integration import double_integrate
from equiroad.constants import FADE_S, LOOPS, PAPER_DT_S, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import check_highpass

__all__ = [
    "DIVERGENCE_FACTOR",
    "LOOPS",
    "MAX_STEPS_PER_SAMPLE",
    "PAPER_DT",
    "PAPER_GAINS",
    "Loop",
    "check_gains",
    "check_loop",
    "divergence_limit",
    "faded_in",
    "first_guess_highpass",
    "internal_steps_per_sample",
    "loop_parameters",
    "loop_result",
    "preliminary_excitation",
]

#: The paper's Table 2 gains (read-only).
PAPER_GAINS: Mapping[str, float] = MappingProxyType(
    {"kp": PAPER_KP, "ki": PAPER_KI, "kd": PAPER_KD}
)
#: The paper's internal step (s).
PAPER_DT = PAPER_DT_S
#: Internal steps per sample at most: 1e4 is dt = 1e-7 s at 1 kHz, 100 times finer than
#: the paper's step, past which the loop changes by rounding only.
MAX_STEPS_PER_SAMPLE = 10_000
#: A loop whose acceleration error exceeds this many times the measured peak diverged.
DIVERGENCE_FACTOR = 1e3

Loop = Literal["explicit", "implicit"]


def divergence_limit(accel: np.ndarray) -> float:
    """The acceleration error (m/s^2) beyond which a loop is taken to have diverged.

    Parameters
    ----------
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    """
    return DIVERGENCE_FACTOR * max(float(np.max(np.abs(accel))), 1.0)


def internal_steps_per_sample(fs: float, dt: float) -> int:
    """Number of internal steps per sample interval: the smallest with step <= ``dt``.

    Parameters
    ----------
    fs : float
        Sample rate (Hz).
    dt : float
        Internal step (s).
    """
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"internal step dt must be a positive number of seconds, got {dt!r}")
    ratio = 1.0 / (fs * dt)
    n_sub = max(1, math.ceil(ratio - 1e-9 * ratio))
    if n_sub > MAX_STEPS_PER_SAMPLE:
        smallest = 1 / (fs * MAX_STEPS_PER_SAMPLE)
        raise InputError(
            f"internal step dt={dt:g} s is {n_sub} steps per {fs:g} Hz sample, more than "
            f"{MAX_STEPS_PER_SAMPLE}: hours of work for nothing; give dt >= {smallest:.3g} s"
        )
    return n_sub


def check_gains(kp: float, ki: float, kd: float) -> tuple[float, float, float]:
    """Validate PID gains (finite numbers) and return them as floats.

    Parameters
    ----------
    kp, ki, kd : float
        The PID gains: proportional (1), integral (1/s), derivative (s).
    """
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

    Parameters
    ----------
    accel : ndarray
        Measured wheel acceleration (m/s^2).
    fs : float
        Sample rate (Hz).
    highpass_hz : float, optional
        High-pass cut-off (Hz).
    """
    if highpass_hz is None:
        z_pre, v_pre = double_integrate(accel, fs)
        return accel, z_pre, v_pre
    from scipy import signal

    filtered = signal.sosfiltfilt(first_guess_highpass(highpass_hz, fs), accel)
    z_pre, v_pre = double_integrate(filtered, fs)
    t = np.arange(accel.size) / fs
    slope, offset = np.polyfit(t, z_pre, 1)
    z_pre -= offset + slope * t
    v_pre -= slope
    return faded_in(filtered, z_pre, v_pre, t, t[-1])


def first_guess_highpass(highpass_hz: float, fs: float) -> np.ndarray:
    """The second-order sections of the first guess's high-pass (``highpass_hz``): a
    Butterworth of order 2, run forwards and backwards by its caller.

    Parameters
    ----------
    highpass_hz : float
        Cut-off (Hz).
    fs : float
        Sample rate (Hz).
    """
    from scipy import signal

    check_highpass(highpass_hz, fs)
    return signal.butter(2, highpass_hz, btype="highpass", fs=fs, output="sos")


def faded_in(
    accel: np.ndarray, z: np.ndarray, v: np.ndarray, t: np.ndarray, duration_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a, z, z')`` faded in with a half cosine w(t) over the first ``FADE_S`` seconds
    (a quarter of a short record): ``w z``, and its exact derivatives ``w z' + w' z`` and
    ``w a + 2 w' z' + w'' z``; at any stretch of the record (``t`` its times).

    Parameters
    ----------
    accel, z, v : ndarray
        The acceleration (m/s^2), displacement (m) and velocity (m/s) at ``t``.
    t : ndarray
        Their times (s) from the record's start.
    duration_s : float
        The whole record's duration (s).
    """
    fade = min(FADE_S, 0.25 * duration_s)
    phase = np.pi * np.minimum(t / fade, 1.0)
    w = 0.5 - 0.5 * np.cos(phase)
    w1 = np.where(t < fade, 0.5 * np.pi / fade * np.sin(phase), 0.0)
    w2 = np.where(t < fade, 0.5 * (np.pi / fade) ** 2 * np.cos(phase), 0.0)
    return w * accel + 2 * w1 * v + w2 * z, w * z, w * v + w1 * z


def check_loop(loop: str) -> str:
    """Validate the loop variant name (case-insensitive); return it in lower case.

    Parameters
    ----------
    loop : {"explicit", "implicit"}
        The loop variant.
    """
    key = str(loop).strip().lower()
    if key not in LOOPS:
        raise InputError(f"unknown loop {loop!r}; use one of: {', '.join(LOOPS)}", "loop")
    return key


def loop_parameters(gains: tuple[float, float, float], step: float, n_sub: int, loop: str,
                    highpass_hz: float | None, **more: object) -> dict:  # fmt: skip
    """A Virtual RPC loop's ``Reconstruction.parameters``: its gains, its internal step
    and steps per sample, its variant and high-pass, and ``more`` (the lanes').

    Parameters
    ----------
    gains : (float, float, float)
        kp, ki (1/s), kd (s).
    step : float
        The internal step (s).
    n_sub : int
        Internal steps per sample.
    loop : str
        The loop variant.
    highpass_hz : float or None
        The excitation's high-pass (Hz).
    **more
        Further parameters the loop reports.
    """
    kp, ki, kd = gains
    return {"kp": kp, "ki": ki, "kd": kd, "dt": step, "steps_per_sample": n_sub,
            "loop": check_loop(loop), "highpass_hz": highpass_hz, **more}  # fmt: skip


def loop_result(out_h: np.ndarray, out_a: np.ndarray, a_meas: np.ndarray, z_pre: np.ndarray,
                fs: float, gains: tuple[float, float, float], step: float, n_sub: int,
                loop: str, highpass_hz: float | None, car, **more: object):  # fmt: skip
    """The :class:`~equiroad.methods.result.Reconstruction` of a Virtual RPC loop (the
    compiled one and the protocol model's, stepped from Python).

    Parameters
    ----------
    out_h, out_a : ndarray
        The excitation (m) and the simulated wheel acceleration (m/s^2) at the samples.
    a_meas, z_pre : ndarray
        The measured acceleration (m/s^2) and the preliminary excitation (m).
    fs : float
        Sample rate (Hz).
    gains, step, n_sub, loop, highpass_hz, **more
        The loop's parameters, as :func:`loop_parameters` takes them.
    car : object
        The model the result carries (None: none).
    """
    from equiroad.methods.result import Reconstruction

    parameters = loop_parameters(gains, step, n_sub, loop, highpass_hz, **more)
    return Reconstruction(time=np.arange(a_meas.size) / fs, excitation=out_h,
                          accel_simulated=out_a, accel_measured=a_meas,
                          preliminary_excitation=z_pre, method="vrpc", parameters=parameters,
                          model=car)  # fmt: skip
