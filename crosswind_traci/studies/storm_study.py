"""Storm-replay files (``analysis/sweeps/storm.toml``): the storm, the operator's rule, the run settings.

A storm replay runs one whole storm of time-varying wind through a coupled SUMO run
(:mod:`~crosswind_traci.studies.storm_replay`). Its file holds the storm (``[storm]``: a
:func:`~crosswind_traci.wind.storm.typhoon_passage`, a list of 10-minute means, or a recorded anemometer
series), the rule (the coupling's ``[policy]`` table, or a name of the policy library) and the run
(``[run]``: base scenario, compression, turbulence, mode, seed, demand level).

**Compression.** An hours-long storm costs hours of simulation. ``compression = C`` divides every storm time
scale by C: each 10-minute window lasts 600/C s, and the rule's averaging, lag and minimum durations are
divided by C too (:func:`compress_policy`, :func:`compressed_storm`), so the sequence of actions is the
storm's. What is not compressed: the turbulence (its spectrum and the vehicles' response are physical) and
the traffic (a vehicle crosses the road in ~8 min whatever C is). So the number of events per storm is that
of a storm 1/C as long; per-hour rates under each rule state are not affected. One thing compression does
change: the rule averages the turbulent reading over 600/C s instead of 600 s, so its sampling noise grows
by ~sqrt(C) (at Iu 0.15 and 25 m/s roughly 0.3 m/s for a 10-minute mean, 1 m/s for a 60-s one, C = 10):
rules trigger a little earlier and flicker more than in the real storm. ``compression = 1`` is the
full-length storm.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from .._toml import boolean, check_keys, check_table, check_tables, integer, string
from .._toml import check_number as number
from ..coupling.policy_library import POLICIES, scenario_table, shipped_class_heights
from ..coupling.scenario import load_scenario
from ..errors import ConfigError
from ..network.site import load_site
from ..sweep.study_file import load_study_file, study_scenario
from ..wind.storm import StormSeries, read_anemometer_csv, storm_from_anemometer, typhoon_passage
from .climate import climate_dir

#: the storm's window length [s] (10-minute means, docs/glossary.md)
WINDOW_S = 600.0

_STORM_KEYS = {"kind", "n_windows", "lowest_mps", "highest_mps", "overall_mean_mps", "peak_window",
               "direction_from_deg", "direction_veer_deg", "u10_mps", "scale", "file", "anemometer", "start_h",
               "hours"}
_RUN_KEYS = {"scenario", "compression", "turbulence_intensity", "compare_without_policy", "mode", "seed",
             "demand_level", "policy"}


@dataclasses.dataclass(frozen=True)
class StormStudy:
    """A storm-replay file (``analysis/sweeps/storm.toml``): storm, rule and run settings."""

    file: str
    scenario: Path
    storm: StormSeries  # in real (uncompressed) storm time, t = 0 at the storm's start
    policy: dict  # the coupling's [policy] table, real time scales
    compression: float = 10.0
    turbulence_intensity: float | None = None  # Iu at 10 m; None: the site terrain's (EN 1991-1-4 Eq. 4.7)
    compare_without_policy: bool = True
    mode: str = "fast"
    seed: int | None = None
    demand_level: str | None = None
    policy_name: str = "custom"

    @property
    def duration_s(self) -> float:
        """The storm's real duration [s]: from 0 to half a window after its last window centre."""
        return float(self.storm.time_s[-1]) + WINDOW_S / 2.0


