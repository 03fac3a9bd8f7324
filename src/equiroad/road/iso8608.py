"""ISO 8608 road profiles: synthesis from a displacement PSD, and classification.

The displacement PSD of a road class is G_d(n) = G_d(n0) (n / n0)^-w with n the spatial
frequency (cycles/m), n0 = 0.1 cycles/m and waviness w = 2. Class A has the geometric
mean G_d(n0) = 16e-6 m^3 and each class up to H is 4 times rougher, with borders at half
and twice the mean (ISO 8608 as tabulated in public code; see
shared/reference-data/iso8608-classes/SOURCE.md). At a constant speed v the profile is a
time signal with f = n v and G_t(f) = G_d(n) / v.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from equiroad.analysis.spectra import octave_bands, welch_psd
from equiroad.errors import InputError
from equiroad.working_arrays import release

__all__ = [
    "ISO_CLASSES",
    "N0",
    "SPATIAL_BAND",
    "WAVINESS",
    "Classification",
    "classify_profile",
    "classify_profiles",
    "displacement_psd",
    "gd_of_class",
    "iso_class_of",
    "road_excitation",
    "road_profile",
]

N0 = 0.1  #: reference spatial frequency (cycles/m)
WAVINESS = 2.0
#: Spatial band of the synthesis by default (cycles/m): wavelengths 0.35 m to 90 m.
SPATIAL_BAND = (0.011, 2.83)
#: Geometric-mean G_d(n0) (m^3) of classes A-H: 16e-6 * 4^k.
ISO_CLASSES = {letter: 16e-6 * 4.0**k for k, letter in enumerate("ABCDEFGH")}


def gd_of_class(letter: str) -> float:
    """Geometric-mean G_d(n0) (m^3) of an ISO 8608 class letter A-H.

    Parameters
    ----------
    letter : str
        A-H (case-insensitive).
    """
    key = str(letter).strip().upper()
    if key not in ISO_CLASSES:
        raise InputError(f"unknown class {letter!r}; use one of A-H", "iso_class")
    return ISO_CLASSES[key]


def iso_class_of(gd_n0: float) -> str:
    """The class whose borders (half and twice its mean) contain ``gd_n0`` (m^3).

    Parameters
    ----------
    gd_n0 : float
        G_d(n0) (m^3) at n0 = 0.1 cycles/m.
    """
    for letter, mean in ISO_CLASSES.items():
        if gd_n0 < 2.0 * mean:
            return letter
    return "H"


def displacement_psd(n: np.ndarray, gd_n0: float, waviness: float = WAVINESS) -> np.ndarray:
    """G_d(n) = G_d(n0) (n/n0)^-w (m^3), for n in cycles/m.

    Parameters
    ----------
    n : ndarray
        Spatial frequencies (cycles/m).
    gd_n0 : float
        G_d(n0) (m^3) at n0 = 0.1 cycles/m.
    waviness : float
        PSD exponent w.
    """
    n = np.asarray(n, dtype=float)
    with np.errstate(divide="ignore"):
        return gd_n0 * (n / N0) ** (-waviness)


def _check_positive(name: str, value: float) -> float:
    if not (np.isfinite(value) and value > 0):
        raise InputError(f"must be a positive number, got {value!r}", name)
    return float(value)


#: The largest ISO 8608 road synthesised: points (of a profile or an excitation).
MAX_POINTS = 200_000_000


def _check_road(waviness: float, seed: int | None, points: float) -> None:
    """A waviness in (0, 10], a seed that numpy takes (None or >= 0), a size that fits."""
    if not (np.isfinite(waviness) and 0 < waviness <= 10):
        raise InputError(f"must be a number in (0, 10], got {waviness!r}", "waviness")
    if seed is not None and not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise InputError(f"must be a whole number >= 0, got {seed!r}", "seed")
    if not points <= MAX_POINTS:
        raise InputError(f"{points:.3g} points are more than {MAX_POINTS:.0e}: shorten it or "
                         f"sample it coarser")  # fmt: skip


def road_profile(
    length_m: float,
    spacing_m: float,
    gd_n0: float,
    waviness: float = WAVINESS,
    band: tuple[float, float] = SPATIAL_BAND,
    seed: int | None = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Synthesise a random road profile with the ISO 8608 PSD.

    Harmonics on the record's FFT grid with amplitudes sqrt(2 G_d(n_k) dn) and uniform
    random phases, inside ``band`` only; the profile's variance is the PSD integrated
    over the band (on that grid).

    Parameters
    ----------
    length_m, spacing_m : float
        Profile length and sample spacing (m).
    gd_n0 : float
        G_d(n0) (m^3), e.g. ``gd_of_class("C")``.
    waviness : float
    band : (float, float)
        Spatial band (cycles/m); the upper edge is capped at Nyquist.
    seed : int, optional

    Returns
    -------
    distance, elevation : ndarray
        Distance from 0 (m) and elevation (m).
    """
    length_m = _check_positive("length_m", length_m)
    spacing_m = _check_positive("spacing_m", spacing_m)
    gd_n0 = _check_positive("gd_n0", gd_n0)
    _check_road(waviness, seed, length_m / spacing_m)
    if not (0 < band[0] < band[1]):
        raise InputError(f"band: expected 0 < low < high cycles/m, got {band!r}")
    n = round(length_m / spacing_m) + 1
    if n < 8:
        raise InputError(
            f"{length_m:g} m at a spacing of {spacing_m:g} m gives {n} samples", "length_m"
        )
    if n > 200_000_000:
        raise InputError(f"{n} samples at this spacing is too many", "length_m")
    freq = np.fft.rfftfreq(n, spacing_m)
    dn = 1.0 / (n * spacing_m)
    inside = (freq >= band[0]) & (freq <= band[1]) & (freq > 0)
    if n % 2 == 0:
        inside[-1] = False  # the Nyquist bin has no phase freedom
    amplitude = np.zeros(freq.size)
    amplitude[inside] = np.sqrt(2.0 * displacement_psd(freq[inside], gd_n0, waviness) * dn)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, freq.size)
    spectrum = 0.5 * n * amplitude * np.exp(1j * phase)
    elevation = np.fft.irfft(spectrum, n=n)
    return np.arange(n) * spacing_m, elevation


