"""Closure-threshold study: every library policy on the site climate, its trade-off curve, and a storm replay.

From risk curves (:mod:`.risk_study`), a directional Weibull climate and anemometer records
(:mod:`.climate`), traffic and unit costs (:mod:`.evaluate`): expected events, closure hours, delay and cost
per year of each policy, by the frequency method (Weibull) and by the time-series method (a year of
records with the rules' lag, hysteresis and minimum durations); the Pareto front of accident cost against
delay with the dominated policies marked; and a replay of one storm showing when the expected events fall
relative to the rule's actions. All policies see the same readings and traffic (common random numbers).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..coupling.policy_library import POLICIES, shipped_class_heights
from ..coupling.rules import Policy
from .climate import DirectionalWeibull, load_storm, load_synthetic_year, load_weibull, record_step_s
from .evaluate import Traffic, UnitCosts, evaluate_climate, evaluate_records, pareto_front, policy_regimes
from .facts import exposed_length_km  # noqa: F401  (re-exported: the studies' exposed length)
from .report import Report, pyplot
from .risk_model import DEFAULT_DRAWS, RiskModel, nearest_direction

#: annual-average flow both directions and the normal demand level's mix (sumo_nets/expressway/
#: expressway.demand.toml, level "normal", ~3400 veh/h by day; ~1300 at night): 2500 veh/h as a year-round
#: average is an assumption
DEFAULT_FLOW_VPH = 2500.0
DEFAULT_MIX = {"compact_car": 0.70, "light_van": 0.10, "box_truck_empty": 0.07, "box_truck_laden": 0.10,
               "coach": 0.03}
#: free speeds: the network's 100 km/h limit for cars, vans and coaches (a large passenger vehicle has the
#: expressway's general limit in Japan); 80 km/h for the trucks: the Japanese expressway limit for large
#: trucks (raised to 90 km/h from April 2024; 80 is kept here as the long-standing value), compliance an
#: assumption
DEFAULT_FREE_SPEED_KMH = {"compact_car": 100.0, "light_van": 100.0, "box_truck_empty": 80.0,
                          "box_truck_laden": 80.0, "coach": 100.0}
EVENT_TYPES = ("conflict_contact", "conflict_near_miss", "lift_off", "sideslip", "road_departure")
#: policies evaluated by default (the study devices always_* are not operating rules)
DEFAULT_POLICIES = tuple(n for n in POLICIES if not n.startswith("always_"))


def default_traffic(classes, class_heights_m: dict, length_km: float, flow_vph: float = DEFAULT_FLOW_VPH,
                    mix: dict | None = None) -> Traffic:
    """Traffic for the evaluation: ``flow_vph`` split by ``mix`` over ``classes`` (renormalised).

    Parameters
    ----------
    classes : iterable of str
        The vehicle classes.
    class_heights_m : dict
        Class -> body height [m] (2 m where missing).
    length_km : float
        Exposed road length [km].
    flow_vph : float
        Year-average flow, both directions [veh/h].
    mix : dict, optional
        Class -> share (default :data:`DEFAULT_MIX`).

    Returns
    -------
    Traffic
        With the free speeds of :data:`DEFAULT_FREE_SPEED_KMH` (100 km/h where missing).
    """
    mix = {c: (mix or DEFAULT_MIX).get(c, 0.0) for c in classes}
    total = sum(mix.values()) or 1.0
    return Traffic(flow_vph={c: flow_vph * mix[c] / total for c in classes}, exposed_length_km=float(length_km),
                   free_speed_kmh={c: DEFAULT_FREE_SPEED_KMH.get(c, 100.0) for c in classes},
                   class_heights_m={c: class_heights_m.get(c, 2.0) for c in classes})


def recommended_policy(table: pd.DataFrame) -> pd.Series:
    """The recommended rule: of the policies on the Pareto front (not dominated in accident cost and
    delay), the one with the lowest total cost per year (accident cost + value of the delay).

    Parameters
    ----------
    table : DataFrame
        :func:`.evaluate.pareto_front` of an evaluation.

    Returns
    -------
    Series
        Its row.
    """
    front = table[~table["dominated"]]
    return (front if len(front) else table).sort_values(["cost_per_year", "delay_vehicle_hours_per_year"]).iloc[0]


def interval_cell(value, lo, hi, digits: int = 3) -> str:
    """A value with its 95 % interval as text, ``"12.3 (8.1-19.4)"`` (no interval: the value alone).

    Parameters
    ----------
    value, lo, hi : float
        The central value and its interval.
    digits : int
        Significant digits.

    Returns
    -------
    str
    """
    fmt = (lambda v: f"{v:,.{digits}g}" if abs(v) < 10 ** digits else f"{v:,.0f}")
    if not np.isfinite(value):
        return "-"
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return fmt(value)
    return f"{fmt(value)} ({fmt(lo)}-{fmt(hi)})"


def plot_pareto(table: pd.DataFrame, x="delay_vehicle_hours_per_year", y="accident_cost_per_year", title="",
                currency: str = "EUR", recommended: str | None = None):
    """Accident cost against delay, one point per policy, the Pareto front drawn, dominated ones hollow and
    the recommended rule starred.

    Parameters
    ----------
    table : DataFrame
        :func:`.evaluate.pareto_front` of an evaluation.
    x, y : str
        The columns on the axes.
    title : str
        The plot's title.
    currency : str
        The cost data's currency (axis label).
    recommended : str, optional
        The recommended policy, starred.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    front = table[~table["dominated"]].sort_values(x)
    ax.plot(front[x], front[y], "-", color="tab:blue", lw=1, alpha=0.6, label="Pareto front")
    ax.scatter(front[x], front[y], color="tab:blue", marker="o", zorder=3, label="not dominated")
    dom = table[table["dominated"]]
    ax.scatter(dom[x], dom[y], facecolors="none", edgecolors="tab:red", marker="s", zorder=3, label="dominated")
    if recommended is not None and recommended in set(table["policy"]):
        r = table[table["policy"] == recommended].iloc[0]
        ax.scatter([r[x]], [r[y]], marker="*", s=220, color="gold", edgecolors="k", zorder=4,
                   label=f"recommended: {recommended}")
    for _, r in table.iterrows():
        ax.annotate(r["policy"], (r[x], r[y]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("delay [vehicle-hours per year]")
    ax.set_ylabel(f"expected accident cost [{currency} per year]")
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("log" if (table[y] > 0).all() else "symlog", **({} if (table[y] > 0).all() else {"linthresh": 1.0}))
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def storm_replay(policy: Policy, storm: pd.DataFrame, risk: RiskModel, traffic: Traffic,
                 event_types=EVENT_TYPES) -> pd.DataFrame:
    """Per 10-minute step of a storm: readings, the rule's actions (with its lag), and the expected events
    with the policy and on the open road (the risk curves' rates x the step's vehicle-km).

    Parameters
    ----------
    policy : Policy
        The operating rule.
    storm : DataFrame
        Anemometer records (:func:`.climate.read_anemometer_csv`; ``direction_deg`` picks the curves of the
        nearest simulated direction).
    risk : RiskModel
        Rates by class, event type, reading, speed limit and direction.
    traffic : Traffic
        Flows and exposed length.
    event_types : sequence of str
        The event types counted.

    Returns
    -------
    DataFrame
        ``time``, ``mean_mps``, ``gust_mps``, ``closed``, ``speed_limit_kmh`` (NaN: none), ``classes_banned``,
        ``expected_events_open``, ``expected_events_policy``.
    """
    step = record_step_s(storm)
    out = storm[["time", "mean_mps", "gust_mps"]].copy()
    closed, banned, limit = policy_regimes(policy, storm["mean_mps"], storm["gust_mps"], step, traffic.classes,
                                           traffic.class_heights_m)
    out["closed"] = closed
    out["speed_limit_kmh"] = limit
    out["classes_banned"] = [", ".join(c for c in traffic.classes if banned[c][i]) for i in range(len(storm))]
    h = step / 3600.0
    u = storm["mean_mps"].to_numpy(float)
    with_policy = np.zeros(len(storm))
    open_road = np.zeros(len(storm))
    if risk.directions:
        mapped = nearest_direction(storm["direction_deg"].to_numpy(float), risk.directions)
        groups = [(float(d), mapped == d) for d in risk.directions]
    else:
        groups = [(None, np.ones(len(storm), bool))]
    for c in traffic.classes:
        vkm = traffic.flow_vph[c] * traffic.exposed_length_km * h
        for e in event_types:
            r_open = np.zeros(len(storm))
            r = np.zeros(len(storm))
            for d, at in groups:
                r_open[at] = risk.rate_per_vkm(c, e, u[at], direction_deg=d)
                r[at] = r_open[at]
                for v in np.unique(limit[np.isfinite(limit)]):
                    lim = at & (limit == v)
                    r[lim] = risk.rate_per_vkm(c, e, u[lim], v, direction_deg=d)
            open_road += vkm * r_open
            with_policy += vkm * r * ~closed * ~banned[c]
    out["expected_events_open"] = open_road
    out["expected_events_policy"] = with_policy
    return out


def plot_storm(replay: pd.DataFrame, policy_name: str):
    """A storm replay: readings and the rule's actions above, expected events per step below.

    Parameters
    ----------
    replay : DataFrame
        :func:`storm_replay`.
    policy_name : str
        The policy, in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    t = (replay["time"] - replay["time"].iloc[0]).dt.total_seconds() / 3600.0
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    a1.plot(t, replay["mean_mps"], label="10-min mean")
    a1.plot(t, replay["gust_mps"], lw=0.8, alpha=0.7, label="gust")
    for ax in (a1, a2):
        ax.fill_between(t, 0, 1, where=replay["closed"], transform=ax.get_xaxis_transform(), color="C3",
                        alpha=0.15, step="post", label="closed" if ax is a1 else None)
        ax.fill_between(t, 0, 1, where=replay["speed_limit_kmh"].notna() & ~replay["closed"],
                        transform=ax.get_xaxis_transform(), color="C1", alpha=0.12, step="post",
                        label="speed limit" if ax is a1 else None)
    a1.set_ylabel("anemometer [m/s]")
    a1.legend(fontsize=8, ncol=4)
    a1.set_title(f"storm replay: {policy_name}")
    a2.step(t, replay["expected_events_open"], where="post", label="open road")
    a2.step(t, replay["expected_events_policy"], where="post", label="with the policy")
    a2.set_ylabel("expected events per 10 min")
    a2.set_xlabel("hours from the start of the record")
    a2.legend(fontsize=8)
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    return fig


def closure_study(curves: pd.DataFrame, out_dir, report: Report, *, climate: DirectionalWeibull | None = None,
                  records: pd.DataFrame | None = None, storm: pd.DataFrame | None = None,
                  traffic: Traffic | None = None, costs: UnitCosts = UnitCosts(), policies=DEFAULT_POLICIES,
                  length_km: float | None = None, class_heights_m: dict | None = None,
                  storm_policies=("jh_25", "great_belt", "hokkaido_gust"), draws: int = DEFAULT_DRAWS,
                  seed: int = 0, dispersion=None) -> dict:
    """Evaluate policies on a site climate, write CSV/PNG into ``out_dir`` and add sections to ``report``.

    Parameters
    ----------
    curves : DataFrame
        Risk curves (:func:`.risk_study.risk_curves_from_sweep`), per speed limit and wind direction where
        simulated.
    out_dir : str or Path
        The output folder.
    report : Report
        The report the sections are added to.
    climate : DirectionalWeibull, optional
        The site climate (default: the shipped synthetic one, :func:`.climate.load_weibull`).
    records : DataFrame, optional
        A year of anemometer records (default: the shipped synthetic year).
    storm : DataFrame, optional
        The storm replayed (default: the shipped synthetic storm).
    traffic : Traffic, optional
        The traffic (default: :func:`default_traffic` over the curves' classes on ``length_km``).
    costs : UnitCosts
        Unit costs of events and delay.
    policies : sequence of str or Policy
        The policies evaluated (names of ``POLICIES`` or policies).
    length_km : float, optional
        Exposed road length for the default traffic [km] (default: the default scenario's site,
        :func:`.facts.exposed_length_km`).
    class_heights_m : dict, optional
        Class -> body height [m] for bans of class groups (default: the shipped classes').
    storm_policies : sequence of str
        The policies whose storm replay is shown.
    draws : int
        Draws of the risk model for the 95 % intervals (0: none).
    seed : int
        Seed of the draws.
    dispersion : float or dict, optional
        Dispersion factor of the draws (:func:`.uncertainty.replicate_dispersion`; default 1, Poisson).

    Returns
    -------
    dict
        ``weibull`` and ``records`` (the per-policy tables of the two methods), ``storm`` (policy -> replay),
        ``recommended`` (the row of :func:`recommended_policy`, frequency method) and ``risk`` (the model).
    """
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    climate = climate or load_weibull()
    records = load_synthetic_year() if records is None else records
    storm = load_storm() if storm is None else storm
    risk = RiskModel.from_curves(curves, draws=draws, seed=seed, dispersion=dispersion)
    classes = sorted(set(curves["vehicle_class"]))
    heights = class_heights_m or shipped_class_heights()
    if traffic is None:
        if length_km is None:
            from ..coupling.scenario import load_scenario
            from ..network.site import load_site
            from ..sweep.study_file import DEFAULT_SCENARIO

            sc = load_scenario(DEFAULT_SCENARIO)
            length_km = exposed_length_km(load_site(sc.site_file, net_file=sc.net_file))
        traffic = default_traffic(classes, heights, length_km)
    chosen = [POLICIES[p] if isinstance(p, str) else p for p in policies]
    freq = pareto_front(evaluate_climate(chosen, climate, risk, traffic, costs, event_types=EVENT_TYPES))
    series = pareto_front(evaluate_records(chosen, records, risk, traffic, costs, event_types=EVENT_TYPES))
    freq.to_csv(out_dir / "policies_weibull.csv", index=False)
    series.to_csv(out_dir / "policies_year_records.csv", index=False)
    best = recommended_policy(freq)
    no_benefit = sorted(risk.missing_limits)  # before the storm replays, which may ask for other limits
    _report_policies(report, chosen, freq, series, climate, records, traffic, costs, out_dir, best, risk)
    replays = _storm_replays(report, storm_policies, storm, risk, traffic, out_dir)
    _report_caveats(report, risk, no_benefit, freq, curves)
    return {"weibull": freq, "records": series, "storm": replays, "recommended": best, "risk": risk,
            "traffic": traffic, "costs": costs, "climate": climate}


def policy_table(table: pd.DataFrame, currency: str = "EUR") -> pd.DataFrame:
    """The report's view of an evaluation: per policy, incidents, conflicts and cost per year with their 95 %
    intervals as text, closure, ban and speed-limit hours, delay, and whether it is dominated.

    Parameters
    ----------
    table : DataFrame
        :func:`.evaluate.pareto_front` of an evaluation.
    currency : str
        The cost data's currency.

    Returns
    -------
    DataFrame
        Headers with units.
    """
    def cell(r, col):
        return interval_cell(r[col], r.get(f"{col}_lo", np.nan), r.get(f"{col}_hi", np.nan))

    rows = []
    for _, r in table.iterrows():
        rows.append({"policy": r["policy"], "incidents [per year]": cell(r, "incidents_per_year"),
                     "conflicts [per year]": cell(r, "conflicts_per_year"),
                     "closure [h/year]": r["closure_hours_per_year"], "ban [h/year]": r["ban_hours_per_year"],
                     "speed limit [h/year]": r["speed_limit_hours_per_year"],
                     "delay [veh-h/year]": r["delay_vehicle_hours_per_year"],
                     f"cost [{currency}/year]": cell(r, "cost_per_year"), "dominated": "yes" if r["dominated"] else ""})
    return pd.DataFrame(rows)


def _report_policies(report, chosen, freq, series, climate, records, traffic, costs, out_dir: Path, best,
                     risk) -> None:
    """The policies, their per-year tables by both methods and the Pareto plot."""
    plt = pyplot()
    labels = {c: c for c in policy_table(freq.head(1), costs.currency).columns}
    report.heading("Closure thresholds and operating rules")
    directions = (f"; the curves of {len(risk.directions)} simulated wind directions "
                  f"({', '.join(f'{d:g}' for d in risk.directions)} deg) each serve the climate's sectors nearest "
                  "to them" if risk.directions else "")
    report.paragraph(
        f"Each rule is applied to the site's wind climate ({climate.name}: {climate.description or 'directional Weibull'}, "
        f"{len(climate.sectors)} direction sectors{directions}) with traffic of {sum(traffic.flow_vph.values()):.0f} "
        f"vehicles/h on {traffic.exposed_length_km:.1f} km of exposed road; events per year follow from the risk "
        f"curves. Costs in {costs.currency}: "
        + ", ".join(f"{k.replace('_', ' ')} {v:,.0f} {costs.currency}" for k, v in costs.per_event.items())
        + f"; value of time {costs.value_of_time_per_vehicle_hour:g} {costs.currency} per vehicle-hour "
          "(assumptions, configurable).")
    report.bullets([p.name + ": " + p.description + (f" [{p.source}]" if p.source else "") for p in chosen])
    report.table(policy_table(freq, costs.currency), "Per year, frequency method (Weibull climate; rules act at their thresholds): "
                 "compare each rule's incidents and cost with the open road's, in brackets the 95 % intervals from "
                 "the runs' counts", labels=labels)
    fig = plot_pareto(freq, title="trade-off: expected accident cost against delay (Weibull climate)",
                      currency=costs.currency, recommended=str(best["policy"]))
    report.figure(fig, path=out_dir / "pareto_weibull.png",
                  caption="Pareto front: rules to the lower left are better in both; hollow red squares are dominated "
                       "(another rule is no worse in both and better in one); the star is the recommended rule, the "
                       "front's lowest total cost (accident cost + value of the delay).")
    plt.close(fig)
    report.table(policy_table(series, costs.currency),
                 "Per year, time-series method (one year of 10-min records with each rule's "
                 "lag, hysteresis and minimum duration): a rule whose numbers differ much from the frequency "
                 "method's acts on few, clustered readings", labels=labels)
    report.paragraph(f"The year of records reaches {records['mean_mps'].max():.1f} m/s (10-min mean) and "
                     f"{records['gust_mps'].max():.1f} m/s (gust) at most: rules above these readings never act in it, "
                     "which the frequency method, with its tail, does not show.")


def _storm_replays(report, storm_policies, storm, risk, traffic, out_dir: Path) -> dict:
    """The storm replay of each named policy: CSV, PNG and a figure in the report; policy -> replay."""
    plt = pyplot()
    replays = {}
    for name in storm_policies:
        if name not in POLICIES:
            continue
        replay = storm_replay(POLICIES[name], storm, risk, traffic)
        replay.to_csv(out_dir / f"storm_replay_{name}.csv", index=False)
        fig = plot_storm(replay, name)
        report.figure(fig, path=out_dir / f"storm_replay_{name}.png",
                      caption=f"Storm replay with {name}: readings, the rule's actions (shaded) and expected events "
                           f"per 10 minutes; open road {replay['expected_events_open'].sum():.3g}, with the policy "
                           f"{replay['expected_events_policy'].sum():.3g} expected events over the storm")
        plt.close(fig)
        replays[name] = replay
    return replays


def _report_caveats(report, risk, no_benefit, freq, curves) -> None:
    def where(limit, directions):
        dirs = sorted(d for d in directions.get(limit, ()) if d is not None)
        return f" (wind from {', '.join(f'{d:g}' for d in dirs)} deg)" if dirs else ""

    if risk.substituted_limits:
        report.caveat("Speed limits without their own simulated curve use the nearest simulated limit above them "
                      "(assumed no safer): " + ", ".join(f"{k:.0f} km/h -> {v:.0f} km/h{where(k, risk.substituted_directions)}"
                                                        for k, v in sorted(risk.substituted_limits.items())) + ".")
    if no_benefit:
        report.caveat("Speed limits with no simulated risk curve at or above them: "
                      + ", ".join(f"{v:.0f} km/h{where(v, risk.missing_directions)}" for v in no_benefit) + ". There their rates are taken "
                      "as the open road's (no safety benefit assumed), only their delay counts.")
    if float(freq["extrapolated_hours_per_year"].max()) > 0:
        report.caveat(f"{freq['extrapolated_hours_per_year'].max():.2g} hours per year lie above the highest "
                      "simulated reading; there the highest bin's rate is used.")
    below = float(freq["below_range_events_per_year"].max()) if "below_range_events_per_year" in freq else 0.0
    if below > 0:
        report.alert(f"Up to {below:.3g} expected events per year come from readings below the lowest simulated "
                     "bin of a curve that still has events there: its rate is held down to calm (an upper bound, "
                     "never 0). Extend the sweep to lower U10 to replace this by simulated rates.")
    report.caveat("Rates between simulated readings are interpolated; below a curve's lowest bin its rate is held "
                  "(0 only where the lowest bin has no event); above the highest bin the highest bin's rate is "
                  "held. The 95 % intervals combine every rate's Poisson uncertainty (Jeffreys posterior of the "
                  "runs' counts, widened by the replicates' dispersion where measured), including what bins "
                  "without events cannot rule out.")
    report.caveat("The frequency method ignores the rules' lag, hysteresis and minimum durations; the "
                  "time-series method includes them but only for the readings in the record.")
