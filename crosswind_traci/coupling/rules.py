"""Operating rules on an anemometer reading: the rule types, how a rule switches, what the operator reads.

A policy (:class:`Policy`) is a set of rules on one anemometer reading (the 10-minute mean or the 3-s gust;
docs/glossary.md, "anemometer reading"): speed limits (:class:`SpeedLimit`), bans of vehicle classes
(:class:`Ban`) and a full closure (:class:`Closure`). Each rule switches on when the reading reaches
``threshold_mps`` and off when it falls below ``release_mps`` (hysteresis), never before ``min_duration_s``
after it switched on (:class:`RuleState`, the one state machine). The operator sees the reading averaged over
``averaging_s`` and ``lag_s`` late (:func:`operator_reading`).

The same types serve the coupling (the scenario's ``[policy]``, applied inside SUMO by
:class:`~crosswind_traci.coupling.policy.PolicyController`) and the studies (a policy evaluated on a series
of readings: :func:`rule_active`); operators' named policies are in
:mod:`~crosswind_traci.coupling.policy_library`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Rule:
    """A threshold rule with hysteresis and a minimum duration, on the anemometer reading.

    Attributes
    ----------
    threshold_mps : float
        The rule switches on when the reading reaches it [m/s].
    release_mps : float or None
        It switches off when the reading falls below it [m/s] (<= threshold); None: at the threshold (no
        hysteresis).
    min_duration_s : float
        It stays on at least this long [s] (assumption where a source gives none: one 10-minute window, so
        a rule does not flicker with the reading it acts on).
    """

    threshold_mps: float
    release_mps: float | None = None
    min_duration_s: float = 600.0

    @property
    def release(self) -> float:
        """The release level in force [m/s] (the threshold when ``release_mps`` is None)."""
        return self.threshold_mps if self.release_mps is None else self.release_mps

    def record(self) -> dict:
        """The rule as ``run.json`` records it: every kind of rule with the same keys (``speed_kmh`` None
        and ``classes`` empty where they do not apply)."""
        return {"threshold_mps": self.threshold_mps, "release_mps": self.release,
                "min_duration_s": self.min_duration_s, "speed_kmh": None, "classes": []}


@dataclass(frozen=True)
class SpeedLimit(Rule):
    """A posted speed limit ``speed_kmh`` [km/h] on the zones' edges while the rule is on."""

    speed_kmh: float = 80.0

    def record(self) -> dict:
        """The rule as ``run.json`` records it (see :meth:`Rule.record`)."""
        return {**super().record(), "speed_kmh": self.speed_kmh}


@dataclass(frozen=True)
class Ban(Rule):
    """A ban of vehicle classes while the rule is on: class names, or (in the policy library) groups
    (``high_sided``, ``bus``, ``all``: :func:`~crosswind_traci.coupling.policy_library.resolve_classes`)."""

    classes: tuple = ()

    def record(self) -> dict:
        """The rule as ``run.json`` records it (see :meth:`Rule.record`)."""
        return {**super().record(), "classes": list(self.classes)}


@dataclass(frozen=True)
class Closure(Rule):
    """A full closure while the rule is on.

    Attributes
    ----------
    detour_length_m : float
        Length of the detour each diverted vehicle takes [m] (assumption: a detour over the parallel local
        road of a mountain expressway, no site data; recorded, not simulated).
    detour_delay_s : float
        Extra travel time of the detour per vehicle [s] (assumption).
    hold : bool
        The studies' alternative to a detour: vehicles wait at the closure until it reopens.
    """

    detour_length_m: float = 10_000.0
    detour_delay_s: float = 600.0
    hold: bool = False

    def record(self) -> dict:
        """The rule as ``run.json`` records it (see :meth:`Rule.record`)."""
        return {**super().record(), "detour_length_m": self.detour_length_m, "detour_delay_s": self.detour_delay_s}


@dataclass(frozen=True)
class Policy:
    """An operating rule set on one anemometer reading.

    Attributes
    ----------
    name, description : str
        The policy's name and what it does, in words.
    reading : {"mean", "gust"}
        The reading the rules act on: the mean over ``averaging_s`` or the 3-s gust in it.
    lag_s : float
        Time from the end of the reading's window to the rule's action [s] (assumption: one minute from the
        mast to the operator's sign or barrier).
    speed_limits : tuple of SpeedLimit
    bans : tuple of Ban
    closure : Closure or None
    source : str
        Where the thresholds come from (the policy library's citations).
    averaging_s : float
        Length of the reading's window [s] (docs/glossary.md: thresholds refer to the 10-minute mean).
    anemometer : str or None
        The site anemometer read; None: the site's first.
    """

    name: str = "custom"
    description: str = ""
    reading: str = "mean"
    lag_s: float = 60.0
    speed_limits: tuple = ()
    bans: tuple = ()
    closure: Closure | None = None
    source: str = ""
    averaging_s: float = 600.0
    anemometer: str | None = None

    @property
    def active(self) -> bool:
        """Whether the policy has any rule."""
        return bool(self.speed_limits or self.bans or self.closure)

    def with_lag(self, lag_s: float) -> "Policy":
        """The same policy with another lag.

        Parameters
        ----------
        lag_s : float
            The new lag [s].

        Returns
        -------
        Policy
        """
        return replace(self, lag_s=float(lag_s))

    def record(self) -> dict:
        """The policy as ``run.json`` records it (the scenario's ``[policy]`` fields)."""
        return {"anemometer": self.anemometer, "reading": self.reading, "averaging_s": self.averaging_s,
                "lag_s": self.lag_s, "speed_limits": [r.record() for r in self.speed_limits],
                "bans": [r.record() for r in self.bans],
                "closure": self.closure.record() if self.closure is not None else None}


