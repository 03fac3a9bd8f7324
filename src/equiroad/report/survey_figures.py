"""Figures of a surveyed drive: the road along the route, and the route coloured by IRI."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.report.style import envelope, figure_style, save_png

__all__ = ["route_figure", "survey_figure"]

#: ISO 8608 classes, a colour each (green A to dark red H).
_CLASS_COLOURS = dict(zip("ABCDEFGH", ("#1a9850", "#66bd63", "#a6d96a", "#fee08b", "#fdae61",
                                       "#f46d43", "#d73027", "#7f0000"), strict=True))  # fmt: skip
#: Up to this many segments the class strip carries each segment's letter.
_LABELLED_SEGMENTS = 40
#: Mean Earth radius (m) for the plain projection of the route.
_EARTH_RADIUS_M = 6_371_000.0


def survey_figure(result, method: str, path: str | Path) -> Path:
    """The profile over distance, the IRI per segment, the ISO class strip and the speed.

    Parameters
    ----------
    result : ChannelSurvey
        One wheel of :func:`equiroad.workflows.survey.survey`'s result.
    method : str
        The estimator, for the title.
    path : str or Path
        Output PNG file.
    """
    rows = result.segments
    starts = np.array([r["start_m"] for r in rows])
    widths = np.array([r["end_m"] - r["start_m"] for r in rows])
    with figure_style() as plt:
        fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 2, 0.6, 2]})  # fmt: skip
        profile = result.profile
        # the envelope of the profile as it is (a long one mapped, its pages given back
        # as it goes), scaled after: not a scaled copy of the whole profile
        along, elevation = envelope(profile.distance, profile.elevation)
        axes[0].plot(along, elevation * 1e3, lw=0.7)
        for stop in profile.standstills:
            axes[0].axvspan(stop.start_m, max(stop.end_m, stop.start_m + 1.0), color="0.8",
                            label="stop: no profile")  # fmt: skip
        axes[0].set_ylabel("elevation (mm)")
        axes[0].set_title(f"Enveloped profile ({result.channel}, {method}); "
                          f"IRI {result.total_iri:.3g} m/km")  # fmt: skip
        # one artist an axis, not one a segment: a drive of hours has thousands of
        # segments, and a bar each held their patches (and their memory) by the thousand
        edges = np.append(starts, starts[-1] + widths[-1]) if rows else np.zeros(1)
        iri = np.array([r["iri"] for r in rows])
        axes[1].stairs(iri, edges, fill=True, color="C0")
        axes[1].set_ylabel("IRI (m/km)")
        colours = [_CLASS_COLOURS.get(r["iso_class"] or "", "0.9") for r in rows]
        axes[2].broken_barh(list(zip(starts.tolist(), widths.tolist(), strict=True)), (0.0, 1.0),
                            facecolors=colours, edgecolor="white", linewidth=0.3)  # fmt: skip
        if len(rows) <= _LABELLED_SEGMENTS:  # a letter each, where they can be read
            for left, width, row in zip(starts, widths, rows, strict=True):
                if row["iso_class"]:
                    axes[2].text(left + width / 2, 0.5, row["iso_class"], ha="center",
                                 va="center", fontsize=8)  # fmt: skip
        axes[2].set_ylim(0.0, 1.0)
        axes[2].set_yticks([])
        axes[2].set_ylabel("ISO 8608")
        speed = np.array([np.nan if r["speed_m_s"] is None else r["speed_m_s"] * 3.6
                          for r in rows])  # fmt: skip
        axes[3].stairs(speed, edges, fill=True, color="C2")
        axes[3].set_ylabel("speed (km/h)")
        axes[3].set_xlabel("distance (m)")
        fig.tight_layout()
        return save_png(fig, path)


def route_figure(result, path: str | Path) -> Path:
    """The route as a plain projection (east and north in km from its start, no map
    tiles), each segment coloured by its IRI.

    Parameters
    ----------
    result : Survey
        A survey with GPS (``segments`` carry ``lat_start`` ...).
    path : str or Path
        Output PNG file.
    """
    rows = result.segments
    lat0 = np.radians(rows[0]["lat_start"])
    lon0 = rows[0]["lon_start"]

    def east_north(lat: float, lon: float) -> tuple[float, float]:
        return (np.radians(lon - lon0) * np.cos(lat0) * _EARTH_RADIUS_M / 1e3,
                np.radians(lat - rows[0]["lat_start"]) * _EARTH_RADIUS_M / 1e3)  # fmt: skip

    iri = np.array([r["iri"] for r in rows])
    with figure_style() as plt:
        from matplotlib import colormaps
        from matplotlib.colors import Normalize

        fig, ax = plt.subplots(figsize=(7, 6))
        norm = Normalize(vmin=float(iri.min()), vmax=float(max(iri.max(), iri.min() + 1e-6)))
        cmap = colormaps["RdYlGn_r"]
        for row in rows:
            x0, y0 = east_north(row["lat_start"], row["lon_start"])
            x1, y1 = east_north(row["lat_end"], row["lon_end"])
            ax.plot([x0, x1], [y0, y1], color=cmap(norm(row["iri"])), lw=4,
                    solid_capstyle="round")  # fmt: skip
        if result.route is not None:
            lat, lon = result.route
            xs, ys = east_north(lat, lon)
            ax.plot(xs, ys, color="k", lw=0.5, alpha=0.5)
        mappable = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(mappable, ax=ax, label="IRI (m/km)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("east (km)")
        ax.set_ylabel("north (km)")
        ax.set_title("Route coloured by IRI (plain projection from the start)")
        fig.tight_layout()
        return save_png(fig, path)
