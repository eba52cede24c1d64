"""What a barrier layout does: counts per layout, events avoided per hour and per km of barrier, cost, and
the best subset of the site's barrier candidates for a given length.

Every layout runs with the same seeds (``barrier_layout`` is a treatment: common random numbers), so the same
vehicles meet the same turbulence and differences are the barriers' effect. Measures (:func:`layout_effects`):
events per counted hour of traffic at the study's wind, and per million vehicle-km in the gust zones, with
exact Poisson (Garwood) 95 % intervals; avoided events per hour against ``none`` and per km of barrier; the
barrier's capital cost (``cost_per_m``, configurable: default 2000 per metre, an assumption of the order of
bridge wind screens) and its annualised cost (capital recovery factor, 30 years at 4 %: assumptions).

The search (:func:`best_subset`) picks, among the site's barrier candidates, the subset of total length
<= L that avoids the most events. Each candidate's effect is measured by one run with every candidate built
(``all_candidates``) against ``none`` (:func:`candidate_effects`): the events inside its stretch **and
downstream of it over the drivers' re-trim length** (:func:`retrim_length_m`). A barrier changes the wind only
over its own stretch (site.Barrier: recovery inside its ends), but the drivers do not: a vehicle trimmed to the
sheltered wind meets the full wind again at the barrier's end and drifts until its driver has re-trimmed,
so a barrier's protrusions just past its end (and at its gaps) are its own. Each event is charged to the
nearest candidate upstream of it on its carriageway whose window reaches it (windows end where the next
candidate starts), so the effects still add up over the candidates; the subset is found exhaustively
(2^n, n <= 20) or greedily by avoided events per metre.
"""
from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from ...errors import ConfigError
from ...physics import default_driver
from ..rates import rate_with_interval
from .layouts import ALL_CANDIDATES

#: trim time constants a driver needs to re-trim after the wind changes (below 0.1 m of drift after 3:
#: docs/wind.md, barrier ends)
RETRIM_TIME_CONSTANTS = 3.0
#: speed at which the re-trim length is travelled where a class's speed is not given [km/h] (the default
#: network's limit)
RETRIM_SPEED_KMH = 100.0

#: barrier cost per metre of barrier (one carriageway side) [currency units]: assumption, the order of
#: magnitude of bridge wind screens; configurable in barriers.toml (study.cost_per_m) and on the CLI
DEFAULT_COST_PER_M = 2000.0
#: life and discount rate of the annualised cost: assumptions (typical appraisal values)
DEFAULT_LIFE_YEARS = 30
DEFAULT_DISCOUNT_RATE = 0.04


def annuity_factor(rate: float = DEFAULT_DISCOUNT_RATE, years: int = DEFAULT_LIFE_YEARS) -> float:
    """Capital recovery factor: the yearly cost of one unit of capital over ``years`` at ``rate``.

    Parameters
    ----------
    rate : float
        Discount rate r per year [-].
    years : int
        Life n [years].

    Returns
    -------
    float
        r / (1 - (1 + r)^-n), or 1/n at r = 0 [1/year].
    """
    return rate / (1.0 - (1.0 + rate) ** -years) if rate > 0 else 1.0 / years


