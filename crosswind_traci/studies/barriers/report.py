"""The barrier study's outputs: CSV tables, PNG plots (events by layout, cost and effect, protrusions along
the road) and the sections of report.html (what was simulated, assumptions, results, caveats).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..facts import duration_text, run_facts, site_facts
from ..report import pyplot
from ..style import distinct_styles
from .effects import annuity_factor
from .layouts import ALL_CANDIDATES, barrier_length_m


def _plot_layouts(effects: pd.DataFrame, currency: str = "EUR"):
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2))
    x = np.arange(len(effects))
    ax = axes[0]
    for i, e in enumerate(("protrusion", "conflict")):
        r = effects[f"{e}_per_h"].to_numpy(float)
        ax.errorbar(x + (i - 0.5) * 0.22, r, yerr=[r - effects[f"{e}_per_h_lo"], effects[f"{e}_per_h_hi"] - r],
                    fmt="os"[i], color=("tab:blue", "tab:red")[i], capsize=3,
                    label=e + ("s (fast mode: upper bound)" if e == "conflict" else "s"))
    ax.set_xticks(x, effects["layout"], rotation=35, ha="right", fontsize=8)
    ax.set_ylabel("events per hour of traffic (95 % Poisson interval)")
    ax.set_title("events by layout, same wind and traffic (CRN)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax = axes[1]
    m = effects["barrier_km"] > 0
    if "conflict_avoided_per_h" in effects:
        for (_, r), st in zip(effects[m].iterrows(), distinct_styles(int(m.sum()))):
            ax.errorbar(r["capital_cost"] / 1e6, r["conflict_avoided_per_h"],
                        yerr=[[r["conflict_avoided_per_h"] - r["conflict_avoided_per_h_lo"]],
                              [r["conflict_avoided_per_h_hi"] - r["conflict_avoided_per_h"]]], fmt=st["marker"],
                        color=st["color"], capsize=3)
            ax.annotate(r["layout"], (r["capital_cost"] / 1e6, r["conflict_avoided_per_h"]), fontsize=7,
                        xytext=(4, 3), textcoords="offset points")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(f"barrier capital cost [million {currency}]")
    ax.set_ylabel("conflicts avoided per hour vs no barrier")
    ax.set_title("cost and effect (conservative intervals)", fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


#: bin of the protrusion profiles along the road [m]: several bins per barrier and per ~1 s of travel
WHERE_BIN_M = 100.0


def protrusions_by_chainage(events: pd.DataFrame, bin_m: float = WHERE_BIN_M) -> pd.DataFrame:
    """Protrusions by layout, carriageway and chainage bin, the start of each protrusion counted: where along
    the road each layout moves them (barrier ends and gaps show as peaks, sheltered stretches as troughs).

    Parameters
    ----------
    events : DataFrame
        Events with ``layout``, ``event_type``, ``direction`` (the carriageway) and ``chainage_m``.
    bin_m : float
        Bin length [m].

    Returns
    -------
    DataFrame
        ``layout``, ``direction``, ``chainage_bin_m`` (the bin's start [m]; every bin from 0 to the last one
        seen on the carriageway) and ``protrusions``.
    """
    p = events[events["event_type"] == "protrusion"]
    binned = p.assign(chainage_bin_m=np.floor(p["chainage_m"].to_numpy(float) / bin_m) * bin_m)
    counts = binned.groupby(["layout", "direction", "chainage_bin_m"]).size()
    # every bin from 0 to the last one seen on the carriageway, zeros included (a profile, not a sparse list)
    layouts = sorted(events["layout"].unique())
    rows = []
    for cw in sorted(binned["direction"].unique()):
        last = binned.loc[binned["direction"] == cw, "chainage_bin_m"].max()
        rows += [(lay, cw, b) for lay in layouts for b in np.arange(0.0, last + bin_m / 2, bin_m)]
    index = pd.MultiIndex.from_tuples(rows, names=["layout", "direction", "chainage_bin_m"])
    return counts.reindex(index, fill_value=0).rename("protrusions").reset_index()


def _plot_where(where: pd.DataFrame, tables: dict, bin_m: float = WHERE_BIN_M):
    """Protrusion profiles along each carriageway, one line per layout, with each layout's barriers drawn
    as bars of its colour under the axis."""
    plt = pyplot()
    directions = sorted(where["direction"].unique()) if len(where) else []
    fig, axes = plt.subplots(max(len(directions), 1), 1, figsize=(11.0, 3.0 * max(len(directions), 1)),
                             squeeze=False)
    layouts = list(tables)
    styles = dict(zip(layouts, distinct_styles(len(layouts))))
    colours = {name: styles[name]["color"] for name in layouts}
    for ax, cw in zip(axes[:, 0], directions):
        top = max(1, int(where.loc[where["direction"] == cw, "protrusions"].max()))
        for k, name in enumerate(layouts):
            w = where[(where["direction"] == cw) & (where["layout"] == name)]
            ax.step(w["chainage_bin_m"] + bin_m / 2, w["protrusions"], where="mid", color=colours[name],
                    ls=("-", "--", "-.", ":")[k % 4], lw=1.6, alpha=0.9, label=name)
            for f in tables[name]:
                if f.get("carriageway") == cw:
                    y = -0.06 * top * (k + 1)
                    ax.plot([f["chainage_m"], f["chainage_m"] + f["length_m"]], [y, y], color=colours[name], lw=3)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{cw}: protrusions per {bin_m:g} m")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, ncol=min(len(layouts), 4))
    axes[-1, 0].set_xlabel("chainage along the carriageway [m] (bars below the axis: each layout's barriers)")
    fig.tight_layout()
    return fig


def summary_text(effects: pd.DataFrame, event: str = "conflict", currency: str = "EUR") -> str:
    """A plain-language summary: which layouts avoid events beyond their (conservative) interval, and the
    most effective per km of barrier.

    Parameters
    ----------
    effects : DataFrame
        :func:`~.effects.layout_effects`.
    event : str
        The event type summarised.
    currency : str
        The currency of the cost data.

    Returns
    -------
    str
    """
    if f"{event}_avoided_per_h" not in effects:
        return "No 'none' layout in the study: nothing to compare against."
    built = effects[effects["barrier_km"] > 0]
    sure = built[built[f"{event}_avoided_per_h_lo"] > 0]
    worse = built[built[f"{event}_avoided_per_h_hi"] < 0]
    parts = []
    if len(sure):
        best = sure.sort_values(f"{event}_avoided_per_h_per_km", ascending=False).iloc[0]
        parts.append(f"Layouts that avoid {event}s beyond doubt (conservative interval above zero): "
                     f"{', '.join(sure['layout'])}; per km of barrier the most effective is {best['layout']} "
                     f"({best[f'{event}_avoided_per_h_per_km']:.3g} {event}s avoided per hour per km, "
                     f"{best['capital_cost']:,.0f} {currency} capital).")
    else:
        parts.append(f"No layout avoids {event}s beyond its conservative interval in these runs.")
    if len(worse):
        parts.append(f"Layouts with more {event}s than no barrier beyond their interval: {', '.join(worse['layout'])} "
                     "(sheltered stretches entered from open road and the jets at gaps and ends).")
    return " ".join(parts)


def write_outputs(study, site, tables, effects, cands, best, runs, out_dir, report, events=None) -> None:
    """Write the CSV tables and PNG plots of a barrier study and add its sections to ``report``.

    Parameters
    ----------
    study : BarrierStudy
        The study (its settings are quoted in the report).
    site : Site
        The scenario's site.
    tables : dict
        Layout name -> its barrier feature tables (:func:`~.layouts.layout_features`).
    effects : DataFrame
        :func:`~.effects.layout_effects` of the runs.
    cands : DataFrame
        :func:`~.effects.candidate_effects` (empty without a candidates run).
    best : dict or None
        :func:`~.effects.best_subset` of the candidates (None without a search).
    runs : DataFrame
        The done runs (:func:`~.study.load_results`).
    out_dir : str or Path
        The output folder.
    report : Report
        The report the sections are added to.
    events : DataFrame, optional
        The events with a ``layout`` column: adds the protrusions along the road.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, where_fig = _write_tables_and_plots(tables, effects, cands, events, out_dir, study.currency)
    _report_simulated(report, study, site, tables, effects, out_dir)
    _report_assumptions(report, study)
    _report_results(report, study, effects, cands, best, fig, where_fig)
    _report_caveats(report, cands)


