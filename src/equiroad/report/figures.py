"""Figures of reconstructions: acceleration match, excitation, PSD with the ISO 8608
class borders, transfer functions; tuning heat maps and profile classification.

Every figure labels its axes with quantity and unit and is sized to be read at 100 %
zoom (:mod:`equiroad.report.style`).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from equiroad.analysis.checks import USEFUL_BAND_HZ
from equiroad.analysis.spectra import transfer_h1, welch_in_blocks, welch_psd, welch_segment
from equiroad.report import long_series
from equiroad.report.long_series import (
    Series,
    every,
    give_back,
    largest_abs_index,
    measured_samples,
    part,
    rms,
)
from equiroad.report.style import RC, envelope, figure_style, pyplot, save_png

if TYPE_CHECKING:  # pragma: no cover
    from equiroad.methods.evidence.assessment import Assessment
    from equiroad.methods.result import Reconstruction

__all__ = [
    "REFERENCE_SPEED_M_S",
    "acceleration_figure",
    "classification_figure",
    "excitation_figure",
    "excitation_psd_figure",
    "frf_comparison_figure",
    "held_out_figure",
    "identification_figure",
    "measured_samples",
    "method_title",
    "reconstruction_figure",
    "transfer_figure",
    "tuning_heatmaps",
    "vehicle_roads_figure",
]

#: Speed (m/s) at which the ISO 8608 borders are drawn on a temporal PSD when the
#: vehicle's speed is not given; the figure says so.
REFERENCE_SPEED_M_S = 20.0


def reconstruction_figure(rec: Reconstruction, path: str | Path | None = None):
    """Excitation estimate and acceleration match of one reconstruction.

    Parameters
    ----------
    rec : Reconstruction
        The reconstruction to draw.
    path : str or Path, optional
        Also write the figure as a PNG file.
    """
    plt = pyplot()
    fig, (ax1, ax0, ax2, ax3) = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True)
    ax1.plot(rec.time, rec.excitation * 1e3, lw=0.8, label="estimated excitation h")
    _std_band(ax1, rec, slice(None))
    ax1.set_ylabel("excitation (mm)")
    ax1.legend(loc="upper right")
    # the first guess on its own scale: mid-drive it drifts by metres
    ax0.plot(rec.time, rec.preliminary_excitation * 1e3, lw=0.8, color="C2",
             label="first guess (∬a)")  # fmt: skip
    ax0.set_ylabel("∬a (mm)")
    ax0.legend(loc="upper right")
    ax2.plot(rec.time, rec.accel_measured, lw=0.8, label="measured")
    ax2.plot(rec.time, rec.accel_simulated, lw=0.8, ls="--", label="simulated")
    ax2.set_ylabel("wheel accel. (m/s²)")
    ax2.legend(loc="upper right")
    ax3.plot(rec.time, rec.accel_measured - rec.accel_simulated, lw=0.8, color="C3")
    ax3.set_ylabel("accel. error (m/s²)")
    ax3.set_xlabel("time (s)")
    kind = "in-loop" if rec.method == "vrpc" else "open-loop"
    fig.suptitle(
        f"{method_title(rec.method, rec.parameters)}; "
        f"RMS {kind} accel. error {rec.rms_accel_error:.3g} m/s²"
    )
    fig.tight_layout()
    if path is not None:
        save_png(fig, path, close=False)
    return fig


#: Points at most of the shaded uncertainty band (a long record is drawn decimated).
_BAND_POINTS = 20_000


def _std_band(ax, rec: Reconstruction, sel) -> None:
    """Shade the estimate ±2 standard deviations where it has them: kalman's
    ``excitation_std`` (95 % of the true excitation inside, calibrated by Monte Carlo,
    tests/methods/kalman/test_smoother.py), or the model's, the noise's and the low band's
    (:mod:`equiroad.methods.evidence.model_band`, calibrated in
    tests/methods/evidence/test_model_band.py)."""
    std = rec.details.get("excitation_std")
    if std is None:
        return
    label = ("±2σ (model, noise, low band)" if "excitation_std_parts" in rec.details
             else "±2σ (smoother)")  # fmt: skip
    start, stop, _ = sel.indices(rec.time.size)
    step = max(1, (stop - start) // _BAND_POINTS)  # taken before the sums: no copy
    t, h, s = (every(x, step, start, stop) for x in (rec.time, rec.excitation, std))
    ax.fill_between(t, (h - 2 * s) * 1e3, (h + 2 * s) * 1e3,
                    color="C0", alpha=0.25, lw=0, label=label)  # fmt: skip


def method_title(method: str, parameters: dict) -> str:
    """``method: name=value, ...`` of the method's own numeric and text settings.

    Parameters
    ----------
    method : str
        The estimator's name.
    parameters : dict
        Its settings (``Reconstruction.parameters``); None values and the internal step
        count are left out, so each method shows only what it has.

    Returns
    -------
    str
    """
    shown = [
        f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
        for k, v in parameters.items()
        if v is not None and k != "steps_per_sample" and isinstance(v, int | float | str)
    ]
    return f"{method}: {', '.join(shown)}" if shown else method


def tuning_heatmaps(result, directory: str | Path) -> list[Path]:
    """One heat map of the error over (kp, ki) per kd slice: ``tune_kd_<i>.png``.

    Parameters
    ----------
    result : GridResult
        The tuning grid.
    directory : str or Path
        Folder for the PNG files (existing).
    """
    plt = pyplot()
    from matplotlib.colors import LogNorm

    out_dir = Path(directory)
    finite = result.errors[np.isfinite(result.errors)]
    norm = None
    if finite.size and np.min(finite) > 0:
        norm = LogNorm(vmin=float(np.min(finite)) * 1e3, vmax=float(np.max(finite)) * 1e3)
    best = result.best()
    written = []
    with plt.rc_context(RC):
        for k, kd in enumerate(result.kd):
            fig, ax = plt.subplots(figsize=(7, 5.5))
            slice_mm = result.errors[:, :, k].T * 1e3  # rows: ki, columns: kp
            mesh = ax.pcolormesh(
                _edges(result.kp), _edges(result.ki), np.ma.masked_invalid(slice_mm),
                norm=norm, cmap="viridis", shading="flat",
            )  # fmt: skip
            ax.set_facecolor("0.75")  # unstable cells (NaN) show as grey
            for j, i in np.argwhere(~np.isfinite(slice_mm)):
                ax.text(result.kp[i], result.ki[j], "×", ha="center", va="center", color="k")
            if best["kd"] is not None and np.isclose(best["kd"], kd):
                ax.plot(best["kp"], best["ki"], "r*", ms=14, label="grid minimum")
                ax.legend(loc="upper right")
            fig.colorbar(mesh, ax=ax, label="band RMS excitation error (mm)")
            ax.set_xlabel("proportional gain kp (–)")
            ax.set_ylabel("integral gain ki (1/s)")
            ax.set_title(f"{result.method} error, kd = {kd:.4g} s  (× = unstable, grey)")
            fig.tight_layout()
            written.append(save_png(fig, out_dir / f"tune_kd_{k:02d}.png", close=False))
            plt.close(fig)
    return written


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges around grid values (for pcolormesh)."""
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def classification_figure(result, path: str | Path):
    """Displacement PSD of a profile with the ISO 8608 class borders.

    Parameters
    ----------
    result : Classification
        The classification of the profile.
    path : str or Path
        Output PNG file.
    """
    from equiroad.road.iso8608 import ISO_CLASSES, N0, SPATIAL_BAND, displacement_psd

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 6))
    sel = result.frequency > 0
    ax.loglog(result.frequency[sel], result.psd[sel], lw=0.8, label="Welch PSD")
    n = np.geomspace(SPATIAL_BAND[0], SPATIAL_BAND[1], 50)
    for letter, mean in ISO_CLASSES.items():
        ax.loglog(n, displacement_psd(n, 2 * mean), "k--", lw=0.6)
        ax.text(n[0], displacement_psd(n[0], mean), letter, fontsize=9, ha="right")
    label = f"fit w = 2: Gd(n0) = {result.gd_n0:.3g} m³ (class {result.iso_class})"
    ax.loglog(n, displacement_psd(n, result.gd_n0), "r", lw=1.5, label=label)
    for band in result.bands:
        nb = np.geomspace(band["n_low"], band["n_high"], 5)
        ax.loglog(nb, displacement_psd(nb, band["gd_n0"]), color="C2", lw=2.5)
    ax.axvline(N0, color="0.6", lw=0.5)
    ax.set_xlim(SPATIAL_BAND[0] / 2, SPATIAL_BAND[1] * 2)
    ax.set_ylim(
        float(displacement_psd(np.array(SPATIAL_BAND[1]), ISO_CLASSES["A"] / 2)) / 10,
        float(displacement_psd(np.array(SPATIAL_BAND[0]), ISO_CLASSES["H"] * 2)) * 10,
    )
    ax.set_xlabel("spatial frequency n (cycles/m)")
    ax.set_ylabel("displacement PSD Gd(n) (m³)")
    ax.set_title("ISO 8608 classification (dashed: class borders; green: octave-band fits)")
    ax.legend(loc="lower left")
    fig.tight_layout()
    save_png(fig, path, close=False)
    plt.close(fig)
    return fig


