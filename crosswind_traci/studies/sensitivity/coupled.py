"""The coupled result of the sensitivity study: protrusion and conflict rates of SUMO runs with each input
at its low and high value, one at a time.

Protrusions and conflicts per million vehicle-km in the gust zones of the study's scenario at a reference
``U10``, each run a plain ``crosswind run`` of the sweep engine, every input a scenario key read and checked
by the coupling's scenario loader. All runs share one seed (the inputs are listed in the sweep's
``common_random_numbers``): the same traffic, drivers and normalised turbulence, so a change is the input's.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ...sweep.dataset import read_table
from ...sweep.parameters import PARAMETERS
from ...sweep.spec import parse_sweep
from ..rates import rate_with_interval

if TYPE_CHECKING:  # for annotations only: study.py imports this module
    from .study import SensitivityStudy


def sweep_table(study: SensitivityStudy) -> dict:
    """The sweep table of the coupled part: the base point and each input at its low and high value (one at a
    time), every run on the same seed (the inputs are common random numbers), each a ``crosswind run``.

    Parameters
    ----------
    study : SensitivityStudy
        The study.

    Returns
    -------
    dict
        ``[sweep]``, ``[fixed]`` and the one-at-a-time points under ``_points`` (input, level, parameters):
        :func:`sweep_spec` turns them into runs.
    """
    coupled = [i for i in study.inputs if i.coupled]
    crn = sorted({n for n, p in PARAMETERS.items() if p.treatment} | {i.name for i in coupled})
    return {"sweep": {"name": "sensitivity", "scenario": str(study.scenario), "replicates": study.replicates,
                      "max_retries": 1, "timeout_s": float(study.timeout_s), "common_random_numbers": crn},
            "fixed": {"end_s": float(study.end_s), "mode": study.mode, "wind_speed_mps": float(study.wind_speed_mps),
                      "wind_direction_deg": float(study.wind_direction_deg)},
            "random": {}, "grid": {}, "_points": _points(coupled)}


def _points(coupled) -> list[dict]:
    pts = [{"input": "base", "level": "base", "params": {i.name: i.base for i in coupled}}]
    for i in coupled:
        for level, value in (("low", i.low), ("high", i.high)):
            if value != i.base:
                pts.append({"input": i.name, "level": level, "params": {**{j.name: j.base for j in coupled},
                                                                       i.name: value}})
    return pts


def sweep_spec(study: SensitivityStudy):
    """The sweep of the coupled part (one-at-a-time points are not a grid: the spec is built by expanding a
    grid per point and joining the runs).

    Parameters
    ----------
    study : SensitivityStudy
        The study.

    Returns
    -------
    (SweepSpec, dict)
        The sweep and run id -> (input, level).
    """
    table = sweep_table(study)
    points = table.pop("_points")
    table.pop("random")
    runs, labels = [], {}
    spec = None
    for p in points:
        t = dict(table, grid={k: [v] for k, v in p["params"].items()})
        spec = parse_sweep(t, file=f"<sensitivity {study.file}>")
        for r in spec.runs:
            if r.run_id not in labels:
                runs.append(r)
            labels.setdefault(r.run_id, (p["input"], p["level"]))
    return dataclasses.replace(spec, runs=tuple(runs)), labels


def coupled_table(sweep_dir, labels: dict, study: SensitivityStudy) -> pd.DataFrame:
    """Per (input, level): protrusion and conflict counts and rates per million vehicle-km in the gust
    zones with Garwood 95 % intervals, and the change from the base.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep directory.
    labels : dict
        Run id -> (input, level) (:func:`sweep_spec`).
    study : SensitivityStudy
        The study (the inputs' values).

    Returns
    -------
    DataFrame
        ``input``, ``level``, ``value``, ``runs``, ``vehicle_km``, ``<e>_count`` and ``<e>_per_mvkm`` with
        ``_lo`` / ``_hi`` per event type, ``<e>_change_pct`` and ``<e>_beyond_noise`` (the interval does not
        overlap the base's) for protrusions and conflicts.
    """
    runs = pd.read_parquet(Path(sweep_dir) / "dataset" / "runs.parquet")
    runs = runs[(runs["state"] == "done") & runs["run_id"].isin(list(labels))].copy()
    runs["input"] = [labels[r][0] for r in runs["run_id"]]
    runs["level"] = [labels[r][1] for r in runs["run_id"]]
    ev = read_table(sweep_dir, "events")
    if "event_type" not in ev:  # no event at all (an empty dataset has no schema)
        ev["event_type"] = pd.Series([], dtype=object)
    ev = ev.merge(runs[["run_id", "input", "level"]], on="run_id")
    ex = read_table(sweep_dir, "exposure")
    if "vehicle_km" not in ex:
        ex["vehicle_km"] = pd.Series([], dtype=float)
    ex = ex.merge(runs[["run_id", "input", "level"]], on="run_id")
    values = {(i.name, "low"): i.low for i in study.inputs} | {(i.name, "high"): i.high for i in study.inputs}
    rows = []
    for (inp, level), g in runs.groupby(["input", "level"], sort=False):
        vkm = float(ex.loc[(ex["input"] == inp) & (ex["level"] == level), "vehicle_km"].sum())
        row = {"input": inp, "level": level, "value": values.get((inp, level), np.nan), "runs": len(g),
               "vehicle_km": vkm}
        for e in ("protrusion", "conflict", "lift_off", "sideslip"):
            k = int(((ev["input"] == inp) & (ev["level"] == level) & (ev["event_type"] == e)).sum())
            r, lo, hi = rate_with_interval(k, vkm, scale=1e6)
            row |= {f"{e}_count": k, f"{e}_per_mvkm": float(r), f"{e}_per_mvkm_lo": float(lo),
                    f"{e}_per_mvkm_hi": float(hi)}
        rows.append(row)
    out = pd.DataFrame(rows)
    if (out["input"] == "base").any():
        b = out[out["input"] == "base"].iloc[0]
        for e in ("protrusion", "conflict"):
            out[f"{e}_change_pct"] = 100.0 * (out[f"{e}_per_mvkm"] / b[f"{e}_per_mvkm"] - 1.0) \
                if b[f"{e}_per_mvkm"] > 0 else np.nan
            # beyond sampling noise: the level's 95 % interval does not overlap the base's
            out[f"{e}_beyond_noise"] = (out[f"{e}_per_mvkm_lo"] > b[f"{e}_per_mvkm_hi"]) | \
                                       (out[f"{e}_per_mvkm_hi"] < b[f"{e}_per_mvkm_lo"])
    return out