def storm_series(table: dict, file=None) -> StormSeries:
    """The ``[storm]`` table -> a StormSeries in real time (window centres at 300, 900, ... s).

    ``kind = "typhoon_passage"``: :func:`crosswind_traci.wind.storm.typhoon_passage` with the table's
    parameters (its defaults: the seed paper's Fig. 5 typhoon, 7.6-11.2 m/s), times ``scale``;
    ``kind = "series"``: ``u10_mps = [...]`` one 10-minute mean per window, ``direction_from_deg`` one value
    or one per window; ``kind = "anemometer_csv"``: see :func:`storm_from_csv` (needs the site: use
    :func:`parse_study`).

    Parameters
    ----------
    table : dict
        The ``[storm]`` table.
    file : str or Path, optional
        The study file, named in errors.

    Returns
    -------
    StormSeries
    """
    check_keys(table, _STORM_KEYS, "storm", file)
    kind = table.get("kind", "typhoon_passage")
    scale = number(table.get("scale", 1.0), "storm.scale", file, 0.0, 10.0)
    if kind == "typhoon_passage":
        kw = {k: table[k] for k in ("n_windows", "lowest_mps", "highest_mps", "overall_mean_mps", "peak_window",
                                    "direction_from_deg", "direction_veer_deg") if k in table}
        try:
            storm = typhoon_passage(window_s=WINDOW_S, **kw)
        except ConfigError as exc:
            raise ConfigError(f"storm.{exc.field}", exc.value, exc.allowed, file=file) from None
    elif kind == "series":
        u = table.get("u10_mps")
        if not isinstance(u, list) or len(u) < 1:
            raise ConfigError("storm.u10_mps", u, "a list of 10-minute means U10 [m/s], one per window", file=file)
        u = [number(x, "storm.u10_mps", file, 0.0, 100.0) for x in u]
        d = table.get("direction_from_deg", 0.0)
        d = [float(d)] * len(u) if not isinstance(d, list) else [float(x) for x in d]
        if len(d) != len(u):
            raise ConfigError("storm.direction_from_deg", d, f"one value or {len(u)} values", file=file)
        storm = StormSeries(tuple((k + 0.5) * WINDOW_S for k in range(len(u))), tuple(u), tuple(d),
                            f"series in {file}")
    elif kind == "anemometer_csv":
        raise ConfigError("storm.kind", kind, "'anemometer_csv' through parse_study / load_study (needs the site)",
                          file=file)
    else:
        raise ConfigError("storm.kind", kind, "'typhoon_passage', 'series' or 'anemometer_csv'", file=file)
    return storm.scaled(scale) if scale != 1.0 else storm


def storm_from_csv(table: dict, site, file=None, base_dir=None) -> StormSeries:
    """``kind = "anemometer_csv"``: a recorded storm, turned into U10 at the site.

    The record (CSV: time, mean, gust, direction; :func:`crosswind_traci.wind.storm.read_anemometer_csv`;
    default ``file``: the shipped 36-h storm of crosswind_traci/data/climate/storm.csv) is read at the
    site's ``anemometer`` (U10 by the profile at the mast's height above the ground:
    :func:`~crosswind_traci.wind.storm.storm_from_anemometer`); the part from ``start_h`` for ``hours``,
    times ``scale``.

    Parameters
    ----------
    table : dict
        The ``[storm]`` table.
    site : Site
        The base scenario's site (its anemometers and exposure).
    file : str or Path, optional
        The study file, named in errors.
    base_dir : str or Path, optional
        The folder a relative ``file`` starts from.

    Returns
    -------
    StormSeries
    """
    check_keys(table, _STORM_KEYS, "storm", file)
    path = Path(table["file"]) if "file" in table else climate_dir() / "storm.csv"
    if not path.is_absolute() and "file" in table:
        path = Path(base_dir or ".") / path
    record = read_anemometer_csv(path)
    names = [a.name for a in site.anemometers]
    name = table.get("anemometer", names[0] if names else None)
    mast = next((a for a in site.anemometers if a.name == name), None)
    if mast is None:
        raise ConfigError("storm.anemometer", name, "one of " + ", ".join(names), file=file)
    height = float(site.exposure.road_height_m(mast.station_m)) + mast.height_m
    full = storm_from_anemometer(record, height, site.exposure.roughness_length_m, window_s=WINDOW_S)
    t0 = number(table.get("start_h", 0.0), "storm.start_h", file, 0.0, 1e5) * 3600.0
    hours = number(table.get("hours", 2.0), "storm.hours", file, 1.0 / 6.0, 1e4)
    t = np.asarray(full.time_s, float) - t0
    keep = (t >= 0.0) & (t < hours * 3600.0)
    if not keep.any():
        raise ConfigError("storm.start_h", table.get("start_h", 0.0), f"a start inside the record {path}", file=file)
    storm = StormSeries(tuple(float(x) for x in t[keep]), tuple(np.asarray(full.u10_mps)[keep]),
                        tuple(np.asarray(full.direction_from_deg)[keep]),
                        f"{path.name} at {name}, hours {t0 / 3600:g}-{t0 / 3600 + hours:g}")
    scale = number(table.get("scale", 1.0), "storm.scale", file, 0.0, 10.0)
    return storm.scaled(scale) if scale != 1.0 else storm


