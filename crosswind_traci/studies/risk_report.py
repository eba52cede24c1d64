"""The risk-curve study's outputs: tidy CSV tables, PNG plots (one panel per wind direction, one style per
class) and the report section, with the reading at which each class reaches the tolerable level, bracketed
or said to be not bracketed.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .rates import PER_MILLION, rate_with_interval
from .report import Report, pyplot
from .risk import tolerable_readings, worst_over
from .risk_study import TOLERABLE_PER_MVKM
from .style import class_style

#: the event types whose curves and readings the report shows
REPORTED_EVENTS = ("protrusion", "conflict", "lift_off", "sideslip")


def open_road(curves: pd.DataFrame) -> pd.DataFrame:
    """The open road's rows of risk curves (no speed limit in force).

    Parameters
    ----------
    curves : DataFrame
        :func:`.risk_study.risk_curves_from_sweep`.

    Returns
    -------
    DataFrame
    """
    return curves[curves["speed_limit_kmh"].isna()] if "speed_limit_kmh" in curves.columns else curves


def plot_risk_curves(curves: pd.DataFrame, event_type: str, *, ratio: float = float("nan"),
                     tolerable_per_mvkm: float | None = None):
    """Rate per million vehicle-km against the reading, one panel per wind direction, one line per class
    with 95 % Garwood bars; bins with no event show their upper bound as a hollow downward triangle.

    Parameters
    ----------
    curves : DataFrame
        :func:`.risk_study.risk_curves_from_sweep` (the open road's rows are plotted).
    event_type : str
        The event type.
    ratio : float
        Reading / U10, for a U10 axis on top (NaN: none).
    tolerable_per_mvkm : float, optional
        A tolerable level drawn as a dashed line.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    sub = open_road(curves)
    sub = sub[sub["event_type"] == event_type]
    directions = sorted(sub["wind_direction_deg"].dropna().unique()) if "wind_direction_deg" in sub else [None]
    directions = directions or [None]
    ncols = min(2, len(directions))
    nrows = int(np.ceil(len(directions) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.2 * ncols, 3.9 * nrows), squeeze=False, sharex=True,
                             sharey=True)
    classes = sorted(sub["vehicle_class"].unique())
    for ax in axes.ravel()[len(directions):]:
        ax.set_visible(False)
    for ax, d in zip(axes.ravel(), directions):
        panel = sub if d is None else sub[sub["wind_direction_deg"] == d]
        for i, cls in enumerate(classes):
            g = panel[panel["vehicle_class"] == cls].groupby("reading_mps", as_index=False)[["count", "vehicle_km"]].sum()
            g = g[g["vehicle_km"] > 0]
            if g.empty:
                continue
            st = class_style(cls, classes)
            r, lo, hi = rate_with_interval(g["count"], g["vehicle_km"], scale=PER_MILLION)
            x = g["reading_mps"].to_numpy() + (i - (len(classes) - 1) / 2) * 0.12
            pos = g["count"].to_numpy() > 0
            ax.errorbar(x[pos], r[pos], yerr=[r[pos] - lo[pos], hi[pos] - r[pos]], color=st["color"],
                        marker=st["marker"], ls=st["linestyle"], ms=4, capsize=2, lw=1)
            ax.plot(x[~pos], hi[~pos], "v", color=st["color"], mfc="none", ms=6)
        if tolerable_per_mvkm:
            ax.axhline(tolerable_per_mvkm, color="k", ls="--", lw=0.9)
        ax.set_yscale("log")
        ax.set_title("all directions" if d is None else f"wind from {d:g} deg", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if np.isfinite(ratio) and ratio > 0:
            sec = ax.secondary_xaxis("top", functions=(lambda v: v / ratio, lambda v: v * ratio))
            sec.set_xlabel("U10 [m/s]", fontsize=8)
    for row in axes:
        row[0].set_ylabel(f"{event_type.replace('_', ' ')} per million veh-km")
    for ax in axes[-1]:
        ax.set_xlabel("anemometer reading, 10-min mean [m/s]")
    handles = [plt.Line2D([], [], **{**class_style(c, classes), "ms": 5}) for c in classes]
    labels = list(classes)
    handles += [plt.Line2D([], [], color="0.3", marker="v", mfc="none", ls="none")]
    labels += ["upper bound of a bin with no event"]
    if tolerable_per_mvkm:
        handles.append(plt.Line2D([], [], color="k", ls="--", lw=0.9))
        labels.append(f"tolerable level ({tolerable_per_mvkm:g} per million veh-km)")
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"{event_type.replace('_', ' ')}: rate with 95 % Garwood interval", fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    return fig


def feature_summary(by_feature: pd.DataFrame, event_types=("protrusion", "conflict")) -> pd.DataFrame:
    """Per feature kind and event type (open road, all readings, directions and classes pooled): count,
    vehicle-km and the rate per million vehicle-km with its Garwood interval.

    Parameters
    ----------
    by_feature : DataFrame
        :func:`.risk_study.risk_curves_from_sweep` with ``by_feature=True``.
    event_types : sequence of str
        The event types shown.

    Returns
    -------
    DataFrame
    """
    sub = open_road(by_feature)
    sub = sub[sub["event_type"].isin(event_types)]
    g = sub.groupby(["feature_kind", "event_type"], as_index=False)[["count", "vehicle_km"]].sum()
    r, lo, hi = rate_with_interval(g["count"], g["vehicle_km"], scale=PER_MILLION)
    return g.assign(rate_per_mvkm=r, rate_per_mvkm_lo=lo, rate_per_mvkm_hi=hi)


def readings_tables(curves: pd.DataFrame, tolerable_per_mvkm: float, event_types=REPORTED_EVENTS):
    """The tolerable readings per class, event type and direction, and their worst over the directions.

    Parameters
    ----------
    curves : DataFrame
        :func:`.risk_study.risk_curves_from_sweep`.
    tolerable_per_mvkm : float
        The tolerable rate [per million vehicle-km].
    event_types : sequence of str
        The event types.

    Returns
    -------
    (DataFrame, DataFrame)
        :func:`.risk.tolerable_readings` by direction and :func:`.risk.worst_over` of it.
    """
    c = open_road(curves)
    by = ("wind_direction_deg",) if "wind_direction_deg" in c.columns else ()
    tol = pd.concat([tolerable_readings(c, tolerable_per_mvkm, event_type=e, by=by) for e in event_types
                     if e in set(c["event_type"])], ignore_index=True)
    if not by:
        tol["wind_direction_deg"] = np.nan
    return tol, worst_over(tol)


def risk_report(curves: pd.DataFrame, out_dir, report: Report, *, tolerable_per_mvkm: float = TOLERABLE_PER_MVKM,
                ratio: float = float("nan"), mode: str = "fast", description: str = "",
                by_feature: pd.DataFrame | None = None) -> dict:
    """Write risk-curve CSVs and PNGs into ``out_dir`` and add a section to ``report``.

    Parameters
    ----------
    curves : DataFrame
        :func:`.risk_study.risk_curves_from_sweep`.
    out_dir : str or Path
        The output folder.
    report : Report
        The report the section is added to.
    tolerable_per_mvkm : float
        The tolerable level [per million vehicle-km] (an illustrative assumption).
    ratio : float
        Reading / U10 for the plots' U10 axis (:func:`.risk_study.reading_per_u10`).
    mode : str
        The runs' coupling mode (a caveat for the interactive mode).
    description : str
        The section's first paragraph (default: a standard one).
    by_feature : DataFrame, optional
        :func:`.risk_study.risk_curves_from_sweep` with ``by_feature=True``: adds a table by feature kind.

    Returns
    -------
    dict
        ``curves``, ``tolerable`` and ``worst`` (CSV paths), ``tolerable_table`` and ``worst_table`` (the
        tables) and event type -> PNG path.
    """
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    curves.to_csv(out_dir / "risk_curves.csv", index=False)
    tol, worst = readings_tables(curves, tolerable_per_mvkm)
    tol.to_csv(out_dir / "tolerable_readings.csv", index=False)
    worst.to_csv(out_dir / "tolerable_readings_worst_direction.csv", index=False)
    oc = open_road(curves)
    report.heading("Risk curves")
    report.paragraph(description or "Rates of wind-induced events per million vehicle-km by vehicle class, wind "
                     "direction and anemometer reading, from a sweep of coupled SUMO runs over the reference wind U10.")
    figs = {}
    for event in REPORTED_EVENTS:
        if event not in set(oc["event_type"]):
            continue
        fig = plot_risk_curves(oc, event, ratio=ratio, tolerable_per_mvkm=tolerable_per_mvkm)
        path = out_dir / f"risk_{event}.png"
        report.figure(fig, path=path,
                      caption=f"{event.replace('_', ' ')}: where a class's line crosses the dashed tolerable level is "
                           "the reading it reaches it at; a line that starts above the level has no answer inside "
                           "the simulated readings; hollow triangles are the upper bounds of bins with no event "
                           "(the runs cannot show a rate below them).")
        figs[event] = path
        pyplot().close(fig)
    report.paragraph(f"Reading at which each class's rate reaches the tolerable level of {tolerable_per_mvkm:g} per "
                     "million vehicle-km (an illustrative assumption, not a regulatory value), for each simulated "
                     "wind direction: the central estimate and its 95 % interval (from where the interval's upper "
                     "bound reaches the level to where its lower bound does). In red: not bracketed - the rate is "
                     "already at or above the level at the lowest simulated reading, so the answer lies below it.")
    shown = tol[["vehicle_class", "event_type", "wind_direction_deg", "answer", "reading_cautious_mps",
                 "reading_optimistic_mps", "min_reading_simulated_mps", "max_reading_simulated_mps",
                 "exposure_vehicle_km"]]
    report.table(shown, "Readings by class, event type and direction: look for red cells (no answer inside the "
                        "simulated readings) and for the lowest reading of each class",
                 labels={"answer": "reading at the tolerable level [m/s]",
                         "reading_cautious_mps": "95 % low end [m/s]", "reading_optimistic_mps": "95 % high end [m/s]",
                         "min_reading_simulated_mps": "lowest simulated [m/s]",
                         "max_reading_simulated_mps": "highest simulated [m/s]"}, max_rows=80)
    summary = (oc.groupby(["vehicle_class", "event_type"], as_index=False)
               .agg(events=("count", "sum"), vehicle_km=("vehicle_km", "sum")))
    summary = summary[summary["event_type"].isin(["protrusion", "conflict", "conflict_contact", "lift_off",
                                                  "sideslip"])]
    wide = summary.pivot_table(index="vehicle_class", columns="event_type", values="events", aggfunc="sum")
    wide.columns = [f"{c} events" for c in wide.columns]
    wide = wide.join(summary.groupby("vehicle_class")["vehicle_km"].first()).reset_index()
    report.table(wide, "Events counted and exposure by class (open road, all simulated readings and directions): "
                       "the counts behind the curves", labels={"vehicle_km": "exposure [veh-km]"})
    if by_feature is not None and len(by_feature):
        by_feature.to_csv(out_dir / "risk_curves_by_feature.csv", index=False)
        report.table(feature_summary(by_feature), "Rates by feature kind (open road, all classes, directions and "
                     "readings pooled): which kind of road the events happen on")
    if mode != "fast":
        report.caveat("These runs used the interactive mode: neighbours react to protruding vehicles.")
    return {"curves": out_dir / "risk_curves.csv", "tolerable": out_dir / "tolerable_readings.csv",
            "worst": out_dir / "tolerable_readings_worst_direction.csv", "tolerable_table": tol,
            "worst_table": worst, **figs}