def layout_effects(counts: pd.DataFrame, *, baseline: str = "none", cost_per_m: float = DEFAULT_COST_PER_M,
                   life_years: int = DEFAULT_LIFE_YEARS, discount_rate: float = DEFAULT_DISCOUNT_RATE,
                   event_types=("protrusion", "conflict")) -> pd.DataFrame:
    """Per-layout measures from a count table.

    ``counts``: one row per layout with ``layout``, ``barrier_m`` (total barrier length), ``hours`` (counted
    hours of traffic, summed over runs), ``vehicle_km`` (in the gust zones) and ``<event>_count``.

    Adds per event type: ``<e>_per_h`` with Garwood 95 % bounds ``_lo``/``_hi``; ``<e>_per_mvkm``;
    ``<e>_avoided_per_h`` = baseline per hour - layout per hour, with a conservative interval
    [lo_base - hi_layout, hi_base - lo_layout] (the two Garwood intervals combined as if independent, which
    over-states the spread of common-random-number differences); ``<e>_avoided_per_h_per_km`` = avoided per
    hour / barrier km; and the cost columns ``capital_cost`` = barrier_m x cost_per_m, ``annual_cost`` =
    capital x annuity factor, ``capital_per_<e>_avoided_per_h`` = capital / avoided per hour (NaN where
    nothing is avoided).

    Parameters
    ----------
    counts : DataFrame
        :func:`count_table`.
    baseline : str
        The layout the others are compared against.
    cost_per_m : float
        Barrier cost per metre [currency units/m].
    life_years : int
        Life of the annualised cost [years].
    discount_rate : float
        Discount rate of the annualised cost [-/year].
    event_types : sequence of str
        The event types measured (each needs a ``<e>_count`` column).

    Returns
    -------
    DataFrame
        ``counts`` with the columns above, one row per layout.
    """
    out = counts.copy().set_index("layout")
    for e in event_types:
        k = out[f"{e}_count"].to_numpy(float)
        r, lo, hi = rate_with_interval(k, out["hours"].to_numpy(float))
        out[f"{e}_per_h"], out[f"{e}_per_h_lo"], out[f"{e}_per_h_hi"] = r, lo, hi
        out[f"{e}_per_mvkm"] = rate_with_interval(k, out["vehicle_km"].to_numpy(float), scale=1e6)[0]
    out["barrier_km"] = out["barrier_m"] / 1000.0
    out["capital_cost"] = out["barrier_m"] * float(cost_per_m)
    out["annual_cost"] = out["capital_cost"] * annuity_factor(discount_rate, life_years)
    if baseline in out.index:
        b = out.loc[baseline]
        for e in event_types:
            av = b[f"{e}_per_h"] - out[f"{e}_per_h"]
            out[f"{e}_avoided_per_h"] = av
            out[f"{e}_avoided_per_h_lo"] = b[f"{e}_per_h_lo"] - out[f"{e}_per_h_hi"]
            out[f"{e}_avoided_per_h_hi"] = b[f"{e}_per_h_hi"] - out[f"{e}_per_h_lo"]
            with np.errstate(divide="ignore", invalid="ignore"):
                out[f"{e}_avoided_per_h_per_km"] = np.where(out["barrier_km"] > 0, av / out["barrier_km"], np.nan)
                out[f"capital_per_{e}_avoided_per_h"] = np.where(av > 0, out["capital_cost"] / av, np.nan)
    return out.reset_index()


def count_table(runs: pd.DataFrame, events: pd.DataFrame, exposure: pd.DataFrame, lengths_m: dict,
                event_types=("protrusion", "conflict")) -> pd.DataFrame:
    """The count table of :func:`layout_effects` from a sweep's runs, events and exposure.

    Parameters
    ----------
    runs, events, exposure : DataFrame
        :func:`~.study.load_results` (each with a ``layout`` column; runs with ``counted_h``).
    lengths_m : dict
        Layout name -> its total barrier length [m]; one row per entry.
    event_types : sequence of str
        The event types counted.

    Returns
    -------
    DataFrame
        ``layout``, ``runs``, ``barrier_m``, ``hours``, ``vehicle_km``, ``<e>_count`` and
        ``conflict_contact_count``.
    """
    rows = []
    for name in lengths_m:
        r = runs[runs["layout"] == name]
        row = {"layout": name, "runs": len(r), "barrier_m": float(lengths_m[name]), "hours": float(r["counted_h"].sum()),
               "vehicle_km": float(exposure.loc[exposure["layout"] == name, "vehicle_km"].sum())}
        for e in event_types:
            row[f"{e}_count"] = int(((events["layout"] == name) & (events["event_type"] == e)).sum())
        row["conflict_contact_count"] = int(((events["layout"] == name) & (events["event_type"] == "conflict")
                                             & (events["conflict_kind"] == "contact")).sum())
        rows.append(row)
    return pd.DataFrame(rows)


