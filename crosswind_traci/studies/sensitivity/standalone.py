"""The standalone result of the sensitivity study: the protrusion threshold of a vehicle class in an
idealised gust, from the physics core alone.

The threshold is the critical gust speed for protrusion in the seed paper's idealised gust (uniform crosswind
for 2 s from calm, Maruyama & Yamazaki 2006 Fig. 12; criterion and geometry of
:mod:`crosswind_traci.studies.characteristic`), from the physics core's ``Fleet`` (the integrator the coupling
uses): every wind speed of a grid and every driver sampling phase is one vehicle of one vectorised
simulation, the threshold being the lowest grid speed at which the body outline crosses a lane marking,
averaged over the phases (the phase moves thresholds by 1-3 m/s, a property of the driver population:
docs/references.md, "The seed paper"). The inputs perturb the ``Fleet`` through
:func:`crosswind_traci.physics.perturb.perturbed_fleet`, the function ``run_scenario`` uses for
``physics.aero_coefficient_scale`` (F = s C q A, through the air density of each class's parameter row).
"""
from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ...errors import ConfigError
from ...physics import default_driver
from ...physics.perturb import perturbed_fleet
from ..characteristic import GustCase, body_excursion_m, class_geometry

if TYPE_CHECKING:  # for annotations only: study.py imports this module
    from .study import SensitivityStudy


def protrusion_threshold(vehicle: str, *, speed_kmh: float = 100.0, wind_angle_deg: float = 90.0,
                         gust_duration_s: float = 2.0, phases: int = 4, grid_step_mps: float = 0.25,
                         grid_max_mps: float = 45.0, aero_coefficient_scale: float = 1.0, friction: float = 1.0,
                         preview_time_s: float | None = None, gain_scale: float = 1.0) -> dict:
    """Critical speed of the idealised gust for protrusion (module docstring), phase-averaged.

    One ``Fleet`` holds a vehicle per (grid wind speed, driver phase); the gust
    (:class:`~crosswind_traci.studies.characteristic.GustCase`: on from calm at 0.5 s for ``gust_duration_s``,
    6 s after it) is uniform along the body. Per phase the threshold is the lowest grid speed that protrudes
    (inf if none).

    Parameters
    ----------
    vehicle : str
        A vehicle class name.
    speed_kmh : float
        Vehicle speed [km/h].
    wind_angle_deg : float
        Wind angle relative to the direction of travel [deg].
    gust_duration_s : float
        How long the gust blows [s].
    phases : int
        Driver sampling phases, uniform over the sampling period (1: phase 0).
    grid_step_mps : float
        Step of the wind-speed grid [m/s].
    grid_max_mps : float
        Highest grid speed [m/s].
    aero_coefficient_scale : float
        Factor on every aerodynamic coefficient [-].
    friction : float
        Factor on the tyres' peak friction [-].
    preview_time_s : float, optional
        Driver preview time tau [s] (default: the class's driver's).
    gain_scale : float
        Factor on the driver's gain [-].

    Returns
    -------
    dict
        ``vehicle_class``, ``threshold_mps`` (mean over the phases; inf if any phase never protrudes),
        ``threshold_min_mps``, ``threshold_max_mps`` and ``per_phase_mps`` [m/s].

    Raises
    ------
    ConfigError
        The perturbed driver loop is unstable (``physics`` checks each driver).
    """
    gust = GustCase(duration_s=gust_duration_s)
    # the class's own default driver, as the coupling (Fleet driver=True) and characteristic.critical_wind_speed
    # use: a class with a driver file (a truck, a coach) is not driven by the paper's car driver
    base = default_driver(vehicle)
    tau = base.preview_time_s if preview_time_s is None else float(preview_time_s)
    winds = np.arange(grid_step_mps, grid_max_mps + 1e-9, grid_step_mps)
    phase_values = (np.arange(phases) + 0.5) / phases if phases > 1 else np.array([0.0])
    drivers = [dataclasses.replace(base, preview_time_s=tau, gain_scale=base.gain_scale * gain_scale, phase=float(p))
               for p in phase_values for _ in winds]
    u = np.tile(winds, len(phase_values))
    n = u.size
    fleet = perturbed_fleet(aero_coefficient_scale=aero_coefficient_scale, friction=friction, capacity=n)
    speed = speed_kmh / 3.6
    slots = fleet.add([vehicle] * n, np.full(n, speed), 0.0, drivers)
    points = fleet.body_sample_points_m(slots)
    used = np.isfinite(points)
    geo = class_geometry(vehicle)
    angle = np.full(n, math.radians(wind_angle_deg))
    dt = 0.01  # as simulate_vehicle's default output / wind-sampling step
    unit = gust.wind(1.0)  # the idealised callables are linear in their amplitude
    peak = np.full(n, -np.inf)
    for k in range(int(round(gust.total_s / dt))):
        t = k * dt
        x = fleet.x_m[slots][:, None] - np.where(used, points, 0.0)
        w = np.asarray(unit(x.ravel(), t), dtype=float).reshape(x.shape) * u[:, None]
        w = np.where(used, w, np.nan)
        fleet.advance(slots, dt, np.full(n, speed), w, angle)
        exc = body_excursion_m(fleet.lateral_offset_m[slots], fleet.yaw_angle_rad[slots], **geo)
        peak = np.maximum(peak, exc)
    hit = (peak > 0.0).reshape(len(phase_values), winds.size)
    per_phase = np.array([winds[np.argmax(h)] if h.any() else np.inf for h in hit])
    return {"vehicle_class": vehicle, "threshold_mps": float(np.mean(per_phase)),
            "threshold_min_mps": float(np.min(per_phase)), "threshold_max_mps": float(np.max(per_phase)),
            "per_phase_mps": per_phase.tolist()}