def _zoom_window(t: np.ndarray, x, focus_s: float) -> slice:
    """Samples of a short window around ``focus_s``: about eight periods of the local
    frequency (from zero crossings of ``x`` near the focus), at most 2 s or a fifth of
    the record. ``t`` is increasing, so the windows are found by bisection (no mask as
    long as the record)."""
    t0, t1 = float(t[0]), float(t[-1])
    width = min(2.0, 0.2 * (t1 - t0))
    a = int(np.searchsorted(t, focus_s - width / 2, "left"))
    b = int(np.searchsorted(t, focus_s + width / 2, "right"))
    near = np.asarray(part(x, a, b), dtype=float)
    y = near - np.mean(near) if near.size else near
    crossings = np.count_nonzero(np.signbit(y[1:]) != np.signbit(y[:-1]))
    span = float(t[b - 1] - t[a]) if b > a else 0.0
    if crossings >= 2 and span > 0:
        local_hz = crossings / (2 * span)
        width = float(np.clip(8.0 / local_hz, 20.0 / _fs(t), width))
    lo = float(np.clip(focus_s - width / 2, t0, t1 - width))
    return slice(int(np.searchsorted(t, lo, "left")), int(np.searchsorted(t, lo + width, "right")))


def _fs(t: np.ndarray) -> float:
    return 1.0 / float(t[1] - t[0])