def road_excitation(
    speed_m_s: float,
    duration_s: float,
    fs: float,
    gd_n0: float,
    waviness: float = WAVINESS,
    band: tuple[float, float] = SPATIAL_BAND,
    seed: int | None = 0,
    envelope_m: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A time excitation: the profile driven over at ``speed_m_s``, sampled at ``fs``.

    The profile is synthesised at spacing v/fs over v * duration, optionally enveloped
    with a moving average of ``envelope_m`` (tyre contact patch), then t = x / v; so
    f = n v and G_t(f) = G_d(n) / v.

    Parameters
    ----------
    speed_m_s : float
        Vehicle speed v (m/s).
    duration_s : float
        Length (s).
    fs : float
        Sample rate (Hz).
    gd_n0 : float
        G_d(n0) (m^3) at n0 = 0.1 cycles/m.
    waviness : float
        PSD exponent w.
    band : (float, float)
        Spatial band (cycles/m).
    seed : int, optional
        Random seed.
    envelope_m : float, optional
        Tyre contact length (m) of the moving average.

    Returns
    -------
    time, excitation : ndarray
        Time from 0 (s) and excitation (m).
    """
    from equiroad.road.envelope import envelope_moving_average

    speed_m_s = _check_positive("speed_m_s", speed_m_s)
    duration_s = _check_positive("duration_s", duration_s)
    fs = _check_positive("fs", fs)
    _check_road(waviness, seed, duration_s * fs)
    distance, elevation = road_profile(
        speed_m_s * duration_s, speed_m_s / fs, gd_n0, waviness, band, seed
    )
    if envelope_m:
        elevation = envelope_moving_average(elevation, speed_m_s / fs, envelope_m)
    return distance / speed_m_s, elevation


@dataclass(frozen=True)
class Classification:
    """ISO 8608 classification of a profile's PSD.

    Attributes
    ----------
    gd_n0 : float
        G_d(n0) (m^3) fitted with w = 2.
    iso_class : str
        Its class, A-H.
    gd_n0_free, waviness : float
        G_d(n0) (m^3) and w fitted together.
    bands : list of dict
        Per octave band: ``n_low``, ``n_high`` (cycles/m), ``gd_n0`` (m^3), ``class``.
    frequency, psd : ndarray
        The Welch PSD: spatial frequency (cycles/m) and G_d (m^3).
    fit_band : (float, float)
        Band (cycles/m) the fit used.
    """

    gd_n0: float
    iso_class: str
    gd_n0_free: float
    waviness: float
    bands: list[dict]
    frequency: np.ndarray = field(repr=False)
    psd: np.ndarray = field(repr=False)
    fit_band: tuple[float, float] = (0.0, 0.0)

    def summary(self) -> dict:
        """JSON shape: ``gd_n0``, ``class``, ``waviness``, ``bands`` and the free fit."""
        return {
            "gd_n0": self.gd_n0,
            "class": self.iso_class,
            "waviness": self.waviness,
            "gd_n0_free_waviness": self.gd_n0_free,
            "class_free_waviness": iso_class_of(self.gd_n0_free),
            "fit_band": list(self.fit_band),
            "bands": self.bands,
        }


def classify_profiles(
    distance: np.ndarray, elevation: np.ndarray, spans: list[tuple[int, int]]
) -> list[Classification | None]:
    """:func:`classify_profile` of each stretch ``distance[a:b]`` of one profile, many at
    once (a survey's segments): stretches of one length and spacing share their Welch
    segments, their bands and their fits' design, and are transformed and fitted
    together (one per segment took a tenth of a four-wheel survey's time). None for a
    stretch too short to resolve the ISO band (where :func:`classify_profile` raises).

    Parameters
    ----------
    distance : array_like, shape (N,)
        Distance (m), uniform.
    elevation : array_like, shape (N,)
        Elevation (m).
    spans : list of (int, int)
        Each stretch's first and end sample.

    Returns
    -------
    list of Classification or None
        In the order of ``spans``; each as :func:`classify_profile` gives it.
    """
    x = np.asarray(distance, dtype=float)
    z = np.asarray(elevation, dtype=float)
    out: list[Classification | None] = [None] * len(spans)
    # grouped by length and span, then by spacing (each stretch's median step, as
    # classify_profile takes it: one median per group of stretches)
    by_size: dict[tuple[int, float], list[int]] = {}
    for k, (a, b) in enumerate(spans):
        if b - a >= 2:
            by_size.setdefault((b - a, float(x[b - 1] - x[a])), []).append(k)
    groups: dict[tuple[float, float, int], list[int]] = {}
    for (size, span), members in by_size.items():
        chunk = max(1, _ROWS_VALUES // size)  # a chunk of stretches' steps at a time
        for first in range(0, len(members), chunk):
            some = members[first : first + chunk]
            steps = np.diff(np.stack([x[spans[k][0] : spans[k][1]] for k in some]), axis=1)
            release(x)  # a long profile's mapped pages given back as it goes
            for k, spacing in zip(some, np.median(steps, axis=1).tolist(), strict=True):
                groups.setdefault((spacing, span, size), []).append(k)
    for key, members in groups.items():
        if len(members) < _TOGETHER_FROM:
            for k in members:
                out[k] = _classified_or_none(x[spans[k][0] : spans[k][1]],
                                             z[spans[k][0] : spans[k][1]])  # fmt: skip
            continue
        # a chunk of stretches at a time: the stretches of a long profile stacked, with
        # their Welch segments and spectra, were several copies of it at once
        chunk = max(1, _ROWS_VALUES // key[2])
        for first in range(0, len(members), chunk):
            some = members[first : first + chunk]
            rows = np.stack([z[spans[k][0] : spans[k][1]] for k in some])
            release(z)
            for k, fit in zip(some, _classify_rows(key, rows), strict=True):
                out[k] = fit
    return out


#: Values of the stretches fitted together at a time (2 MB).
_ROWS_VALUES = 1 << 18


#: Stretches of one length and spacing from which they are fitted together.
_TOGETHER_FROM = 2


def _classified_or_none(x: np.ndarray, z: np.ndarray) -> Classification | None:
    try:
        return classify_profile(x, z)
    except InputError:
        return None


def _classify_rows(key: tuple[float, float, int], rows: np.ndarray) -> list[Classification | None]:
    """:func:`classify_profile` of each row of ``rows`` (elevations of one spacing, span
    and length: ``key``), its steps done for all rows at once."""
    from numpy.lib.stride_tricks import sliding_window_view
    from scipy import fft

    from equiroad.analysis.spectra import hann_window, welch_segment

    spacing, span, size = key
    fs_spatial = 1.0 / spacing
    segment = max(256, size // 4) * spacing
    nper = welch_segment(size, fs_spatial, segment)
    low = max(SPATIAL_BAND[0], 4.0 / (min(segment, span)))
    high = min(SPATIAL_BAND[1], 0.4 * fs_spatial)
    if not low < high:
        return [None] * rows.shape[0]
    # Welch (welch_in_blocks's estimate, every row's segments in one transform)
    centred = rows - rows.mean(axis=1, keepdims=True)
    window = hann_window(nper)
    step = nper - nper // 2
    count = (size - nper) // step + 1
    segments = sliding_window_view(centred, nper, axis=1)[:, ::step][:, :count]
    windowed = (segments - segments.mean(axis=2, keepdims=True)) * window
    spectrum = fft.rfft(windowed, axis=2)
    total = np.zeros((rows.shape[0], nper // 2 + 1))
    total += np.sum(spectrum.real**2 + spectrum.imag**2, axis=1)
    g = total / (count * fs_spatial * float(np.sum(window**2)))
    g[:, 1 : -1 if nper % 2 == 0 else None] *= 2.0
    n = fft.rfftfreq(nper, 1 / fs_spatial)
    counts, sums, logs = _band_sums(n, g)
    thirds, edges, octaves, spans = _fit_design(n, low, high)
    # the thirds each row resolves: where every row resolves the same ones (a road's
    # PSD is positive throughout), the fits are done for all rows at once
    has_all = counts[:, edges[:, 1]] > counts[:, edges[:, 0]]
    if not np.all(has_all == has_all[:1]) or np.count_nonzero(has_all[0]) < 2:
        return [_fit_row(r, counts, sums, logs, thirds, edges, octaves, spans, n, g, low, high)
                for r in range(rows.shape[0])]  # fmt: skip
    has = has_all[0]
    a, b = edges[has, 0], edges[has, 1]
    centres = np.sqrt(np.prod(thirds[has], axis=1))
    means = (sums[:, b] - sums[:, a]) / (counts[:, b] - counts[:, a])
    gd_fixed = np.exp(np.mean(np.log(means * (centres / N0) ** WAVINESS), axis=1))
    u, v = np.log(centres / N0), np.log(means)
    dv = v - v.mean(axis=1, keepdims=True)
    slope = np.sum((u - u.mean()) * dv, axis=1) / np.sum((u - u.mean()) ** 2)
    intercept = v.mean(axis=1) - slope * u.mean()
    octave_gd = []  # per octave band: (its edges, each row's G_d(n0) or None)
    for (lo, hi), (a_k, b_k) in zip(octaves, spans, strict=True):
        if b_k > a_k:
            held = counts[:, b_k] > counts[:, a_k]
            bins = np.where(held, counts[:, b_k] - counts[:, a_k], 1.0)
            gd = np.exp((logs[:, b_k] - logs[:, a_k]) / bins)
            octave_gd.append((lo, hi, held.tolist(), gd.tolist()))
    results: list[Classification | None] = []
    for r in range(rows.shape[0]):
        bands = [{"n_low": lo, "n_high": hi, "gd_n0": gd[r], "class": iso_class_of(gd[r])}
                 for lo, hi, held, gd in octave_gd if held[r]]  # fmt: skip
        fixed = float(gd_fixed[r])
        results.append(Classification(
            gd_n0=fixed, iso_class=iso_class_of(fixed), gd_n0_free=float(np.exp(intercept[r])),
            waviness=float(-slope[r]), bands=bands, frequency=n, psd=g[r],
            fit_band=(float(low), float(high)),
        ))  # fmt: skip
    return results


def _fit_row(r, counts, sums, logs, thirds, edges, octaves, spans, n, g, low,
             high) -> Classification | None:  # fmt: skip
    """Row ``r``'s fits alone (as classify_profile's), for rows that resolve other thirds."""
    c, sm, lg = counts[r], sums[r], logs[r]
    has = c[edges[:, 1]] > c[edges[:, 0]]
    if np.count_nonzero(has) < 2:
        return None
    a, b = edges[has, 0], edges[has, 1]
    centres = np.sqrt(np.prod(thirds[has], axis=1))
    means = (sm[b] - sm[a]) / (c[b] - c[a])
    gd_fixed = float(np.exp(np.mean(np.log(means * (centres / N0) ** WAVINESS))))
    u, v = np.log(centres / N0), np.log(means)
    slope = float(np.sum((u - u.mean()) * (v - v.mean())) / np.sum((u - u.mean()) ** 2))
    intercept = float(v.mean() - slope * u.mean())
    bands = []
    for (lo, hi), (a_k, b_k) in zip(octaves, spans, strict=True):
        if not (b_k > a_k and c[b_k] > c[a_k]):
            continue
        gd = float(np.exp((lg[b_k] - lg[a_k]) / (c[b_k] - c[a_k])))
        bands.append({"n_low": lo, "n_high": hi, "gd_n0": gd, "class": iso_class_of(gd)})
    return Classification(
        gd_n0=gd_fixed,
        iso_class=iso_class_of(gd_fixed),
        gd_n0_free=float(np.exp(intercept)),
        waviness=float(-slope),
        bands=bands,
        frequency=n,
        psd=g[r],
        fit_band=(float(low), float(high)),
    )


def classify_profile(distance: np.ndarray, elevation: np.ndarray) -> Classification:
    """Classify a uniformly sampled profile by its displacement PSD.

    Welch PSD (Hann, 50 % overlap, segments of a quarter of the record, at least 256
    samples); the fit uses the PSD averaged in 1/3-octave bands (so every decade weighs
    the same) within the ISO band 0.011-2.83 cycles/m, limited to what the record
    resolves (from 4 Welch bins up) and to 80 % of Nyquist. Fitted: G_d(n0) with w = 2
    fixed (geometric mean of G (n/n0)^2), G_d(n0) and w free (least squares in log-log),
    and G_d(n0) with w = 2 per octave band, each with its class.

    Parameters
    ----------
    distance : array_like, shape (N,)
        Distance (m), uniform.
    elevation : array_like, shape (N,)
        Elevation (m).
    """
    x = np.asarray(distance, dtype=float)
    z = np.asarray(elevation, dtype=float)
    spacing = float(np.median(np.diff(x)))
    fs_spatial = 1.0 / spacing
    segment = max(256, x.size // 4) * spacing
    n, g = welch_psd(z - np.mean(z), fs_spatial, segment_s=segment)
    low = max(SPATIAL_BAND[0], 4.0 / (min(segment, x[-1] - x[0])))
    high = min(SPATIAL_BAND[1], 0.4 * fs_spatial)
    if not low < high:
        raise InputError(
            f"profile of {x[-1] - x[0]:g} m at {spacing:g} m spacing resolves no part of the "
            "ISO band 0.011-2.83 cycles/m"
        )
    counts, sums, logs = _band_sums(n, g[np.newaxis])
    fit = _fit_row(0, counts, sums, logs, *_fit_design(n, low, high), n, g[np.newaxis], low, high)
    if fit is None:
        raise InputError("profile too short to fit an ISO 8608 PSD")
    return fit


def _band_sums(n: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Prefix sums over each row of ``g`` (PSDs on the sorted bins ``n``): the positive
    bins' count, their PSD and their log of the w = 2 weighted PSD, so that a band's
    mean is two lookups (a loop of masks per band made a survey's tables a sixth of its
    time). No band reaches the mean's bin (n = 0)."""
    positive = (g > 0) & (n > 0)
    log_weighted = np.zeros_like(g)
    log_weighted[positive] = np.log((g * (n / N0) ** WAVINESS)[positive])
    zero = np.zeros((g.shape[0], 1))
    counts = np.concatenate([zero, np.cumsum(positive, axis=1)], axis=1)
    sums = np.concatenate([zero, np.cumsum(np.where(positive, g, 0.0), axis=1)], axis=1)
    logs = np.concatenate([zero, np.cumsum(log_weighted, axis=1)], axis=1)
    return counts, sums, logs


def _fit_design(
    n: np.ndarray, low: float, high: float
) -> tuple[np.ndarray, np.ndarray, list, list]:
    """The fit's bands on the bins ``n``: the 1/3 octaves in ``[low, high]`` and their
    bin edges, the ISO octaves and their bin spans (clipped to ``[low, high]``)."""
    thirds = np.array(octave_bands(low, high, fraction=3), dtype=float)
    edges = np.searchsorted(n, thirds.reshape(-1), "left").reshape(-1, 2)
    octaves = octave_bands(SPATIAL_BAND[0], SPATIAL_BAND[1], fraction=1)
    limits = np.clip(np.array(octaves, dtype=float), low, high)
    spans = np.searchsorted(n, limits.reshape(-1), "left").reshape(-1, 2).tolist()
    return thirds, edges, octaves, spans