def _write_tables_and_plots(tables, effects, cands, events, out_dir: Path, currency: str = "EUR"):
    """The CSV tables and PNG plots; returns the layouts figure and the along-the-road figure (or None)."""
    effects.to_csv(out_dir / "barrier_layouts.csv", index=False)
    pd.DataFrame([dict(layout=k, **t) for k, v in tables.items() for t in v]).to_csv(
        out_dir / "barrier_layout_features.csv", index=False)
    if len(cands):
        cands.to_csv(out_dir / "barrier_candidates.csv", index=False)
    fig = _plot_layouts(effects, currency)
    fig.savefig(out_dir / "barrier_layouts.png", dpi=110, bbox_inches="tight")
    where_fig = None
    if events is not None and len(events):
        where = protrusions_by_chainage(events)
        where.to_csv(out_dir / "barrier_protrusions_by_chainage.csv", index=False)
        where_fig = _plot_where(where, tables)
        where_fig.savefig(out_dir / "barrier_protrusions_by_chainage.png", dpi=110, bbox_inches="tight")
    return fig, where_fig


def _report_simulated(report, study, site, tables, effects, out_dir: Path) -> None:
    hours = effects["hours"].max() if len(effects) else 0.0
    facts = site_facts(site)
    runs = run_facts(Path(out_dir) / "sweep")
    report.heading("What was simulated")
    report.paragraph(
        f"{facts.road_text()}. In SUMO with the crosswind coupling ({study.mode} mode), at U10 = "
        f"{', '.join(f'{u:g}' for u in study.wind_speed_mps)} m/s from "
        f"{', '.join(f'{d:g}' for d in study.wind_direction_deg)} deg, {study.replicates} replicate(s) of "
        f"{duration_text(runs['counted_s'])} of counted traffic per layout ({hours:.2f} h per layout in all), "
        f"after a warm-up of {duration_text(runs['warmup_s'])} that is not counted. Every layout ran with the same "
        "seeds (common random numbers): the same vehicles, drivers and turbulence, so the differences are the "
        "barriers' effect.")
    report.bullets([f"{lay.name}: {lay.description or '-'} ({barrier_length_m(tables[lay.name]):,.0f} m)"
                    for lay in study.layouts] +
                   ([f"{ALL_CANDIDATES}: every barrier candidate of the site ({barrier_length_m(tables[ALL_CANDIDATES]):,.0f} m), "
                     "to measure each candidate's effect for the search"] if ALL_CANDIDATES in tables else []))