def retrim_length_m(vehicle_class: str, speed_kmh: float = RETRIM_SPEED_KMH,
                    time_constants: float = RETRIM_TIME_CONSTANTS) -> float:
    """How far a class's driver travels while re-trimming after the wind changes (a barrier's end).

    Parameters
    ----------
    vehicle_class : str
        A vehicle class (its default driver's trim time constant T_i).
    speed_kmh : float
        The speed [km/h].
    time_constants : float
        Trim time constants needed [-].

    Returns
    -------
    float
        time_constants x T_i x speed [m] (0 for a driver without trim).
    """
    return float(time_constants * default_driver(vehicle_class).trim_time_constant_s * speed_kmh / 3.6)


def _charged_to(events: pd.DataFrame, candidates, retrim_m: dict, default_m: float) -> np.ndarray:
    """For each event, the index of the candidate it is charged to (-1: none; module docstring)."""
    out = np.full(len(events), -1)
    direction = events["direction"].astype(str).to_numpy()
    chainage = events["chainage_m"].to_numpy(float)
    reach = np.array([retrim_m.get(str(c), default_m) for c in events.get("vehicle_class", pd.Series([""] * len(events)))],
                     dtype=float) if len(events) else np.zeros(0)
    by_cw: dict = {}
    for i, c in enumerate(candidates):
        by_cw.setdefault(c.carriageway, []).append(i)
    for cw, idx in by_cw.items():
        idx = sorted(idx, key=lambda i: candidates[i].start_chainage_m)
        on = direction == cw
        for k, i in enumerate(idx):
            c = candidates[i]
            stop = candidates[idx[k + 1]].start_chainage_m if k + 1 < len(idx) else np.inf
            inside = on & (chainage >= c.start_chainage_m) & (chainage <= c.end_chainage_m)
            downstream = on & (chainage > c.end_chainage_m) & (chainage <= np.minimum(c.end_chainage_m + reach, stop)) \
                & (chainage < stop)
            out[inside | downstream] = i
    return out