def _largest_excursion_time(t: np.ndarray, x: np.ndarray) -> float:
    """Time of the largest |x - mean(x)| (for the zoom panel without a truth)."""
    centre = long_series.mean(x)
    return float(t[largest_abs_index(Series(lambda v: v - centre, x))])


def _worst_time(t: np.ndarray, error, settle_s: float = 1.0,
                unmeasured: Sequence[tuple[float, float]] = ()) -> float:  # fmt: skip
    """Time of the largest |error| after the start-up, outside the ``unmeasured``
    stretches (for the zoom panel)."""
    start = int(np.searchsorted(t, t[0] + min(settle_s, 0.25 * (t[-1] - t[0]))))
    return float(t[largest_abs_index(error, start, t, unmeasured)])


def acceleration_figure(
    assessment: Assessment, path: str | Path, unmeasured: Sequence[tuple[float, float]] = ()
) -> Path:
    """Measured against re-simulated wheel acceleration: whole record, zoom, error.

    The re-simulation is the model driven open loop by the estimated excitation; where
    there is none (a protocol model) the estimator's in-loop acceleration is drawn.

    Parameters
    ----------
    assessment : Assessment
        The reconstruction's assessment.
    path : str or Path
        Output PNG file.
    unmeasured : sequence of (float, float)
        Stretches (s, on the reconstruction's time) no sensor measured: shaded, and
        left out of the error's RMS and of the zoom's choice.
    """
    rec = assessment.reconstruction
    t = rec.time
    measured = rec.accel_measured
    if assessment.accel_resimulated is not None:
        simulated, label = assessment.accel_resimulated, "re-simulated (model driven by estimate)"
    else:
        simulated, label = rec.accel_simulated, "simulated in the loop (no re-simulation)"
    error = Series(np.subtract, measured, simulated)
    zoom = _zoom_window(t, measured, _worst_time(t, error, unmeasured=unmeasured))
    with figure_style() as plt:
        fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8))
        ax1.plot(*envelope(t, measured), color="C0", label="measured")
        ax1.plot(*envelope(t, simulated), color="C1", ls="--", label=label)
        ax1.set_xlabel("time t (s)")
        ax1.set_ylabel("wheel acceleration (m/s²)")
        ax1.set_title("Measured and re-simulated unsprung-mass acceleration")
        ax1.legend(loc="upper right")
        ax2.plot(t[zoom], measured[zoom], color="C0", label="measured")
        ax2.plot(t[zoom], simulated[zoom], color="C1", ls="--", label=label)
        ax2.set_xlabel("time t (s)")
        ax2.set_ylabel("wheel acceleration (m/s²)")
        ax2.set_title("Zoom on the largest error")
        ax2.legend(loc="upper right")
        error_rms = rms(error, t, unmeasured)
        where = " where measured" if unmeasured else ""
        ax3.plot(*envelope(t, error), color="C3",
                 label=f"measured − re-simulated, RMS{where} {error_rms:.3g}")  # fmt: skip
        ax3.set_xlabel("time t (s)")
        ax3.set_ylabel("acceleration error (m/s²)")
        for ax, sel in ((ax1, slice(None)), (ax2, zoom), (ax3, slice(None))):
            _shade_unmeasured(ax, t[sel], unmeasured)
        ax3.legend(loc="upper right")
        fig.tight_layout()
        return save_png(fig, path)


