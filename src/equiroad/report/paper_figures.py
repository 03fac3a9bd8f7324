"""Counterparts of the paper's Figures 3-5, in the paper's layout, beside its numbers.

Figures 3 and 4: for two sine frequencies side by side, original and reconstructed
excitation above, their difference below. Figure 5: relative magnitude error of the
estimate to the original over frequency above, phase shift between them below (the
chirp 0.1-30 Hz; our H1 estimate, the closed-loop oracle and the paper's stated values).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from equiroad.report.style import figure_style, save_png

if TYPE_CHECKING:  # pragma: no cover
    from equiroad.studies.paper_verification import VerificationResult

__all__ = [
    "verification_figures",
]


def verification_figures(result: VerificationResult, directory: str | Path) -> list[Path]:
    """Write ``sines_1_5hz.png``, ``sines_12_25hz.png`` and ``chirp_transfer.png``.

    Parameters
    ----------
    result : VerificationResult
        The verification.
    directory : str or Path
        Folder for the PNG files (existing).
    """
    from equiroad.studies.paper_verification import (
        CHIRP_BAND_HZ,
        CHIRP_DURATION_S,
        PAPER_REPORTED,
    )

    out_dir = Path(directory)
    written = []
    paper_sines = {c["frequency_hz"]: c["max_error_pct"] for c in PAPER_REPORTED["sines"]}
    with figure_style() as plt:
        for number, pair in ((3, result.sines[:2]), (4, result.sines[2:4])):
            fig, axes = plt.subplots(2, len(pair), figsize=(11, 6.5), squeeze=False)
            for col, case in enumerate(pair):
                t = case.time
                window = t >= t[-1] - max(3.0 / case.frequency_hz, 0.2)
                est = case.reconstruction.excitation
                ax = axes[0, col]
                ax.plot(t[window], case.true_excitation[window] * 1e3, color="k", label="original")
                ax.plot(t[window], est[window] * 1e3, color="C0", ls="--", label="reconstructed")
                ax.set_title(f"{case.frequency_hz:g} Hz sine (steady state)")
                ax.set_xlabel("time t (s)")
                ax.set_ylabel("excitation h (mm)")
                ax.legend(loc="upper right")
                ax = axes[1, col]
                ax.plot(t[window], (est - case.true_excitation)[window] * 1e3, color="C3")
                paper = paper_sines.get(case.frequency_hz)
                paper_text = f"; paper {paper:g} %" if paper is not None else "; paper: not stated"
                ax.set_title(f"error: max {case.max_error_pct:.2f} % of amplitude{paper_text}")
                ax.set_xlabel("time t (s)")
                ax.set_ylabel("error (mm)")
            fig.suptitle(f"Counterpart of the paper's Figure {number}")
            fig.tight_layout()
            names = "_".join(f"{c.frequency_hz:g}" for c in pair)
            written.append(save_png(fig, out_dir / f"sines_{names}hz.png"))

        chirp = result.chirp
        paper = PAPER_REPORTED["chirp"]
        f = chirp.frequency_hz
        band = (f > 0) & (f <= 30.0)
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        ax1.plot(f[band], (np.abs(chirp.h1[band]) - 1) * 100, color="C0", label="ours (H1)")
        ax1.plot(f[band], (np.abs(chirp.oracle[band]) - 1) * 100, color="k", ls="--",
                 label="closed-loop oracle")  # fmt: skip
        ax1.plot([paper["at_frequency_hz"]], [paper["max_magnitude_error_pct"]], "rx", ms=9,
                 label=f"paper: max {paper['max_magnitude_error_pct']:g} %")  # fmt: skip
        ax1.set_ylabel("relative error |H| − 1 (%)")
        ax1.set_title("Relative error of the estimated to the original excitation", pad=28)
        # the paper reads the chirp's time as its frequency: show both scales
        (f0, f1), span = CHIRP_BAND_HZ, CHIRP_DURATION_S
        top = ax1.secondary_xaxis(
            "top",
            functions=(lambda f: (f - f0) * span / (f1 - f0), lambda t: f0 + t * (f1 - f0) / span),
        )
        top.set_xlabel("time in the chirp t (s)")
        ax1.legend(loc="upper left")
        ax2.plot(f[band], np.degrees(np.angle(chirp.h1[band])), color="C0", label="ours (H1)")
        ax2.plot(f[band], np.degrees(np.angle(chirp.oracle[band])), color="k", ls="--",
                 label="closed-loop oracle")  # fmt: skip
        ax2.plot([30.0], [-paper["phase_deg_at_30hz"]], "rx", ms=9,
                 label=f"paper: |phase| ≈ {paper['phase_deg_at_30hz']:g}° at 30 Hz")  # fmt: skip
        ax2.set_ylabel("phase shift (deg)")
        ax2.set_xlabel("frequency f (Hz)")
        ax2.set_title("Phase shift between them")
        ax2.legend(loc="lower left")
        fig.suptitle("Counterpart of the paper's Figure 5: chirp 0.1-30 Hz")
        fig.tight_layout()
        written.append(save_png(fig, out_dir / "chirp_transfer.png"))
    return written