def standalone_table(study: SensitivityStudy, progress: bool = True) -> pd.DataFrame:
    """One row per (class, input, level) with the phase-averaged protrusion threshold and its change from
    the base; an input whose value makes the driver loop unstable is reported as such (no threshold).

    Parameters
    ----------
    study : SensitivityStudy
        The study (its classes, gust and inputs).
    progress : bool
        Show a progress bar (one step per threshold: a class at one input value).

    Returns
    -------
    DataFrame
        ``vehicle_class``, ``input``, ``level``, ``value``, ``threshold_mps`` (min, max), ``note``,
        ``base_threshold_mps``, ``change_mps``, ``change_pct``.
    """
    kw = dict(speed_kmh=study.speed_kmh, wind_angle_deg=study.wind_angle_deg, gust_duration_s=study.gust_duration_s,
              phases=study.phases, grid_step_mps=study.grid_step_mps, grid_max_mps=study.grid_max_mps)
    from tqdm import tqdm

    rows = []
    cases = len(study.classes) * (1 + 2 * sum(1 for i in study.inputs if i.standalone))
    bar = tqdm(total=cases, unit="threshold", desc="sensitivity: standalone thresholds", disable=not progress,
               dynamic_ncols=True)
    for cls in study.classes:
        # the input's base value stands for the class's own default preview time (protrusion_threshold's driver)
        tau0 = default_driver(cls).preview_time_s
        bar.set_postfix_str(f"{cls}, base")
        base = protrusion_threshold(cls, **kw)
        bar.update(1)
        rows.append({"vehicle_class": cls, "input": "base", "level": "base", "value": np.nan,
                     "threshold_mps": base["threshold_mps"], "threshold_min_mps": base["threshold_min_mps"],
                     "threshold_max_mps": base["threshold_max_mps"], "note": ""})
        for inp in study.inputs:
            if not inp.standalone:
                continue
            for level, value in (("low", inp.low), ("high", inp.high)):
                args = dict(kw)
                if inp.name == "aero_coefficient_scale":
                    args["aero_coefficient_scale"] = value
                elif inp.name == "friction":
                    args["friction"] = value
                elif inp.name == "preview_time_s":
                    args["preview_time_s"] = value * tau0 / inp.base
                elif inp.name == "gain_scale":
                    args["gain_scale"] = value / inp.base
                note = ""
                bar.set_postfix_str(f"{cls}, {inp.name} {level}")
                try:
                    r = protrusion_threshold(cls, **args)
                except ConfigError as exc:  # an unstable driver loop (the physics core's driver check)
                    r = {"threshold_mps": np.nan, "threshold_min_mps": np.nan, "threshold_max_mps": np.nan}
                    note = f"not simulated: {exc}"[:160]
                bar.update(1)
                rows.append({"vehicle_class": cls, "input": inp.name, "level": level, "value": value,
                             "threshold_mps": r["threshold_mps"], "threshold_min_mps": r["threshold_min_mps"],
                             "threshold_max_mps": r["threshold_max_mps"], "note": note})
    bar.close()
    out = pd.DataFrame(rows)
    base = out[out["input"] == "base"].set_index("vehicle_class")["threshold_mps"]
    out["base_threshold_mps"] = out["vehicle_class"].map(base)
    out["change_mps"] = out["threshold_mps"] - out["base_threshold_mps"]
    with np.errstate(divide="ignore", invalid="ignore"):
        out["change_pct"] = 100.0 * out["change_mps"] / out["base_threshold_mps"]
    return out