def _report_assumptions(report, study) -> None:
    report.heading("Assumptions")
    report.bullets([
        f"Barrier cost {study.cost_per_m:,.0f} {study.currency} per metre of barrier on one carriageway (assumption, "
        f"configurable: study.cost_per_m or --cost-per-m); annualised over {study.life_years} years at {study.discount_rate:.0%} "
        f"(factor {annuity_factor(study.discount_rate, study.life_years):.4f}).",
        "Barrier wind effect from the site model: shelter factor 0.15 + porosity at vehicle height behind it "
        "(0.5 at the default porosity 0.35; docs/references.md, Wind: 0.3-0.6 of free stream for optimum "
        "porosity), recovering to open road over 10 barrier heights inside each end, so gaps and ends see near "
        "free-stream wind.",
        "Layouts replace the site's own valley barriers" if study.site_barriers == "replace" else
        "Layouts are added to the site's own valley barriers",
        "Rates are per counted hour of traffic at this wind (the same traffic for every layout) and per million "
        "vehicle-km in the gust zones; multiply by the hours per year at this wind (the closure study's climate) "
        "for yearly numbers.",
    ])


def _report_results(report, study, effects, cands, best, fig, where_fig) -> None:
    plt = pyplot()
    report.heading("Results")
    report.paragraph(summary_text(effects, currency=study.currency))
    report.figure(fig, "Left: protrusions and conflicts per hour by layout (95 % Poisson intervals): a layout below "
                       "'none' helps. Right: conflicts avoided per hour against no barrier vs capital cost: only "
                       "points whose bar stays above zero avoid conflicts beyond doubt.")
    plt.close(fig)
    if where_fig is not None:
        report.figure(where_fig, "Where: protrusions along each carriageway by layout (starts per 100 m, the same "
                                 "traffic and wind for every layout; bars under the axis: each layout's barriers). "
                                 "Peaks at barrier starts and gaps are the re-trim drift (see the caveats); "
                                 "table: barrier_protrusions_by_chainage.csv.")
        plt.close(where_fig)
    cols = [c for c in ("layout", "barrier_km", "runs", "protrusion_count", "protrusion_per_h", "protrusion_per_h_lo",
                        "protrusion_per_h_hi", "conflict_count", "conflict_contact_count", "conflict_per_h",
                        "conflict_per_h_lo", "conflict_per_h_hi", "protrusion_avoided_per_h_per_km",
                        "conflict_avoided_per_h_per_km", "capital_cost", "annual_cost",
                        "capital_per_conflict_avoided_per_h") if c in effects.columns]
    report.table(effects[cols], "Layouts: counts, events per hour with 95 % intervals, avoided per hour per km of "
                                "barrier, cost (all layouts in barrier_layouts.csv)")
    if len(cands):
        shown = cands.assign(**{c: cands[c].round(0).astype(int) for c in ("start_chainage_m", "end_chainage_m",
                                                                            "length_m", "downstream_m")})
        report.table(shown, "Each barrier candidate, charged with its stretch and the drivers' re-trim length past its "
                            "end (downstream): events without barriers and with every candidate built, and avoided "
                            "per hour; compare the inside-only counts to see how much of a short barrier's benefit "
                            "reappears behind it")
    if best is not None:
        report.paragraph(_search_text(study, cands, best))


