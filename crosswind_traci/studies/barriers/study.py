"""A barrier-placement study: its file (``[study]`` and ``[[layout]]``), its sweep and its run.

:func:`load_study` reads the study file (``analysis/sweeps/barriers.toml``); :func:`prepare_layouts` writes
every layout's site file; :func:`sweep_table` is the study's sweep (layouts x winds x replicates, the layouts
on common random numbers); :func:`run_study` runs it (resumable), measures each layout and candidate
(:mod:`.effects`), searches the best subset of candidates and writes the outputs (:mod:`.report`).
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..._toml import check_number, integer, number, string
from ...coupling.scenario import load_scenario
from ...errors import ConfigError
from ...network.site import load_site
from ...sweep.dataset import read_table
from ...sweep.engine import run_sweep, summary
from ...sweep.spec import parse_sweep
from ...sweep.study_file import load_study_file, study_head
from ..facts import site_facts
from ..report import Report
from .effects import (DEFAULT_COST_PER_M, DEFAULT_DISCOUNT_RATE, DEFAULT_LIFE_YEARS, best_subset, candidate_effects,
                      count_table, layout_effects)
from .layouts import (ALL_CANDIDATES, DEFAULT_POROSITY, Layout, barrier_length_m, candidates_layout, parse_layout,
                      write_layout_site)
from .report import write_outputs

_STUDY_KEYS = {"scenario", "wind_speed_mps", "wind_direction_deg", "replicates", "end_s", "mode", "demand_level",
               "cost_per_m", "life_years", "discount_rate", "search_length_m", "search_event", "site_barriers",
               "workers", "timeout_s", "currency"}


@dataclasses.dataclass(frozen=True)
class BarrierStudy:
    """A barrier-placement study file: the runs' settings (``[study]``) and the layouts.

    Attributes
    ----------
    file : str
        The study file.
    scenario : Path
        The base scenario (``study.scenario``, relative to the file; default: the studies' default).
    layouts : tuple of Layout
        The ``[[layout]]`` tables.
    wind_speed_mps : tuple of float
        U10 of the runs [m/s].
    wind_direction_deg : tuple of float
        Wind directions of the runs (from, clockwise from north) [deg].
    replicates : int
        Seeds per layout and wind.
    end_s : float
        SUMO end time of each run, warm-up included [s].
    mode : str
        Coupling mode, ``"fast"`` or ``"interactive"``.
    demand_level : str or None
        A named demand level of the network (None: the scenario's).
    cost_per_m : float
        Barrier cost per metre [``currency``/m].
    currency : str
        The currency of the cost data (default EUR, as the closure study's unit costs).
    life_years : int
        Life of the annualised cost [years].
    discount_rate : float
        Discount rate of the annualised cost [-/year].
    search_length_m : float
        The searched layout's largest total barrier length [m].
    search_event : str
        What the search maximises the avoidance of, ``"conflict"`` or ``"protrusion"``.
    site_barriers : str
        ``"replace"`` the site's own barriers, or ``"keep"`` them.
    timeout_s : float
        A run still going after this long is killed [s].
    """

    file: str
    scenario: Path
    layouts: tuple
    wind_speed_mps: tuple = (22.0,)
    wind_direction_deg: tuple = (0.0,)
    replicates: int = 1
    end_s: float = 480.0
    mode: str = "fast"
    demand_level: str | None = None
    cost_per_m: float = DEFAULT_COST_PER_M
    currency: str = "EUR"
    life_years: int = DEFAULT_LIFE_YEARS
    discount_rate: float = DEFAULT_DISCOUNT_RATE
    search_length_m: float = 2200.0
    search_event: str = "conflict"
    site_barriers: str = "replace"
    timeout_s: float = 3600.0


def load_study(path) -> BarrierStudy:
    """Read a barrier study file (``[study]`` and ``[[layout]]``, module docstring).

    Parameters
    ----------
    path : str or Path
        The study file; the paths in it are relative to its folder.

    Returns
    -------
    BarrierStudy

    Raises
    ------
    ConfigError
        Naming the file, the field, the value and what is allowed.
    """
    return load_study_file(path, "barrier study", parse_study)


def parse_study(data: dict, file: str = "<barrier study>", base_dir=None) -> BarrierStudy:
    """A parsed barrier study file -> :class:`BarrierStudy` (every field checked).

    Parameters
    ----------
    data : dict
        The file's tables ``[study]`` and ``[[layout]]``.
    file : str
        The file, named in errors.
    base_dir : str or Path, optional
        The folder the file's relative paths start from (default: the working directory).

    Returns
    -------
    BarrierStudy
    """
    study, scenario = study_head(data, ("study", "layout"), _STUDY_KEYS, file, base_dir,
                                 describe="tables [study] and [[layout]]")
    layouts = [parse_layout(t, i, file) for i, t in enumerate(data.get("layout", []))]
    names = [lay.name for lay in layouts]
    if len(set(names)) != len(names):
        raise ConfigError("layout[].name", names, "distinct layout names", file=file)
    if not layouts:
        raise ConfigError("layout", [], "at least one [[layout]]", file=file)
    kw = {}
    for key in ("wind_speed_mps", "wind_direction_deg"):
        if key in study:
            v = study[key] if isinstance(study[key], list) else [study[key]]
            kw[key] = tuple(check_number(x, f"study.{key}", file, 0.0, 360.0) for x in v)
    kw["replicates"] = integer(study, "study.replicates", file, lo=1, hi=1000)
    for key, lo, hi in (("end_s", 0.0, 1e6), ("cost_per_m", 0.0, 1e9), ("search_length_m", 0.0, 1e6),
                        ("discount_rate", 0.0, 1.0), ("timeout_s", 1.0, 1e6)):
        kw[key] = number(study, f"study.{key}", file, lo=lo, hi=hi)
    kw["life_years"] = integer(study, "study.life_years", file, lo=1, hi=200)
    kw["mode"] = string(study, "study.mode", file, choices=("fast", "interactive"))
    kw["site_barriers"] = string(study, "study.site_barriers", file, choices=("replace", "keep"))
    kw["search_event"] = string(study, "study.search_event", file, choices=("conflict", "protrusion"))
    kw["demand_level"] = string(study, "study.demand_level", file)
    kw["currency"] = string(study, "study.currency", file)
    return BarrierStudy(file=str(file), scenario=scenario, layouts=tuple(layouts),
                        **{k: v for k, v in kw.items() if v is not None})


def prepare_layouts(study: BarrierStudy, out_dir, *, include_candidates: bool = True):
    """Validate every layout on the scenario's site and write its site file under ``out_dir/layouts``.

    Parameters
    ----------
    study : BarrierStudy
        The study.
    out_dir : str or Path
        The output folder.
    include_candidates : bool
        Add the layout with every barrier candidate built (:data:`~.layouts.ALL_CANDIDATES`) if the site has
        candidates.

    Returns
    -------
    (Site, dict, dict)
        The site, layout name -> its site file (absolute: each run reads it from its own folder), and
        layout name -> its feature tables.
    """
    scenario = load_scenario(study.scenario)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    layouts = list(study.layouts)
    if include_candidates and site.barrier_candidates and ALL_CANDIDATES not in [lay.name for lay in layouts]:
        layouts.append(candidates_layout(site))
    files, tables = {}, {}
    for i, lay in enumerate(layouts):
        files[lay.name], tables[lay.name] = write_layout_site(
            scenario.site_file, site, lay, Path(out_dir).resolve() / "layouts" / f"{lay.name}.site.toml",
            file=study.file, index=i, site_barriers=study.site_barriers)
    return site, files, tables


def sweep_table(study: BarrierStudy, layout_files: dict) -> dict:
    """The study's sweep table (as SWEEP.toml would hold it): layouts x winds x replicates, the layouts on
    common random numbers (``barrier_layout`` is a treatment).

    Parameters
    ----------
    study : BarrierStudy
        The study.
    layout_files : dict
        Layout name -> its site file (:func:`prepare_layouts`).

    Returns
    -------
    dict
        For :func:`crosswind_traci.sweep.spec.parse_sweep`.
    """
    fixed = {"end_s": float(study.end_s), "mode": study.mode}
    if study.demand_level:
        fixed["demand_level"] = study.demand_level
    return {"sweep": {"name": "barriers", "scenario": str(study.scenario), "replicates": study.replicates,
                      "max_retries": 1, "timeout_s": float(study.timeout_s)},
            "fixed": fixed,
            "grid": {"barrier_layout": [str(layout_files[k]) for k in layout_files],
                     "wind_speed_mps": [float(u) for u in study.wind_speed_mps],
                     "wind_direction_deg": [float(d) for d in study.wind_direction_deg]}}


def load_results(sweep_dir, layout_files: dict) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """The done runs, events and exposure of a barrier sweep, each with a ``layout`` column.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep directory.
    layout_files : dict
        Layout name -> its site file (the runs' ``barrier_layout``).

    Returns
    -------
    (DataFrame, DataFrame, DataFrame)
        Runs (with their counted hours ``counted_h`` from each run's run.json), events and exposure.
    """
    sweep_dir = Path(sweep_dir)
    runs = pd.read_parquet(sweep_dir / "dataset" / "runs.parquet")
    runs = runs[runs["state"] == "done"].copy()
    by_file = {str(v): k for k, v in layout_files.items()}
    runs["layout"] = runs["param_barrier_layout"].map(by_file)
    runs = runs[runs["layout"].notna()]
    hours = []
    for rid in runs["run_id"]:
        info = json.loads((sweep_dir / "runs" / rid / "run.json").read_text())
        hours.append((float(info["end_time_s"]) - float(info["counted_from_s"])) / 3600.0)
    runs["counted_h"] = hours
    ev = read_table(sweep_dir, "events")
    ex = read_table(sweep_dir, "exposure")
    for col, fill in (("event_type", ""), ("conflict_kind", ""), ("direction", ""), ("chainage_m", np.nan)):
        if col not in ev:  # no event at all in the sweep (calm): an empty table without the run's schema
            ev[col] = pd.Series([fill] * len(ev), dtype=object if fill == "" else float)
    if "vehicle_km" not in ex:
        ex["vehicle_km"] = pd.Series([0.0] * len(ex), dtype=float)
    keep = runs[["run_id", "layout"]]
    return runs, ev.merge(keep, on="run_id"), ex.merge(keep, on="run_id")


def run_study(study: BarrierStudy, out_dir, *, workers=None, progress: bool = True, verify: bool = False,
              report=None, demonstration: bool = False) -> dict:
    """Run the barrier study (its sweep, resumable), search the best candidates, write CSV, PNG and report.html.

    Parameters
    ----------
    study : BarrierStudy
        The study (:func:`load_study`).
    out_dir : str or Path
        The output folder (the sweep in ``out_dir/sweep``, the layout site files in ``out_dir/layouts``).
    workers : int, optional
        Parallel runs (default: the number of cores).
    progress : bool
        Show the sweep's progress bar.
    verify : bool
        Also simulate the searched layout.
    report : Report, optional
        Add the sections to this report (default: a new one, written to ``out_dir/report.html``).
    demonstration : bool
        Label a new report "demonstration, not for decisions".

    Returns
    -------
    dict
        ``effects``, ``candidates``, ``best``, ``report`` (the path), ``site``, ``files`` (layout site files).
    """
    out_dir = Path(out_dir).resolve()  # layout site files are referenced from each run's own folder
    site, files, tables = prepare_layouts(study, out_dir)
    lengths = {k: barrier_length_m(v) for k, v in tables.items()}
    runs, events, effects = _run_layouts(study, files, lengths, out_dir, workers, progress)
    cands, best = _search(study, site, files, runs, events)
    if verify and best and best["candidates"]:
        lay = Layout("searched", ({"candidate": best["candidates"], "porosity": DEFAULT_POROSITY},),
                     f"searched layout for {study.search_length_m:g} m")
        files["searched"], tables["searched"] = write_layout_site(
            _base_site_file(study), site, lay, out_dir / "layouts" / "searched.site.toml",
            file=study.file, index=len(study.layouts), site_barriers=study.site_barriers)
        lengths["searched"] = barrier_length_m(tables["searched"])
        runs, events, effects = _run_layouts(study, files, lengths, out_dir, workers, progress)  # the new runs only
    report = report or Report(f"Wind-barrier placement: {site_facts(site, load_scenario(study.scenario)).title_text()}",
                              demonstration=demonstration, currency=study.currency)
    write_outputs(study, site, tables, effects, cands, best, runs, out_dir, report, events=events)
    path = report.write(out_dir / "report.html")
    return {"effects": effects, "candidates": cands, "best": best, "report": path, "site": site, "files": files}


def _run_layouts(study: BarrierStudy, files: dict, lengths: dict, out_dir: Path, workers, progress: bool):
    """Run (or resume) the sweep of the layouts in ``files``; (runs, events, layout effects)."""
    spec = parse_sweep(sweep_table(study, files), file=f"<barrier study {study.file}>")
    print(summary(run_sweep(spec, out_dir / "sweep", workers=workers, progress=progress)))
    runs, events, exposure = load_results(out_dir / "sweep", files)
    effects = layout_effects(count_table(runs, events, exposure, lengths), cost_per_m=study.cost_per_m,
                             life_years=study.life_years, discount_rate=study.discount_rate)
    return runs, events, effects


def _search(study: BarrierStudy, site, files: dict, runs, events):
    """Each candidate's effect and the best subset (empty and None without the ``none`` and candidates runs)."""
    if ALL_CANDIDATES not in files or "none" not in files:
        return pd.DataFrame(), None
    h0 = float(runs.loc[runs["layout"] == "none", "counted_h"].sum())
    h1 = float(runs.loc[runs["layout"] == ALL_CANDIDATES, "counted_h"].sum())
    cands = candidate_effects(events, site, h0, h1)
    other = "protrusion" if study.search_event == "conflict" else "conflict"
    best = best_subset(cands, study.search_length_m, f"{study.search_event}_avoided_per_h",
                       tie_break=f"{other}_avoided_per_h")
    return cands, best


def _base_site_file(study: BarrierStudy) -> Path:
    """The base scenario's site file."""
    return Path(load_scenario(study.scenario).site_file)
