"""The storm replay's timeline: which rule state was in force when each event happened.

From the policy log of a run (``run.json``'s ``policy_log``: time, rule, on/off, reading) the rules'
intervals in force (:func:`rule_intervals`), the rule state at any time (:func:`regime_at`: open, speed
limit, ban, closed, or reopened after the last action), each event with the state and the last action
before it (:func:`align_events`), and the events per hour in each state (:func:`regime_summary`).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .rates import rate_with_interval


def rule_intervals(actions: pd.DataFrame, end_s: float) -> pd.DataFrame:
    """Intervals in which each rule was in force, from a policy log.

    A rule switched on and never off stays in force to ``end_s``.

    Parameters
    ----------
    actions : pandas.DataFrame
        The policy log (``time_s``, ``rule``, ``on``).
    end_s : float
        The run's end [s].

    Returns
    -------
    pandas.DataFrame
        ``rule``, ``start_s``, ``end_s``, ``reopened`` (False when still in force at the end).
    """
    rows = []
    if len(actions):
        for rule, g in actions.sort_values("time_s", kind="stable").groupby("rule", sort=False):
            start = None
            for _, a in g.iterrows():
                if bool(a["on"]) and start is None:
                    start = float(a["time_s"])
                elif not bool(a["on"]) and start is not None:
                    rows.append({"rule": rule, "start_s": start, "end_s": float(a["time_s"]), "reopened": True})
                    start = None
            if start is not None:
                rows.append({"rule": rule, "start_s": start, "end_s": float(end_s), "reopened": False})
    return pd.DataFrame(rows, columns=["rule", "start_s", "end_s", "reopened"])


def regime_at(times_s, intervals: pd.DataFrame) -> np.ndarray:
    """The rule state at each time: the rules in force joined by "+" (``closure`` first), or "open" before
    the first action and "reopened" after the last rule was lifted.

    Parameters
    ----------
    times_s : array_like of float
        Times [s].
    intervals : pandas.DataFrame
        :func:`rule_intervals`.

    Returns
    -------
    ndarray of str
    """
    t = np.asarray(times_s, dtype=float)
    out = np.empty(t.shape, dtype=object)
    first = intervals["start_s"].min() if len(intervals) else math.inf
    for i, ti in enumerate(t.ravel()):
        active = sorted(intervals.loc[(intervals["start_s"] <= ti) & (ti < intervals["end_s"]), "rule"].unique(),
                        key=lambda r: (r != "closure", r))
        out.ravel()[i] = "+".join(active) if active else ("open" if ti < first else "reopened")
    return out


def align_events(events: pd.DataFrame, actions: pd.DataFrame, end_s: float) -> pd.DataFrame:
    """Each event (``start_time_s``) with the rule state in force (``regime``), the last action before it
    (``last_action``: "rule on/off" or "none") and the time since that action (``since_action_s``).

    Parameters
    ----------
    events : pandas.DataFrame
        The run's events (``events.parquet``).
    actions : pandas.DataFrame
        The policy log.
    end_s : float
        The run's end [s].

    Returns
    -------
    pandas.DataFrame
        The events with the three columns added.
    """
    ev = events.copy()
    iv = rule_intervals(actions, end_s)
    ev["regime"] = regime_at(ev["start_time_s"].to_numpy(float), iv) if len(ev) else []
    acts = actions.sort_values("time_s", kind="stable") if len(actions) else actions
    last, since = [], []
    for t in ev["start_time_s"].to_numpy(float):
        before = acts[acts["time_s"] <= t] if len(acts) else acts
        if len(before):
            a = before.iloc[-1]
            last.append(f"{a['rule']} {'on' if bool(a['on']) else 'off'}")
            since.append(t - float(a["time_s"]))
        else:
            last.append("none")
            since.append(np.nan)
    ev["last_action"], ev["since_action_s"] = last, since
    return ev


def regime_summary(aligned: pd.DataFrame, actions: pd.DataFrame, start_s: float, end_s: float,
                   event_types=("protrusion", "conflict", "lift_off", "sideslip")) -> pd.DataFrame:
    """Per rule state: its total duration (between ``start_s`` and ``end_s``), the events of each type in it
    and their rate per hour with exact Poisson 95 % intervals.

    Parameters
    ----------
    aligned : pandas.DataFrame
        :func:`align_events`.
    actions : pandas.DataFrame
        The policy log.
    start_s, end_s : float
        The counted time [s] (the storm's start on SUMO's clock, the run's end).
    event_types : sequence of str
        The event types counted.

    Returns
    -------
    pandas.DataFrame
        ``regime``, ``duration_h`` and per type ``{type}_count``, ``{type}_per_h`` and its interval
        ``_lo`` / ``_hi``.
    """
    iv = rule_intervals(actions, end_s)
    grid = np.arange(start_s, end_s, 1.0) + 0.5  # 1-s resolution of the durations
    regimes = regime_at(grid, iv)
    rows = []
    for reg in dict.fromkeys(list(regimes) + list(aligned.get("regime", []))):
        hours = float(np.sum(regimes == reg)) / 3600.0
        row = {"regime": reg, "duration_h": hours}
        for e in event_types:
            k = int(((aligned["regime"] == reg) & (aligned["event_type"] == e)).sum()) if len(aligned) else 0
            r, lo, hi = rate_with_interval(k, hours)
            row |= {f"{e}_count": k, f"{e}_per_h": float(r), f"{e}_per_h_lo": float(lo), f"{e}_per_h_hi": float(hi)}
        rows.append(row)
    return pd.DataFrame(rows)
