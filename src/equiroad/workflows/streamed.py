"""Long records reconstructed block by block, in bounded memory.

:func:`reconstruct_streamed` gives what :func:`~equiroad.methods.reconstruct.
reconstruct_channels` gives for the wheels of one record (the same conditioning, the
same estimate, the same figures, to rounding: tests/workflows/test_streamed.py), without
holding any channel whole: the record is read a block at a time (an RPC III file by its
groups; another format is read whole first), and every stage runs over blocks in order,
its state carried, with its series kept in working files
(:class:`~equiroad.io.series_store.SeriesStore`):

1. the measurement's mean and line (the conditioning's mean removal and trend,
   :mod:`equiroad.methods.conditioning.steps`): one pass summing them;
2. the conditioned measurement, its peak (the loop's divergence limit) and its spectra
   (the trusted band and the noise floor): a second;
3. the estimator: Virtual RPC's lanes (:class:`~equiroad.methods.vrpc.lanes.
   LaneStepper`), the causal inverse (:class:`~equiroad.methods.inverse.causal.
   CausalInverse`), kalman (:class:`~equiroad.methods.kalman.smoother.KalmanPasses`: the filter
   forwards and the smoother backwards over mapped working columns, then the inverse's
   wheel displacement forwards) or rpc (its model update on a linear car: the causal
   inverse's drive, exact, and one simulation judged by sums), with the excitation's
   trend summed as it goes;
4. per channel, the excitation's trend removed and its low band filtered, window by
   window (:class:`~equiroad.methods.streaming.HighpassWindows`), the model re-driven
   open loop by the result (:class:`~equiroad.methods.streaming.OpenLoop`), and the
   figures and the plausibility rule summed.

What streams: the wheel accelerations (``--all`` or named channels, one rate and
length) on a linear model, with ``vrpc`` (its ``highpass_hz`` too: the measurement
filtered forwards and backwards over blocks, scipy's numbers), the causal ``inverse``
(its ``lowpass_hz`` causal with its state carried, or zero-phase a window at a time
below 8.9 % of the sample rate and above it over the whole padded record out of core),
the spectral ``inverse`` (the whole padded record's
transform out of core: :func:`~equiroad.methods.conditioning.regularisation.
apply_response_in_blocks`), ``kalman`` (level ``prior`` with its standard deviation too,
and its ``highpass_hz`` a window at a time) and ``rpc`` (update ``model``, its default,
and ``frf``: each iteration a few passes over working arrays, its correction through the
whole padded record out of core; on a nonlinear car, ``model``: :meth:`_Run.
_rpc_nonlinear`, and ``frf`` through its compiled simulation). Other targets and
protocol models run in memory (:func:`stream_refusal` says why).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.series_store import SeriesStore, release, stacked_rows
from equiroad.io.units import acceleration_to_si
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.result import StoredReconstruction
from equiroad.models.quarter_car import QuarterCar

__all__ = [
    "BLOCK_SAMPLES",
    "STREAM_FROM_SAMPLES",
    "BlockSource",
    "OpenedRecording",
    "mapped_time",
    "reconstruct_streamed",
    "save_in_blocks",
    "stream_refusal",
]

#: Records of at least this many samples in all (channels x samples) stream by default:
#: 35 min of one channel at 1 kHz, 9 min of four.
STREAM_FROM_SAMPLES = 2**21
#: Samples per block and channel (4.4 min at 1 kHz; 2 MB a channel).
BLOCK_SAMPLES = 2**18

ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True)
class BlockSource:
    """The selected channels of a recording, read a block of samples at a time.

    Attributes
    ----------
    path : Path
        The file, for messages.
    names : tuple of str
        The channels, as the result names them.
    units : tuple of str
        Their units (converted to m/s^2 as read).
    fs : float
        Sample rate (Hz).
    samples : int
        Samples per channel.
    reader : callable
        ``reader(start, stop)`` -> the channels' samples [start, stop), shape (M, L),
        in their own units.
    start_s : float
        Time of the first sample (s).
    """

    path: Path
    names: tuple[str, ...]
    units: tuple[str, ...]
    fs: float
    samples: int
    reader: Callable[[int, int], np.ndarray]
    start_s: float = 0.0

    def read(self, start: int, stop: int) -> np.ndarray:
        """Samples [start, stop) in m/s^2, shape (M, L), checked finite.

        Parameters
        ----------
        start, stop : int
            The samples.
        """
        raw = self.reader(start, stop)
        out = np.empty(raw.shape)
        for g, (name, unit) in enumerate(zip(self.names, self.units, strict=True)):
            where = f"{self.path}: channel {name!r}"
            out[:, g] = acceleration_to_si(raw[:, g], unit, where)
            bad = np.flatnonzero(~np.isfinite(out[:, g]))
            if bad.size:
                k = int(bad[0])
                raise InputError(f"{where}: sample {start + k} is {float(raw[k, g])} "
                                 f"(NaN or inf)")  # fmt: skip
        return out


def stream_refusal(method: str, options: Any, models: Sequence[Any]) -> str | None:
    """Why the wheels cannot stream with ``method`` (None: they can).

    Parameters
    ----------
    method : str
        The estimator.
    options : object
        Its options (made by its :meth:`~equiroad.methods.registry.Estimator.make_options`).
    models : sequence
        Each channel's model.
    """
    if method not in ("vrpc", "inverse", "kalman", "rpc"):
        return f"{method} sees the whole record at once"
    if not all(m is None or type(m) is QuarterCar for m in models):
        from equiroad.models.nonlinear import NonlinearQuarterCar

        # Virtual RPC steps a nonlinear car's own compiled loop block by block, and rpc
        # simulates it so (its model's update a Newton iteration, its frf's identified
        # on a random drive of its own)
        if not all(m is None or type(m) in (QuarterCar, NonlinearQuarterCar) for m in models):
            return "a protocol model is run in memory"
        if method not in ("vrpc", "rpc"):
            return f"a nonlinear model with {method} is run in memory"
    if method == "rpc" and options.noise is not None:
        return "rpc's noise weighs several targets"
    return None


def _spans(n: int, block: int, offset: int = 0) -> list[tuple[int, int]]:
    return [(offset + s, offset + min(n, s + block)) for s in range(0, n, block)]


class _Progress:
    """Progress over the stages, in samples of every channel (from any thread)."""

    def __init__(self, callback: ProgressCallback | None, samples: int, stages: int) -> None:
        import threading

        self.callback, self.total, self.done = callback, samples * stages, 0
        self._lock = threading.Lock()

    def add(self, samples: int) -> None:
        with self._lock:
            self.done += samples
            done = min(self.done, self.total)
        if self.callback is not None:
            self.callback(done, self.total)


def reconstruct_streamed(
    source: BlockSource,
    models: Sequence[Any],
    method: str,
    options: dict[str, Any],
    conditioning: Conditioning | None = None,
    progress: ProgressCallback | None = None,
    block: int = BLOCK_SAMPLES,
) -> list[StoredReconstruction]:
    """The wheel accelerations of ``source`` reconstructed block by block (module notes).

    Parameters
    ----------
    source : BlockSource
        The channels.
    models : sequence
        Each channel's linear model (None: Table 1's).
    method : str
        ``"vrpc"``, ``"inverse"``, ``"kalman"`` or ``"rpc"`` (module notes).
    options : dict
        The estimator's options.
    conditioning : Conditioning, optional
        As for :func:`equiroad.reconstruct` (mid-drive by default).
    progress : callable, optional
        ``progress(done, total)``.
    block : int
        Samples per block and channel.

    Returns
    -------
    list of StoredReconstruction
        One per channel, its series mapped from working files that are already removed.

    Raises
    ------
    InputError
        For what cannot stream (:func:`stream_refusal`), bad samples, or a full disk.
    """
    from equiroad.analysis.checks import MIN_SAMPLES, check_sample_rate
    from equiroad.methods.registry import estimator

    spec = estimator(method)
    chosen = spec.make_options(options)
    cars = [QuarterCar.paper() if m is None else m for m in models]
    refusal = stream_refusal(spec.name, chosen, cars)
    if refusal:
        raise InputError(f"cannot stream: {refusal}", "method")
    check_sample_rate(source.fs, f"{source.path}")
    if source.samples < MIN_SAMPLES:
        raise InputError(f"{source.path}: {source.samples} samples, at least {MIN_SAMPLES} "
                         f"are needed")  # fmt: skip
    conditioning = conditioning or Conditioning()
    if conditioning.low_band_hz is not None:
        from equiroad.methods.streaming import HighpassWindows

        try:
            HighpassWindows(source.samples, source.fs, float(conditioning.low_band_hz))
        except ValueError:
            message = (f"{source.path}: {source.samples} samples are shorter than the low "
                       f"band's padding: run it in memory")  # fmt: skip
            raise InputError(message, "stream") from None
    run = _Run(source, cars, spec, chosen, conditioning, progress, block)
    try:
        return run.all()
    finally:
        run.store.close()


class _Run:
    """One streamed reconstruction's stages (see the module notes)."""

    def __init__(self, source, cars, spec, chosen, conditioning, progress, block) -> None:
        self.source, self.cars, self.spec, self.chosen = source, cars, spec, chosen
        self.conditioning = conditioning
        self.block = max(int(block), 16)
        self.n, self.fs, self.lanes = source.samples, source.fs, len(cars)
        self.spans = _spans(self.n, self.block)
        self.store = SeriesStore()
        self.progress = _Progress(progress, self.n * self.lanes, 4)
        self._low_band_parts: dict[int, Any] = {}  # per lane: what the low band took out
        # per lane: the RMS of a measurement the loop tracked in its own form (vrpc's
        # highpass_hz), stored as "used"
        self._used_rms: dict[int, float] = {}
        import threading

        self.stopping = threading.Event()

    def all(self) -> list[StoredReconstruction]:
        from concurrent.futures import ThreadPoolExecutor

        from equiroad.executors import default_workers

        # the channels share the cores: FFTs, filters and kernels release the GIL
        self.pool = ThreadPoolExecutor(min(self.lanes, default_workers()))
        try:
            removals, lines = self._measurement()
            spectra, peaks, measured_rms = self._conditioned(removals, lines)
            parameters, fits = self._estimate(peaks, spectra, measured_rms)
            self._time()
            futures = [self.pool.submit(self._channel, g, removals[g], spectra[g],
                                        measured_rms[g], parameters[g], fits[g])
                       for g in range(self.lanes)]  # fmt: skip
            return [future.result() for future in futures]
        except BaseException:
            self.stopping.set()  # an interrupt or an error: the other channels stop too
            raise
        finally:
            self.pool.shutdown(wait=True, cancel_futures=True)

    def _each_lane(self, work: Callable[[int], Any]) -> list[Any]:
        """``work(g)`` for every lane, side by side."""
        return list(self.pool.map(work, range(self.lanes)))

    # stage 1: the measurement's mean and line
    def _measurement(self):
        from equiroad.methods.streaming import TrendFit

        sums = np.zeros(self.lanes)
        fit = TrendFit(self.n, 1, self.lanes)
        detrend = self.conditioning.detrends_measurement
        for s, e in self.spans:
            a = self.source.read(s, e)
            sums += np.sum(a, axis=0)
            if detrend:
                fit.add(a, s)
            self.progress.add((e - s) * self.lanes)
        removals = [self.conditioning.mean_removal(float(total / self.n)) for total in sums]
        lines = [fit.coefficients(less=r.removed_m_s2, lane=g) if detrend else None
                 for g, r in enumerate(removals)]  # fmt: skip
        return removals, lines

    # stage 2: the conditioned measurement, its peak and spectra
    def _conditioned(self, removals, lines):
        from equiroad.analysis.spectra import _segment
        from equiroad.methods.conditioning.noise import noise_segment
        from equiroad.methods.evidence.band import segment_s
        from equiroad.methods.streaming import TrendFit, WelchSum

        band_nper = _segment(self.n, self.fs, segment_s(self.n, self.fs))
        noise_nper = _segment(self.n, self.fs, noise_segment(self.n) / self.fs)
        band = [WelchSum(band_nper, self.fs) for _ in range(self.lanes)]
        noise = [WelchSum(noise_nper, self.fs) for _ in range(self.lanes)]
        peaks, squares = np.zeros(self.lanes), np.zeros(self.lanes)
        line = TrendFit(self.n, 1)

        def condition(g: int, a: np.ndarray, s: int) -> None:
            removed = removals[g].removed_m_s2
            used = a[:, g] - removed if removed else a[:, g]
            if lines[g] is not None:
                used = line.subtract(used, s, lines[g])
            self.store.append(f"measured{g}", used)
            peaks[g] = max(peaks[g], float(np.max(np.abs(used))))
            squares[g] += float(np.sum(np.square(used)))
            band[g].add(used)
            noise[g].add(used)

        for s, e in self.spans:
            a = self.source.read(s, e)
            self._each_lane(lambda g, a=a, s=s: condition(g, a, s))
            self.progress.add((e - s) * self.lanes)
        spectra = [(b.result(), w.result()) for b, w in zip(band, noise, strict=True)]
        return spectra, list(peaks), list(np.sqrt(squares / self.n))

    def _measured_block(self, s: int, e: int, lanes: Sequence[int],
                        key: str = "measured") -> np.ndarray:  # fmt: skip
        return np.column_stack([self.store.read(f"{key}{g}", s, e) for g in lanes])

    # stage 3: the estimator, with the excitation's trend summed
    def _estimate(self, peaks, spectra, measured_rms):
        """The estimator's parameters and each lane's excitation trend (None: none)."""
        if self.spec.name == "kalman":
            return self._kalman(spectra, measured_rms)
        if self.spec.name == "rpc":
            return self._rpc()
        if self.spec.name == "inverse" and self.chosen.form == "spectral":
            return self._spectral()
        return self._vrpc(peaks) if self.spec.name == "vrpc" else self._inverse()

    def _vrpc(self, peaks):
        from equiroad.methods.streaming import DoubleIntegral, TrendFit
        from equiroad.methods.vrpc.common import DIVERGENCE_FACTOR
        from equiroad.methods.vrpc.lanes import LaneStepper
        from equiroad.methods.vrpc.loop import LoopStepper

        o = self.chosen
        highpass = o.highpass_hz is not None
        if highpass:  # the loop's measurement and first guess, drift removed
            peaks = self._each_lane(lambda g: self._highpassed_guess(g, float(o.highpass_hz)))
        limits = [DIVERGENCE_FACTOR * max(peak, 1.0) for peak in peaks]
        # the lanes in groups, one per core, each group stepped together
        groups = [list(g) for g in np.array_split(np.arange(self.lanes), self.pool._max_workers)
                  if g.size]  # fmt: skip
        # a group of linear cars steps together (the mapped kernel); a nonlinear car's
        # group steps each lane's own compiled loop
        steppers = [(LaneStepper if all(type(self.cars[g]) is QuarterCar for g in group)
                     else LoopStepper)([self.cars[g] for g in group],
                                       [(o.kp, o.ki, o.kd)] * len(group), self.fs, o.dt, o.loop,
                                       [limits[g] for g in group])
                    for group in groups]  # fmt: skip
        integrals = [DoubleIntegral(self.fs, len(group)) for group in groups]
        degree = self.conditioning.trend_degree
        group_fits = [TrendFit(self.n, degree, len(group)) if degree >= 0 else None
                      for group in groups]  # fmt: skip

        def step(k: int, s: int, e: int) -> None:
            group = groups[k]
            used = "used" if highpass else "measured"
            u = self._measured_block(s, e, group, used)
            after = self._measured_block(e, e + 1, group, used)
            if highpass:
                z = self._measured_block(s, e, group, "guess")
                v = self._measured_block(s, e, group, "guess_rate")
            else:
                z, v = integrals[k].step(u)
            h, simulated = steppers[k].step(u, z, v, after[0] if e < self.n else
                                            np.zeros(len(group)), ends=e == self.n)  # fmt: skip
            if group_fits[k] is not None:  # the group's trends summed together
                group_fits[k].add(h, s)
            for column, g in enumerate(group):
                self.store.append(f"raw{g}", h[:, column])
                self.store.append(f"simulated{g}", simulated[:, column])
                self.store.append(f"preliminary{g}", z[:, column])

        for s, e in self.spans:
            list(self.pool.map(lambda k, s=s, e=e: step(k, s, e), range(len(groups))))
            self.progress.add((e - s) * self.lanes)
        for g in range(self.lanes) if highpass else ():
            self.store.drop(f"guess{g}")
            self.store.drop(f"guess_rate{g}")
        fits: list[Any] = [None] * self.lanes
        parameters: list[dict] = [{}] * self.lanes
        for k, group in enumerate(groups):
            for column, g in enumerate(group):
                fits[g] = None if group_fits[k] is None else _Column(group_fits[k], column)
                lanes = {"lanes": self.lanes} if isinstance(steppers[k], LaneStepper) else {}
                parameters[g] = (
                    steppers[k].parameters(column)
                    | lanes
                    | {
                        "highpass_hz": o.highpass_hz,
                    }
                )
        return parameters, fits

    def _highpassed_guess(self, g: int, cutoff_hz: float) -> float:
        """Lane ``g``'s loop measurement and first guess with vrpc's ``highpass_hz``
        (:func:`~equiroad.methods.vrpc.common.preliminary_excitation`'s steps, over
        blocks): the measurement high-passed forwards and backwards (scipy's numbers,
        :func:`~equiroad.methods.streaming.sosfiltfilt_into`), integrated twice, its
        least-squares line taken off (summed in a first pass), and faded in; stored as
        ``used``, ``guess`` and ``guess_rate``. Returns the used measurement's peak (the
        loop's divergence limit)."""
        from equiroad.methods.streaming import DoubleIntegral, sosfiltfilt_into
        from equiroad.methods.vrpc.common import faded_in, first_guess_highpass
        from equiroad.working_arrays import working_table

        n, fs = self.n, self.fs
        sos = first_guess_highpass(cutoff_hz, fs)
        filtered = working_table(1, n)[0]
        # its pages given back as it goes: held, an 8 h record's filtered copy stayed
        # resident (230 MB; 674 MB in all where the other estimators take 413-445 MB)
        sosfiltfilt_into(sos, lambda a, b: self.store.read(f"measured{g}", a, b), n, filtered,
                         self.block, functools.partial(release, filtered))  # fmt: skip
        # the line through the double integral: the normal equations about the mean time
        t_mean, sums = 0.5 * (n - 1) / fs, np.zeros(3)  # z, (t - t_mean) z, (t - t_mean)^2
        integral = DoubleIntegral(fs, 1)
        for s, e in self.spans:
            z = integral.step(filtered[s:e])[0][:, 0]
            t = np.arange(s, e) / fs - t_mean
            sums += (np.sum(z), np.dot(t, z), np.dot(t, t))
            release(filtered)
        slope = sums[1] / sums[2]
        offset = sums[0] / n - slope * t_mean
        integral, peak, squares = DoubleIntegral(fs, 1), 0.0, 0.0
        for s, e in self.spans:
            a = np.array(filtered[s:e])
            z, v = (x[:, 0] for x in integral.step(a))
            t = np.arange(s, e) / fs
            z -= offset + slope * t
            v -= slope
            used, guess, guess_rate = faded_in(a, z, v, t, (n - 1) / fs)
            self.store.append(f"used{g}", used)
            self.store.append(f"guess{g}", guess)
            self.store.append(f"guess_rate{g}", guess_rate)
            peak, squares = max(peak, float(np.max(np.abs(used)))), squares + float(used @ used)
            release(filtered)
        del filtered
        self._used_rms[g] = float(np.sqrt(squares / n))
        return peak

    def _inverse(self):
        from equiroad.methods.inverse.causal import CausalInverse
        from equiroad.methods.streaming import TrendFit

        degree = self.conditioning.trend_degree
        # one fit per lane: the lanes run in threads
        fits = [TrendFit(self.n, degree) if degree >= 0 else None for _ in range(self.lanes)]
        steppers = [CausalInverse(car, self.fs, self.n) for car in self.cars]
        lowpass = self.chosen.lowpass_hz
        own_simulation = self.conditioning.is_identity and lowpass is None
        raw = "unfiltered" if lowpass is not None else "raw"

        def step(g: int, s: int, e: int) -> None:
            stepper = steppers[g]
            u = self.store.read(f"measured{g}", s, e)
            out = stepper.step(u, self.store.read(f"measured{g}", e, e + 2))
            self.store.append(f"{raw}{g}", out[1])
            if fits[g] is not None and lowpass is None:
                fits[g].add(out[1], s)
            self.store.append(f"preliminary{g}", out[0])
            if own_simulation and stepper.has_rate:
                self.store.append(f"rate{g}", out[2])

        for s, e in self.spans:
            self._each_lane(lambda g, s=s, e=e: step(g, s, e))
            self.progress.add((e - s) * self.lanes)
        parameters = {"form": "causal"}
        if lowpass is not None:
            form = self.chosen.lowpass_form
            parameters |= {"lowpass_hz": lowpass, "lowpass_form": form}
            self._each_lane(lambda g: self._lowpassed(f"unfiltered{g}", f"raw{g}", lowpass,
                                                      form, fits[g]))  # fmt: skip
        return [dict(parameters) for _ in range(self.lanes)], fits

    def _spectral(self):
        """The spectral inverse (:func:`~equiroad.methods.inverse.causal.model_inverse`):
        the measurement integrated twice a block at a time (its first guess), then the
        inverse's response applied to it over the whole padded record, transformed out of
        core (:func:`~equiroad.methods.conditioning.regularisation.apply_response_in_blocks`:
        the in-memory filter's numbers to rounding)."""
        from equiroad.methods.conditioning.regularisation import apply_response_in_blocks
        from equiroad.methods.inverse.causal import (
            SPECTRAL_HIGHPASS_HZ,
            check_wheel_options,
            spectral_inverse_response,
        )
        from equiroad.methods.streaming import DoubleIntegral, TrendFit

        o = self.chosen
        check_wheel_options(o)
        highpass = SPECTRAL_HIGHPASS_HZ if o.highpass_hz is None else o.highpass_hz
        degree = self.conditioning.trend_degree
        fits = [TrendFit(self.n, degree) if degree >= 0 else None for _ in range(self.lanes)]
        parameters: list[dict] = [{}] * self.lanes

        def lane(g: int) -> None:
            response, parameters[g] = spectral_inverse_response(
                self.cars[g], self.fs, highpass, o.pad_s, o.lowpass_hz
            )
            integral = DoubleIntegral(self.fs, 1)
            for s, e in self.spans:
                z, _ = integral.step(self.store.read(f"measured{g}", s, e))
                self.store.append(f"preliminary{g}", z[:, 0])
            raw = apply_response_in_blocks(
                lambda a, b: self.store.read(f"preliminary{g}", a, b), self.n, self.fs,
                response, parameters[g]["pad_s"], mapped_from=0,
            )  # fmt: skip
            for s, e in self.spans:
                self._filtered_block(f"raw{g}", np.asarray(raw[s:e]), s, fits[g])
                release(raw)
            self.progress.add(self.n)

        self._each_lane(lane)
        return parameters, fits

    def _lowpassed(self, source: str, target: str, cutoff_hz: float, form: str, fit) -> None:
        """``source`` low-passed as the inverse's ``lowpass_hz`` does in memory
        (:func:`~equiroad.methods.inverse.causal.lowpass`) into ``target``: zero-phase a
        window at a time, or the causal Butterworth with its state carried (the same
        numbers), the trend fit fed with it."""
        from equiroad.methods.conditioning.regularisation import check_highpass

        cutoff = float(cutoff_hz)
        check_highpass(cutoff, self.fs, "lowpass_hz")
        if form == "causal":
            from scipy import signal

            from equiroad.methods.inverse.causal import causal_lowpass

            sos = causal_lowpass(cutoff, self.fs)
            state = signal.sosfilt_zi(sos) * float(self.store.read(source, 0, 1)[0])
            for s, e in self.spans:
                h, state = signal.sosfilt(sos, self.store.read(source, s, e), zi=state)
                self._filtered_block(target, h, s, fit)
        else:
            from equiroad.methods.streaming import LowpassWindows

            try:
                windows = LowpassWindows(self.n, self.fs, cutoff)
            except InputError:  # close to the Nyquist frequency: the whole padded record
                self._lowpassed_out_of_core(source, target, cutoff, fit)
            else:
                self._windowed(source, target, windows, fit)
        self.store.drop(source)

    def _lowpassed_out_of_core(self, source: str, target: str, cutoff: float, fit) -> None:
        """The zero-phase low-pass whose weight at the Nyquist frequency is too large for
        windows (:class:`~equiroad.methods.streaming.LowpassWindows`): the whole padded
        record's transform out of core, as the spectral inverse's
        (:func:`~equiroad.methods.conditioning.regularisation.apply_response_in_blocks`,
        the in-memory filter's numbers to rounding)."""
        from equiroad.methods.conditioning.regularisation import (
            apply_response_in_blocks,
            lowpass_weight,
        )
        from equiroad.methods.inverse.causal import LOWPASS_PAD_PERIODS

        filtered = apply_response_in_blocks(
            lambda a, b: self.store.read(source, a, b), self.n, self.fs,
            lambda f: lowpass_weight(f, cutoff), LOWPASS_PAD_PERIODS / cutoff, mapped_from=0,
        )  # fmt: skip
        for s, e in self.spans:
            self._filtered_block(target, np.asarray(filtered[s:e]), s, fit)
            release(filtered)

    def _filtered_block(self, target: str, h: np.ndarray, start: int, fit) -> None:
        self.store.append(target, h)
        if fit is not None:
            fit.add(h, start)

    def _windowed(self, source: str, target: str, windows, fit) -> None:
        """``source`` filtered by ``windows`` (a
        :class:`~equiroad.methods.streaming.ZeroPhaseWindows`) into ``target``, a block
        at a time."""

        def read(a: int, b: int) -> np.ndarray:
            return self.store.read(source, a, b)

        for s, e in self.spans:
            self._filtered_block(target, windows.apply(windows.window(read, s, e), s, e), s, fit)

    def _kalman(self, spectra, measured_rms):
        """The Kalman smoother (level measured), each lane in three passes over the
        stored measurement: the filter forwards and the smoother backwards on two mapped
        working columns, then the causal inverse's wheel displacement forwards with the
        smoothed tyre deflection added (:func:`~equiroad.methods.kalman.smoother.kalman_smoother`'s
        numbers: tests/workflows/test_streamed.py)."""
        from equiroad.io.series_store import working_table
        from equiroad.methods.conditioning.noise import noise_levels
        from equiroad.methods.inverse.causal import CausalInverse
        from equiroad.methods.kalman.smoother import (
            _R_FLOOR,
            KalmanPasses,
            augmented_model,
            central_stretch,
            first_guess_log_q,
            likelihood_level,
            measurement_rows,
        )
        from equiroad.methods.streaming import DoubleIntegral, TrendFit

        o, n, fs, names = self.chosen, self.n, self.fs, ("accel_unsprung",)
        start = o.start or ("moving" if self.conditioning.record == "mid-drive" else "rest")
        degree = self.conditioning.trend_degree
        fits = [TrendFit(self.n, degree) if degree >= 0 else None for _ in range(self.lanes)]
        keep_simulated = self.conditioning.is_identity  # else re-simulated once conditioned
        prior = o.level == "prior"
        highpass = o.highpass_hz is not None  # (level prior only: its options say so)

        def lane(g: int) -> dict[str, Any]:
            car, key = self.cars[g], f"measured{g}"
            levels, estimated = noise_levels(o.noise, names, [None], fs, spectra=[spectra[g][1]],
                                             rms=[measured_rms[g]])  # fmt: skip
            mean = sum(float(np.sum(self.store.read(key, s, e))) for s, e in self.spans) / n
            variance = sum(float(np.sum(np.square(self.store.read(key, s, e) - mean)))
                           for s, e in self.spans) / n  # fmt: skip
            beta = 2 * np.pi * o.shaping_corner_hz
            f, l_vec, _ = augmented_model(car, beta)
            shape, hm = np.outer(l_vec, l_vec), measurement_rows(car, names)
            r_diag = np.array([max(levels[0] ** 2, _R_FLOOR * (variance or 1.0))])
            integral = DoubleIntegral(fs, 1)
            for s, e in self.spans:
                velocity = integral.step(self.store.read(key, s, e) - mean)[1]
                self.store.append(f"velocity{g}", velocity[:, 0])
            log_q0 = first_guess_log_q(self.store.map(f"velocity{g}"), beta)
            self.store.drop(f"velocity{g}")
            measured = self.store.map(key)
            q = likelihood_level(central_stretch(measured[:, None]), fs, f, shape, hm, r_diag,
                                 log_q0)  # fmt: skip
            release(measured)
            # the response, and the tyre's deflection h - z_m (level measured) or h itself
            kept = np.zeros((2, hm.shape[1]))
            kept[0], kept[1, 4] = hm[0], 1.0
            if not prior:
                kept[1, 2] = -1.0
            passes = KalmanPasses.of(f, shape, q, fs, hm, r_diag, start, n, kept)
            x_pred, innov = working_table(2, n).T, working_table(1, n).T
            variance = working_table(1, n).T[:, 0] if prior else None
            first = max(self.block, passes.start_samples)
            spans = [(0, min(n, first)), *_spans(n - first, self.block, first)]
            for s, e in spans:
                if self.stopping.is_set():
                    raise InputError("stopped", "stream")  # pragma: no cover - another's error
                y = self.store.read(key, s, e)[:, None]
                passes.filter(y, x_pred[s:e], innov[s:e], s)
                release(x_pred, innov)
            for s, e in reversed(spans):
                passes.smooth(x_pred[s:e], innov[s:e], x_pred[s:e], s)
                if variance is not None:  # the smoother's own standard deviation of h
                    passes.variance(4, variance[s:e], s)
                release(x_pred, innov, variance)
            del innov
            inverse = CausalInverse(car, fs, n)
            integral = DoubleIntegral(fs, 1)
            for s, e in self.spans:
                u = self.store.read(key, s, e)
                if variance is not None:  # level prior: the smoother's own h, and the
                    # measurement's double integral beside it
                    wheel = integral.step(u)[0][:, 0]
                    h = np.array(x_pred[s:e, 1])
                    self.store.append(f"std{g}", np.sqrt(np.maximum(variance[s:e], 0.0)))
                    release(variance)
                else:  # the wheel's integral plus the tyre's deflection
                    wheel = inverse.step(u, self.store.read(key, e, e + 2))[0]
                    h = x_pred[s:e, 1] + wheel
                self.store.append(f"unfiltered{g}" if highpass else f"raw{g}", h)
                if fits[g] is not None and not highpass:
                    fits[g].add(h, s)
                self.store.append(f"preliminary{g}", wheel)
                if keep_simulated:
                    self.store.append(f"simulated{g}", np.ascontiguousarray(x_pred[s:e, 0]))
                release(x_pred)
                self.progress.add(e - s)
            if highpass:  # the smoother's h high-passed zero-phase, a window at a time
                self._highpassed(f"unfiltered{g}", f"raw{g}", o.highpass_hz, fits[g])
            return {
                "q": q, "noise_rms": float(np.sqrt(r_diag[0])),
                "noise_by_target": {names[0]: float(np.sqrt(r_diag[0]))},
                "noise_estimated": estimated, "shaping_corner_hz": o.shaping_corner_hz,
                "highpass_hz": o.highpass_hz, "level": "prior" if prior else "measured",
                "start": start,
                "targets": list(names),
            }  # fmt: skip

        return self._each_lane(lane), fits

    def _highpassed(self, source: str, target: str, cutoff_hz: float, fit) -> None:
        """``source`` filtered as kalman's ``highpass_hz`` filters its estimate in memory
        (:func:`~equiroad.methods.conditioning.regularisation.apply_response`, the odd
        reflection) into ``target``, window by window, the trend fit fed with it."""
        from equiroad.methods.conditioning.regularisation import check_highpass
        from equiroad.methods.streaming import HighpassWindows

        check_highpass(float(cutoff_hz), self.fs)
        windows = HighpassWindows(self.n, self.fs, float(cutoff_hz), reflection="odd")
        self._windowed(source, target, windows, fit)
        self.store.drop(source)

    def _rpc(self):
        """RPC with the model's update on a linear quarter car: its first drive is the
        causal inverse, exact, so the run is that drive and one simulation judged
        (:func:`~equiroad.methods.rpc.iterative.iterative_rpc`'s numbers), the error's figures
        summed as the response comes."""
        from equiroad.methods.inverse.causal import CausalInverse
        from equiroad.methods.rpc.iterative import model_update_parameters, run_details
        from equiroad.methods.streaming import DoubleIntegral, OpenLoop, TrendFit

        o, n, fs = self.chosen, self.n, self.fs
        if o.update == "frf":
            return self._rpc_frf()
        if not all(type(car) is QuarterCar for car in self.cars):
            return self._rpc_nonlinear()
        degree = self.conditioning.trend_degree
        fits = [TrendFit(self.n, degree) if degree >= 0 else None for _ in range(self.lanes)]
        keep_simulated = self.conditioning.is_identity  # else re-simulated once conditioned

        def lane(g: int) -> dict[str, Any]:
            car, key = self.cars[g], f"measured{g}"
            inverse, integral = CausalInverse(car, fs, n), DoubleIntegral(fs, 1)
            response = OpenLoop(car, fs, moving=False)  # the run's simulator: from rest
            # sums of target x and response y: RMS of the error and their correlation
            sums = np.zeros(6)  # x, y, xx, yy, xy, (x - y)^2
            judged = 0

            def judge(y: np.ndarray) -> None:
                nonlocal judged
                x = self.store.read(key, judged, judged + y.size)
                sums[:] += (np.sum(x), np.sum(y), np.dot(x, x), np.dot(y, y), np.dot(x, y),
                            np.dot(x - y, x - y))  # fmt: skip
                judged += y.size
                if keep_simulated:
                    self.store.append(f"simulated{g}", y)

            for s, e in self.spans:
                u = self.store.read(key, s, e)
                h = inverse.step(u, self.store.read(key, e, e + 2))[1]
                self.store.append(f"raw{g}", h)
                if fits[g] is not None:
                    fits[g].add(h, s)
                self.store.append(f"preliminary{g}", integral.step(u)[0][:, 0])
                judge(response.push(h))
                self.progress.add(e - s)
            judge(response.finish())
            sx, sy, sxx, syy, sxy, see = sums / n
            rms_pct = 100 * math.sqrt(see) / max(math.sqrt(sxx), 1e-300)
            vx, vy = sxx - sx * sx, syy - sy * sy
            corr = max(-1.0, min(1.0, (sxy - sx * sy) / math.sqrt(vx * vy))) \
                if vx > 0 and vy > 0 else 0.0  # fmt: skip
            finite = math.isfinite(rms_pct)
            history = [{"iteration": 1, "rms_error_pct": rms_pct, "correlation": corr}]
            self._rpc_details[g] = run_details(history, finite, not finite,
                                               rms_pct if finite else math.inf, int(finite),
                                               True, o.tolerance_pct)  # fmt: skip
            gain = 1.0 if o.gain is None else o.gain
            return model_update_parameters(gain, o.max_iterations, o.tolerance_pct)

        self._rpc_details: dict[int, dict] = {}
        return self._each_lane(lane), fits

    def _rpc_frf(self):
        """RPC with the identified FRF's update, as a rig does it
        (:func:`~equiroad.methods.rpc.iterative.iterative_rpc`, ``update="frf"``), each
        iteration in passes over working arrays: the drive simulated a block at a time,
        the error's line and figures summed over the judged stretch, its weighted double
        integral through the inverse over the whole padded record out of core
        (:func:`~equiroad.methods.conditioning.regularisation.apply_response_in_blocks`),
        the next drive tapered; the best drive kept (:func:`~equiroad.methods.rpc.
        iteration.iterate`'s rules)."""
        from equiroad.methods.conditioning.regularisation import (
            apply_response_in_blocks,
            check_highpass,
        )
        from equiroad.methods.rpc.iterative import RigWindows, frf_inverse
        from equiroad.models.simulate import simulate_accel_unsprung

        o, n, fs = self.chosen, self.n, self.fs
        cutoff = check_highpass(o.highpass_hz, fs)
        if cutoff is None:
            raise InputError("method 'rpc' needs a cut-off", "highpass_hz")

        def start(g: int, car, key: str, gain: float):
            inverse, pad, lowpass = frf_inverse(lambda h: simulate_accel_unsprung(h, fs, car),
                                                fs, cutoff, o.lowpass_hz, o.pad_s)  # fmt: skip
            windows = RigWindows(n, fs)
            first = apply_response_in_blocks(
                lambda a, b: self.store.read(f"preliminary{g}", a, b), n, fs, inverse, pad,
                mapped_from=0,
            )  # fmt: skip
            drive = self._tapered(first, None, 1.0, windows)
            parameters = {"gain": gain, "max_iterations": int(o.max_iterations),
                          "tolerance_pct": o.tolerance_pct, "highpass_hz": cutoff,
                          "lowpass_hz": lowpass}  # fmt: skip
            return _FrfIteration(self, key, car, windows, inverse, pad, gain), drive, parameters

        return self._iterated_rpc(start)

    def _rpc_nonlinear(self):
        """RPC with the model's update on a nonlinear car (:func:`~equiroad.methods.rpc.
        iterative.iterative_rpc`, its update ``model``): a Newton iteration with the
        linear part's causal inverse, each iteration a few passes over working arrays
        (:class:`_ModelIteration`): the drive simulated from rest a block at a time, the
        error's figures summed, the error through the inverse forwards, the best drive
        kept (:func:`~equiroad.methods.rpc.iteration.iterate`'s rules)."""
        from equiroad.methods.rpc.iterative import model_update_parameters

        o = self.chosen

        def start(g: int, car, key: str, gain: float):
            run = _ModelIteration(self, key, car, gain)
            first = run.inverse_of(lambda a, b: self.store.read(key, a, b), None)
            return run, first, model_update_parameters(gain, int(o.max_iterations),
                                                       o.tolerance_pct)  # fmt: skip

        return self._iterated_rpc(start)

    def _iterated_rpc(self, start):
        """The lanes of an rpc iterated over working arrays (frf's update, or the model's
        on a nonlinear car): each lane's measurement integrated twice (its preliminary
        excitation), ``start(g, car, key, gain)`` giving its iteration, first drive and
        parameters, the iteration run, and the best drive's blocks conditioned with its
        response kept."""
        from equiroad.methods.streaming import DoubleIntegral, TrendFit

        o, n, fs = self.chosen, self.n, self.fs
        degree = self.conditioning.trend_degree
        fits = [TrendFit(self.n, degree) if degree >= 0 else None for _ in range(self.lanes)]
        keep_simulated = self.conditioning.is_identity
        gain = 1.0 if o.gain is None else float(o.gain)
        self._rpc_details = {}

        def lane(g: int) -> dict[str, Any]:
            car, key = self.cars[g], f"measured{g}"
            integral = DoubleIntegral(fs, 1)
            for s, e in self.spans:
                z = integral.step(self.store.read(key, s, e))[0][:, 0]
                self.store.append(f"preliminary{g}", z)
            run, drive, parameters = start(g, car, key, gain)
            drive, response, details = run.iterate(drive, int(o.max_iterations),
                                                   float(o.tolerance_pct))  # fmt: skip
            for s, e in self.spans:
                self._filtered_block(f"raw{g}", np.asarray(drive[s:e]), s, fits[g])
                if keep_simulated:
                    self.store.append(f"simulated{g}", np.asarray(response[s:e]))
                release(drive, response)
            self._rpc_details[g] = details
            self.progress.add(n)
            return parameters

        return self._each_lane(lane), fits

    def _tapered(self, correction, drive, gain: float, windows) -> np.ndarray:
        """``drive + gain * correction * taper`` (``correction * taper`` without a
        drive), into a working array a block at a time."""
        from equiroad.working_arrays import table_for

        out = table_for(self.n, 1, 0)[:, 0]
        for s, e in self.spans:
            step = np.asarray(correction[s:e]) * windows.taper(s, e)
            out[s:e] = step if drive is None else np.asarray(drive[s:e]) + gain * step
            release(out, correction, *(() if drive is None else (drive,)))
        return out

    # stage 4: one channel's excitation conditioned, re-simulated and judged
    def _channel(self, g, removal, spectra, measured_rms, parameters, fit) -> StoredReconstruction:
        from equiroad.methods.evidence.plausibility import (
            DRIFT_BAND_HZ,
            DRIFT_RATIO,
            MAX_ROAD_PTP_M,
        )
        from equiroad.methods.streaming import BandWindows, OpenLoop, RunningStats

        n, fs, car = self.n, self.fs, self.cars[g]
        conditioning = self.conditioning
        coefficients = fit.coefficients() if fit is not None else None
        low_band = conditioning.low_band_hz
        identity = conditioning.is_identity
        moving = conditioning.record == "mid-drive"
        resim = OpenLoop(car, fs, moving)
        offline = not self.spec.in_loop
        # an offline estimate's acceleration is the conditioned estimate's re-simulation;
        # unconditioned, the inverse's own (from rest, its rate where the tyre is damped)
        own, rate = None, bool(self.store.size(f"rate{g}"))
        # the inverse with its low-pass: its response simulated from rest, as in memory
        # (the spectral inverse's, from rest: model_inverse simulates its estimate)
        from_rest = (getattr(self.chosen, "lowpass_hz", None) is not None
                     or getattr(self.chosen, "form", None) == "spectral")  # fmt: skip
        if offline and identity and (rate or from_rest):
            own = OpenLoop(car, fs, moving=False, with_rate=rate)
        # the estimator's own response, where it gave one that is kept (vrpc's, kalman's
        # unconditioned), or the one re-simulated
        excitation = RunningStats()
        for s, e in self._final_excitation(g, coefficients, low_band, fit):
            h = self.store.read(f"excitation{g}", s, e)
            excitation.add(h)
            self.store.append(f"resimulated{g}", resim.push(h))
            if own is not None:
                given = self.store.read(f"rate{g}", s, e) if rate else None
                self.store.append(f"simulated{g}", own.push(h, given))
            self.progress.add(e - s)
        self.store.append(f"resimulated{g}", resim.finish())
        if own is not None:
            self.store.append(f"simulated{g}", own.finish())
        self.store.drop(f"raw{g}")
        self.store.drop(f"rate{g}")
        simulated_key = f"simulated{g}" if self.store.size(f"simulated{g}") else f"resimulated{g}"
        judged = _judged_from(conditioning, fs, n)
        in_loop, resimulated, judged_error = RunningStats(), RunningStats(), RunningStats()
        # the measurement as the estimator tracked it (vrpc's highpass_hz: its own form)
        measured_key = f"used{g}" if g in self._used_rms else f"measured{g}"
        tracked_rms = self._used_rms.get(g, measured_rms)
        for s, e in self.spans:
            u = self.store.read(measured_key, s, e)
            in_loop.add(u - self.store.read(simulated_key, s, e))
            error = u - self.store.read(f"resimulated{g}", s, e)
            resimulated.add(error)
            judged_error.add(error[max(0, judged - s) :] if e > judged else error[:0])
        drift = self._drifts(g, DRIFT_BAND_HZ, DRIFT_RATIO, BandWindows)
        problems = []
        if not excitation.finite:
            problems = ["it is not finite"]
        else:
            if excitation.ptp > MAX_ROAD_PTP_M:
                problems.append(f"peak to peak {excitation.ptp:.4g} m > {MAX_ROAD_PTP_M:g} m")
            elif excitation.peak > MAX_ROAD_PTP_M:
                problems.append(f"largest excursion {excitation.peak:.4g} m > "
                                f"{MAX_ROAD_PTP_M:g} m")  # fmt: skip
            if drift:
                problems.append("it drifts (its ends sit apart by more than the road is rough)")
        figures = {
            "fs_hz": fs,
            "duration_s": (n - 1) / fs,
            "rms_accel_error_m_s2": in_loop.rms,
            "rms_accel_measured_m_s2": tracked_rms,
            "rms_excitation_m": excitation.std,
            "excitation_ptp_m": excitation.ptp,
            "excitation_range_m": [excitation.minimum, excitation.maximum],
            "resimulated_error_m_s2": judged_error.rms,
            "resimulated_error_all_m_s2": resimulated.rms,
            "resimulated_error_max_m_s2": resimulated.peak,
            "drift": drift,
            "implausible": problems,
        }
        # the estimator's own details first (rpc's run, kalman's standard deviation), as in
        # memory
        estimator_details = dict(getattr(self, "_rpc_details", {}).get(g, {}))
        if self.store.size(f"std{g}"):
            estimator_details["excitation_std"] = self.store.map(f"std{g}")
        details = {**estimator_details, **self._trusted_band(spectra, low_band, measured_rms)}
        from equiroad.methods.verdict import resonance_check

        # the road's spectrum read a few segments at a time from the mapped series,
        # their pages given back as it goes
        mapped = self.store.map(f"excitation{g}"), self.store.map(f"measured{g}")
        checked, reason = resonance_check(
            *mapped, fs, car, "accel_unsprung", details["trusted_band_noise"]["accel_unsprung"],
            after_block=functools.partial(release, *mapped),
        )  # fmt: skip
        details["model_check"] = checked if checked is not None else {"not_run": reason}
        info: dict[str, Any] = {
            **conditioning.describe(), "mean_m_s2": removal.mean_m_s2,
            "gravity": removal.gravity, "mean_removed_m_s2": removal.removed_m_s2,
        }  # fmt: skip
        time = self._time()
        return StoredReconstruction(
            time=time,
            excitation=self.store.map(f"excitation{g}"),
            accel_simulated=self.store.map(simulated_key),
            accel_measured=self.store.map(measured_key),
            preliminary_excitation=self.store.map(f"preliminary{g}"),
            method=self.spec.name,
            parameters=parameters,
            model=car,
            details=details,
            conditioning=info,
            figures=figures,
            resimulated=self.store.map(f"resimulated{g}"),
            low_band=self._low_band_parts.get(g),
        )

    def _time(self) -> np.ndarray:
        if self.store.size("time") == 0:
            for s, e in self.spans:
                self.store.append("time", np.arange(s, e) / self.fs)
        return self.store.map("time")

    def _final_excitation(self, g, coefficients, low_band, fit):
        """The excitation's blocks, each written to the store before it is yielded:
        the trend removed and the low band filtered."""
        from equiroad.methods.conditioning.steps import LowBandPart
        from equiroad.methods.streaming import HighpassWindows

        windows = HighpassWindows(self.n, self.fs, low_band) if low_band is not None else None
        # what the low band takes out, at the samples the in-memory run keeps it at
        # (LowBandPart.between): a long record's profile over distance puts it back
        kept = LowBandPart.kept_samples(self.n, self.fs, low_band) if windows else None
        removed = np.empty(kept.size) if kept is not None else None

        def detrended(a: int, b: int) -> np.ndarray:
            values = self.store.read(f"raw{g}", a, b)
            return values if coefficients is None else fit.subtract(values, a, coefficients)

        for s, e in self.spans:
            if self.stopping.is_set():
                raise InputError("stopped", "stream")  # pragma: no cover - another's error
            if windows is None:
                h = detrended(s, e)
            else:
                window = np.concatenate([detrended(a, b)[::-1] if reverse else detrended(a, b)
                                         for a, b, reverse in windows.runs(s, e)])  # fmt: skip
                h = windows.apply(window, s, e)
                first, last = np.searchsorted(kept, [s, e])
                at = kept[first:last] - s
                removed[first:last] = window[windows.margin + at] - h[at]
            self.store.append(f"excitation{g}", h)
            yield s, e
        if kept is not None:
            self._low_band_parts[g] = LowBandPart(float(low_band), float(self.fs), self.n, kept,
                                                  removed)  # fmt: skip

    def _drifts(self, g, band_low_hz, ratio, band_windows) -> bool:
        """:func:`~equiroad.methods.evidence.plausibility.drifts` over the stored excitation."""
        n, fs = self.n, self.fs
        if n < 20:
            return False
        tenth = max(n // 10, 1)
        first = self._mean_of(f"excitation{g}", 0, tenth)
        last = self._mean_of(f"excitation{g}", n - tenth, n)
        windows = band_windows(n, fs, (min(band_low_hz, 0.2 * fs), 0.5 * fs))
        low, high = np.inf, -np.inf
        for s, e in self.spans:
            a, b = windows.span(s, e)
            y = windows.apply(self.store.read(f"excitation{g}", a, b), s, e)
            low, high = min(low, float(np.min(y))), max(high, float(np.max(y)))
        return abs(last - first) > ratio * (high - low)

    def _mean_of(self, key: str, start: int, stop: int) -> float:
        total = 0.0
        for s in range(start, stop, self.block):
            total += float(np.sum(self.store.read(key, s, min(stop, s + self.block))))
        return total / (stop - start)

    def _trusted_band(self, spectra, low_band, rms) -> dict[str, Any]:
        """The details :func:`equiroad.methods.reconstruct` adds: the trusted band."""
        from equiroad.methods.conditioning.noise import noise_levels
        from equiroad.methods.evidence.band import band_of_snr, snr_of_spectra

        (f_band, psd_band), noise_spectrum = spectra
        # the noise given to the estimator (kalman's), else the spectral floor's
        (level,), estimated = noise_levels(getattr(self.chosen, "noise", None),
                                           ("accel_unsprung",), [None], self.fs, warn=False,
                                           spectra=[noise_spectrum], rms=[rms])  # fmt: skip
        band = band_of_snr(*snr_of_spectra([(f_band, psd_band)], [level], self.fs), self.fs,
                           low_band if isinstance(low_band, float) else None)  # fmt: skip
        return {"trusted_band_hz": None if band is None else list(band),
                "trusted_band_noise": {"accel_unsprung": level},
                "trusted_band_noise_estimated": estimated}  # fmt: skip


@dataclass(frozen=True)
class _Column:
    """One column of a trend fit made over several (its channel's)."""

    fit: Any
    column: int

    def coefficients(self) -> np.ndarray:
        return self.fit.coefficients(lane=self.column)

    def subtract(self, x: np.ndarray, start: int, coefficients: np.ndarray) -> np.ndarray:
        return self.fit.subtract(x, start, coefficients)


def _judged_from(conditioning: Conditioning, fs: float, n: int) -> int:
    """:func:`~equiroad.workflows.reconstruction.resimulation_judged_from`'s sample."""
    from equiroad.methods.evidence.validation import MID_DRIVE_SETTLE_S

    if conditioning.record != "mid-drive":
        return 0
    return min(round(MID_DRIVE_SETTLE_S * fs), n // 4)


@dataclass(frozen=True)
class OpenedRecording:
    """A recording opened for streaming: an RPC III file's channels named but not read
    (``layout``, their values empty), or any other file read whole.

    Attributes
    ----------
    recording : Recording
        Its channels (empty values where ``layout`` reads them).
    layout : Rpc3Layout or None
        The RPC III file's layout, or None for a recording read whole.
    """

    recording: Any
    layout: Any = None

    @classmethod
    def open(cls, path: str | Path, file_format: str | None, read_options: dict) -> OpenedRecording:
        """Open a recording: RPC III lazily (when no reader option is given), else whole.

        Parameters
        ----------
        path : str or Path
            The file.
        file_format : str or None
            Its format, when its extension does not tell it.
        read_options : dict
            The reader's options (CSV's).
        """
        from equiroad.io.formats import read_recording
        from equiroad.io.inputs import check_input_file
        from equiroad.io.recording import Channel, Recording
        from equiroad.io.registry import format_for_path
        from equiroad.io.rpc3 import Rpc3Layout

        check_input_file(path)
        given = {k: v for k, v in read_options.items() if v is not None}
        if format_for_path(path, file_format, sniff=True).name != "rpc3" or given:
            return cls(read_recording(path, file_format, **read_options))
        layout = Rpc3Layout.open(path)
        channels = [Channel(name, np.zeros(0), layout.fs, unit)
                    for name, unit in zip(layout.names, layout.units, strict=True)]  # fmt: skip
        return cls(Recording(channels, metadata=layout.params, source=layout.path), layout)

    def samples(self, channel: Any) -> int:
        """Samples of a channel of :attr:`recording`.

        Parameters
        ----------
        channel : Channel
            The channel.
        """
        return self.layout.samples if self.layout is not None else int(channel.values.size)

    def _column(self, channel: Any) -> int:
        for k, own in enumerate(self.recording.channels):
            if own.values is channel.values:  # renamed by --column ALIAS=NAME: the same array
                return k
        raise InputError(f"{self.recording.source}: no channel {channel.name!r}")

    def whole(self, channel: Any) -> Any:
        """A channel with its values (read, by blocks, from a lazily opened file).

        Parameters
        ----------
        channel : Channel
            A channel of :attr:`recording`.
        """
        import dataclasses

        if self.layout is None:
            return channel
        from equiroad.io.series_store import read_into_table

        k = self._column(channel)
        # a block of rows at a time into the channel's own column: the blocks' views of
        # one column held every channel's rows until the last was read (five hours-long
        # channels for one speed)
        values = read_into_table(lambda s, e: self.layout.read(s, e)[:, k], self.layout.samples)
        return dataclasses.replace(channel, values=values)

    def source(self, channels: Sequence[Any], units: str | None) -> BlockSource:
        """The block source of channels chosen from :attr:`recording`.

        Parameters
        ----------
        channels : sequence of Channel
            The channels (renamed ones too).
        units : str or None
            Their unit, or None for each its own.
        """
        first = channels[0]
        names = tuple(ch.name for ch in channels)
        from equiroad.workflows.reconstruction import unit_for

        unit_of = tuple(unit_for(units, ch.name, ch.unit) for ch in channels)
        if self.layout is None:
            data = [ch.values for ch in channels]

            def reader(start: int, stop: int) -> np.ndarray:
                # a file read into a working file: its pages back as it goes
                return np.asarray(stacked_rows(data, start, stop), dtype=float)

            n = int(first.values.size)
        else:
            columns = [self._column(ch) for ch in channels]
            layout = self.layout

            def reader(start: int, stop: int) -> np.ndarray:
                return layout.read(start, stop)[:, columns]

            n = layout.samples
        return BlockSource(Path(self.recording.source or "recording"), names, unit_of, first.fs,
                           n, reader, first.start_s)  # fmt: skip


class _FrfIteration:
    """The iterations of :meth:`_Run._rpc_frf` for one lane (module notes), each a few
    passes over working arrays."""

    def __init__(self, run: _Run, key: str, car, windows, inverse, pad: float,
                 gain: float) -> None:  # fmt: skip
        self.run, self.key, self.car, self.windows = run, key, car, windows
        self.inverse, self.pad, self.gain = inverse, pad, gain
        self.judged = windows.judged

    def _target(self, a: int, b: int) -> np.ndarray:
        return self.run.store.read(self.key, a, b)

    def _response(self, drive: np.ndarray) -> np.ndarray:
        """The drive's wheel acceleration from rest (the in-memory run's simulator),
        simulated a block at a time into a working array: a linear car's exact
        discretisation, a nonlinear car's compiled simulation with its state carried."""
        from equiroad.models.simulate import simulate_in_blocks
        from equiroad.working_arrays import table_for

        if type(self.car) is not QuarterCar:
            return _nonlinear_response(self.run, self.car, drive)
        out = table_for(self.run.n, 1, 0)[:, 0]
        for start, y in simulate_in_blocks(drive, self.run.fs, self.car):
            out[start : start + y.shape[0]] = y[:, 0]
            release(out, drive)
        return out

    def _judged_spans(self):
        lo, hi = self.judged.start, self.judged.stop
        return [(max(s, lo), min(e, hi)) for s, e in self.run.spans if s < hi and e > lo]

    def _figures(self, response: np.ndarray):
        """The error's line over the judged stretch (np.polyfit's, by the normal
        equations about the mean index) and the correlation of target and response."""
        sums = np.zeros(5)  # x, y, xx, yy, xy of target x and response y
        count, t_sum = 0, 0.0
        for s, e in self._judged_spans():
            x, y = self._target(s, e), np.asarray(response[s:e])
            sums += (np.sum(x), np.sum(y), np.dot(x, x), np.dot(y, y), np.dot(x, y))
            count += e - s
            t_sum += float(np.sum(np.arange(s, e, dtype=float)))
            release(response)
        t_mean = t_sum / max(count, 1)
        e_sum = sums[0] - sums[1]
        st = se = 0.0  # sum (t - t_mean)^2, sum (t - t_mean) e
        for s, e in self._judged_spans():
            t = np.arange(s, e, dtype=float) - t_mean
            st += float(np.dot(t, t))
            se += float(np.dot(t, self._target(s, e) - np.asarray(response[s:e])))
            release(response)
        slope = se / st if st > 0 else 0.0
        offset = e_sum / max(count, 1) - slope * t_mean
        mx, my, sxx, syy, sxy = (v / max(count, 1) for v in sums)
        vx, vy = sxx - mx * mx, syy - my * my
        corr = max(-1.0, min(1.0, float((sxy - mx * my) / math.sqrt(vx * vy)))) \
            if vx > 0 and vy > 0 else 0.0  # fmt: skip
        return slope, offset, corr, count

    def _error_pass(self, response: np.ndarray, slope: float, offset: float):
        """The error less its line: its sum of squares over the judged stretch, and its
        weighted double integral into a working array (what the next correction
        filters)."""
        from equiroad.methods.streaming import DoubleIntegral
        from equiroad.working_arrays import table_for

        run = self.run
        lo, hi = self.judged.start, self.judged.stop
        weighted = table_for(run.n, 1, 0)[:, 0]
        integral, squares = DoubleIntegral(run.fs, 1), 0.0
        for s, e in run.spans:
            error = self._target(s, e) - np.asarray(response[s:e])
            error = error - (offset + slope * np.arange(s, e, dtype=float))
            a, b = max(s, lo) - s, min(e, hi) - s
            if b > a:
                squares += float(np.dot(error[a:b], error[a:b]))
            weighted[s:e] = integral.step(error * self.windows.weight(s, e))[0][:, 0]
            release(weighted, response)
        return squares, weighted

    def _next_drive(self, drive: np.ndarray, weighted: np.ndarray) -> np.ndarray:
        """The drive plus its correction: the weighted error through the inverse over
        the whole padded record, out of core, tapered."""
        from equiroad.methods.conditioning.regularisation import apply_response_in_blocks

        run = self.run
        corrected = apply_response_in_blocks(lambda a, b: weighted[a:b], run.n, run.fs,
                                             self.inverse, self.pad, mapped_from=0,
                                             give_back=(weighted,))  # fmt: skip
        return run._tapered(corrected, drive, self.gain, self.windows)

    def iterate(self, drive: np.ndarray, max_iterations: int, tolerance_pct: float):
        """:func:`~equiroad.methods.rpc.iteration.iterate` over working arrays (its
        :class:`~equiroad.methods.rpc.iteration.IterationRecord`): ``(best drive, its
        response, details)``."""
        from equiroad.methods.rpc.iteration import IterationRecord

        squares, count = 0.0, 0
        for s, e in self._judged_spans():
            x = self._target(s, e)
            squares, count = squares + float(np.dot(x, x)), count + e - s
        target_rms = math.sqrt(squares / max(count, 1))
        record = IterationRecord(drive, tolerance_pct)
        response = None
        for iteration in range(1, max_iterations + 1):
            response = self._response(drive)
            slope, offset, corr, judged = self._figures(response)
            squares, weighted = self._error_pass(response, slope, offset)
            rms_pct = 100 * math.sqrt(squares / max(judged, 1)) / max(target_rms, 1e-300)
            if record.stops(iteration, rms_pct, corr, drive, response):
                break
            if iteration < max_iterations:  # the last iteration's correction: not filtered
                drive = self._next_drive(drive, weighted)
        return record.result(response)


class _ModelIteration(_FrfIteration):
    """The iterations of :meth:`_Run._rpc_nonlinear` for one lane: the error judged over
    the whole record without its line, and corrected through the linear part's causal
    inverse from rest (the in-memory run's ``_model_update_rpc``)."""

    def __init__(self, run: _Run, key: str, car, gain: float) -> None:
        self.run, self.key, self.car, self.gain = run, key, car, gain
        self.judged = slice(0, run.n)

    def _figures(self, response: np.ndarray):
        """The error judged as it is (no line), and the correlation of target and
        response."""
        _, _, corr, count = super()._figures(response)
        return 0.0, 0.0, corr, count

    def _error_pass(self, response: np.ndarray, slope: float, offset: float):
        """The error's sum of squares and the error itself in a working array."""
        from equiroad.working_arrays import table_for

        error_of = table_for(self.run.n, 1, 0)[:, 0]
        squares = 0.0
        for s, e in self.run.spans:
            error = self._target(s, e) - np.asarray(response[s:e])
            squares += float(np.dot(error, error))
            error_of[s:e] = error
            release(error_of, response)
        return squares, error_of

    def inverse_of(self, read, drive: np.ndarray | None, give_back: tuple = ()) -> np.ndarray:
        """``drive + gain * inverse(x)`` (the inverse alone without a drive) of the
        series ``read(a, b)``: the linear part's causal inverse from rest, forwards a
        block at a time, into a working array (the mapped ``give_back`` that ``read``
        reads giving their pages back as it goes)."""
        from equiroad.methods.inverse.causal import CausalInverse
        from equiroad.working_arrays import table_for

        run = self.run
        inverse = CausalInverse(getattr(self.car, "base", self.car), run.fs, run.n)
        out = table_for(run.n, 1, 0)[:, 0]
        for s, e in run.spans:
            h = inverse.step(np.asarray(read(s, e)), np.asarray(read(e, min(run.n, e + 2))))[1]
            out[s:e] = h if drive is None else np.asarray(drive[s:e]) + self.gain * h
            release(out, *give_back, *(() if drive is None else (drive,)))
        return out

    def _next_drive(self, drive: np.ndarray, weighted: np.ndarray) -> np.ndarray:
        """The drive plus the gain times the error's causal inverse."""
        return self.inverse_of(lambda a, b: weighted[a:b], drive, (weighted,))


def _nonlinear_response(run: _Run, car: Any, drive: np.ndarray) -> np.ndarray:
    """The drive's wheel acceleration from rest on a nonlinear car (its compiled
    simulation, the state carried: the in-memory run's simulator's numbers), a block at
    a time into a working array."""
    from equiroad.methods.streaming import OpenLoop
    from equiroad.working_arrays import table_for

    out = table_for(run.n, 1, 0)[:, 0]
    simulation, at = OpenLoop(car, run.fs, moving=False), 0
    for s, e in run.spans:
        for y in (simulation.push(np.asarray(drive[s:e])),
                  simulation.finish() if e == run.n else np.zeros(0)):  # fmt: skip
            out[at : at + y.size] = y
            at += y.size
        release(out, drive)
    return out


def mapped_time(samples: int, fs: float, start_s: float = 0.0) -> np.ndarray:
    """Sample times (s), ``start_s + k / fs``, as a mapped series (not held in memory).

    Parameters
    ----------
    samples : int
        How many.
    fs : float
        Sample rate (Hz).
    start_s : float
        The first one's (s).
    """
    store = SeriesStore()
    try:
        for s, e in _spans(samples, BLOCK_SAMPLES):
            store.append("time", start_s + np.arange(s, e) / fs)
        return store.map("time")
    finally:
        store.close()


def save_in_blocks(
    path: str | Path,
    named: Sequence[tuple[str, StoredReconstruction]],
    time: np.ndarray,
    format: str | None,
    overwrite: bool,
    taper_s: float | None,
    inputs: tuple[str | Path, ...] = (),
    suffix_always: bool = False,
) -> Path | None:
    """Write streamed reconstructions as :func:`~equiroad.io.results.write_reconstructions`
    writes them, a block at a time: RPC III (a drive file of the excitations) and CSV.
    Other formats take their channels whole: None is returned, for the caller to.

    Parameters
    ----------
    path : str or Path
        Output file.
    named : sequence of (str, StoredReconstruction)
        Channel name and reconstruction.
    time : ndarray
        The record's sample times (s), for the CSV.
    format : str or None
        A registered format name, else the extension's.
    overwrite : bool
        Replace an existing file.
    taper_s : float or None
        Fade the written excitations in and out over this long (s), as
        :func:`~equiroad.analysis.excitations.fade_ends` does.
    inputs : tuple of path
        Files the output must not replace.
    suffix_always : bool
        Suffix the columns with the channel's name for one channel too.
    """
    from equiroad.io.csv import write_csv_blocks
    from equiroad.io.registry import format_for_path
    from equiroad.io.results import DRIVE_FORMAT
    from equiroad.io.rpc3 import write_rpc3_blocks
    from equiroad.io.series_store import release

    kind = format_for_path(path, format)
    if kind.name not in (DRIVE_FORMAT, "csv"):
        return None
    recs = [rec for _, rec in named]
    n, fs = int(recs[0].excitation.size), recs[0].fs
    suffixed = len(named) > 1 or suffix_always

    def faded(rec: StoredReconstruction, s: int, e: int) -> np.ndarray:
        h = np.array(rec.excitation[s:e], dtype=float)
        if taper_s is None:
            return h
        t = np.arange(s, e) / fs
        ramp = np.clip(np.minimum(t, (n - 1) / fs - t) / max(taper_s, 1e-12), 0.0, 1.0)
        return h * (0.5 - 0.5 * np.cos(np.pi * ramp))

    def rows(columns: Sequence[Callable[[int, int], np.ndarray]]):
        for s, e in _spans(n, BLOCK_SAMPLES):
            yield np.column_stack([column(s, e) for column in columns])
            for rec in recs:
                rec.release()
            release(time)

    if kind.name == DRIVE_FORMAT:
        excitations = [functools.partial(faded, rec) for rec in recs]
        limits = []
        for rec, column in zip(recs, excitations, strict=True):
            if taper_s is None:  # summed as the blocks went by
                limits.append(tuple(rec.figures["excitation_range_m"]))
                continue
            low, high = np.inf, -np.inf
            for block in rows([column]):
                low, high = min(low, float(np.min(block))), max(high, float(np.max(block)))
            limits.append((low, high))
        from equiroad.io.results import drive_channel_name

        names = [drive_channel_name(name) for name, _ in named]
        return write_rpc3_blocks(path, names, ["m"] * len(names), fs, n, limits, rows(excitations),
                                 time_type="DRIVE", overwrite=overwrite)  # fmt: skip

    def part(values: np.ndarray) -> Callable[[int, int], np.ndarray]:
        return lambda s, e: np.asarray(values[s:e], dtype=float)

    headers, columns = ["time"], [part(time)]
    for name, rec in named:
        # the in-memory writer's columns (kalman's own level adds its standard deviation)
        for key, values in rec.columns().items():
            if key == "time":
                continue
            headers.append(f"{key}_{name}" if suffixed else key)
            columns.append(functools.partial(faded, rec) if key == "excitation" else part(values))
    largest = max(abs(float(time[0])), abs(float(time[-1])))
    return write_csv_blocks(path, headers, rows(columns), largest, overwrite, inputs)
