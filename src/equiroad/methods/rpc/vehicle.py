"""Iterative RPC on the whole car (:mod:`equiroad.models.vehicle`), as a four-poster rig
iterates: every drive against every response at once (MIMO).

``update="frf"``, the rig's way:

1. Identify the matrix of frequency responses G(f) (responses x drives) by driving all
   corners at once with uncorrelated random drives (:func:`~equiroad.methods.rpc.iterative.
   random_drive`, one seed each), H1 = S_yx S_xx^-1 per frequency
   (:func:`~equiroad.analysis.spectra.transfer_h1_mimo`), with each response's multiple
   coherence. As for the quarter car, an acceleration is taken in the displacement
   domain (integrated twice from rest), where its FRF is flat at low frequency and the
   window's leakage stays out of the low bins; a travel (m) or a tyre force (N) as it
   is.
2. Each response is weighted by the inverse of its target's RMS (in that domain), so
   that metres, newtons and accelerations count alike, and G is inverted per frequency
   by regularised least squares::

       dX = (G_w^H G_w + lambda I)^-1 G_w^H E_w,   lambda = eps tr(G_w^H G_w) / drives

   (eps = ``regularisation``, 1e-3 by default): the least-squares drive correction when
   there are more responses than drives, the least-norm one when there are fewer (body
   accelerometers alone), and bounded where G is nearly singular. A response's row is
   left out where its multiple coherence is below 0.5; the quarter car's high-pass
   (0.3 Hz) and low-pass (100 Hz or fs/4) weights apply.
3. First drive G^+ times the target; then drive += gain G^+ (target - response), until
   the RMS of every channel's error, each in % of its target's RMS, falls below
   ``tolerance_pct`` or ``max_iterations`` is reached; the error's line is taken off;
   the ends are tapered and judged as the quarter car's rig iteration is
   (:func:`~equiroad.methods.rpc.iterative.rig_windows`). The iteration is the quarter car's
   (keep the best, stop on divergence).

``update="model"`` (the default when the wheels' accelerations are the targets, as
``"auto"`` is for the quarter car) corrects the drive with the whole car's causal
inverse instead (:mod:`equiroad.methods.inverse.vehicle`): the whole record is judged
and corrected and nothing is tapered. For the linear car its first drive is already
exact, and it stops there.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    check_highpass,
    highpass_weight,
    lowpass_weight,
)
from equiroad.methods.inverse.vehicle_spectral import (
    apply_matrix,
    displacement_domain,
    highpassed_rms,
    interpolated,
    least_squares_inverse,
)
from equiroad.methods.rpc.iteration import iterate
from equiroad.methods.rpc.iterative import (
    DEFAULT_HIGHPASS_HZ,
    DEFAULT_LOWPASS_HZ,
    random_drive,
    rig_windows,
)
from equiroad.methods.rpc.options import UPDATES

__all__ = ["REGULARISATION", "UPDATES", "identify_vehicle_frf", "vehicle_rpc"]

#: The least-squares inverse's regularisation, relative to G's mean power.
REGULARISATION = 1e-3
#: Welch segment (s) of the identification.
_SEGMENT_S = 8.0


def identify_vehicle_frf(
    model: Any,
    fs: float,
    targets: tuple[str, ...],
    duration_s: float = 120.0,
    rms_m: float = 0.003,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The car's FRF matrix from uncorrelated random drives at every corner (module
    notes, step 1).

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    fs : float
        Sample rate (Hz).
    targets : tuple of str
        The responses (:meth:`~equiroad.models.vehicle.FullCar.response_names`).
    duration_s : float
        The identification run (s).
    rms_m : float
        Each drive's RMS (m).
    seed : int
        Random seed (each corner's drive its own stream).

    Returns
    -------
    f : ndarray
        Frequencies (Hz).
    frf : ndarray, shape (frequencies, responses, corners)
        Per drive metre: an acceleration's displacement (m/m), a travel (m/m), a force
        (N/m).
    coherence : ndarray, shape (frequencies, responses)
        Each response's multiple coherence.
    """
    from equiroad.analysis.spectra import transfer_h1_mimo
    from equiroad.models.vehicle_simulate import simulate_vehicle

    n = round(duration_s * fs)
    streams = np.random.default_rng(seed).spawn(len(model.corner_names))
    drives = {c: random_drive(n, fs, rms_m, rng) for c, rng in zip(model.corner_names, streams,
                                                                    strict=True)}  # fmt: skip
    responses = simulate_vehicle(drives, fs, model)
    y = displacement_domain(model, targets, np.column_stack([responses[t] for t in targets]), fs)
    x = np.column_stack(list(drives.values()))
    return transfer_h1_mimo(x, y, fs, segment_s=_SEGMENT_S)


