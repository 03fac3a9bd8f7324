"""Figures of reconstructions and of the paper's verification (Figures 3-5)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from equiroad.io.atomic import atomic_write

if TYPE_CHECKING:  # pragma: no cover
    from equiroad.methods.result import Reconstruction
    from equiroad.studies.paper_verification import VerificationResult


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: str | Path) -> Path:
    out = Path(path)
    with atomic_write(out, "wb") as handle:
        fig.savefig(handle, format="png", dpi=120)
    return out


def reconstruction_figure(rec: Reconstruction, path: str | Path | None = None):
    """Excitation estimate and acceleration match of one reconstruction."""
    plt = _pyplot()
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    ax1.plot(rec.time, rec.excitation * 1e3, lw=0.8, label="estimated excitation h")
    ax1.plot(rec.time, rec.preliminary_excitation * 1e3, lw=0.8, ls="--", label="preliminary (∬a)")
    ax1.set_ylabel("excitation (mm)")
    ax1.legend(loc="upper right")
    ax2.plot(rec.time, rec.accel_measured, lw=0.8, label="measured")
    ax2.plot(rec.time, rec.accel_simulated, lw=0.8, ls="--", label="simulated")
    ax2.set_ylabel("wheel accel. (m/s²)")
    ax2.legend(loc="upper right")
    ax3.plot(rec.time, rec.accel_measured - rec.accel_simulated, lw=0.8, color="C3")
    ax3.set_ylabel("accel. error (m/s²)")
    ax3.set_xlabel("time (s)")
    p = rec.parameters
    fig.suptitle(
        f"{rec.method}: kp={p.get('kp')}, ki={p.get('ki')}, kd={p.get('kd')}, "
        f"RMS accel. error {rec.rms_accel_error:.3g} m/s²"
    )
    fig.tight_layout()
    if path is not None:
        _save(fig, path)
    return fig


def verification_figures(result: VerificationResult, directory: str | Path) -> list[Path]:
    """Write ``sines_1_5hz.png``, ``sines_12_25hz.png`` and ``chirp_transfer.png``."""
    from equiroad.studies.paper_verification import PAPER_REPORTED

    plt = _pyplot()
    out_dir = Path(directory)
    written = []
    paper_sines = {c["frequency_hz"]: c["max_error_pct"] for c in PAPER_REPORTED["sines"]}
    for number, pair in ((3, result.sines[:2]), (4, result.sines[2:4])):
        fig, axes = plt.subplots(2, len(pair), figsize=(11, 6), squeeze=False)
        for col, case in enumerate(pair):
            t = case.time
            periods = max(3.0 / case.frequency_hz, 0.2)
            window = t >= t[-1] - periods
            est = case.reconstruction.excitation
            ax = axes[0, col]
            ax.plot(t[window], case.true_excitation[window] * 1e3, label="original")
            ax.plot(t[window], est[window] * 1e3, ls="--", label="reconstructed")
            ax.set_title(f"{case.frequency_hz:g} Hz sine (steady state)")
            ax.set_ylabel("excitation (mm)")
            ax.legend(loc="upper right")
            ax = axes[1, col]
            ax.plot(t[window], (est - case.true_excitation)[window] * 1e3, color="C3")
            paper = paper_sines.get(case.frequency_hz)
            paper_text = f", paper {paper:g} %" if paper is not None else ""
            ax.set_title(f"error: max {case.max_error_pct:.2f} % of amplitude{paper_text}")
            ax.set_ylabel("error (mm)")
            ax.set_xlabel("time (s)")
        fig.suptitle(f"Counterpart of the paper's Figure {number}")
        fig.tight_layout()
        names = "_".join(f"{c.frequency_hz:g}" for c in pair)
        written.append(_save(fig, out_dir / f"sines_{names}hz.png"))
        plt.close(fig)

    chirp = result.chirp
    paper = PAPER_REPORTED["chirp"]
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    ax1.plot(chirp.frequency_hz, (np.abs(chirp.h1) - 1) * 100, label="H1 estimate (ours)")
    ax1.plot(
        chirp.frequency_hz, (np.abs(chirp.oracle) - 1) * 100, ls="--", label="closed-loop oracle"
    )
    ax1.plot(
        [paper["at_frequency_hz"]], [paper["max_magnitude_error_pct"]], "kx", label="paper: max"
    )
    ax1.set_ylabel("relative magnitude error (%)")
    ax1.legend()
    ax2.plot(chirp.frequency_hz, np.degrees(np.angle(chirp.h1)), label="H1 estimate (ours)")
    ax2.plot(chirp.frequency_hz, np.degrees(np.angle(chirp.oracle)), ls="--", label="oracle")
    ax2.plot([30.0], [-paper["phase_deg_at_30hz"]], "kx", label="paper: |phase| at 30 Hz")
    ax2.set_ylabel("phase (deg)")
    ax2.legend()
    ax3.plot(chirp.frequency_hz, chirp.coherence)
    ax3.set_ylabel("coherence")
    ax3.set_xlabel("frequency (Hz)")
    ax3.set_ylim(0, 1.05)
    fig.suptitle("Counterpart of the paper's Figure 5: chirp 0.1-30 Hz, estimate / original")
    fig.tight_layout()
    written.append(_save(fig, out_dir / "chirp_transfer.png"))
    plt.close(fig)
    return written


def tuning_heatmaps(result, directory: str | Path) -> list[Path]:
    """One heat map of the error over (kp, ki) per kd slice: ``tune_kd_<i>.png``."""
    plt = _pyplot()
    from matplotlib.colors import LogNorm

    out_dir = Path(directory)
    finite = result.errors[np.isfinite(result.errors)]
    norm = None
    if finite.size and np.min(finite) > 0:
        norm = LogNorm(vmin=float(np.min(finite)) * 1e3, vmax=float(np.max(finite)) * 1e3)
    best = result.best()
    written = []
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
        ax.set_xlabel("kp")
        ax.set_ylabel("ki (1/s)")
        ax.set_title(f"{result.method} error, kd = {kd:.4g} s  (× = unstable, grey)")
        fig.tight_layout()
        written.append(_save(fig, out_dir / f"tune_kd_{k:02d}.png"))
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
    """Displacement PSD of a profile with the ISO 8608 class borders."""
    from equiroad.road.iso8608 import ISO_CLASSES, N0, SPATIAL_BAND, displacement_psd

    plt = _pyplot()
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
        displacement_psd(SPATIAL_BAND[1], ISO_CLASSES["A"] / 2) / 10,
        displacement_psd(SPATIAL_BAND[0], ISO_CLASSES["H"] * 2) * 10,
    )
    ax.set_xlabel("spatial frequency n (cycles/m)")
    ax.set_ylabel("displacement PSD Gd(n) (m³)")
    ax.set_title("ISO 8608 classification (dashed: class borders; green: octave-band fits)")
    ax.legend(loc="lower left")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return fig
