"""The four roads under a car: an ISO 8608 left and right track, coherent with each
other, and the rear wheels rolling over the front wheels' tracks a wheelbase later.

Coherence model (ours, documented here, not a standard's): the magnitude of the
coherence between the left and right tracks at spatial frequency n (cycles/m) and track
width t (m) is::

    gamma(n) = exp(-2 n t)

so the tracks share their long waves (at t = 1.55 m: 0.86 at n = 0.05, 0.54 at 0.2) and
not their short ones (0.21 at 0.5, 0.045 at 1 cycle/m): measured roads behave so
(coherence falling with wavenumber), though their exact curve varies from road to road.
Each track has the ISO 8608 PSD; the right track's harmonic k is gamma_k times the
left's plus sqrt(1 - gamma_k^2) times an independent one, so its PSD is the same in
expectation and the magnitude-squared coherence is gamma^2.

Each track is a sum of harmonics, so the rear axle's road, the front's delayed by the
wheelbase L, is exact at any speed (a phase e^(-2 pi i n L) per harmonic), not
interpolated between samples.
"""

from __future__ import annotations

import numpy as np

from equiroad.errors import InputError
from equiroad.road.iso8608 import SPATIAL_BAND, WAVINESS, _check_positive, displacement_psd

__all__ = ["track_coherence", "vehicle_roads"]


def track_coherence(n: np.ndarray, track_m: float) -> np.ndarray:
    """The coherence magnitude gamma(n) = exp(-2 n t) between two tracks ``track_m``
    apart (module notes).

    Parameters
    ----------
    n : array_like
        Spatial frequency (cycles/m).
    track_m : float
        The tracks' distance (m).
    """
    return np.exp(-2.0 * np.abs(np.asarray(n, dtype=float)) * track_m)


def vehicle_roads(
    speed_m_s: float,
    duration_s: float,
    fs: float,
    gd_n0: float,
    track_m: float,
    wheelbase_m: float,
    seed: int = 0,
    waviness: float = WAVINESS,
    band: tuple[float, float] = SPATIAL_BAND,
) -> dict[str, np.ndarray]:
    """The four corners' roads in time (m), ``FL``, ``FR``, ``RL``, ``RR``.

    Parameters
    ----------
    speed_m_s : float
        Constant speed (m/s).
    duration_s : float
        Length (s).
    fs : float
        Sample rate (Hz).
    gd_n0 : float
        G_d(n0) (m^3) of each track.
    track_m : float
        Left to right (m), for the tracks' coherence.
    wheelbase_m : float
        Front to rear axle (m): the rear roads are the front's this far back.
    seed : int
        Random seed.
    waviness : float
        ISO 8608's w.
    band : (float, float)
        Spatial band (cycles/m).

    Returns
    -------
    dict
        Corner -> its road at t = k / fs (m); the front axle passes distance v t +
        wheelbase, the rear axle v t.
    """
    for name, value in (("speed_m_s", speed_m_s), ("duration_s", duration_s), ("fs", fs),
                        ("gd_n0", gd_n0), ("track_m", track_m),
                        ("wheelbase_m", wheelbase_m)):  # fmt: skip
        _check_positive(name, value)
    spacing = speed_m_s / fs
    samples = round(duration_s * fs)
    # the profile covers the record plus the wheelbase, and is periodic over a longer
    # stretch so that the rear's delay does not wrap the record's end onto its start
    total = 2 * (samples + int(np.ceil(wheelbase_m / spacing)) + 1)
    if samples < 8:
        raise InputError(f"{duration_s:g} s at {fs:g} Hz gives {samples} samples", "duration_s")
    freq = np.fft.rfftfreq(total, spacing)
    dn = 1.0 / (total * spacing)
    inside = (freq >= band[0]) & (freq <= min(band[1], 0.5 / spacing)) & (freq > 0)
    inside[-1] = False  # the Nyquist bin has no phase freedom (total is even)
    amplitude = np.zeros(freq.size)
    amplitude[inside] = np.sqrt(2.0 * displacement_psd(freq[inside], gd_n0, waviness) * dn)
    rng = np.random.default_rng(seed)
    own_left = np.exp(1j * rng.uniform(0.0, 2 * np.pi, freq.size))
    own_right = np.exp(1j * rng.uniform(0.0, 2 * np.pi, freq.size))
    gamma = track_coherence(freq, track_m)
    tracks = {"L": own_left, "R": gamma * own_left + np.sqrt(1.0 - gamma**2) * own_right}
    roads = {}
    # the rear axle at distance x = v t, the front a wheelbase ahead of it
    ahead = np.exp(2j * np.pi * freq * wheelbase_m)
    for side, phases in tracks.items():
        spectrum = 0.5 * total * amplitude * phases
        roads[f"F{side}"] = np.fft.irfft(spectrum * ahead, n=total)[:samples]
        roads[f"R{side}"] = np.fft.irfft(spectrum, n=total)[:samples]
    return {corner: np.ascontiguousarray(roads[corner]) for corner in ("FL", "FR", "RL", "RR")}
