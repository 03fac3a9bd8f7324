"""The command line's side of errors: library parameters shown as flags, one line each.

Library errors name the Python parameter at fault (:class:`~equiroad.errors.InputError`
``parameter``); :data:`FLAGS` is the one table that says which flag sets each of them.
"""

from __future__ import annotations

from equiroad.errors import EquiroadError, InputError

__all__ = ["FLAGS", "one_line", "user_message"]

#: Python parameter -> the flag that sets it (the same in every command that has it).
FLAGS: dict[str, str] = {
    "add_noise_pct": "--add-noise",
    "contact_length_m": "--envelope",
    "duration_s": "--duration",
    "form": "--form",
    "format": "--format",
    "fs": "--fs",
    "gd_n0": "--gd",
    "highpass_hz": "--highpass",
    "iso_class": "--iso-class",
    "length_m": "--length",
    "loop": "--loop",
    "low_band_hz": "--low-band",
    "lowpass_form": "--lowpass-form",
    "lowpass_hz": "--lowpass",
    "method": "--method",
    "model": "--model",
    "noise": "--noise",
    "record": "--record",
    "taper_s": "--taper",
    "resample_hz": "--resample",
    "scheduler": "--scheduler",
    "segment_m": "--segment",
    "spacing_m": "--spacing",
    "speed_m_s": "--speed",
    "units": "--units",
    "kp": "--kp",
    "ki": "--ki",
    "kd": "--kd",
    "dt": "--dt",
}


def one_line(message: str) -> str:
    """``message`` with its line breaks and runs of spaces folded to single spaces.

    Parameters
    ----------
    message : str
        The text.
    """
    return " ".join(message.split())


#: Python switches -> the flag that sets them; the message names them as ``name=True``,
#: and says the flag in their place instead of a prefix.
SWITCHES: dict[str, str] = {"overwrite": "--force"}


def user_message(exc: EquiroadError) -> str:
    """The one-line message for the command line: a parameter shown as its flag.

    Parameters
    ----------
    exc : EquiroadError
        The error.
    """
    if isinstance(exc, InputError) and exc.parameter in SWITCHES:
        switch = f"{exc.parameter}=True"
        return one_line(exc.detail.replace(switch, f"{SWITCHES[exc.parameter]}"))
    if isinstance(exc, InputError) and exc.parameter in FLAGS:
        return one_line(f"{FLAGS[exc.parameter]}: {exc.detail}")
    return one_line(str(exc))