def _shade_unmeasured(ax, t: np.ndarray, unmeasured: Sequence[tuple[float, float]]) -> None:
    """Shade the stretches no sensor measured within ``t``'s span (one legend entry)."""
    if not unmeasured or t.size == 0:
        return
    first = True
    for start, end in unmeasured:
        if end < t[0] or start > t[-1]:
            continue
        ax.axvspan(max(start, t[0]), min(end, t[-1]), color="0.6", alpha=0.35, lw=0,
                   label="no measurement (a sensor's dropout, held or clipped)" if first
                   else None)  # fmt: skip
        first = False


def held_out_figure(
    t: np.ndarray,
    measured: np.ndarray,
    simulated: np.ndarray,
    response: str,
    path: str | Path,
    unit: str | None = None,
    role: str = "held out",
) -> Path:
    """A held-out channel, measured against re-simulated: whole record, zoom, error.

    Parameters
    ----------
    t : ndarray
        Sample times (s).
    measured, simulated : ndarray
        The channel's measured and re-simulated histories (SI, means removed).
    response : str
        Its name (:data:`~equiroad.models.quarter_car.RESPONSE_NAMES`, or a whole car's).
    path : str or Path
        Output PNG file.
    unit : str, optional
        Its unit; the quarter car's response's by default.
    role : str
        What the channel was to the estimate (``held out``, ``target``), for the title.
    """
    from equiroad.models.quarter_car import RESPONSE_UNITS

    unit = (RESPONSE_UNITS.get(response, "") if unit is None else unit).replace("m/s2", "m/s²")
    error = Series(np.subtract, measured, simulated)
    zoom = _zoom_window(t, measured, _worst_time(t, error))
    with figure_style() as plt:
        fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8))
        ax1.plot(*envelope(t, measured), color="C0", label="measured")
        ax1.plot(*envelope(t, simulated), color="C1", ls="--", label="re-simulated")
        ax2.plot(t[zoom], measured[zoom], color="C0", label="measured")
        ax2.plot(t[zoom], simulated[zoom], color="C1", ls="--", label="re-simulated")
        for ax in (ax1, ax2):
            ax.set_xlabel("time t (s)")
            ax.set_ylabel(f"{response} ({unit})")
            ax.legend(loc="upper right")
        ax1.set_title(f"{role.capitalize()}: {response}, measured and re-simulated from the "
                      f"estimate")  # fmt: skip
        ax2.set_title("Zoom on the largest error")
        ax3.plot(*envelope(t, error), color="C3",
                 label=f"measured − re-simulated, RMS {rms(error):.3g}")  # fmt: skip
        ax3.set_xlabel("time t (s)")
        ax3.set_ylabel(f"error ({unit})")
        ax3.legend(loc="upper right")
        fig.tight_layout()
        return save_png(fig, path)