def candidate_effects(events: pd.DataFrame, site, hours_none: float, hours_all: float, *,
                      baseline: str = "none", measured: str = ALL_CANDIDATES,
                      event_types=("protrusion", "conflict"), retrim_m: dict | None = None) -> pd.DataFrame:
    """Each candidate's avoided events per hour, charged with what changes downstream of it: the events
    inside its stretch and over the drivers' re-trim length past its end (module docstring), by carriageway
    = ``direction`` and ``chainage_m``, in the baseline runs minus those in the all-candidates runs.

    Parameters
    ----------
    events : DataFrame
        Events with ``layout``, ``event_type``, ``direction``, ``chainage_m`` and ``vehicle_class``.
    site : Site
        The site and its barrier candidates.
    hours_none : float
        Counted hours of the baseline runs [h].
    hours_all : float
        Counted hours of the all-candidates runs [h].
    baseline : str
        The layout without barriers.
    measured : str
        The layout with every candidate built.
    event_types : sequence of str
        The event types counted.
    retrim_m : dict, optional
        Class -> re-trim length [m] (default :func:`retrim_length_m` of each class in ``events`` at
        :data:`RETRIM_SPEED_KMH`; the longest of them for an event without a class).

    Returns
    -------
    DataFrame
        One row per candidate: its stretch, ``downstream_m`` (the longest re-trim window used past its end,
        cut at the next candidate), ``<e>_without`` / ``<e>_with`` (charged events), ``<e>_inside_without`` /
        ``<e>_inside_with`` (inside the stretch only) and ``<e>_avoided_per_h``.
    """
    candidates = list(site.barrier_candidates)
    if retrim_m is None:
        retrim_m = {}
        for cls in sorted(set(events["vehicle_class"].astype(str))) if "vehicle_class" in events else []:
            try:
                retrim_m[cls] = retrim_length_m(cls)
            except (ConfigError, KeyError, FileNotFoundError, ValueError):
                continue
    default_m = max(retrim_m.values()) if retrim_m else 0.0
    charged = _charged_to(events, candidates, retrim_m, default_m)
    rows = []
    for i, c in enumerate(candidates):
        same = [o for o in candidates if o.carriageway == c.carriageway and o.start_chainage_m > c.start_chainage_m]
        stop = min((o.start_chainage_m for o in same), default=np.inf)
        row = {"candidate": c.name, "carriageway": c.carriageway, "start_chainage_m": c.start_chainage_m,
               "end_chainage_m": c.end_chainage_m, "length_m": c.length_m,
               "downstream_m": float(max(0.0, min(default_m, stop - c.end_chainage_m)))}
        inside = (events["direction"] == c.carriageway) & (events["chainage_m"] >= c.start_chainage_m) & \
                 (events["chainage_m"] <= c.end_chainage_m)
        for e in event_types:
            is_e = (events["event_type"] == e).to_numpy()
            mine = is_e & (charged == i)
            k0 = int((mine & (events["layout"] == baseline).to_numpy()).sum())
            k1 = int((mine & (events["layout"] == measured).to_numpy()).sum())
            row[f"{e}_without"] = k0
            row[f"{e}_with"] = k1
            row[f"{e}_inside_without"] = int((inside & is_e & (events["layout"] == baseline)).sum())
            row[f"{e}_inside_with"] = int((inside & is_e & (events["layout"] == measured)).sum())
            row[f"{e}_avoided_per_h"] = (k0 / hours_none if hours_none > 0 else np.nan) - \
                                        (k1 / hours_all if hours_all > 0 else np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def best_subset(items: pd.DataFrame, length_m: float, value: str, *, tie_break: str | None = None,
                method: str = "auto") -> dict:
    """The subset of ``items`` of total length <= ``length_m`` with the largest summed ``value`` (ties: the
    larger ``tie_break`` sum, then the shorter). Items with value <= 0 are never worth building.

    Parameters
    ----------
    items : DataFrame
        Rows with ``candidate``, ``length_m`` [m] and the column ``value``.
    length_m : float
        The largest total length [m].
    value : str
        The column summed (e.g. ``conflict_avoided_per_h``).
    tie_break : str, optional
        The column that breaks ties.
    method : {"auto", "exhaustive", "greedy"}
        "exhaustive": all 2^n subsets (exact); "greedy": by value per metre, skipping items that no longer
        fit (fast, not always optimal); "auto": exhaustive for n <= 20.

    Returns
    -------
    dict
        ``candidates`` (names), ``length_m``, ``value``, ``tie_break`` (the sums) and ``method`` used.
    """
    rows = items.reset_index(drop=True)
    n = len(rows)
    lengths = rows["length_m"].to_numpy(float)
    vals = rows[value].to_numpy(float)
    ties = rows[tie_break].to_numpy(float) if tie_break else np.zeros(n)
    if method == "auto":
        method = "exhaustive" if n <= 20 else "greedy"
    best = ((), 0.0, 0.0, 0.0)
    if method == "exhaustive":
        for r in range(1, n + 1):
            for combo in itertools.combinations(range(n), r):
                idx = list(combo)
                total = lengths[idx].sum()
                if total > length_m + 1e-9 or np.any(vals[idx] <= 0):
                    continue
                key = (vals[idx].sum(), ties[idx].sum(), -total)
                if key > (best[1], best[2], -best[3]):
                    best = (tuple(combo), key[0], key[1], total)
    elif method == "greedy":
        order = sorted(range(n), key=lambda i: (-(vals[i] / lengths[i]) if lengths[i] > 0 else -np.inf, i))
        chosen, total = [], 0.0
        for i in order:
            if vals[i] > 0 and total + lengths[i] <= length_m + 1e-9:
                chosen.append(i)
                total += lengths[i]
        best = (tuple(sorted(chosen)), float(vals[chosen].sum()) if chosen else 0.0,
                float(ties[chosen].sum()) if chosen else 0.0, total)
    else:
        raise ConfigError("method", method, "'exhaustive', 'greedy' or 'auto'")
    return {"candidates": [str(rows.loc[i, "candidate"]) for i in best[0]], "length_m": float(best[3]),
            "value": float(best[1]), "tie_break": float(best[2]), "method": method}