def load_study(path) -> StormStudy:
    """Read a storm study file (``[run]``, ``[storm]``, ``[policy]``); errors name file and field.

    Parameters
    ----------
    path : str or Path
        The study file.

    Returns
    -------
    StormStudy
    """
    return load_study_file(path, "storm study", parse_study)


def parse_study(data: dict, file: str = "<storm study>", base_dir=None) -> StormStudy:
    """A parsed storm study file, checked.

    Parameters
    ----------
    data : dict
        The parsed file.
    file : str
        The file's name, in errors.
    base_dir : str or Path, optional
        The folder its relative paths start from (default: the working directory).

    Returns
    -------
    StormStudy
    """
    base_dir = Path(base_dir) if base_dir is not None else Path(".")
    check_tables(data, ("run", "storm", "policy"), file, describe="tables [run], [storm], [policy]")
    run = check_table(data, "run", file)
    check_keys(run, _RUN_KEYS, "run", file)
    scenario = study_scenario(run, "run", base_dir, file)
    storm_table = check_table(data, "storm", file)
    if storm_table.get("kind") == "anemometer_csv":
        sc = load_scenario(scenario)
        storm = storm_from_csv(storm_table, load_site(sc.site_file, net_file=sc.net_file), file, base_dir)
    else:
        storm = storm_series(storm_table, file)
    name = "custom"
    if "policy" in run:  # a named rule of the library (crosswind_traci.coupling.policy_library.POLICIES)
        if run["policy"] not in POLICIES:
            raise ConfigError("run.policy", run["policy"], "one of " + ", ".join(POLICIES), file=file)
        if "policy" in data:
            raise ConfigError("policy", "[policy]", "either run.policy (a name) or a [policy] table", file=file)
        name = run["policy"]
        policy = scenario_table(POLICIES[name], shipped_class_heights() or None)
    else:
        policy = dict(check_table(data, "policy", file))
        if not policy:
            raise ConfigError("policy", {}, "a [policy] table (the coupling's) or run.policy", file=file)
    kw = {}
    if "compression" in run:
        kw["compression"] = number(run["compression"], "run.compression", file, 1.0, 600.0)
    if "turbulence_intensity" in run:
        kw["turbulence_intensity"] = number(run["turbulence_intensity"], "run.turbulence_intensity", file, 0.0, 0.6)
    if "compare_without_policy" in run:
        kw["compare_without_policy"] = boolean(run, "run.compare_without_policy", file)
    if "mode" in run:
        kw["mode"] = string(run, "run.mode", file, choices=("fast", "interactive"))
    if "seed" in run:
        kw["seed"] = integer(run, "run.seed", file, lo=0, hi=2 ** 31 - 1)
    if "demand_level" in run:
        kw["demand_level"] = string(run, "run.demand_level", file)
    return StormStudy(file=str(file), scenario=scenario, storm=storm, policy=policy, policy_name=name, **kw)



def compress_policy(policy: dict, compression: float) -> dict:
    """The ``[policy]`` table with its time scales (averaging, lag, minimum durations) divided by
    ``compression`` (its thresholds kept).

    Parameters
    ----------
    policy : dict
        The coupling's ``[policy]`` table, in real time (not changed).
    compression : float
        The storm's compression.

    Returns
    -------
    dict
    """
    out = json.loads(json.dumps(policy))
    c = float(compression)
    out["averaging_s"] = float(out.get("averaging_s", 600.0)) / c
    out["lag_s"] = float(out.get("lag_s", 60.0)) / c
    for key in ("speed_limit", "ban"):
        for r in out.get(key, []):
            r["min_duration_s"] = float(r.get("min_duration_s", 600.0)) / c
    if "closure" in out:
        out["closure"]["min_duration_s"] = float(out["closure"].get("min_duration_s", 600.0)) / c
    return out


def compressed_storm(storm: StormSeries, compression: float, start_s: float) -> StormSeries:
    """The storm on SUMO's clock: real time / compression, starting at ``start_s`` (the end of the warm-up).

    Parameters
    ----------
    storm : StormSeries
        The storm in real time (t = 0 at its start).
    compression : float
        The compression.
    start_s : float
        SUMO's time of the storm's start [s].

    Returns
    -------
    StormSeries
    """
    return StormSeries(tuple(start_s + t / compression for t in storm.time_s), storm.u10_mps,
                       storm.direction_from_deg, f"{storm.source}, compressed x{compression:g}")
