"""Plots of ``crosswind validate-paper``, drawn like the seed paper's figures (Maruyama & Yamazaki 2006).

Each function takes the tidy tables that ``paper.py`` writes as CSV (so a plot can be redrawn from its
CSV alone) and writes one PNG: black-and-white line plots with one marker per vehicle speed (as the
paper's), axis labels with units, a legend, the paper's reported values where it gives them, and a caption
line naming the conditions and the parameter set.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

MARKERS = ("o", "s", "^", "D", "v", "x")
GREYS = ("black", "0.35", "0.55", "0.7")
DPI = 120


def _style(ax):
    ax.grid(True, color="0.88", linewidth=0.6)
    ax.tick_params(direction="in", top=True, right=True)


def _save(fig, path: Path, caption: str) -> Path:
    fig.text(0.01, 0.01, caption, fontsize=7.5, ha="left", va="bottom", wrap=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return Path(path)


def _speed_lines(ax, df: pd.DataFrame, x: str, y: str, label_fmt: str = "{:.0f} km/h"):
    for k, (speed, grp) in enumerate(df.groupby("speed_kmh", sort=True)):
        grp = grp.sort_values(x)
        ax.plot(grp[x], grp[y], color=GREYS[k % len(GREYS)], marker=MARKERS[k % len(MARKERS)],
                markersize=4, markerfacecolor="white", linewidth=1.2, label=label_fmt.format(speed))


def plot_fig4(max_yaw: pd.DataFrame, displacement: pd.DataFrame, path, caption: str) -> Path:
    """Fig. 4: (a) largest yaw rate vs wind speed per vehicle speed (no driver, 1 s of wind); (b) lateral
    displacement vs time at 25 m/s.

    Parameters
    ----------
    max_yaw : pandas.DataFrame
        speed_kmh [km/h], wind_mps [m/s], max_yaw_rate_degps [deg/s].
    displacement : pandas.DataFrame
        speed_kmh [km/h], t_s [s], lateral_offset_m [m].
    path : str or Path
        The PNG file to write.
    caption : str
        The caption line under the figure (conditions and parameter set).

    Returns
    -------
    Path
        The file written.
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.4))
    fig.subplots_adjust(bottom=0.2, wspace=0.28)
    _speed_lines(a, max_yaw, "wind_mps", "max_yaw_rate_degps")
    a.set_xlabel("wind speed [m/s]")
    a.set_ylabel("maximum yaw rate [deg/s]")
    a.set_title("(a) maximum yaw angular velocity (no driver)", fontsize=10)
    a.legend(title="vehicle speed", fontsize=8)
    for k, (speed, grp) in enumerate(displacement.groupby("speed_kmh", sort=True)):
        b.plot(grp["t_s"], grp["lateral_offset_m"], color=GREYS[k % len(GREYS)], linewidth=1.2,
               linestyle=("-", "--", "-.", ":")[k % 4], label=f"{speed:.0f} km/h")
    b.set_xlabel("time [s]")
    b.set_ylabel("lateral displacement [m] (+ left)")
    b.set_title("(b) lateral displacement, wind 25 m/s (no driver)", fontsize=10)
    b.legend(title="vehicle speed", fontsize=8)
    for ax in (a, b):
        _style(ax)
    return _save(fig, path, caption)


