"""Closure-policy evaluation: expected events, closure hours, delay and cost per year, and the Pareto front.

Inputs: a risk model (events per vehicle-km against the anemometer's 10-minute mean, by vehicle class,
event type, speed limit and wind direction: :class:`.risk_model.RiskModel`), a site climate (a directional
Weibull climate or anemometer records: :mod:`.climate`), traffic (:class:`Traffic`) and unit costs
(:class:`UnitCosts`).

For each reading interval ``j`` of weight ``w_{d,j}`` hours per year with the wind from direction sector
``d`` and each class ``c``:

- open or speed-limited: expected events of type e = sum_d w_{d,j} * q_c * L * r_{c,e,d}(u_j, limit)
  (q_c flow [veh/h], L exposed length [km], r events per vehicle-km from the curves of the simulated
  direction nearest the sector's);
- speed limit v below the free speed V_c: delay = w_j * q_c * L * (1/v - 1/V_c) vehicle-hours;
- class banned, or road closed with detours: no events; delay = w_j * q_c * detour_delay;
- closed with holding: vehicles arriving during a closure episode of length D wait until it reopens:
  q D^2 / 2 vehicle-hours per episode (time series only);
- cost = sum_e events_e * cost_e + delay * value_of_time.

Time series (:func:`evaluate_records`) apply the rules' lag, hysteresis and minimum durations
(:func:`crosswind_traci.coupling.rules.rule_active`) and are scaled to a year; the Weibull climate (:func:`evaluate_climate`)
gives frequencies without time order, so there every rule acts exactly at its threshold (stated in the
result's ``method``). The rules act on the reading alone, whatever the direction, so closure, ban and
speed-limit hours and delays follow from the climate without simulation uncertainty; expected events and
costs come with the 95 % intervals of the risk model's draws (``<column>_lo`` / ``_hi``). Every policy is
evaluated on the same readings and traffic: differences between policies are the policies' (common random
numbers).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .climate import HOURS_PER_YEAR, DirectionalWeibull, record_step_s
from ..coupling.policy_library import resolve_classes
from ..coupling.rules import Policy, rule_active, rule_active_static
from .risk_model import RiskModel, nearest_direction

__all__ = ["COUNTED_EVENTS", "INCIDENT_EVENTS", "CONFLICT_EVENTS", "RiskModel", "Traffic", "UnitCosts",
           "direction_hours", "evaluate_climate", "evaluate_records", "pareto_front", "policy_regimes"]

#: event types that count as accidents or near-accidents in the evaluation
COUNTED_EVENTS = ("conflict_contact", "conflict_near_miss", "conflict", "lift_off", "sideslip", "road_departure",
                  "protrusion")
#: incidents (docs/glossary.md, Events) and conflicts (contact and near miss): the evaluation's sums
INCIDENT_EVENTS = ("lift_off", "sideslip", "road_departure")
CONFLICT_EVENTS = ("conflict_contact", "conflict_near_miss")


@dataclass(frozen=True)
class UnitCosts:
    """Unit costs of the evaluation (one currency; defaults are illustrative assumptions, EUR).

    Defaults: a wind-induced contact between vehicles 60 000 (a damage-and-slight-injury collision), a
    lift-off (overturning) 600 000, a sideslip (leaving the lane out of control) and a road departure 200 000 each (orders of
    magnitude of European accident cost values per accident by severity, e.g. HEATCO-style tables:
    assumption, replace by the operator's own values); near misses and protrusions 0 (not accidents);
    value of time 20 per vehicle-hour (assumption, a European mixed-traffic figure).
    """

    per_event: dict = field(default_factory=lambda: {"conflict_contact": 60_000.0, "conflict_near_miss": 0.0,
                                                     "lift_off": 600_000.0, "sideslip": 200_000.0,
                                                     "road_departure": 200_000.0, "protrusion": 0.0})
    value_of_time_per_vehicle_hour: float = 20.0
    currency: str = "EUR"


@dataclass(frozen=True)
class Traffic:
    """Traffic on the exposed road: flows by class, exposed length, free speeds, class heights."""

    flow_vph: dict  # class -> vehicles per hour (both directions), constant over the year (assumption)
    exposed_length_km: float
    free_speed_kmh: dict  # class -> free speed
    class_heights_m: dict  # class -> body height (for bans of groups such as "high_sided")

    @property
    def classes(self):
        """The vehicle classes (the keys of ``flow_vph``)."""
        return tuple(self.flow_vph)


def policy_regimes(policy: Policy, mean, gust, step_s: float, classes, heights, static: bool = False):
    """What a policy does at each reading: road closed, each class banned, the speed limit in force.

    Parameters
    ----------
    policy : Policy
        The operating rule.
    mean, gust : array_like
        The 10-minute mean and gust readings [m/s] (the policy acts on its ``reading``).
    step_s : float
        Time step of the readings [s] (for lag, hysteresis and minimum durations).
    classes : iterable of str
        The vehicle classes.
    heights : dict
        Class -> body height [m] (for bans of class groups).
    static : bool
        Readings without time order (a frequency distribution): every rule acts at its threshold.

    Returns
    -------
    (ndarray, dict, ndarray)
        Closed (bool), class -> banned (bool), and the lowest speed limit in force [km/h] (NaN: none).
    """
    reading = mean if policy.reading == "mean" else gust
    act = (lambda r: rule_active_static(reading, r)) if static else \
        (lambda r: rule_active(reading, step_s, r, policy.lag_s))
    n = len(reading)
    closed = act(policy.closure) if policy.closure is not None else np.zeros(n, bool)
    banned = {c: np.zeros(n, bool) for c in classes}
    for ban in policy.bans:
        on = act(ban)
        for c in resolve_classes(ban.classes, heights):
            if c in banned:
                banned[c] |= on
    limit = np.full(n, np.nan)
    for sl in policy.speed_limits:
        on = act(sl)
        limit = np.where(on, np.fmin(limit, sl.speed_kmh), limit)
    return closed, banned, limit


def direction_hours(hours, directions_deg, risk: RiskModel) -> dict:
    """Hours per reading grouped by the simulated direction whose curves apply to them.

    Parameters
    ----------
    hours : array_like
        (n_groups, n_readings) hours [h]: one row per direction sector (Weibull) or per record.
    directions_deg : array_like
        (n_groups,) the wind direction of each row (from, clockwise from north) [deg].
    risk : RiskModel
        Its simulated directions (none: every row uses the same curves).

    Returns
    -------
    dict
        Simulated direction [deg] (None without directions) -> (n_readings,) hours [h].
    """
    h = np.atleast_2d(np.asarray(hours, dtype=float))
    if not risk.directions:
        return {None: h.sum(axis=0)}
    mapped = nearest_direction(np.asarray(directions_deg, dtype=float), risk.directions)
    return {float(d): h[mapped == d].sum(axis=0) for d in risk.directions if np.any(mapped == d)}


def _interval(draws, central):
    """The 95 % interval of a total from its draws, containing the central value (NaN without draws)."""
    if draws is None or np.size(draws) == 0:
        return float("nan"), float("nan")
    lo, hi = np.quantile(draws, [0.025, 0.975])
    return float(min(lo, central)), float(max(hi, central))


def _class_events(risk, c, e, mean, limit, limits, weight_by_dir):
    """Expected events of class c and type e, their draws, the unresolved total (bins without events) and
    the part from below the simulated range."""
    total, below, unresolved = 0.0, 0.0, 0.0
    draws = np.zeros(risk.n_draws)
    for d, weight in weight_by_dir.items():
        for v in [None, *limits]:
            at = np.isnan(limit) if v is None else limit == v
            w = np.where(at, weight, 0.0)
            if not np.any(w):
                continue
            t, dr, un = risk.weighted_sum(c, e, mean, w, v, direction_deg=d)
            low = mean < risk.lowest_mps(c, e, v, direction_deg=d)
            t_low = risk.weighted_sum(c, e, mean, w * low, v, direction_deg=d)[0] if np.any(low & at) else 0.0
            total, below, unresolved = total + t, below + t_low, unresolved + un
            if dr.size:
                draws = draws + dr
    return total, draws, unresolved, below


def _accumulate(policy, risk: RiskModel, traffic: Traffic, costs: UnitCosts, mean, gust, hours_by_dir: dict,
                step_s, static, event_types, year_scale):
    classes = traffic.classes
    closed, banned, limit = policy_regimes(policy, mean, gust, step_s, classes, traffic.class_heights_m, static)
    hours = sum(hours_by_dir.values())
    detour_h = (policy.closure.detour_delay_s if policy.closure is not None else 600.0) / 3600.0
    hold = policy.closure is not None and policy.closure.hold
    events = {e: 0.0 for e in event_types}
    unresolved = {e: 0.0 for e in event_types}
    event_draws = {e: np.zeros(risk.n_draws) for e in event_types}
    by_class, incidents_by_class = {}, {}
    below_range = 0.0
    delay = {"detour": 0.0, "holding": 0.0, "speed_limit": 0.0}
    extrapolated = float(np.sum(hours[mean >= risk.top_mps]))
    limits = [v for v in np.unique(limit[np.isfinite(limit)])]
    for c in classes:
        q = traffic.flow_vph[c]
        vkm_per_h = q * traffic.exposed_length_km
        moving = ~closed & ~banned[c]
        weight_by_dir = {d: h * moving * vkm_per_h for d, h in hours_by_dir.items()}
        ev_c = 0.0
        inc_c, inc_draws, inc_un = 0.0, np.zeros(risk.n_draws), 0.0
        for e in event_types:
            n_e, draws, un, below = _class_events(risk, c, e, mean, limit, limits, weight_by_dir)
            events[e] += n_e
            unresolved[e] += un
            ev_c += n_e
            below_range += below
            event_draws[e] = event_draws[e] + draws
            if e in INCIDENT_EVENTS:
                inc_c, inc_draws, inc_un = inc_c + n_e, inc_draws + draws, inc_un + un
        by_class[c] = ev_c
        incidents_by_class[c] = (inc_c, *_interval(inc_draws, inc_c), inc_un)
        diverted = banned[c] & ~closed if hold else banned[c] | closed
        delay["detour"] += float(np.sum(hours * diverted * q * detour_h))
        v_free = traffic.free_speed_kmh[c]
        slow = moving & np.isfinite(limit) & (limit < v_free)
        extra_h_per_veh = np.where(slow, traffic.exposed_length_km * (1.0 / np.where(slow, limit, 1.0) - 1.0 / v_free),
                                   0.0)
        delay["speed_limit"] += float(np.sum(hours * slow * q * extra_h_per_veh))
    if hold and not static:
        q_all = sum(traffic.flow_vph.values())
        # closure episodes: runs of True in `closed`; each of length D hours holds q D^2 / 2 vehicle-hours
        edges = np.diff(np.concatenate([[0], closed.astype(int), [0]]))
        starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
        step_h = step_s / 3600.0
        delay["holding"] = float(sum(q_all * ((e - s) * step_h) ** 2 / 2.0 for s, e in zip(starts, ends))) * year_scale
    closure_hours = float(np.sum(hours * closed))
    ban_hours = float(np.sum(hours * np.any([banned[c] & ~closed for c in classes], axis=0))) if classes else 0.0
    limit_hours = float(np.sum(hours * (np.isfinite(limit) & ~closed)))
    delay_total = sum(delay.values())
    accident_cost = sum(events.get(e, 0.0) * costs.per_event.get(e, 0.0) for e in events)
    cost_draws = sum(event_draws[e] * costs.per_event.get(e, 0.0) for e in events) if events else np.zeros(0)
    time_cost = delay_total * costs.value_of_time_per_vehicle_hour
    row = {"policy": policy.name, "description": policy.description, "reading": policy.reading,
           "lag_s": policy.lag_s}
    for e, v in events.items():
        row[f"{e}_per_year"] = v
        row[f"{e}_per_year_lo"], row[f"{e}_per_year_hi"] = _interval(event_draws[e], v)
        row[f"{e}_per_year_unresolved"] = unresolved[e]
    for name, members in (("incidents", INCIDENT_EVENTS), ("conflicts", CONFLICT_EVENTS)):
        kept = [e for e in members if e in events]
        if kept:
            v = sum(events[e] for e in kept)
            row[f"{name}_per_year"] = v
            row[f"{name}_per_year_lo"], row[f"{name}_per_year_hi"] = _interval(sum(event_draws[e] for e in kept), v)
            row[f"{name}_per_year_unresolved"] = sum(unresolved[e] for e in kept)
    row |= {"closure_hours_per_year": closure_hours, "ban_hours_per_year": ban_hours,
            "speed_limit_hours_per_year": limit_hours,
            "delay_detour_vehicle_hours": delay["detour"], "delay_holding_vehicle_hours": delay["holding"],
            "delay_speed_limit_vehicle_hours": delay["speed_limit"], "delay_vehicle_hours_per_year": delay_total,
            "accident_cost_per_year": accident_cost, "time_cost_per_year": time_cost,
            "cost_per_year": accident_cost + time_cost, "extrapolated_hours_per_year": extrapolated,
            "below_range_events_per_year": below_range}
    row["accident_cost_per_year_lo"], row["accident_cost_per_year_hi"] = _interval(cost_draws, accident_cost)
    row["cost_per_year_lo"] = row["accident_cost_per_year_lo"] + time_cost
    row["cost_per_year_hi"] = row["accident_cost_per_year_hi"] + time_cost
    row |= {f"events_{c}_per_year": v for c, v in by_class.items()}
    for c, (v, lo, hi, un) in incidents_by_class.items():
        row |= {f"incidents_{c}_per_year": v, f"incidents_{c}_per_year_lo": lo, f"incidents_{c}_per_year_hi": hi,
                f"incidents_{c}_per_year_unresolved": un}
    return row


def evaluate_climate(policies, climate: DirectionalWeibull, risk: RiskModel, traffic: Traffic,
                     costs: UnitCosts = UnitCosts(), *, event_types=("conflict_contact", "conflict_near_miss",
                                                                      "lift_off", "sideslip", "road_departure"),
                     bin_width_mps: float = 0.25, max_mps: float = 60.0) -> pd.DataFrame:
    """Evaluate policies on a directional Weibull climate (frequency method, see the module docstring).

    Readings are binned at ``bin_width_mps`` up to ``max_mps`` plus an open last bin; each bin is
    represented by its lower edge (so a rule with a threshold on an edge acts on the whole bin above it,
    and a risk bin starting on an edge covers the climate bins above it). Gust = climate.gust_factor x mean.
    Each sector's hours use the curves of the simulated direction nearest to it (one set of curves for all
    sectors if the risk model has no directions): a climate of one sector gives the result of that
    direction alone.

    Parameters
    ----------
    policies : sequence of Policy
        The policies.
    climate : DirectionalWeibull
        The site climate.
    risk : RiskModel
        The rates.
    traffic : Traffic
        Flows, exposed length, free speeds, class heights.
    costs : UnitCosts
        Unit costs.
    event_types : sequence of str
        The event types counted.
    bin_width_mps : float
        Width of the reading bins [m/s].
    max_mps : float
        The last finite edge [m/s].

    Returns
    -------
    DataFrame
        One row per policy: events per year with their 95 % intervals (``<e>_per_year``, ``_lo``, ``_hi``;
        ``incidents_per_year`` and ``conflicts_per_year`` summed) and what bins without events leave
        unresolved (``_unresolved``, :mod:`.risk_model`), closure, ban and speed-limit hours,
        delays and costs per year (``closure_hours_per_year``, ``delay_vehicle_hours_per_year``,
        ``cost_per_year``, ...), per-class incidents, ``below_range_events_per_year`` and the ``method``.
    """
    edges = np.concatenate([np.arange(0.0, max_mps + 1e-9, bin_width_mps), [np.inf]])
    by_dir = direction_hours(climate.bin_hours(edges, by_sector=True),
                             [sec.direction_deg for sec in climate.sectors], risk)
    mean = edges[:-1]
    gust = mean * climate.gust_factor
    rows = [_accumulate(p, risk, traffic, costs, mean, gust, by_dir, 600.0, True, event_types, 1.0)
            for p in policies]
    out = pd.DataFrame(rows)
    out["method"] = "frequency (Weibull): rules act at their thresholds; no lag, hysteresis or minimum duration"
    out.attrs["assumed_no_speed_benefit_kmh"] = sorted(risk.missing_limits)
    out.attrs["directions_deg"] = sorted(d for d in by_dir if d is not None)
    return out


def evaluate_records(policies, records: pd.DataFrame, risk: RiskModel, traffic: Traffic,
                     costs: UnitCosts = UnitCosts(), *, event_types=("conflict_contact", "conflict_near_miss",
                                                                      "lift_off", "sideslip", "road_departure"),
                     per_year: bool = True) -> pd.DataFrame:
    """Evaluate policies on anemometer records with lag, hysteresis and minimum durations.

    Events use the reading at each step (the wind the vehicles meet) and the curves of the simulated
    direction nearest the record's ``direction_deg``; the rules see the reading ``lag_s`` late. With
    ``per_year`` the totals are scaled from the record's length to a year; otherwise they are totals over
    the record (a storm).

    Parameters
    ----------
    policies : sequence of Policy
        The policies.
    records : DataFrame
        Anemometer records (:func:`.climate.read_anemometer_csv`; ``direction_deg`` needed when the risk
        model has directions).
    risk : RiskModel
        The rates.
    traffic : Traffic
        Flows, exposed length, free speeds, class heights.
    costs : UnitCosts
        Unit costs.
    event_types : sequence of str
        The event types counted.
    per_year : bool
        Scale the totals to a year.

    Returns
    -------
    DataFrame
        One row per policy, the columns of :func:`evaluate_climate`.
    """
    step_s = record_step_s(records)
    n = len(records)
    scale = HOURS_PER_YEAR / (n * step_s / 3600.0) if per_year else 1.0
    hours = np.full(n, step_s / 3600.0) * scale
    mean = records["mean_mps"].to_numpy(float)
    gust = records["gust_mps"].to_numpy(float)
    if risk.directions:
        mapped = nearest_direction(records["direction_deg"].to_numpy(float), risk.directions)
        by_dir = {float(d): np.where(mapped == d, hours, 0.0) for d in risk.directions if np.any(mapped == d)}
    else:
        by_dir = {None: hours}
    rows = [_accumulate(p, risk, traffic, costs, mean, gust, by_dir, step_s, False, event_types, scale)
            for p in policies]
    out = pd.DataFrame(rows)
    out["method"] = ("time series: rules with lag, hysteresis and minimum duration"
                     + (f", scaled x{scale:.3f} to a year" if per_year else ", totals over the record"))
    out.attrs["assumed_no_speed_benefit_kmh"] = sorted(risk.missing_limits)
    return out


def pareto_front(table: pd.DataFrame, objectives=("accident_cost_per_year", "delay_vehicle_hours_per_year")):
    """Mark dominated rows: a row is dominated if another is no worse in every objective (all minimised)
    and strictly better in at least one.

    Parameters
    ----------
    table : DataFrame
        One row per policy (``policy`` names them in ``dominated_by``).
    objectives : sequence of str
        The columns minimised.

    Returns
    -------
    DataFrame
        A copy with the boolean ``dominated`` and the text ``dominated_by``.
    """
    values = table[list(objectives)].to_numpy(float)
    names = table["policy"].tolist() if "policy" in table.columns else list(range(len(table)))
    dominated, by = [], []
    for i in range(len(values)):
        better = [j for j in range(len(values)) if j != i and np.all(values[j] <= values[i])
                  and np.any(values[j] < values[i])]
        dominated.append(bool(better))
        by.append(", ".join(str(names[j]) for j in better))
    out = table.copy()
    out["dominated"] = dominated
    out["dominated_by"] = by
    return out
