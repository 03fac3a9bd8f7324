"""What ``equiroad reconstruct`` says and writes after its work: the channels' figures,
the warnings, the profiles over distance and the axles' agreement."""

from __future__ import annotations

import sys
from typing import Any

import typer

from equiroad.cli.common import warn

__all__ = [
    "axles_of",
    "echo_axles",
    "echo_summary",
    "echo_written",
    "profiles_of",
    "report_failures",
    "rpc_failed",
    "write_profiles_of",
]


def echo_written(summary: dict) -> None:
    """The files written, a line each, as every command says them."""
    typer.echo(f"wrote {summary['output']}")
    if "profile" in summary:
        typer.echo(f"wrote {summary['profile']['output']} (the road over distance)")


def echo_axles(summary: dict) -> None:
    """Each rear track's agreement with its front one, a line per side."""
    for side, check in (summary.get("profile", {}).get("axles") or {}).items():
        typer.echo(f"{side} track: {check['rear']} against {check['front']} "
                   f"{check['wheelbase_m']:g} m ahead: correlation {check['correlation']:.4f},"
                   f" RMS difference {check['relative_difference']:.3g} of the front's; "
                   f"best shift {check['best_shift_m']:.3g} m")  # fmt: skip


def echo_summary(summary: dict, damage_slope: float) -> None:
    """The quarter cars' channels, a few lines each: the evidence's headline, the
    figures, the model, the trusted band and the held-out checks."""
    from equiroad.methods.verdict import headline

    for entry in summary["channels"]:
        typer.echo(f"{entry['channel']}: {headline(entry['evidence'])}")
    for entry in summary["channels"]:
        resim = entry["resimulated_accel_error_pct"]
        what = entry.get("target", "accel_unsprung").replace("accel_unsprung", "acceleration")
        quality = (
            ""
            if resim is None
            else (f"numerical consistency: re-simulated {what} error {resim:.3g} % of ")
        )
        typer.echo(
            f"{entry['channel']}: {quality}measured RMS "
            f"{entry['rms_accel_measured_m_s2']:.4g} m/s²"
            f"{_in_loop(entry)}, excitation RMS {entry['rms_excitation_m'] * 1e3:.4g} mm, "
            f"peak to peak {entry['excitation_ptp_m'] * 1e3:.4g} mm"
            f"{', DRIFT' if entry['drift'] else ''}"
        )
    echo_axles(summary)
    for entry in summary["channels"]:
        used = entry.get("model") or {}
        where = used.get("table", "default")
        table = "the shared one" if where == "default" else f"[quarter_car.{where}]"
        if where.startswith("Table 1"):
            table = where
        typer.echo(f"  model: {used.get('type', '?')}, {table}")
        band = entry.get("trusted_band_hz", False)
        if band is not False:
            trusted = "nowhere: the noise" if band is None else f"{band[0]:.3g}-{band[1]:.3g} Hz"
            typer.echo(f"  trusted band (measured SNR >= 1): {trusted}")
        for name, v in (entry.get("validation") or {}).items():
            band = v["in_band_error_pct"]
            typer.echo(
                f"  held out {name}: RMS error {v['rms_error']:.4g}, correlation "
                f"{v['correlation']:.4f}, in band {'-' if band is None else f'{band:.3g} %'}, "
                f"damage ratio {v['damage_ratio']:.3g} (slope {damage_slope:g})"
            )


def _in_loop(entry: dict[str, Any]) -> str:
    if entry["method"] != "vrpc":
        return ""
    return f" (in-loop error {entry['rms_accel_error_m_s2']:.4g} m/s²)"


def rpc_failed(rec: Any) -> bool:
    """Whether ``rec`` is an RPC run that did not converge (exit 1)."""
    return rec.method == "rpc" and not rec.details.get("converged", True)


def report_failures(result: Any, allowed: bool) -> bool:
    """Warn on stderr about implausible channels and RPC that did not converge.

    Returns whether any channel is implausible (the caller refuses to write it).
    """
    implausible = False
    for channel in result.channels:
        rec = channel.reconstruction
        if rpc_failed(rec):
            warn(f"{channel.name}: rpc {rec.details['message']}")
            for row in rec.details["history"]:
                sys.stderr.write(
                    f"  iteration {row['iteration']:3d}: RMS error {row['rms_error_pct']:.4g} %, "
                    f"correlation {row['correlation']:.4f}\n"
                )
        problems = channel.implausibilities()
        if problems:
            implausible = True
            action = (
                "written anyway (--allow-implausible)"
                if allowed
                else ("not written (exit 1); --allow-implausible writes it")
            )
            warn(
                f"{channel.name}: no road has this excitation: {'; '.join(problems)}; {action}. "
                f"An offset or drift in the measurement, or a record that does not start "
                f"mid-drive (--record), are the usual causes"
            )
    return implausible


def profiles_of(
    result, speed, speed_file, speed_history, spacing, low_speed, speed_channel, deenvelope
) -> dict:
    """--profile-out: every channel's excitation over distance, on one grid."""
    from equiroad.methods.profile import to_profile

    if speed_history is not None:
        t, v = speed_history
        track: Any = (t - result.time[0], v)
        name = f"--speed-file {speed_file}"
    elif speed is not None:
        track, name = speed, "--speed"
    else:
        track, name = result.speed, f"{result.source}: channel {speed_channel!r}"
    return {c.name: to_profile(c.reconstruction, track, spacing, low_speed, name, deenvelope)
            for c in result.channels}  # fmt: skip


def write_profiles_of(profiles: dict, path, low_speed, force, inputs, track_width) -> dict:
    """Write --profile-out; its summary for --json (standstills also as warnings)."""
    from equiroad.workflows.profiles import write_profiles

    written = write_profiles(
        path, profiles, overwrite=force, inputs=inputs, track_width_m=track_width
    )
    first = next(iter(profiles.values()))
    for note in first.notes:
        warn(f"--profile-out: {note}")
    for stop in first.standstills:
        warn(f"--profile-out: below {low_speed:g} m/s from {stop.start_s:.4g} to "
             f"{stop.end_s:.4g} s ({stop.start_m:.6g}-{stop.end_m:.6g} m): no profile there, "
             f"{stop.treatment()}")  # fmt: skip
    for name, profile in profiles.items():
        for problem in profile.problems:
            warn(f"--profile-out: {name}: the profile is no road's: {problem}")
    return {"output": str(written)} | first.summary()


def axles_of(profiles: dict, wheelbase: float) -> dict:
    """Each rear track against its front one (:func:`equiroad.road.tracks.axle_agreement`)."""
    from equiroad.errors import InputError
    from equiroad.road.tracks import axle_agreement

    upper = {name.upper(): name for name in profiles}
    pairs = {"left": ("FL", "RL"), "right": ("FR", "RR")}
    found = {side: (upper[f], upper[r]) for side, (f, r) in pairs.items()
             if f in upper and r in upper}  # fmt: skip
    if not found:
        raise InputError(f"--wheelbase: needs channels FL and RL or FR and RR; the channels "
                         f"are {', '.join(profiles)}")  # fmt: skip
    out = {}
    for side, (front, rear) in found.items():
        check = axle_agreement(profiles[front], profiles[rear], wheelbase)
        out[side] = {"front": front, "rear": rear} | check
    return out