def plot_fig7(peaks: pd.DataFrame, series: pd.DataFrame | None, reported: dict, path, caption: str) -> Path:
    """Fig. 7: (a) yaw-rate time histories after the wind first acts (or, without them, the first-peak time
    against the driver's sampling phase); (b) first-peak time per driver phase and condition against the
    paper's reported times.

    Parameters
    ----------
    peaks : pandas.DataFrame
        condition, phase [-], first_peak_s [s].
    series : pandas.DataFrame or None
        Time histories: t_s [s], condition, phase, yaw_rate_degps [deg/s]; None to draw (a) from ``peaks``.
    reported : dict
        The paper's first-peak time [s] by condition.
    path : str or Path
        The PNG file to write.
    caption : str
        The caption line under the figure (conditions and parameter set).

    Returns
    -------
    Path
        The file written.
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.4))
    fig.subplots_adjust(bottom=0.2, wspace=0.28)
    conditions = list(dict.fromkeys(peaks["condition"]))
    if series is not None and len(series):
        for k, cond in enumerate(conditions):
            grp = series[series["condition"] == cond]
            for j, (ph, g) in enumerate(grp.groupby("phase")):
                a.plot(g["t_s"], g["yaw_rate_degps"], color=GREYS[k], linewidth=0.9,
                       linestyle=("-", "--")[k % 2], label=cond if j == 0 else None)
        a.set_xlabel("time after the wind first acts on the body [s]")
        a.set_ylabel("yaw rate [deg/s] (+ nose left)")
        a.set_title("(a) yaw angular velocity, 90 km/h, 22.5 m/s", fontsize=10)
        a.legend(fontsize=8)
    else:   # no time histories: the first-peak time against the driver's sampling phase instead
        for k, cond in enumerate(conditions):
            grp = peaks[peaks["condition"] == cond].sort_values("phase")
            a.plot(grp["phase"], grp["first_peak_s"], color=GREYS[k], marker=MARKERS[k], markerfacecolor="white",
                   linewidth=1.0, label=cond)
        a.set_xlabel("driver phase: first sample at phase x T after the run starts [-]")
        a.set_ylabel("time of the first yaw-rate peak [s]")
        a.set_title("(a) first peak against the driver's sampling phase", fontsize=10)
        a.legend(fontsize=8)
    for k, cond in enumerate(conditions):
        grp = peaks[peaks["condition"] == cond]
        xpos = np.full(len(grp), k) + np.linspace(-0.15, 0.15, len(grp))
        b.plot(xpos, grp["first_peak_s"], linestyle="none", marker=MARKERS[k], color="black",
               markerfacecolor="white", label=f"simulated ({cond}), per driver phase")
        b.plot([k - 0.3, k + 0.3], [grp["first_peak_s"].mean()] * 2, color="black", linewidth=1.5)
        if cond in reported:
            b.plot([k - 0.3, k + 0.3], [reported[cond]] * 2, color="0.5", linewidth=2.5, linestyle="--",
                   label=f"paper, {cond}: ~{reported[cond]:.2f} s")
    b.set_xticks(range(len(conditions)))
    b.set_xticklabels([{"pulse": "simulator\n(0.6 s pulse)", "section": "15 m section\n(Table 1, quasi-steady)",
                        "real_car": "real car\n(15 m section,\nreal-car model)"}.get(c, c) for c in conditions])
    b.set_xlim(-0.6, len(conditions) - 0.4)
    b.set_ylabel("time of the first yaw-rate peak [s]")
    b.set_title("(b) first peak: simulated vs reported", fontsize=10)
    b.legend(fontsize=7.5)
    for ax in (a, b):
        _style(ax)
    return _save(fig, path, caption)


def plot_fig12(responses: pd.DataFrame, protrusion: pd.DataFrame, reported: dict, path,
               caption: str) -> Path:
    """Fig. 12: (a) largest yaw angle and (b) largest course deviation vs wind speed per vehicle speed
    (with driver, 2 s of wind), the 1.0 m protrusion level and the thresholds (simulated, paper).

    Parameters
    ----------
    responses : pandas.DataFrame
        speed_kmh [km/h], wind_mps [m/s], max_yaw_angle_deg [deg], max_deviation_m [m] (optional
        max_deviation_min_m, max_deviation_max_m: the phase range).
    protrusion : pandas.DataFrame
        speed_kmh [km/h], protrusion_wind_mps [m/s] (phase mean).
    reported : dict
        The paper's protrusion wind [m/s] by speed [km/h].
    path : str or Path
        The PNG file to write.
    caption : str
        The caption line under the figure (conditions and parameter set).

    Returns
    -------
    Path
        The file written.
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.4))
    fig.subplots_adjust(bottom=0.2, wspace=0.28)
    _speed_lines(a, responses, "wind_mps", "max_yaw_angle_deg")
    a.set_xlabel("wind speed [m/s]")
    a.set_ylabel("maximum yaw angle [deg]")
    a.set_title("(a) maximum yaw angle (with driver)", fontsize=10)
    a.legend(title="vehicle speed", fontsize=8)
    _speed_lines(b, responses, "wind_mps", "max_deviation_m")
    if "max_deviation_min_m" in responses:
        for k, (speed, grp) in enumerate(responses.groupby("speed_kmh", sort=True)):
            grp = grp.sort_values("wind_mps")
            b.fill_between(grp["wind_mps"], grp["max_deviation_min_m"], grp["max_deviation_max_m"],
                           color=GREYS[k % len(GREYS)], alpha=0.12, linewidth=0)
    b.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    b.text(0.98, 0.02, "dotted: 1.0 m = protrusion\n(lane 3.6 m, car 1.7 m wide)", fontsize=7.5,
           ha="right", va="bottom", transform=b.transAxes)
    for k, row in enumerate(protrusion.sort_values("speed_kmh").itertuples()):
        b.plot(row.protrusion_wind_mps, 1.0, marker="|", markersize=14, color=GREYS[k % len(GREYS)])
        rep = reported.get(int(row.speed_kmh))
        if rep is not None:
            b.plot(rep, 1.0, marker="*", markersize=11, color="0.45", linestyle="none",
                   label="paper: ~22 m/s (80), ~12 m/s (120)" if k == 0 else None)
    b.set_xlabel("wind speed [m/s]")
    b.set_ylabel("maximum course deviation [m]")
    b.set_title("(b) maximum course deviation (with driver)", fontsize=10)
    b.legend(title="vehicle speed", fontsize=8)
    for ax in (a, b):
        _style(ax)
    return _save(fig, path, caption)