def _search_text(study, cands, best) -> str:
    if best["candidates"]:
        return (f"Best layout for at most {study.search_length_m:,.0f} m of barrier ({best['method']} search over "
                f"the site's {len(cands)} candidates, by {study.search_event}s avoided): "
                f"{', '.join(best['candidates'])} ({best['length_m']:,.0f} m), avoiding {best['value']:.3g} "
                f"{study.search_event}s per hour at this wind. The search adds up the candidates' effects measured "
                "with all of them built; rerun with --verify to simulate the searched layout itself.")
    return (f"No subset of the candidates within {study.search_length_m:,.0f} m avoids any "
            f"{study.search_event}: nothing to build at this wind (or too few events to tell).")


def _report_caveats(report, cands=None) -> None:
    if cands is not None and len(cands):
        report.caveat("Each candidate's effect counts the events inside its stretch and over the drivers' re-trim "
                      "length past its end (3 trim time constants at 100 km/h; events are charged to the nearest "
                      "candidate upstream), so the drift where the full wind returns is the barrier's own.")
    report.caveat("Short simulations: counts of a few tens per layout; read the intervals before ranking "
                  "layouts that differ by less than them. The avoided-event intervals combine the two Poisson "
                  "intervals as if independent (conservative under common random numbers).")
    report.caveat("The barrier model is a shelter factor on the mean and turbulent wind; the wind-tunnel "
                  "behaviour of a real screen (e.g. Charuvisit et al. 2004) is represented only by porosity, "
                  "height and the end recovery length.")
    report.caveat("Barrier ends and gaps: a vehicle trimmed to the open-road wind drifts upwind where a barrier "
                  "starts (its driver's held counter-steer meets a halved wind) until the driver re-trims, 3 trim "
                  "time constants or 0.4-0.8 km at 100 km/h (docs/wind.md, barrier ends). Barriers shorter than "
                  "that, and gaps, can add protrusions; behind a long barrier the rate falls far below the "
                  "unsheltered one. The size of the drift rests on the assumed drivers' steering gain, its length "
                  "on their re-trim time (no measured data for vans and lorries): check it before deciding a "
                  "barrier's length or its gaps on these numbers.")
