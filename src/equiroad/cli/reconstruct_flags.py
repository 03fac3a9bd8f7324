"""``equiroad reconstruct``'s own flags, each in its help group (the shared ones are in
:mod:`equiroad.cli.common`), and the ``--config`` job file's keys they answer to."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from equiroad.cli.common import (
    DISTANCE,
    METHOD,
    OUTPUTS,
    READING,
    key_help,
    option_help,
    output_help,
    shared_option_help,
)
from equiroad.methods.inverse.options import InverseOptions  # light: the flags' help from it
from equiroad.methods.kalman.options import KalmanOptions
from equiroad.methods.rpc.options import RpcOptions
from equiroad.methods.vrpc.options import VrpcOptions

__all__ = [
    "CONFIG_FLAGS",
    "INVERSE",
    "OTHERS",
    "TARGETS",
]

TARGETS = "Targets and held-out checks"
INVERSE = "The inverse's options (--method inverse)"
OTHERS = "Kalman's and RPC's options (--method kalman, rpc)"
#: The methods whose options share a flag (--highpass, --noise), for its help.
_METHOD_OPTIONS = (("vrpc", VrpcOptions), ("kalman", KalmanOptions), ("inverse", InverseOptions),
                   ("rpc", RpcOptions))  # fmt: skip

#: A ``--config`` file's ``[reconstruct]`` keys (batch's) -> the flag's parameter that
#: takes them; the method's other options have no flag and pass as they are.
CONFIG_FLAGS = {
    "columns": "column", "all": "all_channels", "units": "units", "resample_hz": "resample",
    "input_format": "file_format", "delimiter": "delimiter", "decimal": "decimal",
    "time_column": "time_column", "bad_samples": "bad_samples", "model": "model",
    "validate": "validate", "damage_slope": "damage_slope", "method": "method",
    "record": "record", "keep_mean": "keep_mean", "low_band_hz": "low_band", "kp": "kp",
    "ki": "ki", "kd": "kd", "dt": "dt", "loop": "loop", "highpass_hz": "highpass",
    "lowpass_hz": "lowpass", "lowpass_form": "lowpass_form", "noise": "noise", "form": "form",
    "targets": "target", "speed_channel": "speed_channel", "speed_m_s": "speed",
    "taper_s": "taper", "stream": "stream",
}  # fmt: skip

Output = Annotated[
    Path,
    typer.Option("-o", "--output", rich_help_panel=OUTPUTS,
                 help=output_help("Output file (.rsp/.drv: a rig drive file of the excitation).")),
]  # fmt: skip
Config = Annotated[
    Path | None,
    typer.Option("--config", rich_help_panel=METHOD,
                 help="A job file (TOML): its [reconstruct] table, as a batch config's (the "
                      "method's every option too); a flag given wins over its key."),
]  # fmt: skip
Column = Annotated[
    list[str] | None,
    typer.Option("--column", rich_help_panel=READING,
                 help="Acceleration channel (repeatable) [accel_unsprung], or a pattern (FL_*); "
                      "with --target, TARGET=COLUMN names a target's channel."),
]  # fmt: skip
AllChannels = Annotated[
    bool, typer.Option("--all", help="Reconstruct every channel.", rich_help_panel=READING)
]
Validate = Annotated[
    list[str] | None,
    typer.Option("--validate", rich_help_panel=TARGETS,
                 help="Held-out check: a measured response that is not a target (accel_sprung, "
                      "suspension_deflection, tyre_force, accel_unsprung), or NAME=COLUMN; "
                      "repeatable. By default every channel named as a response is checked; "
                      "'none' checks none."),
]  # fmt: skip
DamageSlope = Annotated[
    float,
    typer.Option("--damage-slope", rich_help_panel=TARGETS, help=key_help("damage_slope")),
]  # fmt: skip
Target = Annotated[
    list[str] | None,
    typer.Option("--target", rich_help_panel=TARGETS,
                 help="Measured response to reconstruct from (repeatable, together): "
                      "accel_unsprung, accel_sprung, suspension_deflection (m), tyre_force (N) "
                      "[accel_unsprung; another chooses kalman]."),
]  # fmt: skip
Highpass = Annotated[
    float | None,
    typer.Option("--highpass", rich_help_panel=METHOD,
                 help=shared_option_help("highpass_hz", _METHOD_OPTIONS,
                                         "A method's own low-frequency filter.",
                                         "The low band of every method is --low-band.")),
]  # fmt: skip
Lowpass = Annotated[
    float | None,
    typer.Option("--lowpass", rich_help_panel=INVERSE,
                 help=option_help(InverseOptions, "lowpass_hz", "inverse")),
]  # fmt: skip
LowpassForm = Annotated[
    str | None,
    typer.Option("--lowpass-form", rich_help_panel=INVERSE,
                 help=option_help(InverseOptions, "lowpass_form", "inverse")),
]  # fmt: skip
Form = Annotated[
    str | None,
    typer.Option("--form", rich_help_panel=INVERSE,
                 help=option_help(InverseOptions, "form", "inverse")),
]  # fmt: skip
Noise = Annotated[
    str | None,
    typer.Option("--noise", rich_help_panel=OTHERS,
                 help=shared_option_help("noise", _METHOD_OPTIONS[1:], tail="With several "
                                         "targets one for all, or TARGET=VALUE "
                                         "(comma-separated).")),
]  # fmt: skip
WheelbasePrior = Annotated[
    bool,
    typer.Option("--wheelbase-prior", rich_help_panel=OTHERS,
                 help="kalman on a whole car: the rear wheels roll over the front wheels' "
                      "tracks a wheelbase later, at --speed."),
]  # fmt: skip
Taper = Annotated[
    float | None,
    typer.Option("--taper", rich_help_panel=OUTPUTS,
                 help="Fade the written excitation in and out over this many seconds (half "
                      "cosine), for a rig drive file; the reported figures are of the estimate."),
]  # fmt: skip
Stream = Annotated[
    bool | None,
    typer.Option("--stream/--in-memory", rich_help_panel=METHOD, show_default=False,
                 help=key_help("stream")),
]  # fmt: skip
SpeedChannel = Annotated[
    str | None,
    typer.Option("--speed-channel", rich_help_panel=DISTANCE,
                 help="Vehicle speed channel of the recording (m/s, km/h or mph by its unit; a "
                      "CSV column in m/s unless named *_kmh or *_mph)."),
]  # fmt: skip
SpeedFile = Annotated[
    Path | None,
    typer.Option("--speed-file", rich_help_panel=DISTANCE,
                 help="A separate file of time and speed (a speed column)."),
]  # fmt: skip
ProfileOut = Annotated[
    Path | None,
    typer.Option("--profile-out", rich_help_panel=DISTANCE,
                 help="Also write the excitation over distance: .csv (distance, elevation), "
                      ".crg (OpenCRG) or .rdf (Adams 2-D road); needs a speed."),
]  # fmt: skip
Spacing = Annotated[
    float,
    typer.Option("--spacing", help="--profile-out: its spacing (m).", rich_help_panel=DISTANCE),
]
Deenvelope = Annotated[
    float | None,
    typer.Option("--deenvelope", rich_help_panel=DISTANCE,
                 help="--profile-out: invert a moving-average tyre envelope of this contact "
                      "length (m), within its invertible band."),
]  # fmt: skip
Wheelbase = Annotated[
    float | None,
    typer.Option("--wheelbase", rich_help_panel=DISTANCE,
                 help="--profile-out with FL, FR, RL, RR: check each rear track against its "
                      "front one this far ahead (m)."),
]  # fmt: skip
TrackWidth = Annotated[
    float,
    typer.Option("--track-width", rich_help_panel=DISTANCE,
                 help="--profile-out .crg: distance between the left and right tracks (m)."),
]  # fmt: skip
LowSpeed = Annotated[
    float,
    typer.Option("--low-speed", rich_help_panel=DISTANCE,
                 help="--profile-out: below this speed (m/s) a section gives no profile."),
]  # fmt: skip
