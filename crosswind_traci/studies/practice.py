"""Operators' practice next to the model's answers: the readings at which road operators restrict each kind
of vehicle, and whether the model's readings agree with them.

Restrictions are set on experience, not on measured rates, but decades of operation under them bound what a
credible model may say (docs/references.md, "Operators' practice and field data", where every row below is
cited): where nobody restricts anyone (10-minute mean <= 10 m/s, gusts <= ~15 m/s) wind-induced lane exits
must be rare; high-sided and light vehicles are stopped at gusts of ~20-31 m/s (means ~15 m/s); cars cross
unshielded bridges to gusts of ~29 m/s. Gust thresholds are compared with the model's 10-minute-mean
readings through the site climate's gust factor (3-s gust / 10-min mean; an assumption for another site's
anemometer).

Groups of vehicles in the operators' rules, resolved from the classes' data (:func:`class_groups`):
``all``; ``cars`` (body height < 1.8 m); ``vans`` (1.8-2.2 m); ``high_sided`` (>= 2.2 m, as the rule library's
bans, :data:`crosswind_traci.coupling.policy_library.HIGH_SIDED_HEIGHT_M`); ``wind_sensitive`` (vans and
high-sided vehicles under 10 t, the Great Belt's definition); ``bus`` (buses and coaches).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..coupling.policy_library import HIGH_SIDED_HEIGHT_M, MPH

#: body height below which a class is a car, for the operators' groups [m] (assumption: cars and estates
#: are under 1.8 m, vans 1.8-2.2 m)
CAR_HEIGHT_M = 1.8
#: the Great Belt's limit of its wind-sensitive vehicles [kg]
WIND_SENSITIVE_MASS_KG = 10_000.0
_REF = "docs/references.md, Operators' practice and field data"


@dataclass(frozen=True)
class PracticeRule:
    """One operator's threshold: at this reading, this group is restricted.

    Attributes
    ----------
    site : str
        The road or bridge.
    reading : str
        ``"mean"`` (10-minute mean) or ``"gust"`` (3-s gust).
    threshold_mps : float
        The reading at which the action applies [m/s].
    action : str
        ``"speed limit"``, ``"ban"`` or ``"closure"``.
    groups : tuple of str
        The vehicle groups restricted (module docstring).
    source : str
        Where the row is cited.
    """

    site: str
    reading: str
    threshold_mps: float
    action: str
    groups: tuple
    source: str = _REF


#: the operators' thresholds of docs/references.md ("Operators' practice and field data"); mph converted
PRACTICE = (
    PracticeRule("Japanese expressways (JH)", "mean", 25.0, "closure", ("all",), f"{_REF}: the seed paper"),
    PracticeRule("Honshu-Shikoku bridges", "mean", 15.0, "speed limit", ("all",), f"{_REF}: webcartop.jp (2020)"),
    PracticeRule("Honshu-Shikoku bridges", "mean", 25.0, "closure", ("all",), f"{_REF}: webcartop.jp (2020)"),
    PracticeRule("Tokyo Bay Aqua-Line", "mean", 20.0, "closure", ("all",), f"{_REF}: webcartop.jp (2020)"),
    PracticeRule("Hokkaido police", "gust", 20.0, "closure", ("all",), f"{_REF}: merkmal-biz.jp"),
    PracticeRule("Great Belt", "mean", 15.0, "ban", ("wind_sensitive",), f"{_REF}: Sund & Baelt in the Danish press"),
    PracticeRule("Great Belt", "mean", 25.0, "closure", ("all",), f"{_REF}: Sund & Baelt in the Danish press"),
    PracticeRule("Oresund bridge", "mean", 25.0, "closure", ("all",), f"{_REF}: Transportmagasinet"),
    PracticeRule("Forth Road Bridge (no shields)", "gust", 45 * MPH, "ban", ("bus",), f"{_REF}: theforthbridges.org"),
    PracticeRule("Forth Road Bridge (no shields)", "gust", 50 * MPH, "ban", ("high_sided",),
                 f"{_REF}: theforthbridges.org"),
    PracticeRule("Forth Road Bridge (no shields)", "gust", 65 * MPH, "closure", ("all",), f"{_REF}: theforthbridges.org"),
    PracticeRule("Queensferry Crossing (3.5 m shields)", "gust", 60 * MPH, "ban", ("bus",),
                 f"{_REF}: theforthbridges.org"),
    PracticeRule("Queensferry Crossing (3.5 m shields)", "gust", 70 * MPH, "ban", ("high_sided", "vans"),
                 f"{_REF}: theforthbridges.org"),
    PracticeRule("Queensferry Crossing (3.5 m shields)", "gust", 100 * MPH, "closure", ("all",),
                 f"{_REF}: theforthbridges.org"),
    PracticeRule("M48 Severn Bridge", "gust", 40 * 0.514444, "closure", ("all",), f"{_REF}: National Highways"),
    PracticeRule("Skye Bridge", "gust", 50 * MPH, "ban", ("high_sided",), f"{_REF}: highland.gov.uk"),
    PracticeRule("Skye Bridge", "gust", 75 * MPH, "closure", ("all",), f"{_REF}: highland.gov.uk"),
    PracticeRule("Tay Road Bridge", "gust", 60 * MPH, "ban", ("high_sided", "vans"), f"{_REF}: The Courier (2025)"),
    PracticeRule("Tay Road Bridge", "gust", 80 * MPH, "closure", ("all",), f"{_REF}: The Courier (2025)"),
    PracticeRule("Norway, national norm", "gust", 32.0, "closure", ("all",), f"{_REF}: Firda Tidend (2020)"),
    PracticeRule("Mackinac Bridge", "mean", 50 * MPH, "ban", ("high_sided",), f"{_REF}: mackinacbridge.org"),
    PracticeRule("Mackinac Bridge", "mean", 65 * MPH, "closure", ("all",), f"{_REF}: mackinacbridge.org"),
    PracticeRule("Maryland bridges", "mean", 50 * MPH, "ban", ("vans", "wind_sensitive"), f"{_REF}: smnewsnet (2024)"),
    PracticeRule("Wyoming", "gust", 60 * MPH, "ban", ("wind_sensitive",), f"{_REF}: dot.state.wy.us (2018)"),
)
#: where no operator restricts anyone (10-minute mean [m/s]): lane exits of every class must be rare below it
UNRESTRICTED_MEAN_MPS = 10.0
#: the incidents (docs/glossary.md, Events) compared with the operators' rules next to the lane exits
INCIDENT_TYPES = ("lift_off", "sideslip", "road_departure")


def class_groups(heights_m: dict, masses_kg: dict | None = None) -> dict:
    """The operators' groups each class belongs to (module docstring).

    Parameters
    ----------
    heights_m : dict
        Class -> body height [m].
    masses_kg : dict, optional
        Class -> mass [kg] (missing: not wind-sensitive by mass).

    Returns
    -------
    dict
        Class -> set of group names.
    """
    out = {}
    for cls, h in heights_m.items():
        groups = {"all"}
        if h < CAR_HEIGHT_M:
            groups.add("cars")
        elif h < HIGH_SIDED_HEIGHT_M:
            groups.add("vans")
        else:
            groups.add("high_sided")
        if "bus" in cls or "coach" in cls:
            groups.add("bus")
        light = (masses_kg or {}).get(cls, np.inf) < WIND_SENSITIVE_MASS_KG
        if groups & {"vans", "high_sided"} and light:
            groups.add("wind_sensitive")
        out[cls] = groups
    return out


def practice_table(heights_m: dict, masses_kg: dict | None = None, gust_factor: float = 1.43) -> pd.DataFrame:
    """Per class, the lowest reading at which each operator bans it or closes the road (10-min mean
    equivalent), and the range over the operators.

    Parameters
    ----------
    heights_m : dict
        Class -> body height [m].
    masses_kg : dict, optional
        Class -> mass [kg].
    gust_factor : float
        3-s gust / 10-min mean used to compare gust thresholds with mean readings [-].

    Returns
    -------
    DataFrame
        One row per (class, operator): ``vehicle_class``, ``site``, ``action``, ``reading`` (mean or gust),
        ``threshold_mps`` (as the operator states it) and ``mean_equivalent_mps`` [m/s], ``source``.
    """
    groups = class_groups(heights_m, masses_kg)
    rows = []
    for cls, g in groups.items():
        best = {}
        for rule in PRACTICE:
            if rule.action == "speed limit" or not g & set(rule.groups):
                continue
            mean = rule.threshold_mps if rule.reading == "mean" else rule.threshold_mps / gust_factor
            if rule.site not in best or mean < best[rule.site][0]:
                best[rule.site] = (mean, rule)
        for site, (mean, rule) in best.items():
            rows.append({"vehicle_class": cls, "site": site, "action": rule.action, "reading": rule.reading,
                         "threshold_mps": rule.threshold_mps, "mean_equivalent_mps": mean, "source": rule.source})
    return pd.DataFrame(rows)


def verdict(model, practice_lo: float, practice_hi: float) -> str:
    """The model's reading against the operators' range, in words.

    Parameters
    ----------
    model : mapping
        A row of :func:`.risk.worst_over` (``status_central``, ``reading_central_mps``,
        ``min_reading_simulated_mps``, ``max_reading_simulated_mps``).
    practice_lo, practice_hi : float
        The operators' lowest and highest restricting readings (10-min mean equivalent) [m/s].

    Returns
    -------
    str
    """
    status = model["status_central"]
    if status == "not_bracketed":
        low = model["min_reading_simulated_mps"]
        return ("far more restrictive than practice (answer below "
                f"{low:g} m/s)" if low <= practice_lo else f"not bracketed (below {low:g} m/s)")
    if status == "not_reached":
        return f"less restrictive than practice (not reached up to {model['max_reading_simulated_mps']:g} m/s)" \
            if model["max_reading_simulated_mps"] >= practice_hi else "not reached in the simulated readings"
    if status != "bracketed":
        return "no data"
    v = model["reading_central_mps"]
    if not bool(model.get("resolved", True)):  # the answer lies between two simulated readings
        below, above = model["bracket_below_mps"], model["bracket_above_mps"]
        if above < practice_lo:
            return "more restrictive than every operator"
        if below > practice_hi:
            return "less restrictive than every operator"
        return "overlaps the operators' range (between two simulated readings)"
    if v < practice_lo:
        return "more restrictive than every operator"
    if v > practice_hi:
        return "less restrictive than every operator"
    return "within the operators' range"


def plausibility(worst: pd.DataFrame, heights_m: dict, masses_kg: dict | None = None, *,
                 gust_factor: float = 1.43, event_type: str = "protrusion",
                 incident_types=None) -> pd.DataFrame:
    """Per class: the model's reading at the tolerable level next to the readings at which operators
    restrict that class (their lowest ban of it, their lowest closure of the road), and a verdict.

    Parameters
    ----------
    worst : DataFrame
        :func:`.risk.worst_over` of the tolerable readings (the worst direction).
    heights_m : dict
        Class -> body height [m].
    masses_kg : dict, optional
        Class -> mass [kg].
    gust_factor : float
        3-s gust / 10-min mean [-].
    event_type : str
        The model's event type compared (default lane exits: protrusions).
    incident_types : sequence of str, optional
        The incidents compared as well (``incident_answer``, ``incident_verdict``: the class's first one,
        :func:`first_incident`); default :data:`INCIDENT_TYPES`.

    Returns
    -------
    DataFrame
        ``vehicle_class``, ``model_answer`` (text), ``ban_from`` and ``closure_from`` (the lowest such
        threshold, as a 10-min mean equivalent, with where; ``"none"`` where no operator has one), ``practice_lowest_mps``, ``practice_highest_mps``
        [m/s] (over every restricting rule), ``operators``, ``verdict``.
    """
    table = practice_table(heights_m, masses_kg, gust_factor)
    incident_types = INCIDENT_TYPES if incident_types is None else tuple(incident_types)
    rows = []

    def lowest(p, action):
        q = p[p["action"] == action]
        if q.empty:
            return "none"
        r = q.loc[q["mean_equivalent_mps"].idxmin()]
        return f"{r['mean_equivalent_mps']:.1f} m/s ({r['site']}, {r['reading']} {r['threshold_mps']:.1f} m/s)"

    for _, m in worst[worst["event_type"] == event_type].iterrows():
        p = table[table["vehicle_class"] == m["vehicle_class"]]
        if p.empty:
            continue
        lo, hi = float(p["mean_equivalent_mps"].min()), float(p["mean_equivalent_mps"].max())
        row = {"vehicle_class": m["vehicle_class"], "model_answer": m["answer"],
               "ban_from": lowest(p, "ban"), "closure_from": lowest(p, "closure"),
               "practice_lowest_mps": lo, "practice_highest_mps": hi,
               "operators": int(p["site"].nunique()), "verdict": verdict(m, lo, hi)}
        # what the operators' rules are there to prevent: the class's first incident (a lane exit of a few cm
        # is everyday driving, not what a ban or closure is set against)
        first = first_incident(worst, m["vehicle_class"], incident_types)
        if first is not None:
            row |= {"incident_answer": f"{first['event_type'].replace('_', '-')} {first['answer']}",
                    "incident_verdict": verdict(first, lo, hi)}
        rows.append(row)
    return pd.DataFrame(rows)


def first_incident(worst: pd.DataFrame, vehicle_class: str, incident_types=INCIDENT_TYPES):
    """The class's incident type whose tolerable reading comes first (unbracketed answers before bracketed
    ones, those by their central reading; not reached last).

    Parameters
    ----------
    worst : DataFrame
        :func:`.risk.worst_over` of the tolerable readings.
    vehicle_class : str
        The class.
    incident_types : sequence of str
        The incident event types.

    Returns
    -------
    Series or None
        Its row of ``worst`` (None: no incident type in it).
    """
    rows = worst[(worst["vehicle_class"] == vehicle_class) & worst["event_type"].isin(list(incident_types))]
    if rows.empty:
        return None
    order = {"not_bracketed": 0, "bracketed": 1, "not_reached": 2}

    def key(r):
        central = r["reading_central_mps"] if r["status_central"] == "bracketed" else 0.0
        return (order.get(r["status_central"], 3), float(central) if np.isfinite(central) else np.inf)

    return min((r for _, r in rows.iterrows()), key=key)


def unrestricted_rates(curves: pd.DataFrame, event_type: str = "protrusion",
                       below_mps: float = UNRESTRICTED_MEAN_MPS) -> pd.DataFrame:
    """Per class, the open road's rate of ``event_type`` at readings where no operator restricts anyone
    (bins ending at or below ``below_mps``), all directions pooled: practice implies it is rare.

    Parameters
    ----------
    curves : DataFrame
        :func:`.risk_study.risk_curves_from_sweep`.
    event_type : str
        The event type.
    below_mps : float
        The reading up to which nobody is restricted [m/s].

    Returns
    -------
    DataFrame
        ``vehicle_class``, ``count``, ``vehicle_km``, ``rate_per_mvkm`` with its Garwood ``_lo`` / ``_hi``
        (empty if no simulated bin lies that low).
    """
    from .rates import PER_MILLION, rate_with_interval

    c = curves[curves["speed_limit_kmh"].isna()] if "speed_limit_kmh" in curves.columns else curves
    c = c[(c["event_type"] == event_type) & (c["reading_hi_mps"] <= below_mps + 1e-9)]
    g = c.groupby("vehicle_class", as_index=False)[["count", "vehicle_km"]].sum()
    r, lo, hi = rate_with_interval(g["count"], g["vehicle_km"], scale=PER_MILLION)
    return g.assign(rate_per_mvkm=r, rate_per_mvkm_lo=lo, rate_per_mvkm_hi=hi)
