"""Risk-curve study: a sweep over ``U10``, wind directions and speed limits -> rates by class, event type,
direction and reading, extended downwards until every answer is bracketed.

:class:`RiskDesign` is the study's design (so the risk curves, the closure study and the barrier study use
the same runs and seeds); :func:`run_bracketed` runs it and, wherever some class's rate is still at or
above the tolerable level at the lowest simulated reading of a direction, adds runs at lower ``U10`` for that
direction (``BRACKET_STEP_MPS`` at a time, down to ``floor_mps``): a study answers "at what reading" only
where its sweep brackets the answer (docs/studies.md). :func:`risk_curves_from_sweep` forms the curves from
the sweep's dataset; :mod:`.risk_report` writes their tables, plots and report section.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from ..sweep.dataset import read_table
from ..sweep.engine import load_plan, run_sweep, summary
from ..sweep.run_check import envelope_refusals
from ..sweep.spec import parse_sweep
from ..sweep.study_file import DEFAULT_SCENARIO  # the studies' default scenario (re-exported)
from ..coupling.policy_library import POLICIES
from .risk import risk_curves

#: tolerable rate of an event [per million vehicle-km] marked on the risk curves and used for the readings at
#: which a class reaches it: an ILLUSTRATIVE ASSUMPTION, NOT A REGULATORY VALUE (no standard or operator sets
#: a tolerable rate of wind-induced protrusions or conflicts; a road authority would have to choose one).
#: The demo and analysis/risk_curves.py show this level.
TOLERABLE_PER_MVKM = 10.0
#: the wind directions (from, clockwise from north) of the default design: the four quadrants, so that every
#: sector of a 12-sector climate is within 45 deg of a simulated direction
QUADRANTS_DEG = (0.0, 90.0, 180.0, 270.0)
#: U10 of the default design [m/s]; the bracketing adds lower values where needed
DEFAULT_U10_MPS = (10.0, 15.0, 20.0, 25.0, 30.0)
#: the bracketing's step and its lowest U10 [m/s] (below ~5 m/s no operator restricts traffic and the
#: anemometer's 10-min mean hardly moves vehicles: docs/references.md, "Operators' practice and field data")
BRACKET_STEP_MPS = 5.0
BRACKET_FLOOR_MPS = 5.0
#: the event types whose readings the bracketing checks
BRACKET_EVENTS = ("protrusion", "conflict", "lift_off", "sideslip")
#: the runs a study left out because ``crosswind run`` refuses them (operating envelope), in the sweep folder
REFUSED_RUNS_FILE = "refused_runs.csv"


def _always_on_limit_kmh(policy) -> float | None:
    """The posted speed of a policy whose only rule is one speed limit in force at every reading (threshold
    0: a study device such as always_80kmh), else None."""
    limits = policy.speed_limits
    if len(limits) == 1 and limits[0].threshold_mps <= 0.0 and not policy.bans and policy.closure is None:
        return float(limits[0].speed_kmh)
    return None


#: speed-limit policies whose runs give the rates under a limit: name -> posted speed [km/h], read from
#: the policy library (POLICIES: its always-on limits, in its order), so a speed lives in one place only
LIMIT_POLICIES = {name: kmh for name, kmh in ((n, _always_on_limit_kmh(p)) for n, p in POLICIES.items())
                  if kmh is not None}


def risk_sweep(u10_mps=DEFAULT_U10_MPS, *, directions_deg=QUADRANTS_DEG, replicates: int = 2,
               end_s: float = 900.0, speed_limits: bool = True, mode: str = "fast", demand_level=None,
               scenario: str | Path = DEFAULT_SCENARIO, extra_grid: dict | None = None) -> dict:
    """One cartesian sweep table (as SWEEP.toml would hold it) of a risk-curve study.

    With ``speed_limits`` the grid also runs the always-on 80 and 50 km/h limits, so that the closure study
    knows the rates under a limit; the policy is a treatment, so these runs reuse the open runs' seeds.

    Parameters
    ----------
    u10_mps : iterable of float
        U10 of the runs [m/s].
    directions_deg : iterable of float
        Wind directions (from, clockwise from north) [deg].
    replicates : int
        Seeds per point.
    end_s : float
        SUMO end time of each run [s] (the scenario's warm-up is not counted).
    speed_limits : bool
        Also run the always-on limits of :data:`LIMIT_POLICIES`.
    mode : str
        Coupling mode, ``"fast"`` or ``"interactive"``.
    demand_level : str, optional
        A named demand level of the network.
    scenario : str or Path
        The base scenario.
    extra_grid : dict, optional
        More grid parameters (they replace those above of the same name).

    Returns
    -------
    dict
        For :func:`crosswind_traci.sweep.spec.parse_sweep`.
    """
    grid = {"wind_speed_mps": [float(u) for u in u10_mps], "wind_direction_deg": [float(d) for d in directions_deg]}
    if speed_limits:
        grid["policy"] = ["open", *LIMIT_POLICIES]
    grid.update(extra_grid or {})
    fixed = {"end_s": float(end_s), "mode": mode}
    if demand_level:
        fixed["demand_level"] = demand_level
    return {"sweep": {"name": "risk_curves", "scenario": str(scenario), "replicates": int(replicates),
                      "max_retries": 1, "timeout_s": 3600.0}, "fixed": fixed, "grid": grid}


@dataclasses.dataclass(frozen=True)
class RiskDesign:
    """The runs of a risk-curve study: open road over U10 x directions, speed limits over a subset.

    Attributes
    ----------
    u10_mps : tuple of float
        U10 of the open-road runs [m/s].
    directions_deg : tuple of float
        Wind directions of the open-road runs (from, clockwise from north) [deg].
    limit_policies : tuple of str
        Always-on speed-limit policies (:data:`LIMIT_POLICIES`) run as well.
    limit_u10_mps : tuple of float or None
        U10 of the limit runs (None: ``u10_mps``) [m/s].
    limit_directions_deg : tuple of float or None
        Directions of the limit runs (None: ``directions_deg``) [deg]; a direction without them uses the
        open road's curve under a limit (no benefit assumed, reported).
    lower_u10_mps : tuple of (float, float)
        (direction, U10) pairs added by the bracketing, open road only.
    replicates : int
        Seeds per point.
    end_s : float
        SUMO end time of each run [s].
    mode : str
        Coupling mode.
    demand_level : str or None
        A named demand level of the network.
    scenario : str
        The base scenario.
    """

    u10_mps: tuple = DEFAULT_U10_MPS
    directions_deg: tuple = QUADRANTS_DEG
    limit_policies: tuple = tuple(LIMIT_POLICIES)
    limit_u10_mps: tuple | None = None
    limit_directions_deg: tuple | None = None
    lower_u10_mps: tuple = ()
    replicates: int = 2
    end_s: float = 900.0
    mode: str = "fast"
    demand_level: str | None = None
    scenario: str = str(DEFAULT_SCENARIO)

    def tables(self) -> list[dict]:
        """The design as cartesian sweep tables (:func:`risk_sweep`), whose runs :meth:`spec` joins.

        Returns
        -------
        list of dict
        """
        kw = dict(replicates=self.replicates, end_s=self.end_s, speed_limits=False, mode=self.mode,
                  demand_level=self.demand_level, scenario=self.scenario)
        out = [risk_sweep(self.u10_mps, directions_deg=self.directions_deg, extra_grid={"policy": ["open"]}, **kw)]
        if self.limit_policies:
            out.append(risk_sweep(self.limit_u10_mps or self.u10_mps,
                                  directions_deg=self.limit_directions_deg or self.directions_deg,
                                  extra_grid={"policy": list(self.limit_policies)}, **kw))
        for direction, u10 in self.lower_u10_mps:
            out.append(risk_sweep((u10,), directions_deg=(direction,), extra_grid={"policy": ["open"]}, **kw))
        return out

    def spec(self, *, standin: bool = False, name: str = "risk_curves"):
        """The sweep of the design: the runs of every table, once each (ids hash the parameters, so adding
        lower U10 later never changes a run that is done).

        Parameters
        ----------
        standin : bool
            Run the SUMO-free stand-in instead of ``crosswind run`` (pipeline checks only).
        name : str
            The sweep's name.

        Returns
        -------
        SweepSpec
        """
        runs, seen, spec = [], set(), None
        for table in self.tables():
            table["sweep"]["name"] = name
            if standin:
                table["sweep"]["runner"] = "standin"
                table["sweep"].pop("scenario", None)
            spec = parse_sweep(table, file=f"<{name} sweep>")
            for r in spec.runs:
                if r.run_id not in seen:
                    seen.add(r.run_id)
                    runs.append(r)
        return dataclasses.replace(spec, runs=tuple(runs))

    def lowest_u10(self, direction_deg: float) -> float:
        """The lowest open-road U10 of a direction [m/s].

        Parameters
        ----------
        direction_deg : float
            The direction [deg].

        Returns
        -------
        float
        """
        extra = [u for d, u in self.lower_u10_mps if d == direction_deg]
        return float(min([*self.u10_mps, *extra]))


def unbracketed(curves: pd.DataFrame, tolerable_per_mvkm: float, event_types=BRACKET_EVENTS) -> pd.DataFrame:
    """The (class, event type, direction) whose open-road rate is at or above the tolerable level already at
    the lowest simulated reading: where the sweep must go lower before it can answer.

    Parameters
    ----------
    curves : DataFrame
        :func:`risk_curves_from_sweep`.
    tolerable_per_mvkm : float
        The tolerable rate [per million vehicle-km].
    event_types : sequence of str
        The event types checked.

    Returns
    -------
    DataFrame
        ``vehicle_class``, ``event_type``, ``wind_direction_deg`` (NaN without directions),
        ``lowest_reading_mps``, ``rate_per_mvkm`` there.
    """
    c = curves
    if "speed_limit_kmh" in c.columns:
        c = c[c["speed_limit_kmh"].isna()]
    c = c[c["event_type"].isin(event_types) & (c["vehicle_km"] > 0)]
    keys = ["vehicle_class", "event_type"] + (["wind_direction_deg"] if "wind_direction_deg" in c.columns else [])
    g = c.groupby(keys + ["reading_mps"], as_index=False)[["count", "vehicle_km"]].sum()
    low = g.sort_values("reading_mps").groupby(keys, as_index=False).first()
    low["rate_per_mvkm"] = low["count"] / low["vehicle_km"] * 1e6
    out = low[low["rate_per_mvkm"] >= tolerable_per_mvkm].rename(columns={"reading_mps": "lowest_reading_mps"})
    if "wind_direction_deg" not in out.columns:
        out["wind_direction_deg"] = np.nan
    return out[["vehicle_class", "event_type", "wind_direction_deg", "lowest_reading_mps",
                "rate_per_mvkm"]].reset_index(drop=True)


def run_bracketed(design: RiskDesign, sweep_dir, reading_edges_mps, *, tolerable_per_mvkm: float = TOLERABLE_PER_MVKM,
                  floor_mps: float = BRACKET_FLOOR_MPS, step_mps: float = BRACKET_STEP_MPS, workers=None,
                  progress: bool = True, standin: bool = False, name: str = "risk_curves", say=print):
    """Run a design (resumable), then add lower U10 for each direction that is not bracketed, until every
    answer is bracketed or the floor is reached.

    Parameters
    ----------
    design : RiskDesign
        The design.
    sweep_dir : str or Path
        The sweep directory.
    reading_edges_mps : array_like
        Edges of the reading bins [m/s] (multiples of the coupling's 2 m/s exposure bins).
    tolerable_per_mvkm : float
        The tolerable rate [per million vehicle-km].
    floor_mps : float
        The lowest U10 the bracketing adds [m/s].
    step_mps : float
        The U10 step of each addition [m/s].
    workers : int, optional
        Parallel runs.
    progress : bool
        Show the sweep's progress bar.
    standin : bool
        SUMO-free stand-in runs.
    name : str
        The sweep's name.
    say : callable
        Where the progress lines go.

    Returns
    -------
    (RiskDesign, DataFrame, SweepResult)
        The design as finally run, its curves (:func:`risk_curves_from_sweep`) and the last sweep result.
    """
    design = earlier_additions(design, sweep_dir)
    while True:
        spec = design.spec(standin=standin, name=name)
        if not standin:
            spec = _without_refused_runs(spec, design.scenario, sweep_dir, say)
        say(f"{name}: {len(spec.runs)} coupled runs (U10 {_u10_text(design)}; directions "
            f"{', '.join(f'{d:g}' for d in design.directions_deg)} deg)")
        result = run_sweep(spec, sweep_dir, workers=workers, progress=progress)
        say(summary(result))
        curves = risk_curves_from_sweep(sweep_dir, reading_edges_mps)
        if result.completeness["done"] == 0 or standin:
            return design, curves, result
        todo = unbracketed(curves, tolerable_per_mvkm)
        added = []
        for d in sorted(set(todo["wind_direction_deg"].dropna())):
            u = design.lowest_u10(d) - step_mps
            if u >= floor_mps - 1e-9:
                added.append((float(d), float(u)))
        if not added:
            return design, curves, result
        say("not bracketed at the lowest reading: " + "; ".join(
            f"{r.vehicle_class} {r.event_type} from {r.wind_direction_deg:g} deg at {r.lowest_reading_mps:g} m/s"
            for r in todo.head(6).itertuples()) + (" ..." if len(todo) > 6 else "")
            + " -> adding U10 " + ", ".join(f"{u:g} m/s from {d:g} deg" for d, u in added))
        design = dataclasses.replace(design, lower_u10_mps=tuple(design.lower_u10_mps) + tuple(added))


def _without_refused_runs(spec, scenario, sweep_dir, say):
    """The spec without the runs ``crosswind run`` would refuse for its operating envelope; those are listed
    in ``refused_runs.csv`` (parameters and the refusal) and said, never run to a failure or taken as 0."""
    refused = envelope_refusals(spec.runs, scenario)
    rows = [{**r.parameters, "run_id": r.run_id, "reason": refused[r.run_id]}
            for r in spec.runs if r.run_id in refused]
    Path(sweep_dir).mkdir(parents=True, exist_ok=True)
    path = Path(sweep_dir) / REFUSED_RUNS_FILE
    part = path.with_name(path.name + ".part")   # written whole, then renamed: never half a table
    (pd.DataFrame(rows) if rows else pd.DataFrame(columns=["run_id", "reason"])).to_csv(part, index=False)
    part.replace(path)
    if rows:
        points = sorted({(r["policy"], r["wind_speed_mps"], r["wind_direction_deg"]) for r in rows})
        say("not run, outside the drivers' stable set (crosswind run refuses them; no answer there): "
            + "; ".join(f"{p} U10 {u:g} m/s from {d:g} deg" for p, u, d in points[:8])
            + (" ..." if len(points) > 8 else ""))
    return dataclasses.replace(spec, runs=tuple(r for r in spec.runs if r.run_id not in refused))


def earlier_additions(design: RiskDesign, sweep_dir) -> RiskDesign:
    """The design with the lower U10 that an earlier :func:`run_bracketed` into ``sweep_dir`` added (read from
    its ``plan.json``), so that running it again resumes that sweep instead of being refused as another one.

    Parameters
    ----------
    design : RiskDesign
        The design as given.
    sweep_dir : str or Path
        The sweep directory (no ``plan.json`` yet: the design unchanged).

    Returns
    -------
    RiskDesign
    """
    if not (Path(sweep_dir) / "plan.json").is_file():
        return design
    lowest = min(design.u10_mps)
    have = set(design.lower_u10_mps)
    added = []
    for run in load_plan(sweep_dir).get("runs", []):
        p = run.get("parameters", {})
        d, u = float(p.get("wind_direction_deg", np.nan)), float(p.get("wind_speed_mps", np.nan))
        if p.get("policy", "open") == "open" and d in design.directions_deg and u < lowest - 1e-9 \
                and (d, u) not in have:
            have.add((d, u))
            added.append((d, u))
    return dataclasses.replace(design, lower_u10_mps=tuple(design.lower_u10_mps) + tuple(sorted(added)))


def _u10_text(design: RiskDesign) -> str:
    low = sorted({u for _, u in design.lower_u10_mps})
    return ", ".join(f"{u:g}" for u in low) + (" (some directions), " if low else "") + \
        ", ".join(f"{u:g}" for u in design.u10_mps) + " m/s"


def _runs(sweep_dir) -> pd.DataFrame:
    runs = pd.read_parquet(Path(sweep_dir) / "dataset" / "runs.parquet")
    return runs[runs["state"] == "done"]


def risk_curves_from_sweep(sweep_dir, reading_edges_mps, *, by_feature: bool = False, confidence: float = 0.95,
                           group_by=("policy", "wind_direction_deg")) -> pd.DataFrame:
    """Risk curves of a finished sweep, per value of the sweep parameters in ``group_by`` that the sweep
    varies (``policy`` and ``wind_direction_deg`` by default; the always-on limits become a
    ``speed_limit_kmh`` column).

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep directory.
    reading_edges_mps : array_like
        Edges of the reading bins [m/s] (multiples of the coupling's 2 m/s exposure bins).
    by_feature : bool
        Also split by feature kind.
    confidence : float
        Two-sided confidence level of the intervals.
    group_by : sequence of str
        Sweep parameters whose values get curves of their own.

    Returns
    -------
    DataFrame
        :func:`.risk.risk_curves` tables stacked with the group columns, plus ``u10_mps``: the
        exposure-weighted mean ``U10`` of the runs in each reading bin (the curves' second axis).
    """
    events = read_table(sweep_dir, "events")
    exposure = read_table(sweep_dir, "exposure")
    runs = _runs(sweep_dir).copy()
    if "param_policy" in runs.columns:  # a run without a policy parameter is the open road
        runs["param_policy"] = runs["param_policy"].fillna("open")
    cols = [f"param_{g}" for g in group_by if f"param_{g}" in runs.columns]
    keep = ["run_id", *cols] + (["param_wind_speed_mps"] if "param_wind_speed_mps" in runs.columns else [])
    exposure = exposure.merge(runs[keep], on="run_id", how="inner")
    events = events.merge(runs[["run_id", *cols]], on="run_id", how="inner") if len(events) else \
        events.assign(**{c: pd.Series(dtype=object) for c in cols})
    groups = exposure.groupby(cols) if cols else [((), exposure)]
    parts = []
    for key, ex in groups:
        key = key if isinstance(key, tuple) else (key,)
        ev = events
        for c, v in zip(cols, key):
            ev = ev[ev[c] == v]
        curves = risk_curves(ev, ex, reading_edges_mps, by_feature=by_feature, confidence=confidence)
        for c, v in zip(cols, key):
            curves[c.removeprefix("param_")] = v
        if "param_wind_speed_mps" in ex.columns:
            b = np.digitize(ex["anemometer_mean_mps"].to_numpy(float), reading_edges_mps) - 1
            w = ex.assign(bin=b, wu=ex["vehicle_km"] * ex["param_wind_speed_mps"].astype(float))
            u10 = w.groupby("bin")[["wu", "vehicle_km"]].sum()
            centres = 0.5 * (np.asarray(reading_edges_mps[:-1]) + np.asarray(reading_edges_mps[1:]))
            u10_by_centre = {centres[i]: r.wu / r.vehicle_km for i, r in u10.iterrows()
                             if 0 <= i < len(centres) and r.vehicle_km > 0}
            curves["u10_mps"] = curves["reading_mps"].map(u10_by_centre)
        parts.append(curves)
    out = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
    if "policy" in out.columns:
        out["speed_limit_kmh"] = out["policy"].map(lambda p: LIMIT_POLICIES.get(p, np.nan)).astype(float)
    if "wind_direction_deg" in out.columns:
        out["wind_direction_deg"] = out["wind_direction_deg"].astype(float)
    out.attrs["confidence"] = confidence
    return out


def reading_per_u10(sweep_dir) -> float:
    """The exposure-weighted ratio of the anemometer reading to ``U10`` (for the plots' second axis).

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep directory.

    Returns
    -------
    float
        [-] (NaN without exposure at U10 > 0).
    """
    exposure = read_table(sweep_dir, "exposure").merge(_runs(sweep_dir)[["run_id", "param_wind_speed_mps"]],
                                                       on="run_id")
    ex = exposure[exposure["param_wind_speed_mps"].astype(float) > 0]
    if ex.empty:
        return float("nan")
    r = ex["anemometer_mean_mps"].astype(float) / ex["param_wind_speed_mps"].astype(float)
    return float(np.average(r, weights=ex["vehicle_km"].astype(float)))