def identification_figure(frf: dict, path: str | Path) -> Path:
    """Measured against identified frequency responses: magnitude and phase per response.

    Parameters
    ----------
    frf : dict
        Response -> ``frequency_hz``, ``measured`` and ``model`` (complex), as
        :class:`~equiroad.methods.identification.passive.Identified` holds them; with
        ``passive`` (and ``passive_label``), a quarter car's beside them (dotted).
    path : str or Path
        Output PNG file.
    """
    with figure_style() as plt:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for k, (name, data) in enumerate(frf.items()):
            f = np.asarray(data["frequency_hz"])
            measured, model = np.asarray(data["measured"]), np.asarray(data["model"])
            ax1.loglog(f, np.abs(measured), color=f"C{k}", lw=1.0, label=f"{name} measured (H1)")
            ax1.loglog(f, np.abs(model), color=f"C{k}", ls="--", label=f"{name} model")
            ax2.semilogx(f, np.degrees(np.angle(measured)), color=f"C{k}", lw=1.0)
            ax2.semilogx(f, np.degrees(np.angle(model)), color=f"C{k}", ls="--")
            if "passive" in data:  # a model from data's report: the quarter car beside it
                passive = np.asarray(data["passive"])
                label = data.get("passive_label", "passive quarter car")
                ax1.loglog(f, np.abs(passive), color=f"C{k}", ls=":", label=f"{name} {label}")
                ax2.semilogx(f, np.degrees(np.angle(passive)), color=f"C{k}", ls=":")
        ax1.set_ylabel("|response / excitation| (SI per m)")
        ax1.set_title("Frequency responses: measured (H1, Welch) and of the identified model")
        ax1.legend(loc="best", fontsize=8)
        ax2.set_ylabel("phase (deg)")
        ax2.set_xlabel("frequency f (Hz)")
        fig.tight_layout()
        return save_png(fig, path)


def frf_comparison_figure(name: str, compared: dict, path: str | Path) -> Path:
    """One response's measured frequency response and every model's: magnitude and phase.

    Parameters
    ----------
    name : str
        The response.
    compared : dict
        Its entry of :func:`equiroad.methods.identification.frf_comparison.compare_frfs`.
    path : str or Path
        Output PNG file.
    """
    with figure_style() as plt:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        f = np.asarray(compared["frequency_hz"])
        measured = np.asarray(compared["measured"])
        ax1.loglog(f, np.abs(measured), color="k", lw=1.2, label="measured (H1)")
        ax2.semilogx(f, np.degrees(np.angle(measured)), color="k", lw=1.2)
        for k, (label, curve) in enumerate(compared["curves"].items()):
            error = compared["figures"][label]["relative_error_pct"]
            ax1.loglog(f, np.abs(curve), color=f"C{k}", ls="--", label=f"{label} ({error:.3g} %)")
            ax2.semilogx(f, np.degrees(np.angle(curve)), color=f"C{k}", ls="--")
        ax1.set_ylabel(f"|{name} / excitation| (SI per m)")
        ax1.set_title(f"{name}: the measured frequency response and the models'")
        ax1.legend(loc="best", fontsize=8)
        ax2.set_ylabel("phase (deg)")
        ax2.set_xlabel("frequency f (Hz)")
        fig.tight_layout()
        return save_png(fig, path)


