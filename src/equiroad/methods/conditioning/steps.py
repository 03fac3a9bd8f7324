"""What no estimator can observe, fixed one way for every estimator.

A wheel acceleration fixes the road beneath the wheel only up to what a double
integration leaves open: the road's level, and its ramp (the wheel's vertical velocity
when the record starts). A measured acceleration adds a sensor offset (or the 1 g of
gravity, for a sensor that measures it), which integrates to a parabola, and a slow
drift. None of these is a property of the road, and no estimator can tell them apart
from one, so :func:`equiroad.reconstruct` fixes them the same way for every method,
before and after the estimator runs (:class:`Conditioning`):

The record is one of three kinds (``record``, :data:`RECORD_KINDS`):

- ``"mid-drive"`` (the default): it starts mid-drive, the wheel's state unknown;
- ``"from-rest"``: it starts at rest (a rig run, a simulation), its end anything;
- ``"event"``: it starts and ends at rest (a bump or a kerb recorded from a smooth road).

1. **Mean.** Mid-drive and for an event the measurement's mean is removed (mid-drive
   with its linear drift: the Hann-weighted line of step 2, before the estimator, as a
   parabola of metres is not kept polynomial by every estimator). For an event
   the true acceleration's mean is zero (the wheel's velocity is zero at both ends), so
   this is exact; over a drive of T seconds the true mean is (v_end - v_start) / T, a
   parabola that step 2 removes. From rest the mean is a real part of the motion and is
   kept, but a mean within :data:`GRAVITY_TOLERANCE` of 1 g is gravity and 1 g is
   subtracted. ``keep_mean=True`` keeps the mean in every case. Gravity is reported.
2. **Trend.** Mid-drive the least-squares polynomial of degree 1 (level and ramp) is
   removed from the estimate, of degree 3 when the mean was removed: the offset's
   parabola and the cubic of a sensor drift linear in time (with degree 2 the noise
   study's drift of 0.002 m/s^3 left 10.9 % in band; with 3, 0.09 %). From rest and for
   an event the state at the start is known and nothing is removed.
3. **Low band.** With a cut-off ``low_band_hz`` (default :data:`DEFAULT_LOW_BAND_HZ`
   mid-drive, off otherwise) the estimate is high-passed by the
   zero-phase weight 1 / (1 + (f_c / f)^8), the power response of a Butterworth of
   order 4 (:func:`~equiroad.methods.conditioning.regularisation.highpass_weight`), on a record
   extended at both ends by its mirror image, so that the filter's own transients fall
   outside the record (:func:`zero_phase_highpass` gives what the ends still cost).
   This removes drift and the double-integrated noise, which grow as 1/f^2 below the
   band.

Over distance (``--profile-out``, :func:`equiroad.to_profile` with a speed that varies)
the band is applied after the mapping instead: near a stop a wave of 20 m passes the car
at 0.1 Hz, below a time cut of 0.2 Hz, though it is a wave the band means to keep. The
result keeps what the time cut took out (:class:`LowBandPart`), and the profile puts it
back, cuts the time record at half ``low_band_hz`` (:data:`PROFILE_TIME_CUT_SHARE`: the
drift of double-integrated noise over a stop kept in bounds) and the profile at
``low_band_hz`` over the median moving speed (cycles/m; the same cut as in time at that
speed). Measured on a class C drive with a 4 s stop (``tests/road/test_drive.py``): the
error above 0.05 cycles/m in the 200 m either side of the stop 2.3-2.4 %, where the time
cut left 3.2-4.6 %. A quarter gave 0.8 %, but with 2 % noise the stop's 100 m segment's
IRI 9.4 % off (1.5 % at a half, 1.15 % with the time cut alone).

What it costs in the lowest band: the weight is 0.5 at f_c, 0.9993 at 2.5 f_c (0.5 Hz
for the default 0.2 Hz) and 1 - 3e-6 at 5 f_c; the trend of a record T seconds long
takes away content below about 2 / T (0.007 Hz for 5 min). What the estimator returns
below f_c is not a measurement of the road.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    HIGHPASS_ORDER,
    apply_response,
    check_highpass,
    highpass_weight,
    padded_length,
)
from equiroad.options import check_instance, option

__all__ = [
    "DEFAULT_LOW_BAND_HZ",
    "GRAVITY_TOLERANCE",
    "RECORD_KINDS",
    "Conditioning",
    "LowBandPart",
    "MeanRemoval",
    "detect_gravity",
    "remove_trend",
    "zero_phase_highpass",
]

#: Default cut-off (Hz) of the excitation's low band for a record that starts mid-drive.
DEFAULT_LOW_BAND_HZ = 0.2
#: A measured mean within this share of 1 g (either sign) is taken as gravity.
GRAVITY_TOLERANCE = 0.05
#: What is known of the record's ends (see the module notes).
RECORD_KINDS = ("mid-drive", "from-rest", "event")
#: Padding each side of the zero-phase high-pass, in periods of its cut-off.
PAD_PERIODS = 4.0


def detect_gravity(mean_m_s2: float) -> bool:
    """Whether a measured mean acceleration (m/s^2) is 1 g of gravity, of either sign.

    Parameters
    ----------
    mean_m_s2 : float
        The mean of a measured acceleration (m/s^2).
    """
    return abs(abs(mean_m_s2) - STANDARD_GRAVITY_M_S2) <= GRAVITY_TOLERANCE * STANDARD_GRAVITY_M_S2


@dataclass(frozen=True)
class MeanRemoval:
    """The measured mean and what was done with it.

    Attributes
    ----------
    mean_m_s2 : float
        Mean of the measured acceleration (m/s^2).
    gravity : bool
        The mean is 1 g within :data:`GRAVITY_TOLERANCE`.
    removed_m_s2 : float
        What was subtracted before the estimator ran (m/s^2): the mean, 1 g, or 0.
    """

    mean_m_s2: float
    gravity: bool
    removed_m_s2: float

    @property
    def removed(self) -> bool:
        """Whether anything was subtracted."""
        return self.removed_m_s2 != 0.0

    def message(self) -> str | None:
        """One line for the user when the mean is gravity, else None (an offset is in the
        summary's ``conditioning``, and ``equiroad info`` shows each channel's mean)."""
        mean = self.mean_m_s2
        if not self.gravity:
            return None
        what = f"measured mean {mean:.4g} m/s^2 ({mean / STANDARD_GRAVITY_M_S2:+.3f} g) is gravity"
        if self.removed:
            return f"{what}: removed {self.removed_m_s2:.4g} m/s^2 (--keep-mean keeps it)"
        return f"{what}: kept; it integrates to a parabola (--record mid-drive removes it)"


def remove_trend(x: np.ndarray, fs: float, degree: int) -> np.ndarray:
    """``x`` less its polynomial trend of ``degree`` in time (none for -1).

    The polynomial is fitted by least squares weighted with a Hann window over the
    record: a polynomial is fitted exactly whatever the weights, and the partial cycles
    at the record's ends, which an unweighted fit turns into a tilt of the whole record
    (measured: 1.3 % of an 8 Hz sine's amplitude at the ends of 17 s), weigh nothing.

    Parameters
    ----------
    x : ndarray
        The signal.
    fs : float
        Sample rate (Hz).
    degree : int
        Polynomial degree; -1 removes nothing.
    """
    x = np.ascontiguousarray(x, dtype=float)
    if degree < 0 or x.size <= degree:
        return x.copy()
    if degree > _MAX_TREND_DEGREE:  # pragma: no cover - the conditioning uses 1 and 3
        raise InputError(f"must be at most {_MAX_TREND_DEGREE}, got {degree}", "degree")
    # the normal equations in the Legendre basis on t in [-1, 1] (well conditioned on
    # records of any length), summed in one pass with no temporary arrays: an hour at
    # 1 kHz took 2.5 s through a Vandermonde matrix
    gram = np.zeros((degree + 1, degree + 1))
    rhs = np.zeros((1, degree + 1))
    _legendre_moments(x[:, None], degree, gram, rhs, 0, x.size)
    coefficients = np.linalg.solve(gram, rhs[0])
    out = np.empty_like(x)
    _subtract_legendre(x, coefficients, out)
    return out


_MAX_TREND_DEGREE = 3


#: Samples between exact evaluations of the Hann weight's cosine (a rotation between):
#: its error stays within this many roundings.
_RESYNC = 4096


@njit(cache=True, nogil=True)
def _legendre_moments(x, degree, gram, rhs, start, total):  # pragma: no cover - compiled
    """Sums of W P_i P_j (into ``gram``) and W P_i x (into ``rhs``, (L, degree + 1)) over
    the L columns of ``x`` (M, L), W the Hann weight on t in [-1, 1] (zero at both ends:
    the partial cycles there weigh nothing). ``x`` may be a block: its first sample the
    record's ``start``, of ``total`` samples in all.

    P0..P3 are summed in scalars whatever ``degree`` (a lower degree's sums are the
    leading block), and the weight's cosine is a rotation from sample to sample, made
    exact every :data:`_RESYNC` samples: 8 ns a sample, where a cosine and an array of
    polynomials per sample took 46 ns."""
    n = total
    dt = 2.0 / (n - 1) if n > 1 else 0.0
    cd, sd = np.cos(np.pi * dt), np.sin(np.pi * dt)
    g00 = g01 = g02 = g03 = g11 = g12 = g13 = g22 = g23 = g33 = 0.0
    sums = np.zeros((x.shape[1], 4))
    c = s = 0.0
    for i in range(x.shape[0]):
        t = -1.0 + (start + i) * dt if n > 1 else 0.0
        if i % _RESYNC == 0:
            c, s = np.cos(np.pi * t), np.sin(np.pi * t)
        else:
            c, s = c * cd - s * sd, s * cd + c * sd
        w = 0.5 + 0.5 * c
        p1 = t
        p2 = 0.5 * (3.0 * t * t - 1.0)
        p3 = 0.5 * t * (5.0 * t * t - 3.0)
        for g in range(x.shape[1]):
            wx = w * x[i, g]
            sums[g, 0] += wx
            sums[g, 1] += wx * p1
            sums[g, 2] += wx * p2
            sums[g, 3] += wx * p3
        w1, w2 = w * p1, w * p2
        g00 += w
        g01 += w1
        g02 += w2
        g03 += w * p3
        g11 += w1 * p1
        g12 += w1 * p2
        g13 += w1 * p3
        g22 += w2 * p2
        g23 += w2 * p3
        g33 += w * p3 * p3
    full = np.array([[g00, g01, g02, g03], [g01, g11, g12, g13], [g02, g12, g22, g23],
                     [g03, g13, g23, g33]])  # fmt: skip
    for a in range(degree + 1):
        for g in range(x.shape[1]):
            rhs[g, a] += sums[g, a]
        for b in range(degree + 1):
            gram[a, b] += full[a, b]


@njit(cache=True, nogil=True)
def _subtract_legendre(x, coefficients, out, start=0, total=-1):  # pragma: no cover - compiled
    """``x`` less the Legendre series of ``coefficients``; a block (from ``start`` of
    ``total``) as for :func:`_legendre_moments`."""
    n = x.shape[0] if total < 0 else total
    m = coefficients.shape[0]
    c0 = coefficients[0]
    c1 = coefficients[1] if m > 1 else 0.0
    c2 = coefficients[2] if m > 2 else 0.0
    c3 = coefficients[3] if m > 3 else 0.0
    dt = 2.0 / (n - 1) if n > 1 else 0.0
    for i in range(x.shape[0]):
        t = -1.0 + (start + i) * dt if n > 1 else 0.0
        fit = c0 + t * c1 + c2 * 0.5 * (3.0 * t * t - 1.0) + c3 * 0.5 * t * (5.0 * t * t - 3.0)
        out[i] = x[i] - fit


def zero_phase_highpass(x: np.ndarray, fs: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase high-pass of ``x`` with no end transients.

    The weight is 1 / (1 + (f_c / f)^8) (Butterworth power response, order 4); the record
    is extended by its mirror image at both ends by :data:`PAD_PERIODS` periods of the
    cut-off, filtered and cut back. (An odd reflection, which continues value and slope,
    pins a high-pass to zero at both ends: the error there is then the signal itself.)
    What the ends still cost is the low band's ambiguity there: measured at the last
    sample, about 0.5 f_c / f of the amplitude of content at f (1.6 % at 40 f_c, 2.6 %
    at 20 f_c, 5 % at 10 f_c), fading within about 1 / f_c.

    Parameters
    ----------
    x : ndarray
        The signal, free of polynomial trend (see :func:`remove_trend`): a trend's
        reflection wraps round the padded record as a jump.
    fs : float
        Sample rate (Hz).
    cutoff_hz : float
        Cut-off (Hz), where the weight is 0.5.
    """
    cutoff = float(check_highpass(cutoff_hz, fs, "low_band_hz"))  # type: ignore[arg-type]
    x = np.asarray(x, dtype=float)
    n_fft = padded_length(x.size, fs, PAD_PERIODS / cutoff)
    # the part removed, 1 - w = 1 / (1 + (f / f_c)^8), is below 1e-16 above 100 f_c: its
    # spectrum's inverse on a grid of 400 f_c is the part at those samples, exactly, and
    # an 8-point Lagrange interpolation puts it back on every sample (its error at f_c
    # is (pi / 400)^8 of the part). One forward FFT of the record, where there were two.
    top = int(fs / (_COARSE_PER_CUTOFF * cutoff))
    factor = next(d for d in range(max(top, 1), 0, -1) if n_fft % d == 0)
    if factor < _MIN_FACTOR:
        return apply_response(x, fs, lambda f: highpass_weight(f, cutoff), PAD_PERIODS / cutoff,
                              reflection="even", passes_above_hz=100.0 * cutoff)  # fmt: skip
    from scipy import fft

    lead = (n_fft - x.size) // 2
    spectrum = fft.rfft(_mirrored(x, lead, n_fft), overwrite_x=True)
    coarse = n_fft // factor
    f = np.arange(coarse // 2 + 1) * (fs / n_fft)
    removed = spectrum[: coarse // 2 + 1] / (1.0 + (f / cutoff) ** (2 * HIGHPASS_ORDER))
    part = fft.irfft(removed, n=coarse) / factor
    out = x.copy()
    _subtract_interpolated(part, factor, lead, _lagrange_weights(factor), out)
    return out


#: The coarse grid of the removed part, in samples per unit of f_c (Nyquist at 200 f_c).
_COARSE_PER_CUTOFF = 400.0
#: Below this decimation the whole spectrum is weighted instead.
_MIN_FACTOR = 4


def _mirrored(x: np.ndarray, lead: int, n_fft: int) -> np.ndarray:
    """``x`` extended by its mirror images to ``n_fft`` samples, ``lead`` before it (as
    ``np.pad(mode="symmetric")``, in two copies where a mirror fits in ``x``)."""
    n, tail = x.size, n_fft - x.size - lead
    if lead > n or tail > n:
        return np.pad(x, (lead, tail), mode="symmetric")
    buf = np.empty(n_fft)
    buf[lead : lead + n] = x
    buf[:lead] = x[:lead][::-1]
    buf[lead + n :] = x[::-1][:tail]
    return buf


def _lagrange_weights(factor: int) -> np.ndarray:
    """The Lagrange weights on nodes -3..4 at the ``factor`` fractions r / factor."""
    nodes = np.arange(-_HALF + 1, _HALF + 1)
    fraction = np.arange(factor) / factor
    weights = np.ones((factor, nodes.size))
    for m in range(nodes.size):
        for other in range(nodes.size):
            if other != m:
                weights[:, m] *= (fraction - nodes[other]) / (nodes[m] - nodes[other])
    return weights


#: Half the interpolation's nodes (8: its error at f_c is (pi / 400)^8, 1e-17 of the part).
_HALF = 4


@njit(cache=True, nogil=True)
def _subtract_interpolated(coarse, factor, offset, weights, out):  # pragma: no cover - compiled
    """``out`` less ``coarse`` (a periodic series on every ``factor``-th sample of the
    padded record, ``offset`` samples before ``out``'s first) interpolated to its samples
    by the weights on its nodes -3..4."""
    n_c = coarse.size
    q = offset // factor
    r = offset - q * factor
    for i in range(out.size):
        acc = 0.0
        if 3 <= q < n_c - 4:  # inside: no wrap (the padding is far longer than 4 nodes)
            for m in range(8):
                acc += weights[r, m] * coarse[q - 3 + m]
        else:
            for m in range(8):
                acc += weights[r, m] * coarse[(q - 3 + m) % n_c]
        out[i] -= acc
        r += 1
        if r == factor:
            r = 0
            q += 1


#: The profile's time cut, as a share of the low band's cut-off (module notes).
PROFILE_TIME_CUT_SHARE = 0.5
#: The low band's removed part is kept at this many samples per period of its cut-off.
_LOW_BAND_SAMPLES_PER_PERIOD = 40.0


@dataclass(frozen=True)
class LowBandPart:
    """What the low band took out of an estimate, kept at a coarse rate.

    Below 2.5 f_c the band removes content, above it almost nothing (weight 0.9993), so
    the removed part is smooth and is kept at 40 samples per period of the cut-off (8 Hz
    for 0.2 Hz) and interpolated back by a cubic (:meth:`at`).

    Attributes
    ----------
    cutoff_hz : float
        The low band's cut-off (Hz).
    fs : float
        The estimate's sample rate (Hz).
    size : int
        The estimate's number of samples.
    index : ndarray
        The samples kept (their indices in the estimate; the last sample included).
    values : ndarray
        The removed part (m) at those samples.
    """

    cutoff_hz: float
    fs: float
    size: int
    index: np.ndarray
    values: np.ndarray

    @classmethod
    def between(cls, before: np.ndarray, after: np.ndarray, fs: float,
                cutoff_hz: float) -> LowBandPart:  # fmt: skip
        """The part ``before - after`` that a cut at ``cutoff_hz`` took out.

        Parameters
        ----------
        before, after : ndarray
            The estimate (m) before and after the low band.
        fs : float
            Sample rate (Hz).
        cutoff_hz : float
            The cut-off (Hz).
        """
        index = cls.kept_samples(before.size, fs, cutoff_hz)
        return cls(float(cutoff_hz), float(fs), int(before.size), index,
                   before[index] - after[index])  # fmt: skip

    @staticmethod
    def kept_samples(size: int, fs: float, cutoff_hz: float) -> np.ndarray:
        """The samples a part of ``size`` samples is kept at (:attr:`index`): every
        1 / (40 f_c) s, and the last.

        Parameters
        ----------
        size : int
            The estimate's number of samples.
        fs : float
            Sample rate (Hz).
        cutoff_hz : float
            The cut-off (Hz).
        """
        stride = max(1, int(fs / (_LOW_BAND_SAMPLES_PER_PERIOD * cutoff_hz)))
        index = np.arange(0, size, stride)
        if index[-1] != size - 1:
            index = np.append(index, size - 1)
        return index

    def at_samples(self) -> np.ndarray:
        """The removed part (m) at every sample of the estimate."""
        if self.index.size < 4:
            return np.interp(np.arange(self.size), self.index, self.values)
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.index, self.values)(np.arange(self.size))

    def between_samples(self, start: int, stop: int) -> np.ndarray:
        """The removed part (m) at the samples ``[start, stop)`` (:meth:`at_samples`'
        values there).

        Parameters
        ----------
        start, stop : int
            The samples.
        """
        samples = np.arange(start, stop)
        if self.index.size < 4:
            return np.interp(samples, self.index, self.values)
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.index, self.values)(samples)

    def unbanded(self, excitation: np.ndarray) -> np.ndarray:
        """``excitation`` with the removed part put back (m).

        Parameters
        ----------
        excitation : ndarray
            The conditioned estimate (m) the part was taken from.
        """
        return np.asarray(excitation, dtype=float) + self.at_samples()


@dataclass(frozen=True)
class Conditioning:
    """How the unobservable part of a measurement is fixed (see the module notes).

    Attributes
    ----------
    record : str
        ``"mid-drive"`` (default), ``"from-rest"`` or ``"event"``.
    keep_mean : bool
        Keep the measurement's mean, gravity included.
    low_band_hz : float or None or "auto"
        Cut-off (Hz) of the excitation's low band; ``"auto"`` (default) is
        :data:`DEFAULT_LOW_BAND_HZ` mid-drive and off otherwise; None or ``"off"`` is off.
    """

    record: str = option(
        "mid-drive", "", "what is known of the record's ends", choices=RECORD_KINDS
    )
    keep_mean: bool = option(False, "", "keep the measurement's mean, gravity included")
    low_band_hz: float | str | None = option(
        "auto",
        "Hz",
        "cut-off of the excitation's low band; auto or off",
        above=0.0,
        accepts="a frequency in Hz above 0, auto or off",
    )

    def __post_init__(self) -> None:
        check_instance(self)
        record = self.record
        band = self.low_band_hz
        if isinstance(band, str):
            word = band.strip().lower()
            if word in ("auto", ""):
                band = DEFAULT_LOW_BAND_HZ if record == "mid-drive" else None
            elif word in ("off", "none"):
                band = None
            else:
                try:
                    band = float(word)
                except ValueError:
                    raise InputError(
                        f"must be a frequency in Hz, auto or off, got {self.low_band_hz!r}",
                        "low_band_hz",
                    ) from None
        if band is not None:
            band = float(band)
            if not (np.isfinite(band) and band > 0):
                raise InputError(f"must be a positive frequency in Hz, got {band!r}", "low_band_hz")
        object.__setattr__(self, "low_band_hz", band)

    @classmethod
    def as_measured(cls) -> Conditioning:
        """No conditioning: the record taken from rest as it is (the paper's way)."""
        return cls(record="from-rest", keep_mean=True, low_band_hz=None)

    @property
    def trend_degree(self) -> int:
        """Degree of the polynomial removed from the estimate (-1: none)."""
        if self.record != "mid-drive":
            return -1
        return 1 if self.keep_mean else 3

    @property
    def is_identity(self) -> bool:
        """Whether this conditioning changes nothing."""
        return self.keep_mean and self.trend_degree < 0 and self.low_band_hz is None

    def condition_measurement(
        self, accel: np.ndarray, acceleration: bool = True
    ) -> tuple[np.ndarray, MeanRemoval]:
        """The measurement the estimator sees, and what was done with its mean.

        Parameters
        ----------
        accel : ndarray
            Measured acceleration (m/s^2), or another response (``acceleration`` False:
            a travel or a force, whose mean is a static offset and never gravity).
        acceleration : bool
            Whether ``accel`` is an acceleration (1 g in its mean is then gravity).
        """
        removal = self.mean_removal(float(np.mean(accel)), acceleration)
        removed = removal.removed_m_s2
        used = accel - removed if removed else accel
        if self.detrends_measurement:
            used = remove_trend(used, 1.0, 1)
        return used, removal

    @property
    def detrends_measurement(self) -> bool:
        """Whether the measurement's line (level and drift) is removed before the
        estimator: mid-drive with its mean removed. The offset's drift goes too, as a
        parabola or cubic of metres in the double integral is not kept polynomial by
        every estimator (Kalman's own level, level="prior", bent it: 172 % on an 8 s sine
        before this)."""
        return self.record == "mid-drive" and not self.keep_mean

    def mean_removal(self, mean: float, acceleration: bool = True) -> MeanRemoval:
        """What is done with a measured mean (see the module notes).

        Parameters
        ----------
        mean : float
            The measurement's mean (its unit).
        acceleration : bool
            Whether it is an acceleration (1 g in its mean is then gravity).
        """
        gravity = acceleration and detect_gravity(mean)
        if self.keep_mean:
            removed = 0.0
        elif self.record == "from-rest":
            removed = float(np.copysign(STANDARD_GRAVITY_M_S2, mean)) if gravity else 0.0
        else:
            removed = mean
        return MeanRemoval(mean, bool(gravity), removed)

    def condition_excitation(self, excitation: np.ndarray, fs: float) -> np.ndarray:
        """The estimate with its trend removed and its low band filtered.

        Parameters
        ----------
        excitation : ndarray
            The estimator's excitation (m).
        fs : float
            Sample rate (Hz).
        """
        return self.condition_excitation_parts(excitation, fs)[0]

    def condition_excitation_parts(
        self, excitation: np.ndarray, fs: float
    ) -> tuple[np.ndarray, LowBandPart | None]:
        """The conditioned estimate, and what its low band took out (None with no band).

        Parameters
        ----------
        excitation : ndarray
            The estimator's excitation (m).
        fs : float
            Sample rate (Hz).
        """
        h = remove_trend(excitation, fs, self.trend_degree)
        if self.low_band_hz is None:
            return h, None
        banded = zero_phase_highpass(h, fs, float(self.low_band_hz))
        return banded, LowBandPart.between(h, banded, fs, float(self.low_band_hz))

    def describe(self) -> dict[str, object]:
        """The settings as plain data (for summaries)."""
        return {
            "record": self.record,
            "keep_mean": self.keep_mean,
            "low_band_hz": self.low_band_hz,
            "trend_degree": self.trend_degree,
        }