class RuleState:
    """Whether one rule is in force: the operator's state machine.

    The rule switches on at the first reading >= ``threshold_mps``; once on, it switches off at the first
    reading < ``release_mps`` at least ``min_duration`` after it switched on. A NaN reading (none yet)
    changes nothing.

    Parameters
    ----------
    rule : Rule
        Its threshold and release.
    min_duration : float, optional
        The minimum duration in the unit of the clock passed to :meth:`update` (default: the rule's
        ``min_duration_s``, for a clock in seconds; a series passes it in steps).

    Attributes
    ----------
    active : bool
        The rule is in force.
    since : float
        When it last switched on (clock units).
    """

    def __init__(self, rule: Rule, min_duration: float | None = None):
        self.rule = rule
        self.threshold_mps = rule.threshold_mps
        self.release_mps = rule.release
        self.min_duration = rule.min_duration_s if min_duration is None else min_duration
        self.active = False
        self.since = -math.inf

    def update(self, reading_mps: float, now: float) -> bool | None:
        """Take one reading.

        Parameters
        ----------
        reading_mps : float
            The reading the rule sees now [m/s].
        now : float
            The clock (seconds, or steps of a series), increasing.

        Returns
        -------
        bool or None
            True: switched on now; False: switched off now; None: no change.
        """
        if not self.active:
            if reading_mps >= self.threshold_mps:
                self.active, self.since = True, now
                return True
        elif now - self.since >= self.min_duration and reading_mps < self.release_mps:
            self.active = False
            return False
        return None


def rule_active(reading_mps, step_s: float, rule: Rule, lag_s: float = 0.0):
    """Whether a rule is in force at each step of a reading series (:class:`RuleState` over the series).

    The rule sees the reading ``lag_s`` late (rounded to whole steps; before the first reading it sees the
    first). Its minimum duration is rounded up to whole steps.

    Parameters
    ----------
    reading_mps : array_like
        Readings at a constant time step [m/s].
    step_s : float
        The time step [s].
    rule : Rule
        The rule.
    lag_s : float
        The operator's lag [s].

    Returns
    -------
    ndarray of bool
    """
    u = np.asarray(reading_mps, dtype=float)
    lag = int(round(max(lag_s, 0.0) / step_s))
    seen = np.concatenate([np.full(min(lag, u.size), u[0] if u.size else 0.0), u[:u.size - lag]]) if lag else u
    state = RuleState(rule, min_duration=int(np.ceil(rule.min_duration_s / step_s - 1e-9)))
    active = np.zeros(u.size, dtype=bool)
    for i, x in enumerate(seen.tolist()):
        state.update(x, i)
        active[i] = state.active
    return active


def rule_active_static(reading_mps, rule: Rule):
    """A rule on a frequency distribution (no time order): in force wherever the reading >= threshold.

    Hysteresis, minimum duration and lag need a time series; the frequency method ignores them (stated in
    every result that uses it).

    Parameters
    ----------
    reading_mps : array_like
        Readings [m/s].
    rule : Rule
        The rule.

    Returns
    -------
    ndarray of bool
    """
    return np.asarray(reading_mps, dtype=float) >= rule.threshold_mps


def operator_reading(wind, anemometer: str | None, t_s: float, *, lag_s: float,
                     averaging_s: float) -> tuple[float, float]:
    """What the operator reads at ``t_s``: the anemometer's mean and 3-s gust over ``[t - lag - averaging,
    t - lag]`` (the window shortened to what exists after t = 0).

    Parameters
    ----------
    wind : WindSource
        The run's wind (its ``anemometer_window_mps``).
    anemometer : str or None
        The site anemometer; None: no reading.
    t_s : float
        Time [s].
    lag_s : float
        The operator's lag [s].
    averaging_s : float
        The reading's window [s].

    Returns
    -------
    tuple of float
        (mean, gust) [m/s]; (NaN, NaN) before the lagged window starts or without an anemometer.
    """
    t_read = t_s - lag_s
    if not (t_read > 0 and anemometer is not None):
        return float("nan"), float("nan")
    return wind.anemometer_window_mps(anemometer, t_read, min(averaging_s, t_read))
