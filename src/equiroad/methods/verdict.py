"""Evidence: the checks that can tell a wrong model from a right one, and the verdict.

Re-simulating an estimate through the model that produced it tests the numerics, not the
model: an exact inverse reproduces the measurement whatever the car (a grossly wrong
quarter car scored 0.14 % there, the right one 0.35 %). So the verdict rests on checks
that a wrong model fails:

- **held out**: a measured response that was no target (a body accelerometer, a travel,
  a load cell), predicted by the model from the estimate (:mod:`.validation`); its
  in-band error, correlation and pseudo-damage ratio against limits;
- **the model's resonance in the road** (from the target alone): a wrong model's
  inverse is the true road seen through G_true / G_model, so the estimated road's
  spectrum carries the model's own frequency response, negatively where the model
  resonates and the car does not, positively the other way round. No road has the
  car's wheel-hop resonance in it. The estimate's log spectrum (1/12-octave bands, where
  the measurement stands 10 dB above its noise) is regressed on a smooth trend (a
  quadratic in log f) plus the model's own log response |G_model(f)| in dB: the
  coefficient beta of the latter is 0 for a right model and about -0.4 for the wrong car
  above. Its standard error comes from the regression's residuals (the road's own
  roughness and the PSD's scatter). The check fails when beta is beyond
  :data:`RESONANCE_BETA_LIMIT` *and* :data:`RESONANCE_T_LIMIT` standard errors from 0.
  Its false alarm and detection rates were measured (``equiroad.studies.model_check``;
  docs/guide/commands.md gives them).

The verdict: ``suspect`` when a check that tests the model failed; ``checked`` when at
least one ran and all passed; ``unchecked`` when none could run (said in words). The
re-simulated error is kept as a check of numerical consistency only (it never makes the
verdict).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "HELD_OUT_CORRELATION_MIN",
    "HELD_OUT_DAMAGE_RANGE",
    "HELD_OUT_IN_BAND_MAX_PCT",
    "RESONANCE_BETA_LIMIT",
    "RESONANCE_T_LIMIT",
    "UNCHECKED_ADVICE",
    "Check",
    "Evidence",
    "evidence_of",
    "headline",
    "held_out_checks",
    "resonance_check",
    "resonance_checks",
]

#: abs(beta) above this (and :data:`RESONANCE_T_LIMIT` standard errors) fails the check.
RESONANCE_BETA_LIMIT = 0.12
#: abs(beta) / its standard error above this (and :data:`RESONANCE_BETA_LIMIT`) fails it.
RESONANCE_T_LIMIT = 4.0
#: A held-out response's in-band (0.5-25 Hz) error above this (% of its in-band RMS)
#: fails; a quarter car on a real car's body is rarely better than 10-20 %.
HELD_OUT_IN_BAND_MAX_PCT = 30.0
#: A held-out response's correlation below this fails.
HELD_OUT_CORRELATION_MIN = 0.9
#: A held-out response's pseudo-damage ratio outside this range fails.
HELD_OUT_DAMAGE_RANGE = (0.5, 2.0)
#: What the verdict ``unchecked`` says.
UNCHECKED_ADVICE = ("the model is not checked by these data: add a body accelerometer, or "
                    "identify the car")  # fmt: skip

#: Welch segment of the resonance check (s) at most, and the fewest segments.
_SEGMENT_S = 8.0
_MIN_SEGMENTS = 4
#: The measurement must stand this far above its white noise floor (power ratio).
_SNR_MIN = 10.0
#: Bands per octave, and the fewest bands the regression needs.
_BANDS_PER_OCTAVE = 12
_MIN_BANDS = 24


@dataclass(frozen=True)
class Check:
    """One check of a reconstruction.

    Attributes
    ----------
    name : str
        What was checked (``held_out accel_sprung in-band error``, ...).
    figure : float
        Its figure, in ``unit``.
    threshold : str
        The limit it is held to (``<= 30``, ``|beta| <= 0.12 or |t| <= 4``).
    passed : bool
        Whether it held.
    what : str
        What it tests, in words.
    unit : str
        The figure's unit ("" for none).
    tests_model : bool
        Whether a wrong model fails it (False: numerical consistency only).
    """

    name: str
    figure: float
    threshold: str
    passed: bool
    what: str
    unit: str = ""
    tests_model: bool = True

    def as_dict(self) -> dict[str, Any]:
        """Plain data: ``name``, ``figure``, ``unit``, ``threshold``, ``passed``,
        ``what it tests``, ``tests_model``."""
        return {"name": self.name, "figure": self.figure, "unit": self.unit,
                "threshold": self.threshold, "passed": self.passed,
                "what it tests": self.what, "tests_model": self.tests_model}  # fmt: skip


@dataclass(frozen=True)
class Evidence:
    """The checks of one reconstruction and what they say together.

    Attributes
    ----------
    checks : tuple of Check
    not_run : tuple of str
        Checks that could not run here, and why.
    """

    checks: tuple[Check, ...] = ()
    not_run: tuple[str, ...] = field(default_factory=tuple)

    @property
    def verdict(self) -> str:
        """``suspect``, ``checked`` or ``unchecked`` (module notes)."""
        judged = [c for c in self.checks if c.tests_model]
        if any(not c.passed for c in judged):
            return "suspect"
        return "checked" if judged else "unchecked"

    def headline(self) -> str:
        """One line: the verdict and its strongest figure (:func:`headline`)."""
        return headline(self.as_dict())

    def as_dict(self) -> dict[str, Any]:
        """``{"verdict", "checks", "not_run"}`` as plain data."""
        out: dict[str, Any] = {"verdict": self.verdict,
                               "checks": [c.as_dict() for c in self.checks]}  # fmt: skip
        if self.verdict == "unchecked":
            out["advice"] = UNCHECKED_ADVICE
        if self.not_run:
            out["not_run"] = list(self.not_run)
        return out


def headline(evidence: dict[str, Any]) -> str:
    """One line from :meth:`Evidence.as_dict`'s data: the verdict and the figure of the
    check it rests on (the first failed model check, else the first passed one).

    Parameters
    ----------
    evidence : dict
        ``verdict`` and ``checks`` as :meth:`Evidence.as_dict` gives them.
    """
    verdict = evidence["verdict"]
    if verdict == "unchecked":
        return f"evidence: unchecked: {UNCHECKED_ADVICE}"
    judged = [c for c in evidence["checks"] if c["tests_model"]]
    check = ([c for c in judged if not c["passed"]] or judged)[0]
    unit = f" {check['unit']}" if check["unit"] else ""
    return (f"evidence: {verdict}: {check['name']} {check['figure']:.3g}{unit} "
            f"({'within' if check['passed'] else 'beyond'} {check['threshold']})")  # fmt: skip


def resonance_check(
    excitation: np.ndarray,
    measured: np.ndarray,
    fs: float,
    model: Any,
    target: str = "accel_unsprung",
    noise_rms: float | None = None,
    measured_psd: tuple[np.ndarray, np.ndarray] | None = None,
    after_block: Any = None,
) -> tuple[dict[str, Any] | None, str | None]:
    """The model's own resonance in the estimated road's spectrum (module notes).

    Parameters
    ----------
    excitation : ndarray
        The estimated road (m).
    measured : ndarray
        The target as measured (its unit), on the same samples.
    fs : float
        Sample rate (Hz).
    model : object
        A model with ``frequency_response`` and ``natural_frequencies_hz`` (a linear
        quarter car).
    target : str
        The measured response.
    noise_rms : float, optional
        The target's noise RMS; estimated from its spectral floor when None.
    measured_psd : (ndarray, ndarray), optional
        The target's Welch PSD ``(f, S)`` where the caller holds it (the trusted band's):
        used where its segment is this check's, else computed.
    after_block : callable, optional
        Called after each block of the spectra (mapped series give their pages back).

    Returns
    -------
    figures : dict or None
        ``beta``, ``standard_error``, ``t``, ``band_hz``, ``bands``, ``passed``; None
        where the check cannot run.
    reason : str or None
        Why it could not run.
    """
    from equiroad.analysis.spectra import welch_in_blocks
    from equiroad.methods.conditioning.noise import estimate_noise_rms

    if not (hasattr(model, "frequency_response") and hasattr(model, "natural_frequencies_hz")):
        return None, "the model's frequency response is not known (a nonlinear or user model)"
    h, y = excitation, measured  # read a few segments at a time (they may be mapped)
    segment = int(min(_SEGMENT_S * fs, h.size // _MIN_SEGMENTS))
    if segment < 2 * fs:
        return None, f"the record is too short ({h.size / fs:.3g} s) for the road's spectrum"
    try:
        wheel_hop_hz = float(model.natural_frequencies_hz()[1])
    except (IndexError, TypeError, ValueError):
        return None, "the model has no wheel-hop frequency"
    freq, road = welch_in_blocks(h, fs, segment, after_block=after_block)
    if measured_psd is not None and measured_psd[1].size == freq.size:
        response = measured_psd[1]
    else:
        _, response = welch_in_blocks(y, fs, segment, after_block=after_block)
    noise = estimate_noise_rms(y, fs) if noise_rms is None else float(noise_rms)
    floor = noise**2 / (fs / 2)
    low = max(0.5, _MIN_SEGMENTS * fs / segment)
    high = min(3.0 * wheel_hop_hz, 40.0, 0.4 * fs)
    inside = (freq >= low) & (freq <= high)
    weak = np.flatnonzero(inside & ~(response > _SNR_MIN * floor))
    if weak.size:
        high = min(high, float(freq[weak[0]]))
    if high < 1.3 * wheel_hop_hz:
        return None, (f"the measurement stands above its noise only to {high:.3g} Hz, below "
                      f"the model's wheel hop ({wheel_hop_hz:.3g} Hz)")  # fmt: skip
    edges = low * 2.0 ** (np.arange(0.0, math.log2(high / low) + 1e-9, 1 / _BANDS_PER_OCTAVE))
    centres, level = [], []
    for a, b in itertools.pairwise(edges):
        held = (freq >= a) & (freq < b)
        if np.any(held) and np.all(road[held] > 0):
            centres.append(math.sqrt(a * b))
            level.append(10 * math.log10(float(np.mean(road[held]))))
    if len(centres) < _MIN_BANDS:
        return None, "too few frequency bands above the noise for the road's spectrum"
    f_c = np.asarray(centres)
    x = np.log10(f_c)
    gain = np.abs(np.asarray(model.frequency_response(f_c)[target]))
    if not np.all(np.isfinite(gain) & (gain > 0)):
        return None, f"the model's response of {target} is not finite in the band"
    design = np.column_stack([np.ones_like(x), x, x**2, 20 * np.log10(gain)])
    coef, *_ = np.linalg.lstsq(design, np.asarray(level), rcond=None)
    residual = np.asarray(level) - design @ coef
    dof = max(f_c.size - design.shape[1], 1)
    try:
        covariance = float(residual @ residual) / dof * np.linalg.inv(design.T @ design)
    except np.linalg.LinAlgError:
        return None, "the model's response is a smooth trend in the band (no resonance)"
    beta = float(coef[3])
    se = math.sqrt(max(float(covariance[3, 3]), 0.0))
    t = beta / se if se > 0 else math.inf * np.sign(beta)
    passed = not (abs(beta) > RESONANCE_BETA_LIMIT and abs(t) > RESONANCE_T_LIMIT)
    figures = {"beta": beta, "standard_error": se, "t": float(t),
               "band_hz": [float(edges[0]), float(high)], "bands": int(f_c.size),
               "wheel_hop_hz": wheel_hop_hz, "passed": bool(passed)}  # fmt: skip
    return figures, None


def held_out_checks(validation: dict[str, dict[str, Any]] | None) -> list[Check]:
    """The held-out channels' checks (:func:`~equiroad.methods.evidence.validation.validate`).

    Parameters
    ----------
    validation : dict or None
        Response -> ``in_band_error_pct``, ``correlation``, ``damage_ratio``.

    Returns
    -------
    list of Check
        Three per response (in-band error, correlation, damage ratio).
    """
    out: list[Check] = []
    for name, v in (validation or {}).items():
        band = v.get("in_band_error_pct")
        if band is not None:
            out.append(Check(f"held-out {name} in-band error", float(band),
                             f"<= {HELD_OUT_IN_BAND_MAX_PCT:g} %",
                             bool(band <= HELD_OUT_IN_BAND_MAX_PCT),
                             f"the model's prediction of {name}, a channel the estimate did "
                             f"not use, 0.5-25 Hz", "%"))  # fmt: skip
        corr = float(v["correlation"])
        out.append(Check(f"held-out {name} correlation", corr,
                         f">= {HELD_OUT_CORRELATION_MIN:g}",
                         bool(corr >= HELD_OUT_CORRELATION_MIN),
                         f"the shape of the predicted {name}"))  # fmt: skip
        damage = float(v["damage_ratio"])
        lo, hi = HELD_OUT_DAMAGE_RANGE
        out.append(Check(f"held-out {name} damage ratio", damage, f"{lo:g}-{hi:g}",
                         bool(lo <= damage <= hi),
                         f"the pseudo-damage of the predicted {name} against the "
                         f"measured"))  # fmt: skip
    return out


def resonance_checks(figures: dict[str, dict[str, Any]]) -> tuple[list[Check], list[str]]:
    """The resonance check's figures as checks, and why it did not run where it did not.

    Parameters
    ----------
    figures : dict
        Where (a corner, or "" for the one road) -> :func:`resonance_check`'s figures, or
        ``{"not_run": reason}``.
    """
    checks, not_run = [], []
    for where, got in figures.items():
        at = f" at {where}" if where else ""
        if "beta" in got:
            checks.append(Check(
                f"model's resonance in the road{at} (beta)", float(got["beta"]),
                f"|beta| <= {RESONANCE_BETA_LIMIT:g} or |t| <= {RESONANCE_T_LIMIT:g}",
                bool(got["passed"]),
                f"a wrong model leaves its own frequency response in the road's spectrum "
                f"({got['band_hz'][0]:.3g}-{got['band_hz'][1]:.3g} Hz, t = {got['t']:.3g})",
            ))  # fmt: skip
        elif got.get("not_run"):
            not_run.append(f"model's resonance in the road{at}: {got['not_run']}")
    return checks, not_run


def evidence_of(
    details: dict[str, Any],
    validation: dict[str, dict[str, Any]] | None = None,
    resimulated_error_pct: float | None = None,
) -> Evidence:
    """The evidence of one reconstruction from its figures.

    Parameters
    ----------
    details : dict
        The reconstruction's ``details``: ``model_check`` (the resonance check's figures,
        or ``{"not_run": reason}``) where :func:`equiroad.reconstruct` made it.
    validation : dict, optional
        The held-out check's figures.
    resimulated_error_pct : float, optional
        The re-simulated error (% of the measured RMS): numerical consistency.

    Returns
    -------
    Evidence
    """
    checks = held_out_checks(validation)
    not_run = []
    resonance, skipped = resonance_checks({"": details.get("model_check") or {}})
    checks += resonance
    not_run += skipped
    if not validation:
        not_run.append("held-out channels: none measured besides the targets")
    if resimulated_error_pct is not None:
        checks.append(Check(
            "re-simulated error", float(resimulated_error_pct), "none (not evidence)", True,
            "numerical consistency only: an exact inverse reproduces the measurement "
            "through any model", "%", tests_model=False,
        ))  # fmt: skip
    return Evidence(tuple(checks), tuple(not_run))
