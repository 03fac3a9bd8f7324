"""Block-by-block counterparts of the whole-record numerics, for records too long to
hold: each takes a record a block at a time, in order, and gives what its whole-record
counterpart gives, to rounding (tests/methods/test_streaming.py holds each against it).

- :class:`TrendFit`: the Hann-weighted Legendre trend of
  :func:`~equiroad.methods.conditioning.steps.remove_trend`, its normal equations summed.
- :class:`DoubleIntegral`: :func:`~equiroad.analysis.integration.double_integrate`, its
  two sums carried.
- :class:`OpenLoop`: :func:`~equiroad.methods.evidence.assessment.open_loop_accel` (the linear
  quarter car driven by an estimate, with its lead-in), its state and the central
  differences of h' carried.
- :class:`HighpassWindows`: :func:`~equiroad.methods.conditioning.steps.zero_phase_highpass`
  (and kalman's ``highpass_hz``, its odd reflection),
  window by window: the whole-record filter is a circular convolution of the record
  padded by its mirror image; each window reads that padded record some margin
  (:data:`HIGHPASS_MARGIN_PERIODS`) beyond its ends, where the filter's impulse response
  has fallen below rounding.
- :class:`BandWindows`: the zero-phase band filter of
  :func:`~equiroad.analysis.metrics.band_filter`, window by window likewise (the drift
  rule's roughness).
- :class:`WelchSum`: :func:`~equiroad.analysis.spectra.welch_psd`, its segments'
  periodograms summed.
- :class:`RunningStats`: RMS, standard deviation (Chan's pairwise update), extremes.

- :class:`ZeroPhaseWindows`: any zero-phase weight over a reflected, padded record
  (:func:`~equiroad.methods.conditioning.regularisation.apply_response`) likewise;
  :class:`LowpassWindows` is the inverse's zero-phase ``lowpass_hz``.

Kalman's passes carry their own state over blocks
(:class:`~equiroad.methods.kalman.smoother.KalmanPasses`), Virtual RPC's loop its own
(:class:`~equiroad.methods.vrpc.lanes.LaneStepper`, and
:class:`~equiroad.methods.vrpc.loop.LoopStepper` for a nonlinear car, whose
re-simulation :class:`OpenLoop` steps through its compiled simulation). What cannot be
streamed: ``rpc``'s frequency-domain update sees the whole record at once, as does the
spectral inverse; those run in memory.
"""

from __future__ import annotations

import numpy as np

from equiroad.analysis.blockwise_filters import sosfiltfilt_into
from equiroad.analysis.running_stats import RunningStats
from equiroad.errors import InputError
from equiroad.methods.conditioning.regularisation import (
    lowpass_weight,
)
from equiroad.methods.conditioning.windows import (
    BAND_MARGIN_PERIODS,
    HIGHPASS_MARGIN_PERIODS,
    WINDOWED_FROM_SAMPLES,
    BandWindows,
    HighpassWindows,
    TrendFit,
    ZeroPhaseWindows,
    highpass_by_windows,
)

__all__ = [
    "BAND_MARGIN_PERIODS",
    "DEENVELOPE_MARGIN_LENGTHS",
    "HIGHPASS_MARGIN_PERIODS",
    "BandWindows",
    "DoubleIntegral",
    "HighpassWindows",
    "LowpassWindows",
    "MirroredWindows",
    "OpenLoop",
    "RunningStats",
    "TrendFit",
    "WelchSum",
    "ZeroPhaseWindows",
    "deenvelope_by_windows",
    "highpass_by_windows",
    "sosfiltfilt_into",
]

#: The least margin (samples) each side of a low-pass window, and the largest weight
#: the low-pass may have left at the Nyquist frequency (:class:`LowpassWindows`).
LOWPASS_MARGIN_SAMPLES = 4096
LOWPASS_NYQUIST_WEIGHT = 1e-6


