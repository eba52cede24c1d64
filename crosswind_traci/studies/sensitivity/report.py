"""The sensitivity study's outputs: the inputs ranked by their swing, tornado plots and the report sections."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..facts import duration_text
from ..report import pyplot


def ranking_text(stand: pd.DataFrame, coupled: pd.DataFrame) -> list[str]:
    """Plain-language lines: the inputs ranked by their swing, per result.

    Parameters
    ----------
    stand : DataFrame
        :func:`~.standalone.standalone_table`.
    coupled : DataFrame
        :func:`~.coupled.coupled_table` (empty without coupled runs).

    Returns
    -------
    list of str
    """
    lines = []
    for cls in dict.fromkeys(stand["vehicle_class"]):
        rows = tornado_rows(stand, "change_mps", cls).iloc[::-1]
        base = float(stand.loc[(stand["vehicle_class"] == cls) & (stand["input"] == "base"), "threshold_mps"].iloc[0])
        lines.append(f"{cls} protrusion threshold (base {base:.2f} m/s): " + ", ".join(
            f"{r['input']} {r['swing']:.2f} m/s" for _, r in rows.iterrows()) + " (swing between low and high).")
    for e in ("protrusion", "conflict"):
        if f"{e}_change_pct" in coupled:
            rows = tornado_rows(coupled, f"{e}_change_pct").iloc[::-1]
            noisy = set(coupled.loc[~coupled[f"{e}_beyond_noise"] & (coupled["input"] != "base"), "input"])
            lines.append(f"coupled {e} rate: " + ", ".join(
                f"{r['input']} {r['swing']:.0f} %" + (" (within noise at one end)" if r["input"] in noisy else "")
                for _, r in rows.iterrows()) + ".")
    return lines


def tornado_rows(table: pd.DataFrame, value: str, group: str | None = None) -> pd.DataFrame:
    """Low and high changes per input, sorted by swing.

    Parameters
    ----------
    table : DataFrame
        Columns ``input``, ``level`` (low / high / base) and ``value``.
    value : str
        The column of the change from the base.
    group : str, optional
        Only this vehicle class's rows.

    Returns
    -------
    DataFrame
        ``input``, ``low``, ``high``, ``swing`` = |high - low|, smallest swing first.
    """
    t = table[table["input"] != "base"]
    if group is not None:
        t = t[t["vehicle_class"] == group]
    wide = t.pivot_table(index="input", columns="level", values=value, aggfunc="first")
    for c in ("low", "high"):
        if c not in wide:
            wide[c] = np.nan
    wide = wide[["low", "high"]].fillna(0.0)
    wide["swing"] = (wide["high"] - wide["low"]).abs()
    return wide.sort_values("swing").reset_index()


def plot_tornado(panels: list, title: str):
    """Tornado plots: one panel per result, a bar per input at its low and at its high value.

    Parameters
    ----------
    panels : list of tuple
        (label, :func:`tornado_rows`, unit) per panel.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    ncols = min(2, len(panels))
    nrows = int(math.ceil(len(panels) / ncols))
    height = 0.9 + 0.45 * max(len(p[1]) for p in panels)
    fig, axes = plt.subplots(nrows, ncols, figsize=(6.0 * ncols, height * nrows + 0.6), squeeze=False)
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    for ax, (label, rows, unit) in zip(axes.ravel(), panels):
        y = np.arange(len(rows))
        ax.barh(y, rows["low"], color="C0", alpha=0.8, label="low value")
        ax.barh(y, rows["high"], color="C3", alpha=0.8, label="high value")
        ax.set_yticks(y, rows["input"], fontsize=8)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel(f"change from base [{unit}]")
        ax.set_title(label, fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def tornado_figure(study, stand: pd.DataFrame, coupled: pd.DataFrame):
    """The tornado plots of a study: one panel per standalone class and per coupled event type.

    Parameters
    ----------
    study : SensitivityStudy
        The study (its settings label the panels).
    stand : DataFrame
        :func:`~.standalone.standalone_table`.
    coupled : DataFrame
        :func:`~.coupled.coupled_table` (empty without coupled runs).

    Returns
    -------
    matplotlib.figure.Figure
    """
    panels = [(f"{c}: protrusion threshold, {study.gust_duration_s:g}-s gust, {study.speed_kmh:g} km/h",
               tornado_rows(stand, "change_mps", c), "m/s") for c in study.classes]
    if len(coupled):
        for e in ("protrusion", "conflict"):
            if f"{e}_change_pct" in coupled:
                panels.append((f"coupled {e}s per million veh-km, U10 = {study.wind_speed_mps:g} m/s",
                               tornado_rows(coupled, f"{e}_change_pct"), "%"))
    return plot_tornado(panels, "One-at-a-time sensitivity (bars: the input at its low and high value)")


def report_sections(report, study, stand: pd.DataFrame, coupled: pd.DataFrame, ranges: pd.DataFrame, fig, *,
                    facts=None, runs: dict | None = None) -> None:
    """Add the study's sections to ``report``: the inputs, the results, how to read them, the caveats.

    Parameters
    ----------
    report : Report
        The report.
    study : SensitivityStudy
        The study.
    stand : DataFrame
        :func:`~.standalone.standalone_table`.
    coupled : DataFrame
        :func:`~.coupled.coupled_table` (empty without coupled runs).
    ranges : DataFrame
        One row per input: its range and source.
    fig : matplotlib.figure.Figure
        :func:`tornado_figure` (closed here).
    facts : ScenarioFacts, optional
        The coupled runs' scenario (:func:`..facts.scenario_facts`), named in the text.
    runs : dict, optional
        :func:`..facts.run_facts` of the coupled sweep (counted duration and warm-up).
    """
    plt = pyplot()
    report.heading("What was varied, and from where")
    report.paragraph("Each uncertain input was set to the low and the high end of its range with every other "
                     "input at its base value (one at a time). The ranges and their sources:")
    report.table(ranges, "Inputs")
    report.heading("Results")
    report.paragraph(
        f"Standalone physics: the critical speed of the seed paper's idealised gust (uniform, {study.gust_duration_s:g} s "
        f"from calm) for protrusion at {study.speed_kmh:g} km/h and a {study.wind_angle_deg:g}-deg wind angle, averaged "
        f"over {study.phases} driver sampling phases (grid {study.grid_step_mps:g} m/s). This is a property of "
        "vehicle and driver model, not a closure threshold." +
        (f" Coupled: protrusions and conflicts per million vehicle-km in the gust zones of "
         f"{facts.title_text() if facts is not None else 'the study scenario'} at U10 = {study.wind_speed_mps:g} m/s "
         f"from {study.wind_direction_deg:g} deg, {duration_text(runs['counted_s']) if runs else 'the scenario time'} "
         f"counted per run after a warm-up of {duration_text(runs['warmup_s']) if runs else 'the scenario'}, "
         f"{study.replicates} replicate(s), all runs on the same seed (common random numbers)." if len(coupled) else ""))
    report.paragraph("Inputs ranked by their effect (largest first):")
    report.bullets(ranking_text(stand, coupled))
    report.figure(fig, "Tornado plots: change from the base with the input at its low (blue) and high (red) value; "
                       "inputs sorted by swing (largest at the top).")
    plt.close(fig)
    _result_tables(report, stand, coupled)
    report.heading("How to read this")
    report.bullets([
        "A conclusion is robust to an input if its tornado bar is small against the margin the conclusion relies on "
        "(e.g. the gap between a threshold and the reading at which a rule acts).",
        "The driver sampling phase alone moves the standalone threshold between its min and max columns: a spread "
        "of the driver population, not an uncertainty of the model.",
        "Lower friction lowers the coupled protrusion rate mostly because more vehicles slide (sideslip events): the "
        "physics core freezes a sliding vehicle, which then produces no further protrusions. Read the sideslip "
        "column with it.",
        "Inputs not varied in the coupled runs: the driver gain (no scenario key). The aerodynamic scale, "
        "shelter-factor scale, preview time, friction and turbulence intensity are scenario keys of the coupling.",
    ])
    report.caveat("One-at-a-time ranges do not show interactions (e.g. tau and the aerodynamic level trade off "
                  "along a valley in the calibration, docs/references.md, \"The seed paper\"); the calibrated pair "
                  "is the base.")
    report.caveat("Coupled runs are short: compare the Poisson intervals before trusting a small change.")


def _result_tables(report, stand: pd.DataFrame, coupled: pd.DataFrame) -> None:
    cols = ["vehicle_class", "input", "level", "value", "threshold_mps", "threshold_min_mps", "threshold_max_mps",
            "change_mps", "change_pct", "note"]
    report.table(stand[cols], "Standalone protrusion threshold (mean, min and max over the driver phases)")
    if len(coupled):
        cc = [c for c in ("input", "level", "value", "runs", "protrusion_count", "protrusion_per_mvkm",
                          "protrusion_per_mvkm_lo", "protrusion_per_mvkm_hi", "protrusion_change_pct",
                          "conflict_count", "conflict_per_mvkm", "conflict_per_mvkm_lo", "conflict_per_mvkm_hi",
                          "conflict_change_pct", "protrusion_beyond_noise", "conflict_beyond_noise", "lift_off_count",
                          "sideslip_count") if c in coupled.columns]
        report.table(coupled[cc], "Coupled rates per million vehicle-km with 95 % Poisson intervals (a change "
                                  "is robust where the intervals of low and high do not overlap)")