def excitation_figure(
    assessment: Assessment, path: str | Path, unmeasured: Sequence[tuple[float, float]] = ()
) -> Path:
    """The excitation estimate, a zoom, the first guess ∬a in its own panel, the error.

    The estimate's panels are scaled to the estimate (and the truth): the first guess,
    the measurement integrated twice, drifts by metres on a record that starts
    mid-drive, so it has its own panel. The zoom sits on the largest error where the
    truth is known, else on the estimate's largest excursion.

    Parameters
    ----------
    assessment : Assessment
        The reconstruction's assessment.
    path : str or Path
        Output PNG file.
    unmeasured : sequence of (float, float)
        Stretches (s, on the reconstruction's time) no sensor measured: shaded in every
        panel (the estimate there follows no measurement).
    """
    rec = assessment.reconstruction
    t = rec.time
    truth = assessment.truth
    mm = 1e3
    rows = 4 if truth is not None else 3
    if truth is not None:
        focus = _worst_time(t, Series(np.subtract, rec.excitation, truth))
        where = "Zoom on the largest error"
    else:
        focus = _largest_excursion_time(t, rec.excitation)
        where = "Zoom on the largest excursion"
    zoom = _zoom_window(t, rec.excitation, focus)
    with figure_style() as plt:
        fig, axes = plt.subplots(rows, 1, figsize=(9, 2.5 * rows + 0.4))
        settings = method_title(rec.method, rec.parameters)
        for ax, sel, title in (
            (axes[0], slice(None), f"Kinematic excitation h ({settings})"),
            (axes[1], zoom, where),
        ):
            tt = t[sel]
            if truth is not None:
                ax.plot(*envelope(tt, _in_mm(truth[sel])), color="k", lw=1.4, label="true")
            ax.plot(*envelope(tt, _in_mm(rec.excitation[sel])), color="C0",
                    label=f"{rec.method}")  # fmt: skip
            _std_band(ax, rec, sel)
            _shade_unmeasured(ax, tt, unmeasured)
            ax.set_xlabel("time t (s)")
            ax.set_ylabel("excitation h (mm)")
            ax.set_title(title)
            ax.legend(loc="upper right")
        axes[2].plot(*envelope(t, _in_mm(rec.preliminary_excitation)), color="C2",
                     label="first guess ∬a dt²")  # fmt: skip
        axes[2].set_xlabel("time t (s)")
        axes[2].set_ylabel("∬a dt² (mm)")
        axes[2].set_title("The measurement integrated twice (the first guess; its own scale)")
        _shade_unmeasured(axes[2], t, unmeasured)
        axes[2].legend(loc="upper right")
        if truth is not None:
            error = Series(lambda h, true: (h - true) * mm, rec.excitation, truth)
            axes[3].plot(*envelope(t, error), color="C3", label="estimate − true")
            axes[3].set_xlabel("time t (s)")
            axes[3].set_ylabel("excitation error (mm)")
            axes[3].legend(loc="upper right")
        fig.tight_layout()
        return save_png(fig, path)


def _in_mm(x: np.ndarray) -> Series:
    """A series in metres drawn in millimetres, a block at a time."""
    return Series(lambda v: v * 1e3, x)


def _iso_borders() -> list[tuple[str, float, float]]:
    """(class, lower border, upper border) of G_d(n0) in m^3: half and twice the mean."""
    from equiroad.road.iso8608 import ISO_CLASSES

    return [(k, 0.5 * mean, 2.0 * mean) for k, mean in ISO_CLASSES.items()]


