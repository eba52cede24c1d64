"""The report's site map: the road in plan with its exposed stretches and features, and where the events
happen along each carriageway (by chainage), from the site file and the events table of a sweep.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..network.netxml import read_network_geometry
from .report import pyplot
from .style import class_style

#: colours of the exposure kinds along the road (the site file's kinds)
EXPOSURE_COLOURS = {"tunnel": "0.45", "bridge_deck": "tab:red", "viaduct": "tab:orange", "embankment": "tab:brown",
                    "cutting": "tab:green", "at_grade": "0.85"}
#: markers of the point features drawn on the plan
FEATURE_MARKERS = {"bridge_tower": ("tab:red", "^"), "barrier": ("tab:blue", "|"), "valley_gap": ("tab:orange", "x"),
                   "tunnel_entrance": ("k", ">"), "tunnel_exit": ("k", "<"), "cutting": ("tab:green", "s"),
                   "wind_section": ("tab:purple", "D")}
#: length of the bins of events along the road [m]
MAP_BIN_M = 200.0


def events_by_chainage(events: pd.DataFrame, bin_m: float = MAP_BIN_M) -> pd.DataFrame:
    """Event starts by carriageway, chainage bin and class.

    Parameters
    ----------
    events : DataFrame
        ``direction`` (carriageway), ``chainage_m``, ``vehicle_class``, ``event_type``.
    bin_m : float
        Bin length [m].

    Returns
    -------
    DataFrame
        ``direction``, ``chainage_bin_m`` (the bin's start) [m], ``vehicle_class``, ``event_type``, ``events``.
    """
    need = {"direction", "chainage_m", "vehicle_class", "event_type"}
    if events is None or not len(events) or not need <= set(events.columns):
        return pd.DataFrame(columns=["direction", "chainage_bin_m", "vehicle_class", "event_type", "events"])
    e = events.dropna(subset=["chainage_m"])
    e = e.assign(chainage_bin_m=np.floor(e["chainage_m"].to_numpy(float) / bin_m) * bin_m)
    return (e.groupby(["direction", "chainage_bin_m", "vehicle_class", "event_type"]).size().rename("events")
            .reset_index())


def _exposure_runs(site, cw, step_m: float = 20.0):
    """(start, end, kind) stretches of one carriageway by chainage."""
    c = np.arange(0.0, cw.length_m + step_m, step_m)
    c[-1] = min(c[-1], cw.length_m)
    kinds = np.asarray(site.exposure.kind_at(cw.chainage_to_station(c)))
    runs, start = [], 0
    for i in range(1, len(c)):
        if kinds[i] != kinds[start] or i == len(c) - 1:
            runs.append((float(c[start]), float(c[i]), str(kinds[start])))
            start = i
    return runs


def plot_site_map(site, events: pd.DataFrame | None = None, *, bin_m: float = MAP_BIN_M, title: str = "",
                  event_types=("protrusion", "conflict", "lift_off", "sideslip")):
    """The site in plan (exposed stretches coloured, features and anemometers marked, events as circles by
    number) and, per carriageway, the events per ``bin_m`` of chainage stacked by class over the exposure.

    Parameters
    ----------
    site : Site
        The site.
    events : DataFrame, optional
        Events with ``direction``, ``chainage_m``, ``vehicle_class``, ``event_type``.
    bin_m : float
        Bin length along the road [m].
    title : str
        The figure's title.
    event_types : sequence of str
        The event types counted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    cws = list(site.carriageways)
    net = read_network_geometry(site.net_file)
    xy = np.vstack([np.asarray(lane.shape_xy_m) for e in net.edges.values() if not e.internal for lane in e.lanes])
    span = np.ptp(xy, axis=0) + 1.0
    plan_h = float(np.clip(9.5 * span[1] / span[0], 1.6, 6.0))  # the plan to scale, within limits [in]
    fig = plt.figure(figsize=(12.0, plan_h + 1.2 + 2.1 * len(cws)))
    grid = fig.add_gridspec(1 + len(cws), 1, height_ratios=[plan_h + 0.6] + [1.6] * len(cws), hspace=0.5)
    ax = fig.add_subplot(grid[0])
    for edge in net.edges.values():
        if not edge.internal:
            for lane in edge.lanes:
                xy = np.asarray(lane.shape_xy_m)
                ax.plot(xy[:, 0], xy[:, 1], color="0.8", lw=0.5, zorder=1)
    seen = set()
    for cw in cws:
        for a, b, kind in _exposure_runs(site, cw):
            x, y = cw.xy_m(np.linspace(a, b, 20))
            ax.plot(x, y, color=EXPOSURE_COLOURS.get(kind, "0.6"), lw=4, solid_capstyle="butt", zorder=2,
                    label=kind.replace("_", " ") if kind not in seen else None)
            seen.add(kind)
    marked = set()
    for f in site.features:
        colour, marker = FEATURE_MARKERS.get(f.kind, ("k", "."))
        x, y = site.carriageway(f.carriageway).xy_m(np.array([0.5 * (f.start_chainage_m + f.end_chainage_m)]))
        ax.plot(x, y, marker=marker, color=colour, ls="none", ms=7, zorder=4,
                label=f"{f.kind.replace('_', ' ')} (feature)" if f.kind not in marked else None)
        marked.add(f.kind)
    for i, a in enumerate(sorted(site.anemometers, key=lambda a: a.x_m)):  # labels staggered: neighbours clear
        ax.plot(a.x_m, a.y_m, marker="*", color="k", ms=11, ls="none", zorder=5)
        ax.annotate(f"anemometer {a.name}", (a.x_m, a.y_m), xytext=(0, 14 + 16 * (i % 2)), textcoords="offset points",
                    fontsize=7,
                    ha="center", bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.6", lw=0.5),
                    arrowprops=dict(arrowstyle="-", color="0.5", lw=0.5), zorder=7)
    where = events_by_chainage(events, bin_m)
    where = where[where["event_type"].isin(event_types)]
    if len(where):
        tot = where.groupby(["direction", "chainage_bin_m"], as_index=False)["events"].sum()
        for cw_name, g in tot.groupby("direction"):
            try:
                cw = site.carriageway(cw_name)
            except Exception:  # an events table from another site: nothing to place  # noqa: BLE001
                continue
            x, y = cw.xy_m(g["chainage_bin_m"].to_numpy(float) + bin_m / 2)
            size = 15.0 + 185.0 * g["events"].to_numpy(float) / max(1.0, float(tot["events"].max()))
            ax.scatter(x, y, s=size, facecolors="none", edgecolors="k", lw=0.7, zorder=6)
        ax.scatter([], [], s=60, facecolors="none", edgecolors="k", label=f"events per {bin_m:g} m (area)")
    if span[1] / span[0] >= 0.08:
        ax.set_aspect("equal", adjustable="box")
    else:  # a nearly straight road: widen the plan across it (not to scale)
        mid = float(np.mean(xy[:, 1]))
        ax.set_ylim(mid - 0.06 * span[0], mid + 0.06 * span[0])
        ax.set_ylabel("y (north) [m], not to scale")
    ax.set_xlabel("x (east) [m]")
    if not ax.get_ylabel():
        ax.set_ylabel("y (north) [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    ax.set_title(title or f"{site.name}: exposed road, features and where events happen", fontsize=10)
    classes = sorted(where["vehicle_class"].unique()) if len(where) else []
    for k, cw in enumerate(cws):
        a2 = fig.add_subplot(grid[1 + k])
        for a, b, kind in _exposure_runs(site, cw):
            if kind != "at_grade":
                a2.axvspan(a, b, color=EXPOSURE_COLOURS.get(kind, "0.6"), alpha=0.15, lw=0)
        sub = where[where["direction"] == cw.name]
        bottom = np.zeros(int(np.ceil(cw.length_m / bin_m)) + 1)
        centres = np.arange(bottom.size) * bin_m
        for cls in classes:
            g = sub[sub["vehicle_class"] == cls].groupby("chainage_bin_m")["events"].sum()
            counts = np.zeros_like(bottom)
            idx = np.clip((g.index.to_numpy(float) / bin_m).astype(int), 0, bottom.size - 1)
            np.add.at(counts, idx, g.to_numpy(float))
            st = class_style(cls, classes)
            a2.bar(centres + bin_m / 2, counts, width=bin_m * 0.9, bottom=bottom, color=st["color"],
                   label=cls if k == 0 else None)
            bottom += counts
        a2.set_xlim(0, cw.length_m)
        a2.set_ylabel(f"{cw.name}: events\nper {bin_m:g} m", fontsize=8)
        a2.grid(True, axis="y", alpha=0.3)
        if k == len(cws) - 1:
            a2.set_xlabel("chainage along the carriageway [m] (shaded: exposure kinds as on the plan)")
        if k == 0 and classes:
            a2.legend(fontsize=7, ncol=min(5, len(classes)), loc="upper right")
    return fig