class DoubleIntegral:
    """:func:`~equiroad.analysis.integration.double_integrate` of (M, L) blocks, each
    column a channel, from rest at the record's first sample.

    Parameters
    ----------
    fs : float
        Sample rate (Hz).
    lanes : int
        Columns.
    """

    def __init__(self, fs: float, lanes: int) -> None:
        self._t = 1.0 / fs
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._lanes = lanes

    def step(self, accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Displacement and velocity at the block's samples, shape (M, L) each.

        Parameters
        ----------
        accel : ndarray, shape (M, L) or (M,)
            The next block of accelerations (m/s^2).
        """
        a = np.asarray(accel, dtype=float).reshape(-1, self._lanes)
        t = self._t
        first = self._last is None
        if self._last is None:
            a_all, v_start, z_start = a, np.zeros(self._lanes), np.zeros(self._lanes)
        else:
            a_prev, v_start, z_start = self._last
            a_all = np.concatenate([a_prev[None], a])
        # each sum carried as its first term: the additions of one pass, in its order
        v_all = np.cumsum(np.concatenate([v_start[None], 0.5 * t * (a_all[:-1] + a_all[1:])]),
                          axis=0)  # fmt: skip
        increments = t * v_all[:-1] + t * t * (2.0 * a_all[:-1] + a_all[1:]) / 6.0
        z_all = np.cumsum(np.concatenate([z_start[None], increments]), axis=0)
        v_out, z_out = (v_all, z_all) if first else (v_all[1:], z_all[1:])
        self._last = (a[-1].copy(), v_out[-1].copy(), z_out[-1].copy())
        return z_out, v_out


def _nonlinear_kernel_inputs(model, fs: float):
    """A nonlinear quarter car's tables and internal steps per sample for its compiled
    simulation (:func:`~equiroad.models.nonlinear.nonlinear_simulate`), or None for a
    linear model."""
    import math

    from equiroad.models.nonlinear import NonlinearQuarterCar

    if not isinstance(model, NonlinearQuarterCar):
        return None
    from equiroad.models.simulate import NONLINEAR_STEP_S

    arrays = model.arrays
    assert arrays is not None  # made on construction
    tables = (arrays["params"], arrays["spring_x"], arrays["spring_f"], arrays["poly"],
              arrays["damper_v"], arrays["damper_f"])  # fmt: skip
    return tables, max(1, math.ceil(1.0 / (fs * NONLINEAR_STEP_S) - 1e-9))


class OpenLoop:
    """The linear quarter car's wheel acceleration (m/s^2), or another response, driven by
    an excitation given in blocks:
    :func:`~equiroad.methods.evidence.assessment.open_loop_accel` (``rate`` None), or
    :func:`~equiroad.models.simulate.simulate_accel_unsprung` with the rate given.

    Outputs lag the input by two samples (h' by central differences, and the first-order
    hold's step to the next sample): :meth:`push` returns what is complete,
    :meth:`finish` the rest.

    Parameters
    ----------
    model : QuarterCar or NonlinearQuarterCar
        The model (a nonlinear one through its compiled simulation, its state carried).
    fs : float
        Sample rate (Hz).
    moving : bool
        Precede the record by the lead-in of :func:`~equiroad.methods.evidence.assessment.
        open_loop_accel` (a record that starts mid-drive).
    with_rate : bool
        The rate h' is pushed with h (no differences, no lead-in).
    response : str
        The response put out (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`: a
        held-out channel's), the wheel's acceleration by default.
    """

    def __init__(self, model, fs: float, moving: bool, with_rate: bool = False,
                 response: str = "accel_unsprung") -> None:  # fmt: skip
        from equiroad.methods.evidence.assessment import LEAD_IN_S
        from equiroad.models.discretize import foh
        from equiroad.models.quarter_car import RESPONSE_NAMES

        row = RESPONSE_NAMES.index(response)
        self._nonlinear = _nonlinear_kernel_inputs(model, fs)
        self._row = row
        linear = model.base if self._nonlinear is not None else model
        a, b, c, d = linear.state_space()
        self._phi, self._gam0, self._gam1 = foh(a, b, 1.0 / fs)
        self._c, self._d = c[[row]].T, d[[row]].T
        self._fs, self._dx = fs, 1.0 / fs
        self._lead = round(LEAD_IN_S * fs) if moving and not with_rate else 0
        self._with_rate = with_rate
        self._moving = moving and not with_rate
        self._pending = np.zeros(0)  # h not yet output (with its rate, when given)
        self._pending_rate = np.zeros(0)
        self._history = np.zeros(0)  # the (up to) two samples before the pending ones
        self._shift: float | None = None  # the lead-in line's start, taken off
        self._dropped = 0
        self._x = np.zeros(4)

    def push(self, h: np.ndarray, rate: np.ndarray | None = None) -> np.ndarray:
        """The accelerations complete once this block is added.

        Parameters
        ----------
        h : ndarray
            The next block of the excitation (m).
        rate : ndarray, optional
            Its rate (m/s), when the rate is given (``with_rate``).
        """
        h = np.asarray(h, dtype=float)
        if self._shift is None:
            h = self._start(h)
        else:
            h = h - self._shift
        self._pending = np.concatenate([self._pending, h])
        if self._with_rate:
            self._pending_rate = np.concatenate([self._pending_rate, np.asarray(rate, float)])
        ready = self._pending.size - 2
        return self._emit(ready, final=False) if ready > 0 else np.zeros(0)

    def finish(self) -> np.ndarray:
        """The accelerations of the samples still pending (the record has ended)."""
        return self._emit(self._pending.size, final=True)

    def _start(self, h: np.ndarray) -> np.ndarray:
        """The first block: the lead-in line before it, the line's start taken off."""
        if h.size < 3 and self._lead:
            raise InputError("the first block needs three samples", "h")
        if not self._lead:
            self._shift = float(h[0]) if self._moving else 0.0
            return h - self._shift
        step = min(2, h.size - 1)
        slope = (h[step] - h[0]) * self._fs / max(step, 1)
        line = h[0] + slope * (np.arange(-self._lead, 0) / self._fs)
        self._shift = float(line[0])
        return np.concatenate([line, h]) - self._shift

    def _rates(self, f: np.ndarray, count: int, final: bool) -> np.ndarray:
        """h' at the first ``count`` pending samples ``f``, as np.gradient (edge_order=2)
        takes it over the whole signal: central differences, one-sided of second order
        at the signal's first and last samples."""
        dx = self._dx
        ext = np.concatenate([self._history, f])
        e = self._history.size + np.arange(count)
        inner = e[(e >= 1) & (e + 1 < ext.size)]
        out = np.empty(count)
        out[inner - self._history.size] = (ext[inner + 1] - ext[inner - 1]) / (2.0 * dx)
        if self._history.size == 0:
            out[0] = -1.5 / dx * ext[0] + 2.0 / dx * ext[1] + -0.5 / dx * ext[2]
        if final:
            last = ext.size - 1
            out[count - 1] = (0.5 / dx * ext[last - 2] + -2.0 / dx * ext[last - 1]
                              + 1.5 / dx * ext[last])  # fmt: skip
        return out

    def _emit(self, count: int, final: bool) -> np.ndarray:
        from equiroad.models.kernels import propagate_foh

        f = self._pending
        if count <= 0:
            return np.zeros(0)
        if self._with_rate:
            rate = self._pending_rate[: count + (0 if final else 1)]
        else:
            rate = self._rates(f, count + (0 if final else 1), final)
        steps = count + (0 if final else 1)  # the block and the sample it steps to
        if self._nonlinear is not None:  # its compiled simulation, its state carried
            from equiroad.models.nonlinear import nonlinear_simulate

            tables, n_sub = self._nonlinear
            y = np.empty((count, 4))
            p, sx, sf, poly, dv, df = tables
            nonlinear_simulate(p, sx, sf, poly, dv, df, np.ascontiguousarray(f[:steps]),
                               np.ascontiguousarray(rate[:steps]), self._dx, n_sub, y,
                               self._x)  # fmt: skip
            out = y[:, self._row].copy()
        else:
            u = np.column_stack([f[:steps], rate[:steps]])
            x = np.empty((steps, 4))
            propagate_foh(self._phi, self._gam0, self._gam1, u, self._x, x)
            c, d = self._c[:, 0], self._d[:, 0]  # written out: no BLAS beside the caller's
            out = (x[:count, 0] * c[0] + x[:count, 1] * c[1] + x[:count, 2] * c[2]
                   + x[:count, 3] * c[3] + u[:count, 0] * d[0] + u[:count, 1] * d[1])  # fmt: skip
            if not final:
                self._x = x[count].copy()
        self._history = np.concatenate([self._history, f[:count]])[-2:]
        self._pending = f[count:]
        if self._with_rate:
            self._pending_rate = self._pending_rate[count:]
        drop = min(self._lead - self._dropped, out.size)
        self._dropped += drop
        return out[drop:]


class LowpassWindows(ZeroPhaseWindows):
    """The inverse's zero-phase ``lowpass_hz``
    (:func:`~equiroad.methods.inverse.causal.lowpass`: the weight
    :func:`~equiroad.methods.conditioning.regularisation.lowpass_weight` on the record
    padded by four periods of the cut-off, odd reflection) window by window.

    The weight, folded at the Nyquist frequency where it is not yet zero, has a kink
    there whose impulse response falls only as 1/t: a margin of
    :data:`LOWPASS_MARGIN_SAMPLES` at least, and a cut-off whose weight at the Nyquist
    frequency is at most :data:`LOWPASS_NYQUIST_WEIGHT` (1e-12 of the record measured
    there, tests/methods/test_streaming.py); a higher cut-off is refused (the record is
    then filtered whole).

    Parameters
    ----------
    total : int
        Samples in the record.
    fs : float
        Sample rate (Hz).
    cutoff_hz : float
        Cut-off (Hz).
    """

    def __init__(self, total: int, fs: float, cutoff_hz: float) -> None:
        from equiroad.methods.inverse.causal import LOWPASS_PAD_PERIODS

        self.cutoff = float(cutoff_hz)
        self.check(fs, self.cutoff)
        margin_s = max(HIGHPASS_MARGIN_PERIODS / self.cutoff, LOWPASS_MARGIN_SAMPLES / fs)
        super().__init__(total, fs, lambda f: lowpass_weight(f, self.cutoff),
                         LOWPASS_PAD_PERIODS / self.cutoff, margin_s, "odd")  # fmt: skip

    @staticmethod
    def check(fs: float, cutoff_hz: float) -> None:
        """Refuse a cut-off that leaves more than :data:`LOWPASS_NYQUIST_WEIGHT` of the
        weight at the Nyquist frequency (the record is then filtered whole).

        Parameters
        ----------
        fs : float
            Sample rate (Hz).
        cutoff_hz : float
            Cut-off (Hz).
        """
        at_nyquist = float(lowpass_weight(np.array(0.5 * fs), float(cutoff_hz)))
        if at_nyquist > LOWPASS_NYQUIST_WEIGHT:
            raise InputError(f"{float(cutoff_hz):g} Hz is close to the Nyquist frequency "
                             f"({0.5 * fs:g} Hz): filtered whole", "lowpass_hz")  # fmt: skip


#: Margin of a deenvelope window, in contact lengths: the inverse's impulse response
#: falls as the cube of the distance (measured at L = 0.2 m: 5.5e-5 of the profile off
#: with 5 m, 9.4e-7 with 20 m, 5.1e-8 with 50 m, 7.4e-9 with 100 m); 2000 L leaves 1.3e-10.
DEENVELOPE_MARGIN_LENGTHS = 2000.0


class MirroredWindows(ZeroPhaseWindows):
    """:func:`~equiroad.road.envelope.deenvelope_moving_average` window by window: its
    record mirrored at its end (``[z, z[::-1]]``, period twice the record: an even
    reflection at both ends) and weighted by the inverse of the moving average
    (:func:`~equiroad.road.envelope.deenvelope_weight`); each window reads that circular
    record :data:`DEENVELOPE_MARGIN_LENGTHS` contact lengths beyond its ends.

    Parameters
    ----------
    total : int
        Points of the profile.
    spacing_m : float
        Their spacing (m).
    contact_length_m : float
        The moving average's length L (m).
    """

    def __init__(self, total: int, spacing_m: float, contact_length_m: float) -> None:
        from equiroad.road.envelope import deenvelope_weight

        self.reflection = "even"
        self.weight = lambda n: deenvelope_weight(n, contact_length_m)
        self.total, self.fs = total, 1.0 / spacing_m
        self.n_fft, self.lead = 2 * total, 0  # the mirror after the record, none before
        self.margin = int(np.ceil(DEENVELOPE_MARGIN_LENGTHS * contact_length_m / spacing_m))


def deenvelope_by_windows(elevation: np.ndarray, spacing_m: float,
                          contact_length_m: float) -> np.ndarray:  # fmt: skip
    """:func:`~equiroad.road.envelope.deenvelope_moving_average` of a profile: whole where
    it is short, else window by window (:class:`MirroredWindows`, to 1e-9 of the
    profile's peak) into a working table, a long profile's pages given back as it goes.

    Parameters
    ----------
    elevation : ndarray
        The enveloped profile (m), mapped or not.
    spacing_m : float
        Its spacing (m).
    contact_length_m : float
        The moving average's length (m).
    """
    from equiroad.road.envelope import deenvelope_moving_average
    from equiroad.working_arrays import release, table_for

    size = int(elevation.size)
    windows = MirroredWindows(size, spacing_m, contact_length_m)
    if size < WINDOWED_FROM_SAMPLES or 2 * windows.margin >= size:
        return deenvelope_moving_average(elevation, spacing_m, contact_length_m)
    out = table_for(size, 1)[:, 0]
    block = max(WINDOWED_FROM_SAMPLES, 2 * windows.margin)  # the margins a third at most

    def read(a: int, b: int) -> np.ndarray:
        return np.asarray(elevation[a:b], dtype=float)

    for s in range(0, size, block):
        e = min(size, s + block)
        out[s:e] = windows.apply(windows.window(read, s, e), s, e)
        release(out, elevation)
    return out


class WelchSum:
    """:func:`~equiroad.analysis.spectra.welch_psd` of a record given in blocks: the
    periodograms of its half-overlapping Hann segments, summed.

    Parameters
    ----------
    nper : int
        Segment length (samples), as ``welch_psd`` chooses it for the whole record.
    fs : float
        Sample rate (Hz).
    """

    def __init__(self, nper: int, fs: float) -> None:
        self.nper, self.fs = nper, fs
        self._step = nper - nper // 2
        self._buffer = np.zeros(0)
        self._sum: np.ndarray | None = None
        self._count = 0
        self._f: np.ndarray = np.zeros(0)
        self._window: np.ndarray | None = None
        self._scale = 1.0

    def add(self, x: np.ndarray) -> None:
        """Add the next block.

        Parameters
        ----------
        x : ndarray
            The block.
        """
        buf = np.concatenate([self._buffer, np.asarray(x, dtype=float)])
        if buf.size >= self.nper:
            count = (buf.size - self.nper) // self._step + 1
            pxx = self._periodograms(buf, count)
            self._sum = pxx if self._sum is None else self._sum + pxx
            self._count += count
            buf = buf[count * self._step :]
        self._buffer = buf

    def _periodograms(self, buf: np.ndarray, count: int) -> np.ndarray:
        """The sum of ``count`` segments' one-sided periodograms, as ``scipy.signal.welch``
        makes each (periodic Hann window, each segment's mean removed, density)."""
        from numpy.lib.stride_tricks import sliding_window_view
        from scipy import fft, signal

        if self._window is None:
            self._window = signal.get_window("hann", self.nper)
            self._scale = 1.0 / (self.fs * float(np.sum(self._window**2)))
            self._f = np.fft.rfftfreq(self.nper, 1.0 / self.fs)
        segments = sliding_window_view(buf, self.nper)[: (count - 1) * self._step + 1 : self._step]
        total = np.zeros(self._f.size)
        for first in range(0, count, 64):  # a few MB at a time
            part = segments[first : first + 64]
            spectra = fft.rfft((part - part.mean(axis=1, keepdims=True)) * self._window, axis=1)
            total += np.sum(spectra.real**2 + spectra.imag**2, axis=0)
        total *= self._scale
        total[1 : -1 if self.nper % 2 == 0 else None] *= 2.0
        return total

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """Frequencies (Hz) and the PSD (mean of the segments')."""
        if self._sum is None:
            raise InputError(f"fewer than {self.nper} samples: no whole segment yet", "x")
        return self._f, self._sum / self._count