def excitation_psd_figure(
    series: dict[str, np.ndarray],
    fs: float,
    path: str | Path,
    speed_m_s: float | None = None,
) -> Path:
    """Log-log PSD of excitations with the ISO 8608 class borders (dashed).

    With the vehicle speed the PSD is spatial, G_d(n) in m^3 over n in cycles/m
    (n = f / v, G_d = v G_t); without it, temporal, G_t(f) in m^2/Hz over f in Hz, and
    the borders are drawn for :data:`REFERENCE_SPEED_M_S`, which the title states.

    Parameters
    ----------
    series : dict[str, ndarray]
        Label -> excitation (m), on ``fs``.
    fs : float
        Sample rate (Hz).
    path : str or Path
        Output PNG file.
    speed_m_s : float, optional
        Vehicle speed (m/s); PSDs over cycles/m when given.
    """
    from equiroad.road.iso8608 import SPATIAL_BAND, displacement_psd

    spatial = speed_m_s is not None
    v = float(speed_m_s) if speed_m_s is not None else REFERENCE_SPEED_M_S
    with figure_style() as plt:
        fig, ax = plt.subplots(figsize=(9, 6))
        lowest = np.inf
        colour = 0
        for label, x in series.items():
            x = np.asarray(x, dtype=float)  # a mapped series stays mapped
            duration = x.size / fs
            # each Welch segment's mean is removed: no centred copy of the record; a
            # mapped series gives its pages back block by block
            segment = welch_segment(x.size, fs, min(16.0, duration / 2))
            f, g = welch_in_blocks(x, fs, segment, after_block=functools.partial(give_back, x))
            sel = (f > 0) & (g > 0)
            if not np.any(sel):
                continue
            f, g = f[sel], g[sel]
            lowest = min(lowest, f[0])
            xs, ys = (f / v, g * v) if spatial else (f, g)
            if label == "true":  # the truth is black in every figure; estimates C0, C1, ...
                ax.loglog(xs, ys, color="k", lw=1.4, label=label)
            else:
                ax.loglog(xs, ys, color=f"C{colour}", label=label)
                colour += 1
        n = np.geomspace(*SPATIAL_BAND, 60)
        xb = n if spatial else n * v
        scale = 1.0 if spatial else 1.0 / v
        borders = _iso_borders()
        edges = [borders[0][1]] + [upper for _, _, upper in borders]
        for k, gd in enumerate(edges):
            ax.loglog(xb, displacement_psd(n, gd) * scale, color="0.45", ls="--", lw=0.7,
                      label="ISO 8608 class borders" if k == 0 else None)  # fmt: skip
        for letter, lower, upper in borders:
            gd_mid = np.sqrt(lower * upper)
            ax.text(xb[-1] * 1.08, displacement_psd(n[-1], gd_mid) * scale, letter,
                    va="center", fontsize=9, color="0.3")  # fmt: skip
        if spatial:
            ax.set_xlabel("spatial frequency n (cycles/m)")
            ax.set_ylabel("displacement PSD G_d(n) (m³)")
            title = f"Excitation PSD at v = {v:g} m/s with the ISO 8608 class borders"
        else:
            ax.set_xlabel("frequency f (Hz)")
            ax.set_ylabel("displacement PSD G_t(f) (m²/Hz)")
            title = (
                f"Excitation PSD; ISO 8608 borders drawn for v = {v:g} m/s "
                "(speed not given: assumed)"
            )
        ax.set_title(title)
        # up to four times the ISO band's end (or Nyquist): above, a road has nothing
        top = min(fs / 2 / (v if spatial else 1.0), 4 * xb[-1])
        left = min(lowest / (v if spatial else 1.0), xb[0]) if np.isfinite(lowest) else xb[0]
        ax.set_xlim(left, top)
        gd_low, gd_high = borders[0][1], borders[-1][2]
        ax.set_ylim(displacement_psd(n[-1], gd_low) * scale / 1e3,
                    displacement_psd(n[0], gd_high) * scale * 10)  # fmt: skip
        ax.legend(loc="lower left")
        fig.tight_layout()
        return save_png(fig, path)