def plot_fig14(series: pd.DataFrame, path, caption: str) -> Path:
    """Fig. 14: (a) the crosswind along the road for each change distance D; (b) the lateral displacement
    of the vehicle (100 km/h, with driver, phase averaged) against the same position axis.

    Parameters
    ----------
    series : pandas.DataFrame
        ramp_m [m], x_m [m], wind_mps [m/s], lateral_offset_m [m].
    path : str or Path
        The PNG file to write.
    caption : str
        The caption line under the figure (conditions and parameter set).

    Returns
    -------
    Path
        The file written.
    """
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    fig.subplots_adjust(bottom=0.12, hspace=0.12)
    for k, (d, grp) in enumerate(series.groupby("ramp_m", sort=True)):
        style = dict(color=GREYS[k % len(GREYS)], linestyle=("-", "--", "-.", ":")[k % 4], linewidth=1.2)
        a.plot(grp["x_m"], grp["wind_mps"], label=f"Case {k + 1}: D = {d:.0f} m", **style)
        b.plot(grp["x_m"], grp["lateral_offset_m"], label=f"Case {k + 1}: D = {d:.0f} m", **style)
    a.set_ylabel("crosswind speed [m/s]")
    a.set_title("(a) crosswind applied to the vehicle (Eq. 12, w0 = 25 m/s, hold 300 m)", fontsize=10)
    b.set_xlabel("position of the front bumper along the road [m]")
    b.set_ylabel("lateral displacement [m] (+ left)")
    b.set_title("(b) lateral displacement, 100 km/h, with driver (phase mean)", fontsize=10)
    for ax in (a, b):
        ax.legend(fontsize=8)
        _style(ax)
    return _save(fig, path, caption)


def plot_comparison(table: pd.DataFrame, path, caption: str) -> Path:
    """The paper's reported characteristics against the simulated ones, each on its own scale; the error
    bar on the paper's value is the tolerance within which we call it a match.

    Parameters
    ----------
    table : pandas.DataFrame
        quantity, unit, reported, simulated, tolerance (rows with a numeric reported value are drawn).
    path : str or Path
        The PNG file to write.
    caption : str
        The caption line under the figure (conditions and parameter set).

    Returns
    -------
    Path
        The file written.
    """
    rows = table[pd.to_numeric(table["reported"], errors="coerce").notna()].reset_index(drop=True)
    n = len(rows)
    fig, axes = plt.subplots(1, max(n, 1), figsize=(2.3 * max(n, 1) + 0.6, 4.2))
    axes = np.atleast_1d(axes)
    fig.subplots_adjust(bottom=0.3, wspace=0.9, left=0.06, right=0.98)
    for ax, row in zip(axes, rows.itertuples()):
        rep, sim, tol = float(row.reported), float(row.simulated), float(row.tolerance)
        ax.bar([0, 1], [rep, sim], color=["0.75", "0.3"], width=0.6)
        if np.isfinite(tol):
            ax.errorbar([0], [rep], yerr=[tol], color="black", capsize=4, linewidth=1)
        ax.set_xticks([0, 1])
        ax.set_xticklabels(["paper", "model"], fontsize=8)
        ax.set_title(row.quantity, fontsize=8)
        ax.set_ylabel(row.unit, fontsize=8)
        top = max(rep + (tol if np.isfinite(tol) else 0.0), sim, 1e-9)
        bottom = min(0.0, sim)
        ax.set_ylim(bottom - 0.1 * (top - bottom) * (bottom < 0), top + 0.35 * (top - bottom))
        ax.axhline(0.0, color="black", linewidth=0.6)
        verdict = "within" if abs(sim - rep) <= tol else "outside"
        ax.text(0.5, top + 0.08 * (top - bottom), f"gap {sim - rep:+.3g} ({(sim - rep) / rep:+.0%})\n"
                f"{verdict} +-{tol:g}", ha="center", fontsize=7.5)
        ax.tick_params(labelsize=7.5)
    return _save(fig, path, caption)
