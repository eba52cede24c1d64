"""What the replicates say about the spread of event counts beyond Poisson.

Events in one run are not independent draws: one vehicle can protrude several times in one gust, and one
turbulence realisation moves every vehicle of a run. Replicates (the same point of a sweep on different
seeds) show this as more spread between runs than a Poisson count allows. The quasi-Poisson dispersion
factor measures it:

    phi = sum_cells sum_r (k_r - x_r K / X)^2 / (x_r K / X)  /  sum_cells (R_cell - 1)

over the sweep's design cells (the same U10, direction and treatment) with R_cell >= 2 replicates and at
least one event, for k_r events in x_r vehicle-km of replicate r (K, X the cell's totals). phi = 1 is
Poisson; the risk model's draws are widened by it (:class:`.risk_model.RiskModel`, ``dispersion``). With a
single replicate per cell there is nothing to measure and phi = 1 is assumed (said so in the report).

Reference: McCullagh, P. & Nelder, J.A. (1989). Generalized Linear Models, 2nd ed., Chapman & Hall, section
6.2 (over-dispersion, the Pearson estimate of the dispersion parameter).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

#: the sweep parameters that define a design cell (runs of one cell differ only by their seed)
DESIGN_PARAMETERS = ("param_wind_speed_mps", "param_wind_direction_deg", "param_policy", "param_barrier_layout")


def replicate_dispersion(events: pd.DataFrame, exposure: pd.DataFrame, runs: pd.DataFrame,
                         event_types=("protrusion", "conflict", "lift_off", "sideslip")) -> pd.DataFrame:
    """The quasi-Poisson dispersion factor per vehicle class and event type (module docstring).

    Parameters
    ----------
    events : DataFrame
        ``run_id``, ``vehicle_class``, ``event_type``.
    exposure : DataFrame
        ``run_id``, ``vehicle_class``, ``vehicle_km``.
    runs : DataFrame
        ``run_id`` and the sweep parameters of :data:`DESIGN_PARAMETERS` that it has.
    event_types : sequence of str
        The event types measured.

    Returns
    -------
    DataFrame
        ``vehicle_class``, ``event_type``, ``dispersion`` (>= 1; 1 where nothing could be measured),
        ``dispersion_measured`` (the Pearson estimate, NaN without degrees of freedom), ``dof``.
    """
    design = [c for c in DESIGN_PARAMETERS if c in runs.columns]
    cells = runs[["run_id", *design]].copy()
    cells["run_id"] = cells["run_id"].astype(str)
    cells["cell"] = [("|".join(str(v) for v in row) if design else "") for row in cells[design].itertuples(index=False)]
    vkm = exposure.groupby(["run_id", "vehicle_class"])["vehicle_km"].sum().rename("x").reset_index()
    vkm = vkm.merge(cells[["run_id", "cell"]], on="run_id")
    rows = []
    for e in event_types:
        k = events[events["event_type"] == e].groupby(["run_id", "vehicle_class"]).size().rename("k").reset_index()
        t = vkm.merge(k, on=["run_id", "vehicle_class"], how="left").fillna({"k": 0})
        for cls, g in t.groupby("vehicle_class"):
            chi2, dof = 0.0, 0
            for _, c in g.groupby("cell"):
                total_k, total_x = float(c["k"].sum()), float(c["x"].sum())
                if len(c) < 2 or total_k <= 0 or total_x <= 0:
                    continue
                expected = c["x"].to_numpy(float) * total_k / total_x
                ok = expected > 0
                chi2 += float(np.sum((c["k"].to_numpy(float)[ok] - expected[ok]) ** 2 / expected[ok]))
                dof += int(ok.sum()) - 1
            measured = chi2 / dof if dof > 0 else float("nan")
            rows.append({"vehicle_class": cls, "event_type": e,
                         "dispersion": max(1.0, measured) if dof > 0 else 1.0,
                         "dispersion_measured": measured, "dof": dof})
    return pd.DataFrame(rows, columns=["vehicle_class", "event_type", "dispersion", "dispersion_measured", "dof"])


def dispersion_map(table: pd.DataFrame, curve_event_types=None) -> dict:
    """(class, curve event type) -> dispersion, for :class:`.risk_model.RiskModel`; the split conflict types
    (``conflict_contact``, ``conflict_near_miss``) take the factor of ``conflict``.

    Parameters
    ----------
    table : DataFrame
        :func:`replicate_dispersion`.
    curve_event_types : sequence of str, optional
        Extra event types of the curves mapped to their parent type (default: the conflict kinds).

    Returns
    -------
    dict
    """
    out = {(r.vehicle_class, r.event_type): float(r.dispersion) for r in table.itertuples()}
    for child in curve_event_types or ("conflict_contact", "conflict_near_miss"):
        parent = child.split("_")[0] if child.startswith("conflict") else child
        for (cls, e), phi in list(out.items()):
            if e == parent:
                out[(cls, child)] = phi
    return out