def transfer_figure(
    truth: np.ndarray,
    estimates: dict[str, np.ndarray],
    fs: float,
    path: str | Path,
    segment_s: float = 4.0,
) -> Path:
    """H1 transfer function true → estimated excitation: magnitude, phase, coherence.

    An exact estimate has |H| = 1 and zero phase; the shaded band is the useful band
    0.5-25 Hz of the paper.

    Parameters
    ----------
    truth : ndarray
        True excitation (m).
    estimates : dict[str, ndarray]
        Label -> estimated excitation (m).
    fs : float
        Sample rate (Hz).
    path : str or Path
        Output PNG file.
    segment_s : float
        Welch segment length (s).
    """
    with figure_style() as plt:
        fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
        top = min(fs / 2, 100.0)
        for k, (label, estimate) in enumerate(estimates.items()):
            f, h1, coh = transfer_h1(truth, estimate, fs, segment_s=segment_s)
            # only where the truth has power: elsewhere H1 is a ratio of round-off
            _, pxx = welch_psd(truth, fs, segment_s=segment_s)
            sel = (f > 0) & (f <= top) & (pxx > 1e-8 * np.max(pxx))
            mag = np.where(sel, np.abs(h1), np.nan)
            phase = np.where(sel, np.degrees(np.angle(h1)), np.nan)
            ax1.semilogx(f[1:], mag[1:], color=f"C{k}", label=label)
            ax2.semilogx(f[1:], phase[1:], color=f"C{k}", label=label)
            ax3.semilogx(f[1:], np.where(sel, coh, np.nan)[1:], color=f"C{k}", label=label)
        for ax in (ax1, ax2, ax3):
            ax.axvspan(*USEFUL_BAND_HZ, color="0.9", zorder=0)
        ax1.axhline(1.0, color="k", lw=0.6)
        ax1.set_ylabel("|H1| estimate / true (–)")
        ax1.set_title("Transfer function from the true to the estimated excitation (H1)")
        ax1.legend(loc="best")
        ax2.axhline(0.0, color="k", lw=0.6)
        ax2.set_ylabel("phase (deg)")
        ax3.set_ylabel("coherence γ² (–)")
        ax3.set_ylim(0, 1.05)
        ax3.set_xlabel("frequency f (Hz)  (shaded: useful band 0.5-25 Hz)")
        lowest = max(fs / (segment_s * fs), 0.05)
        ax3.set_xlim(lowest, top)
        fig.tight_layout()
        return save_png(fig, path)


def vehicle_roads_figure(t: np.ndarray, roads: dict[str, np.ndarray], path: str | Path,
                         std: dict[str, np.ndarray] | None = None) -> Path:  # fmt: skip
    """Every corner's road over the record, one panel each, on one scale, its band
    shaded where it has one.

    Parameters
    ----------
    t : ndarray
        Sample times (s).
    roads : dict
        Corner -> its road (m).
    path : str or Path
        Output PNG file.
    std : dict, optional
        Corner -> the road's one-sigma band (m; :mod:`equiroad.methods.evidence.vehicle_band`).
    """
    with figure_style() as plt:
        fig, axes = plt.subplots(len(roads), 1, figsize=(9, 1.9 * len(roads) + 0.8),
                                 sharex=True, sharey=True, squeeze=False)  # fmt: skip
        for k, (ax, (corner, h)) in enumerate(zip(axes[:, 0], roads.items(), strict=True)):
            ax.plot(*envelope(t, _in_mm(h)), color=f"C{k}", lw=0.8)
            if std and corner in std:
                step = max(1, t.size // _BAND_POINTS)
                hs, ss = every(h, step), every(std[corner], step)
                ax.fill_between(every(t, step), (hs - 2 * ss) * 1e3, (hs + 2 * ss) * 1e3,
                                color=f"C{k}", alpha=0.25, lw=0, label="±2σ")  # fmt: skip
            ax.set_ylabel(f"{corner} (mm)")
        axes[0, 0].set_title("The roads under each corner (the drive file's channels)")
        axes[-1, 0].set_xlabel("time t (s)")
        fig.tight_layout()
        return save_png(fig, path)
