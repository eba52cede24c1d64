"""The executive summary an operator reads first: per class and event type the reading at which it reaches
the tolerable level (or that the runs do not bracket it), the recommended rule and what it costs, and the
model's answers next to the operators' practice and the site's expected incidents per year.

:func:`summary_tables` builds the tables from the studies' results; :func:`add_summary` puts them into the
report's front box (:meth:`.report.Report.at_front`); :func:`summary_lines` gives the same as terminal lines.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .closure_study import interval_cell
from .practice import UNRESTRICTED_MEAN_MPS, plausibility, unrestricted_rates
from .risk import interval_text

#: the event types of the summary's first table, and their names there
SUMMARY_EVENTS = {"protrusion": "lane exit (protrusion)", "conflict": "conflict", "lift_off": "lift-off",
                  "sideslip": "sideslip"}


def readings_cell(row) -> str:
    """A worst-direction reading as the summary shows it: ``"14.2 m/s (95 %: 12.0-17.5 m/s; from 0 deg)"``,
    or the not-bracketed / not-reached text.

    Parameters
    ----------
    row : mapping
        A row of :func:`.risk.worst_over`.

    Returns
    -------
    str
    """
    where = row.get("worst_wind_direction_deg", np.nan)
    side = f"; from {where:g} deg" if isinstance(where, float) and np.isfinite(where) else ""
    if row["status_central"] == "bracketed":
        value = f"{row['reading_central_mps']:.1f} m/s" if bool(row.get("resolved", True)) else row["answer"]
        return f"{value} (95 %: {interval_text(row)}{side})"
    return f"{row['answer']}{side.replace('; ', ' (') + ')' if side else ''}"


def summary_tables(worst: pd.DataFrame, curves: pd.DataFrame, closure: dict | None, heights_m: dict,
                   masses_kg: dict | None = None) -> dict:
    """The summary's tables from the studies' results.

    Parameters
    ----------
    worst : DataFrame
        :func:`.risk.worst_over` of the tolerable readings (worst direction).
    curves : DataFrame
        The risk curves (:func:`.risk_study.risk_curves_from_sweep`).
    closure : dict, optional
        :func:`.closure_study.closure_study`'s result (``weibull``, ``recommended``, ``costs``, ``climate``).
    heights_m : dict
        Class -> body height [m] (the operators' groups).
    masses_kg : dict, optional
        Class -> mass [kg].

    Returns
    -------
    dict
        ``readings`` (class x event type), ``practice`` (:func:`.practice.plausibility` with the expected
        incidents per class), ``unrestricted`` (:func:`.practice.unrestricted_rates`), ``rule`` (the recommended
        rule's row or None), ``open`` (the open road's row or None), ``not_bracketed`` (rows of ``worst``).
    """
    classes = sorted(worst["vehicle_class"].unique())
    readings = pd.DataFrame({"vehicle_class": classes})
    for e, name in SUMMARY_EVENTS.items():
        sub = worst[worst["event_type"] == e].set_index("vehicle_class")
        readings[name] = [readings_cell(sub.loc[c]) if c in sub.index else "-" for c in classes]
    gust_factor = closure["climate"].gust_factor if closure else 1.43
    practice = plausibility(worst, heights_m, masses_kg, gust_factor=gust_factor)
    rule = open_row = None
    if closure is not None:
        table = closure["weibull"].set_index("policy")
        rule = closure["recommended"]
        open_row = table.loc["open"] if "open" in table.index else None
        for col, row in (("incidents_open", open_row), ("incidents_rule", rule)):
            if row is None:
                continue
            practice[col] = [interval_cell(row.get(f"incidents_{c}_per_year", np.nan),
                                           row.get(f"incidents_{c}_per_year_lo", np.nan),
                                           row.get(f"incidents_{c}_per_year_hi", np.nan))
                             for c in practice["vehicle_class"]]
    return {"readings": readings, "practice": practice, "unrestricted": unrestricted_rates(curves),
            "rule": rule, "open": open_row, "not_bracketed": worst[worst["status_central"] == "not_bracketed"]}


def rule_text(rule, open_row, currency: str) -> str:
    """The recommended rule and what it costs, in one paragraph.

    Parameters
    ----------
    rule : Series
        Its row of the evaluation (:func:`.closure_study.recommended_policy`).
    open_row : Series or None
        The open road's row.
    currency : str
        The cost data's currency.

    Returns
    -------
    str
    """
    def cell(row, col, digits=3):
        return interval_cell(row[col], row.get(f"{col}_lo", np.nan), row.get(f"{col}_hi", np.nan), digits)

    text = (f"Recommended rule: {rule['policy']} ({rule['description']}), the lowest total cost on the Pareto front "
            f"of expected accident cost against delay. It costs {cell(rule, 'cost_per_year')} {currency} per year "
            f"(accident cost {cell(rule, 'accident_cost_per_year')} {currency}, delay "
            f"{rule['delay_vehicle_hours_per_year']:,.0f} vehicle-hours valued at {rule['time_cost_per_year']:,.0f} "
            f"{currency}), with {rule['closure_hours_per_year']:.1f} h of closure, {rule['ban_hours_per_year']:.1f} h "
            f"of class bans and {rule['speed_limit_hours_per_year']:.0f} h of speed limits a year, and "
            f"{cell(rule, 'incidents_per_year')} incidents (lift-offs, sideslips, road departures) a year.")
    if open_row is not None and rule["policy"] != "open":
        text += (f" Without any rule: {cell(open_row, 'incidents_per_year')} incidents and "
                 f"{cell(open_row, 'cost_per_year')} {currency} a year.")
    text += " In brackets: 95 % intervals from the events the runs counted."
    unresolved = rule.get("incidents_per_year_unresolved", np.nan)
    if np.isfinite(unresolved) and unresolved > 0:
        text += (f" The runs are too short to rule out more: the simulated readings without any incident leave up "
                 f"to {unresolved:,.3g} a year unresolved (their Garwood upper bounds; the full study's longer runs "
                 "shrink this).")
    return text


def add_summary(report, tables: dict, *, facts, design_text: str, tolerable_per_mvkm: float,
                currency: str = "EUR") -> None:
    """Put the executive summary into the report's front box.

    Parameters
    ----------
    report : Report
        The report.
    tables : dict
        :func:`summary_tables`.
    facts : ScenarioFacts
        The scenario (named in the summary).
    design_text : str
        What was simulated, in one sentence.
    tolerable_per_mvkm : float
        The tolerable level [per million vehicle-km].
    currency : str
        The cost data's currency.
    """
    with report.at_front():
        report.heading("Summary for the operator")
        report.paragraph(f"{facts.road_text()}. {design_text}")
        report.subheading("At what wind: the anemometer reading (10-min mean) at which each class reaches the "
                          f"tolerable level of {tolerable_per_mvkm:g} events per million vehicle-km")
        report.table(tables["readings"], "Worst wind direction of the simulated ones; in brackets the 95 % interval. "
                     "Red: not bracketed - the rate is already above the level at the lowest simulated reading, so "
                     "the answer lies below it and is not a threshold.", labels={"vehicle_class": "vehicle class"})
        nb = tables["not_bracketed"]
        if len(nb):
            report.alert(f"{len(nb)} of {len(tables['readings']) * len(SUMMARY_EVENTS)} answers are not bracketed by "
                         "the simulated readings (red above): the model puts them below the lowest reading simulated. "
                         "Run the full study (lower U10) before reading them as thresholds.")
        if tables["rule"] is not None:
            report.subheading("Which rule")
            report.paragraph(rule_text(tables["rule"], tables["open"], currency))
        report.subheading("Does the model agree with practice?")
        practice = tables["practice"]
        shown = [c for c in ("vehicle_class", "model_answer", "verdict", "incident_answer", "incident_verdict",
                             "ban_from", "closure_from", "operators") if c in practice.columns]
        prac = practice[shown].rename(
            columns={"vehicle_class": "vehicle class", "model_answer": "model: lane exits reach the tolerable level at",
                     "ban_from": "operators ban this class from (10-min mean equivalent)",
                     "closure_from": "operators close the road from", "operators": "operators with a rule",
                     "verdict": "lane exits against practice",
                     "incident_answer": "model: the first incident reaches the tolerable level at",
                     "incident_verdict": "incidents against practice"})
        report.table(prac, "The operators' thresholds (docs/references.md, 'Operators' practice and field data'; gust "
                     "thresholds divided by the site's gust factor) next to the model's answers: decades of operation "
                     "under these rules bound what a credible model may say. Bans and closures are set against "
                     "incidents (overturning, loss of control), so the incident column is the comparison that "
                     "matters; a lane exit (any part of the body over a marking, often by a few cm) is everyday "
                     "driving for a wide vehicle in its lane's wander and comes far earlier", labels={c: c for c in prac.columns})
        incidents = [c for c in ("incidents_open", "incidents_rule") if c in practice.columns]
        if incidents:
            inc = practice[["vehicle_class", *incidents]].rename(columns={
                "vehicle_class": "vehicle class", "incidents_open": "incidents per year, no rule (95 %)",
                "incidents_rule": "incidents per year, recommended rule (95 %)"})
            report.table(inc, "The site's expected incidents (lift-offs, sideslips and road departures) per class and year, with and "
                         "without the recommended rule: compare them with the field data below",
                         labels={c: c for c in inc.columns})
        un = tables["unrestricted"]
        if len(un):
            cells = ", ".join(f"{r.vehicle_class} {interval_cell(r.rate_per_mvkm, r.rate_per_mvkm_lo, r.rate_per_mvkm_hi)}"
                              for r in un.itertuples())
            report.paragraph(f"Where no operator restricts anyone (10-min mean <= {UNRESTRICTED_MEAN_MPS:g} m/s), lane "
                             "exits must be rare. The model's protrusions per million vehicle-km at readings up to "
                             f"{UNRESTRICTED_MEAN_MPS:g} m/s (95 %): {cells}.")
        else:
            report.alert(f"No simulated reading lies at or below {UNRESTRICTED_MEAN_MPS:g} m/s, where no operator "
                         "restricts anyone: the comparison with unrestricted traffic is missing.")
        report.paragraph("Field data for scale: on the Great Belt, with wind-sensitive vehicles banned above a 15 m/s "
                         "mean, such vehicles still overturn about once a year (docs/references.md).")


def summary_lines(tables: dict, *, tolerable_per_mvkm: float, currency: str = "EUR") -> list[str]:
    """The executive summary as terminal lines.

    Parameters
    ----------
    tables : dict
        :func:`summary_tables`.
    tolerable_per_mvkm : float
        The tolerable level [per million vehicle-km].
    currency : str
        The cost data's currency.

    Returns
    -------
    list of str
    """
    lines = [f"Reading (10-min mean) at which each class reaches {tolerable_per_mvkm:g} events per million veh-km "
             "(worst direction, 95 % interval):"]
    for _, r in tables["readings"].iterrows():
        lines.append(f"  {r['vehicle_class']}:")
        for name in SUMMARY_EVENTS.values():
            lines.append(f"    {name}: {r[name]}")
    if tables["rule"] is not None:
        lines.append(rule_text(tables["rule"], tables["open"], currency))
    lines.append("Against practice (operators' thresholds as 10-min mean equivalents; lane exits, then the first "
                 "incident, which is what a ban or closure is set against):")
    for _, r in tables["practice"].iterrows():
        extra = f"; incidents/year no rule {r['incidents_open']}" if "incidents_open" in r else ""
        extra += f", with the rule {r['incidents_rule']}" if "incidents_rule" in r else ""
        ban = "no operator bans it" if r["ban_from"] == "none" else f"operators ban it from {r['ban_from']}"
        close = "none closes" if r["closure_from"] == "none" else f"close from {r['closure_from']}"
        first = (f"; first incident {r['incident_answer']}: {r['incident_verdict']}"
                 if isinstance(r.get("incident_answer"), str) else "")
        lines.append(f"  {r['vehicle_class']}: {ban}, {close}; lane exits {r['model_answer']}: {r['verdict']}{first}"
                     f"{extra}")
    return lines
