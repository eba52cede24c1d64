"""Risk curves: event rates by vehicle class, event type and anemometer reading, from a sweep's dataset.

A risk curve is a tidy table, one row per (vehicle class, event type, reading bin[, feature kind]) with the
count, the exposure (vehicle-km and passages), the rate per million vehicle-km and per passage and the
Garwood interval of each (:mod:`.rates`). Every (class, bin) that has exposure gets a row for every event
type, so zero counts appear with their (non-zero) upper bounds instead of vanishing.

Readings are the anemometer's 10-minute means (docs/glossary.md: thresholds refer to anemometer readings); the
sweep's ``U10`` is carried as a second axis (``u10_mps``) where the runs table is given.

Caveat carried into every report: in the coupling's fast mode no neighbour reacts to a protruding vehicle,
so conflict rates are unmitigated upper bounds.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..coupling.events import EVENT_TYPES as COUPLING_EVENT_TYPES
from .rates import (BRACKETED, NO_DATA, NOT_BRACKETED, NOT_REACHED, PER_MILLION, Crossing, bracketed_crossing,
                    rate_with_interval)

#: event types of docs/glossary.md ("Events") as the coupling writes them
EVENT_TYPES = COUPLING_EVENT_TYPES
#: the columns read from the events table (one place to change if the coupling's names differ)
EVENT_COLUMNS = {"class": "vehicle_class", "type": "event_type", "reading": "anemometer_mean_mps",
                 "conflict_kind": "conflict_kind", "feature": "feature_kind"}
#: the columns read from the exposure table
EXPOSURE_COLUMNS = {"class": "vehicle_class", "reading": "anemometer_mean_mps", "vehicle_km": "vehicle_km",
                    "passages": "passages", "feature": "feature_kind"}
#: the caveat of conflict rates from the fast coupling mode
FAST_MODE_CAVEAT = ("Conflicts from the fast coupling mode are unmitigated upper bounds: no neighbouring "
                    "vehicle reacts to a protruding one.")


def _bin(values, edges):
    idx = np.digitize(np.asarray(values, dtype=float), edges) - 1
    idx[(idx < 0) | (idx >= len(edges) - 1)] = -1
    return idx


def risk_curves(events: pd.DataFrame, exposure: pd.DataFrame, reading_edges_mps, *,
                event_types=EVENT_TYPES, by_feature: bool = False, split_conflicts: bool = True,
                confidence: float = 0.95) -> pd.DataFrame:
    """Rates by vehicle class, event type and anemometer-reading bin, with Garwood intervals.

    Parameters
    ----------
    events, exposure : DataFrame
        A sweep's tables (:func:`crosswind_traci.sweep.read_table`) or one run's; columns as in
        ``EVENT_COLUMNS`` / ``EXPOSURE_COLUMNS``.
    reading_edges_mps : array_like
        Edges of the reading bins [m/s]; readings outside them are left out (and counted in the
        ``attrs['outside_bins']`` of the result). The coupling writes exposure in 2 m/s reading bins
        (labelled by their centres): use edges on multiples of 2 m/s so that an event and the exposure of
        its bin cannot be split.
    event_types : sequence of str
        Event types to report (each gets a row even with no events).
    by_feature : bool
        Also split by feature kind (both tables need a ``feature_kind`` column).
    split_conflicts : bool
        Add ``conflict_contact`` and ``conflict_near_miss`` rows (needs ``conflict_kind``).
    confidence : float
        Two-sided confidence level of the intervals.

    Returns
    -------
    DataFrame
        Columns: vehicle_class, event_type, [feature_kind], reading_lo_mps, reading_hi_mps, reading_mps
        (bin centre), count, vehicle_km, passages, rate_per_mvkm, rate_per_mvkm_lo, rate_per_mvkm_hi,
        rate_per_passage, rate_per_passage_lo, rate_per_passage_hi.
    """
    edges = np.asarray(reading_edges_mps, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("reading_edges_mps must be increasing with at least two edges")
    ec, xc = EVENT_COLUMNS, EXPOSURE_COLUMNS
    keys = ["vehicle_class"] + (["feature_kind"] if by_feature else [])
    ex = pd.DataFrame({"vehicle_class": exposure[xc["class"]].astype(str).to_numpy(),
                       "bin": _bin(exposure[xc["reading"]], edges),
                       "vehicle_km": exposure[xc["vehicle_km"]].astype(float).to_numpy(),
                       "passages": exposure[xc["passages"]].astype(float).to_numpy()})
    if by_feature:
        ex["feature_kind"] = exposure[xc["feature"]].astype(str).to_numpy()
    outside = {"exposure_vehicle_km": float(ex.loc[ex["bin"] < 0, "vehicle_km"].sum())}
    ex = ex[ex["bin"] >= 0].groupby(keys + ["bin"], as_index=False)[["vehicle_km", "passages"]].sum()

    types = list(event_types)
    ev = pd.DataFrame({"vehicle_class": events[ec["class"]].astype(str).to_numpy() if len(events) else [],
                       "event_type": events[ec["type"]].astype(str).to_numpy() if len(events) else [],
                       "bin": _bin(events[ec["reading"]], edges) if len(events) else np.array([], int)})
    if by_feature:
        ev["feature_kind"] = events[ec["feature"]].astype(str).to_numpy() if len(events) else []
    if split_conflicts and len(events) and ec["conflict_kind"] in events.columns:
        kind = events[ec["conflict_kind"]].astype(str).to_numpy()
        extra = ev[(ev["event_type"] == "conflict").to_numpy()].copy()
        extra["event_type"] = "conflict_" + kind[(ev["event_type"] == "conflict").to_numpy()]
        ev = pd.concat([ev, extra], ignore_index=True)
    if split_conflicts and "conflict" in types:
        types += [t for t in ("conflict_contact", "conflict_near_miss") if t not in types]
    outside["events"] = int((ev["bin"] < 0).sum())
    ev = ev[(ev["bin"] >= 0) & ev["event_type"].isin(types)]
    counts = ev.groupby(keys + ["event_type", "bin"]).size().rename("count").reset_index()

    grid = ex.merge(pd.DataFrame({"event_type": types}), how="cross")
    table = grid.merge(counts, on=keys + ["event_type", "bin"], how="left")
    orphan = counts.merge(ex[keys + ["bin"]], on=keys + ["bin"], how="left", indicator=True)
    outside["events_without_exposure"] = int(orphan.loc[orphan["_merge"] == "left_only", "count"].sum())
    table["count"] = table["count"].fillna(0).astype(int)
    b = table["bin"].to_numpy()
    table["reading_lo_mps"] = edges[b]
    table["reading_hi_mps"] = edges[b + 1]
    table["reading_mps"] = 0.5 * (edges[b] + edges[b + 1])
    r, lo, hi = rate_with_interval(table["count"], table["vehicle_km"], confidence, PER_MILLION)
    table["rate_per_mvkm"], table["rate_per_mvkm_lo"], table["rate_per_mvkm_hi"] = r, lo, hi
    r, lo, hi = rate_with_interval(table["count"], table["passages"], confidence)
    table["rate_per_passage"], table["rate_per_passage_lo"], table["rate_per_passage_hi"] = r, lo, hi
    cols = keys[:1] + ["event_type"] + keys[1:] + ["reading_lo_mps", "reading_hi_mps", "reading_mps", "count",
                                                    "vehicle_km", "passages", "rate_per_mvkm", "rate_per_mvkm_lo",
                                                    "rate_per_mvkm_hi", "rate_per_passage", "rate_per_passage_lo",
                                                    "rate_per_passage_hi"]
    table = table[cols].sort_values(keys[:1] + ["event_type"] + keys[1:] + ["reading_mps"]).reset_index(drop=True)
    table.attrs["outside_bins"] = outside
    table.attrs["confidence"] = confidence
    return table


def tolerable_readings(curves: pd.DataFrame, tolerable_per_mvkm: float, *, event_type: str = "protrusion",
                       by=(), cautious: bool = True) -> pd.DataFrame:
    """Per class (and per value of the ``by`` columns), the reading at which the rate of ``event_type`` first
    reaches a tolerable level, with its interval and whether the simulated readings bracket it.

    The central reading is where the rate crosses the level; its 95 % interval runs from where the Garwood
    upper bound crosses it (``reading_cautious_mps``: the lowest reading at which the rate *may* reach the
    level) to where the lower bound does (``reading_optimistic_mps``). Each comes with a status of
    :func:`.rates.bracketed_crossing`: a rate already at or above the level at the lowest simulated reading is
    ``not_bracketed`` (the answer is "below that reading", never a threshold) and its reading is NaN.

    Parameters
    ----------
    curves : DataFrame
        :func:`risk_curves` (bins pooled over any grouping not named in ``by``).
    tolerable_per_mvkm : float
        The tolerable rate [per million vehicle-km].
    event_type : str
        The event type.
    by : sequence of str
        More columns of ``curves`` that get readings of their own (e.g. ``("wind_direction_deg",)``).
    cautious : bool
        Also the interval's ends (otherwise NaN).

    Returns
    -------
    DataFrame
        One row per class (and ``by`` value): ``reading_central_mps``, ``reading_cautious_mps``,
        ``reading_optimistic_mps`` [m/s], their ``status_*``, the simulated readings that bracket the central
        crossing ``bracket_below_mps`` / ``bracket_above_mps`` and whether it is ``resolved`` (interpolated
        between positive rates; :class:`.rates.Crossing`), ``answer`` (the central reading or "not bracketed:
        below X m/s" in words), ``min_reading_simulated_mps``, ``max_reading_simulated_mps`` [m/s] and
        ``exposure_vehicle_km``.
    """
    rows = []
    keys = ["vehicle_class", *by]
    sub = curves[curves["event_type"] == event_type]
    confidence = curves.attrs.get("confidence", 0.95)
    for key, g in sub.groupby(keys):
        key = key if isinstance(key, tuple) else (key,)
        g = g.groupby("reading_mps", as_index=False)[["count", "vehicle_km"]].sum().sort_values("reading_mps")
        g = g[g["vehicle_km"] > 0]
        u = g["reading_mps"].to_numpy(float)
        rate, lo, hi = rate_with_interval(g["count"], g["vehicle_km"], confidence, PER_MILLION)
        central = bracketed_crossing(u, rate, tolerable_per_mvkm)
        nan = Crossing(float("nan"), NO_DATA)
        upper = bracketed_crossing(u, hi, tolerable_per_mvkm) if cautious else nan
        lower = bracketed_crossing(u, lo, tolerable_per_mvkm) if cautious else nan
        rows.append({**dict(zip(keys, key)), "event_type": event_type, "tolerable_per_mvkm": tolerable_per_mvkm,
                     "reading_central_mps": central.reading_mps, "status_central": central.status,
                     "bracket_below_mps": central.below_mps, "bracket_above_mps": central.above_mps,
                     "resolved": central.resolved,
                     "reading_cautious_mps": upper.reading_mps, "status_cautious": upper.status,
                     # the optimistic end of a crossing with no event below it is the reading above it
                     "reading_optimistic_mps": lower.reading_mps if lower.resolved else lower.above_mps,
                     "status_optimistic": lower.status,
                     "answer": central.text(),
                     "min_reading_simulated_mps": float(u.min()) if u.size else np.nan,
                     "max_reading_simulated_mps": float(u.max()) if u.size else np.nan,
                     "exposure_vehicle_km": float(g["vehicle_km"].sum())})
    return pd.DataFrame(rows)


def interval_text(row) -> str:
    """The 95 % interval of a :func:`tolerable_readings` row in words, e.g. ``"14.2-19.0 m/s"``,
    ``"below 5 m/s to 19.0 m/s"``, ``"14.2 m/s to above 30 m/s"``.

    Parameters
    ----------
    row : mapping
        One row of :func:`tolerable_readings`.

    Returns
    -------
    str
    """
    def end(value, status):
        if status == BRACKETED:
            return f"{value:.1f}"
        if status == NOT_BRACKETED:
            return f"below {row['min_reading_simulated_mps']:g}"
        if status == NOT_REACHED:
            return f"above {row['max_reading_simulated_mps']:g}"
        return "?"

    a = end(row["reading_cautious_mps"], row["status_cautious"])
    b = end(row["reading_optimistic_mps"], row["status_optimistic"])
    return f"{a}-{b} m/s" if a[0].isdigit() and b[0].isdigit() else f"{a} to {b} m/s"


def worst_over(tolerable: pd.DataFrame, column: str = "wind_direction_deg") -> pd.DataFrame:
    """Per class and event type, the worst of the rows that differ in ``column`` (e.g. over directions):
    not bracketed if any is (the answer lies below that row's lowest reading), else the lowest bracketed
    central reading, else not reached.

    Parameters
    ----------
    tolerable : DataFrame
        :func:`tolerable_readings` with ``by=(column,)``.
    column : str
        The column the worst is taken over.

    Returns
    -------
    DataFrame
        The chosen row of each (class, event type), with ``worst_<column>`` naming where it is and
        ``interval`` (:func:`interval_text`).
    """
    rows = []
    for _, g in tolerable.groupby(["vehicle_class", "event_type"], sort=False):
        bad = g[g["status_central"] == NOT_BRACKETED]
        ok = g[g["status_central"] == BRACKETED]
        if len(bad):
            pick = bad.sort_values("min_reading_simulated_mps").iloc[0]  # the tightest "below"
        elif len(ok):
            pick = ok.sort_values("reading_central_mps").iloc[0]
        else:
            pick = g.sort_values("max_reading_simulated_mps").iloc[0]
        row = pick.to_dict()
        if column in row:
            row[f"worst_{column}"] = row.pop(column)
        row["interval"] = interval_text(pick)
        rows.append(row)
    return pd.DataFrame(rows)
