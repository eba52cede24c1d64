"""Storm replay: a whole storm of time-varying wind in one coupled SUMO run, the operator's rule driven by
the anemometer's lagged, averaged reading, and when the events happen relative to the rule's actions.

What runs: :func:`crosswind_traci.coupling.run.run_scenario` on the study's base scenario with

- the wind: :class:`crosswind_traci.wind.field.WindField` driven by the study's storm
  (:class:`~crosswind_traci.wind.storm.StormSeries`, compressed onto SUMO's clock), turbulence riding on it,
  given to ``run_scenario(wind=...)``; its gust zones are built from the storm's peak (:func:`storm_wind`);
- the rule: the study's ``[policy]`` table, compressed (the coupling's
  :class:`~crosswind_traci.coupling.policy.PolicyController`: reading = mean or gust of the anemometer over
  ``averaging_s``, available ``lag_s`` late; thresholds, releases, minimum durations);
- optionally the same storm, seeds and traffic without the rule (common random numbers), so the events the
  rule avoids are visible.

The study file and the compression: :mod:`~crosswind_traci.studies.storm_study`; the timeline of events
and actions: :mod:`~crosswind_traci.studies.storm_timeline`; the report:
:mod:`~crosswind_traci.studies.storm_report`.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..coupling.rules import operator_reading
from ..coupling.run import run_scenario
from ..coupling.scenario import load_scenario
from ..coupling.windsource import FieldWind, turbulence_arguments
from ..network.site import load_site
from ..sweep.scenario import level_route_files, load_base
from ..wind.field import WindField
from .report import Report
from .storm_report import replay_report
from .storm_study import StormStudy, compress_policy, compressed_storm


def storm_wind(field, site, anemometer: str | None = None):
    """The replay's wind source: the storm's field, with gust zones built from the storm's peak.

    The coupling builds the gust zones once, before the run; from the wind at t = 0 alone a storm that
    rises from a low wind would leave the road without zones, so the zones are built from the highest
    local gust over the storm's window centres (``FieldWind.zone_times_s``).

    Parameters
    ----------
    field : WindField
        The storm's wind field (its ``storm`` on SUMO's clock).
    site : Site
        Its site.
    anemometer : str, optional
        The anemometer recorded with events and exposure (default: the site's first).

    Returns
    -------
    FieldWind
    """
    return FieldWind(field, site, anemometer=anemometer, zone_times_s=field.storm.time_s)


def scenario_dict(study: StormStudy, with_policy: bool) -> tuple[dict, float, float]:
    """The scenario of one replay run: the base scenario shortened to the compressed storm, with the
    study's mode, seed, demand level and turbulence, and its compressed ``[policy]`` (or none).

    Parameters
    ----------
    study : StormStudy
        The study.
    with_policy : bool
        The run with the rule, or the one without it.

    Returns
    -------
    tuple
        (scenario dict, storm start on SUMO's clock [s], SUMO's end time [s]).
    """
    data = load_base(str(study.scenario))
    warm_end = float(data.get("scenario", {}).get("begin_s", 0.0)) + float(data.get("demand", {}).get("warmup_s", 300.0))
    end = warm_end + study.duration_s / study.compression
    data.setdefault("scenario", {})["end_s"] = end
    data["scenario"]["mode"] = study.mode
    if study.seed is not None:
        data["scenario"]["seed"] = int(study.seed)
    if study.demand_level:
        data["demand"]["route_files"] = level_route_files(study.demand_level, data["demand"]["route_files"])
    if study.turbulence_intensity is not None:
        data.setdefault("wind", {})["turbulence_intensity"] = float(study.turbulence_intensity)
    data["wind"]["speed_mps"] = float(max(study.storm.u10_mps))  # recorded only; the storm drives the wind
    data["policy"] = compress_policy(study.policy, study.compression) if with_policy else {}
    return data, warm_end, end


def storm_field(study: StormStudy, with_policy: bool):
    """The replay's scenario, site and wind field (the compressed storm on SUMO's clock, the scenario's
    seed and turbulence): the same for the runs and for the operator's reading series.

    Parameters
    ----------
    study, with_policy
        As :func:`scenario_dict`.

    Returns
    -------
    tuple
        (Scenario, Site, WindField, storm start [s], end [s]).
    """
    data, start, end = scenario_dict(study, with_policy)
    scenario = load_scenario(data)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    storm = compressed_storm(study.storm, study.compression, start)
    w = scenario.wind
    field = WindField(site, storm=storm, seed=scenario.wind_seed, duration_s=end + 1.0,
                      **turbulence_arguments(w.turbulence_intensity))
    return scenario, site, field, start, end


def replay_run(study: StormStudy, out_dir, with_policy: bool = True) -> dict:
    """One replay run (call it in its own process: libsumo holds one simulation per process).

    Parameters
    ----------
    study : StormStudy
        The study.
    out_dir : str or Path
        The run's output folder.
    with_policy : bool
        With the rule, or without it.

    Returns
    -------
    dict
        ``out_dir``, ``complete``, ``with_policy``.
    """
    scenario, site, field, _, _ = storm_field(study, with_policy)
    wind = storm_wind(field, site, anemometer=scenario.policy.anemometer)
    result = run_scenario(scenario, out_dir, wind=wind, overwrite=True)  # a study re-run replaces its runs
    return {"out_dir": str(out_dir), "complete": bool(result.complete), "with_policy": with_policy}


def _replay_worker(args):
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    study, out_dir, with_policy = args
    return replay_run(study, out_dir, with_policy)


def run_replays(study: StormStudy, out_dir, *, workers: int | None = None) -> dict:
    """The replay with the rule (and, if the study asks, without it), each in its own process.

    Parameters
    ----------
    study : StormStudy
        The study.
    out_dir : str or Path
        The runs' parent folder.
    workers : int, optional
        Processes at once (default: the cores, at most the runs).

    Returns
    -------
    dict
        Run label (``with_policy``, ``without_policy``) -> the run's folder.
    """
    out_dir = Path(out_dir).resolve()
    jobs = [("with_policy", True)] + ([("without_policy", False)] if study.compare_without_policy else [])
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    n = max(1, min(len(jobs), workers or os.cpu_count() or 1))
    with cf.ProcessPoolExecutor(n, mp_context=mp.get_context("spawn"), max_tasks_per_child=1) as pool:
        futures = {label: pool.submit(_replay_worker, (study, out_dir / label, flag)) for label, flag in jobs}
        return {label: Path(f.result()["out_dir"]) for label, f in futures.items()}


def reading_series(study: StormStudy, step_s: float = 10.0) -> pd.DataFrame:
    """What the operator saw: U10 and the rule's reading (lagged, averaged) on SUMO's clock, rebuilt from the
    same wind field (same seed) as the runs.

    Parameters
    ----------
    study : StormStudy
        The study.
    step_s : float
        Time step of the series [s].

    Returns
    -------
    pandas.DataFrame
        ``time_s``, ``storm_time_min`` (real storm minutes), ``u10_mps``, ``reading_mean_mps``,
        ``reading_gust_mps``, ``reading_mps`` (the policy's kind).
    """
    scenario, site, field, start, end = storm_field(study, True)
    pol = scenario.policy
    name = pol.anemometer or site.anemometers[0].name
    rows = []
    wind = FieldWind(field, site, anemometer=name)
    for t in np.arange(start, end + 1e-9, step_s):
        mean, gust = operator_reading(wind, name, t, lag_s=pol.lag_s, averaging_s=pol.averaging_s)
        rows.append({"time_s": float(t), "storm_time_min": (t - start) * study.compression / 60.0,
                     "u10_mps": float(field.u10_mps(t)), "reading_mean_mps": float(mean), "reading_gust_mps": float(gust),
                     "reading_mps": float(gust if pol.reading == "gust" else mean)})
    return pd.DataFrame(rows)


def run_study(study: StormStudy, out_dir, *, workers=None, report=None, demonstration: bool = False) -> dict:
    """The whole replay: the runs, their tables, the timeline plot and the report (``report.html``).

    Parameters
    ----------
    study : StormStudy
        The study.
    out_dir : str or Path
        The output folder (the runs in ``out_dir/runs``).
    workers : int, optional
        Processes at once for the runs.
    report : Report, optional
        A report to add the sections to (default: a new one).
    demonstration : bool
        Mark a new report as a demonstration.

    Returns
    -------
    dict
        :func:`~crosswind_traci.studies.storm_report.replay_report`'s, with ``report`` (the HTML file).
    """
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    dirs = run_replays(study, out_dir / "runs", workers=workers)
    report = report or Report("Storm replay: the operator's rule through one storm", demonstration=demonstration)
    _, start, end = scenario_dict(study, True)
    result = replay_report(study, out_dir, dirs, report, reading_series(study), start, end)
    result["report"] = report.write(out_dir / "report.html")
    return result