def vehicle_rpc(
    measured: Mapping[str, Any],
    fs: float,
    model: Any,
    gain: float = 1.0,
    max_iterations: int = 20,
    tolerance_pct: float = 0.02,
    update: str = "auto",
    highpass_hz: float = DEFAULT_HIGHPASS_HZ,
    lowpass_hz: float | None = None,
    regularisation: float = REGULARISATION,
    seed: int = 0,
) -> dict[str, Any]:
    """Every corner's drive by iterative RPC on the whole car, from rest.

    Parameters
    ----------
    measured : mapping
        Response name -> its target samples (SI), all of one length.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    gain : float
        Relaxation of each correction, in (0, 1.5].
    max_iterations : int
        At most this many simulations.
    tolerance_pct : float
        Stop when every channel's error is this % of its target's RMS (their RMS).
    update : {"auto", "model", "frf"}
        How a drive is corrected (module notes); auto: model when the targets are the
        wheels' accelerations, else frf.
    highpass_hz, lowpass_hz : float
        The inverse's regularisation (Hz); lowpass by default 100 Hz or fs/4.
    regularisation : float
        eps of the least-squares inverse (module notes).
    seed : int
        The identification's random seed.

    Returns
    -------
    dict
        ``excitation_<corner>`` (m); ``simulated`` (target -> the best drive's response);
        ``details`` (``history``, ``converged``, ``diverged``, ``best_iteration``,
        ``iterations``, ``message``, ``update``).
    """
    from equiroad.models.vehicle_simulate import simulate_vehicle

    names, target = model.response_columns(measured, fs)
    if not (0 < gain <= 1.5):
        raise InputError(f"must be in (0, 1.5], got {gain!r}", "gain")
    if not (isinstance(max_iterations, int) and max_iterations >= 1):
        raise InputError(f"must be a whole number >= 1, got {max_iterations!r}", "max_iterations")
    if not (regularisation > 0):
        raise InputError(f"must be positive, got {regularisation!r}", "regularisation")
    if update not in UPDATES:
        raise InputError(f"must be one of {', '.join(UPDATES)}, got {update!r}", "update")
    corners = model.corner_names
    wheels = tuple(f"accel_unsprung_{c}" for c in corners)
    if update == "auto":
        update = "model" if names == wheels else "frf"
    if update == "model" and names != wheels:
        raise InputError("update=model corrects with the causal inverse: its targets are every "
                         "wheel's acceleration, in corner order", "update")  # fmt: skip
    scale = np.sqrt(np.mean(target**2, axis=0))
    scale = np.where(scale > 0, scale, 1.0)

    def simulator(drive: np.ndarray) -> np.ndarray:
        out = simulate_vehicle({c: drive[:, i] for i, c in enumerate(corners)}, fs, model)
        return np.column_stack([out[n] for n in names]) / scale

    if update == "model":
        from equiroad.methods.inverse.vehicle import vehicle_inverse

        def inverse(values: np.ndarray) -> np.ndarray:
            roads = vehicle_inverse({c: values[:, i] for i, c in enumerate(corners)}, fs, model,
                                    outputs=("excitation",))  # fmt: skip
            return np.column_stack([roads[f"excitation_{c}"] for c in corners])

        first = inverse(target)

        def correct(drive: np.ndarray, error: np.ndarray) -> np.ndarray:
            return drive + gain * inverse(error * scale)

        drive, response, details = iterate(target / scale, first, simulator,
                                            slice(0, target.shape[0]), correct, max_iterations,
                                            tolerance_pct, remove_line=False, exact=True,
                                            exact_message="exact for the linear car (its causal "
                                            "inverse)")  # fmt: skip
    else:
        cutoff = check_highpass(highpass_hz, fs)
        if cutoff is None:
            raise InputError("needs a cut-off", "highpass_hz")
        given = DEFAULT_LOWPASS_HZ if lowpass_hz is None else lowpass_hz
        top = check_highpass(min(given, 0.25 * fs), fs, "lowpass_hz") or 0.25 * fs
        f_id, frf, coherence = identify_vehicle_frf(model, fs, names, seed=seed)
        in_domain = displacement_domain(model, names, target, fs)
        # each channel's weight from its content above the high-pass (a mid-drive
        # acceleration integrated twice from rest drifts, and that drift is no drive's)
        domain_scale = highpassed_rms(in_domain, fs, cutoff)
        matrix = least_squares_inverse(frf, coherence, domain_scale, regularisation)
        weights = highpass_weight(f_id, cutoff) * lowpass_weight(f_id, top)
        matrix = matrix * weights[:, None, None]

        inverse_at = interpolated(f_id, matrix)

        pad = 4.0 / cutoff
        taper, error_weight, judged = rig_windows(target.shape[0], fs)
        first = apply_matrix(inverse_at, in_domain, fs, pad) * taper[:, None]

        def correct(drive: np.ndarray, error: np.ndarray) -> np.ndarray:
            weighted = displacement_domain(model, names, error * scale * error_weight[:, None], fs)
            return drive + gain * apply_matrix(inverse_at, weighted, fs, pad) * taper[:, None]

        drive, response, details = iterate(target / scale, first, simulator, judged, correct,
                                            max_iterations, tolerance_pct)  # fmt: skip
    details["update"] = update
    out: dict[str, Any] = {f"excitation_{c}": np.ascontiguousarray(drive[:, i])
                           for i, c in enumerate(corners)}  # fmt: skip
    out["simulated"] = {n: np.ascontiguousarray(response[:, k] * scale[k])
                        for k, n in enumerate(names)}  # fmt: skip
    out["details"] = details
    return out
