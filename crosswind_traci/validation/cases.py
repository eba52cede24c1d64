"""The numbers behind the seed paper's Figs. 4, 7, 12 and 14, computed from the one parameter set.

Each function runs a batch of vehicles in one ``Fleet`` (one vehicle per wind speed x driver phase), the
same kernel ``simulate_vehicle`` loops around, with the wind sampled every ``dt_s`` (default 0.01 s, as
``simulate_vehicle``). Conditions (docs/validation.md, docs/glossary.md):

- Fig. 4: no driver, uniform wind for 1 s from calm, 40-100 km/h: maximum |yaw rate|.
- Fig. 7: 90 km/h, 22.5 m/s, a 0.6 s uniform ``pulse`` (simulator) or a 15 m ``section`` (Kito et al.'s
  fans), the latter also with the real-car model (``real_car``: a realistic yaw inertia and a lag of each
  body strip's load); the first yaw-rate peak timed from the moment the wind first acts on the body,
  driver phase averaged.
- Fig. 12: with driver, uniform wind for 2 s from calm; the protrusion wind is the wind speed at which the
  largest course deviation (|lateral offset of the c.g.|) within 10 s of the onset reaches 1.0 m. The
  driver's sampling phase relative to the onset is part of the population: the threshold is found per
  phase (``phases`` equally spaced over T) and averaged.
- Fig. 14: 100 km/h, ``cosine_gust(25, x0, D, 300)``: largest course deviation, phase averaged.

References
----------
Maruyama, Y. & Yamazaki, F. (2006). Driving simulator experiment on the moving stability of an automobile
under strong crosswind. J. Wind Eng. Ind. Aerodyn. 94, 191-201: Figs. 4, 7, 12, 14, Eq. (12).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from ..errors import ConfigError
from ..physics.classes import load_vehicle_class
from ..physics.columns import CP_IZ
from ..physics.driver import DriverParams, default_driver
from ..physics.fleet import Fleet
from ..wind.idealised import cosine_gust, section

DEFAULT_PHASES = 8
DT_S = 0.01
ONSET_S = 1.0
#: Fig. 7, the real-car model: the yaw inertia of Kito et al.'s real car [kg m^2]. Table 1's 637 kg m^2
#: (radius of gyration 0.76 m) is low for a compact car (docs/references.md, The seed paper); 1600 kg m^2 is
#: a radius of gyration of 1.21 m (Iz / (m lf lr) = 0.89), below the BMW 320i's 1791 kg m^2 at 1093 kg
#: (CommonRoad vehicle parameters 2, docs/references.md) (assumption: no measured value of the test car)
REAL_CAR_YAW_INERTIA_KGM2 = 1600.0
#: Fig. 7, the real-car model: each body strip's load lags its quasi-steady value by a first-order lag whose
#: 10-90 % rise time (2.2 tau) is one body-length transit of the relative air, L / V_rel: a gust front's
#: transient side force builds up over about the time the air takes to pass the body (Hucho & Emmelmann
#: 1973; quasi-steady loads mispredict sharp changes: Mansor & Passmore 2008, Charuvisit et al. 2004;
#: docs/references.md, Aerodynamics) (assumption: the rise-time reading of "about one body length")
REAL_CAR_LAG_RISE_FACTOR = 2.2

#: Fig. 14: where the cosine gust starts [m of road, from the vehicle's start] (assumption: the paper gives
#: no start; 50 m at 100 km/h is 1.8 s of calm running first)
FIG14_START_X_M = 50.0


def _phased(driver: DriverParams | None, phases: int, vehicle: str = "compact_car") -> list[DriverParams]:
    """``phases`` copies of the driver at sampling phases k / phases; ``None`` is the class's own default
    driver (``default_driver(vehicle)``, as ``Fleet.add(driver=True)``: the paper driver for the compact
    car and every class without a driver file)."""
    d = default_driver(vehicle) if driver is None else driver
    return [replace(d, phase=k / phases) for k in range(phases)]


def run_batch(vehicle: str, speed_kmh: float, wind_xt, drivers: list, duration_s: float,
              dt_s: float = DT_S, wind_angle_deg: float = 90.0, substep_s: float | None = None,
              integrator: str = "etd2", yaw_inertia_kgm2: float | None = None,
              load_lag_s: float = 0.0) -> dict[str, np.ndarray]:
    """Run one vehicle per driver, all of one class at one speed, in one ``Fleet``.

    Parameters
    ----------
    vehicle : str
        The vehicle class.
    speed_kmh : float
        Held speed [km/h].
    wind_xt : callable
        ``wind_xt(x, t, rows)``: wind speeds [m/s] at the sample points x (n, P) [m of road] at time t [s]
        for the vehicle rows ``rows``.
    drivers : list of DriverParams or None
        One per vehicle (None: no driver).
    duration_s : float
        Simulated time [s].
    dt_s : float, optional
        Output and wind-sampling interval [s] (default 0.01).
    wind_angle_deg : float, optional
        Relative wind angle [deg] (default 90: from the left).
    substep_s : float, optional
        Largest integrator sub-step [s] (default ``Fleet``'s).
    integrator : {"etd2", "rk4"}
        The integrator.
    yaw_inertia_kgm2 : float, optional
        Replaces the class's yaw inertia Iz [kg m^2] (the real-car model of Fig. 7; default: the class's).
    load_lag_s : float, optional
        Time constant of a first-order lag of each body strip's wind (the load of its sample point) [s]
        (the real-car model of Fig. 7; default 0: quasi-steady loads).

    Returns
    -------
    dict of str to ndarray
        Time series (steps + 1, n): "y" offset [m], "psi" yaw angle [rad], "r" yaw rate [rad/s],
        "A" steering-wheel angle [rad], "ltr" load transfer ratio; "t" [s] and the final "status".

    Notes
    -----
    The strip lag: w_eff' = (w - w_eff) / tau at every sample point, integrated exactly over each dt_s with
    the wind held, w_eff(t + dt) = w + (w_eff(t) - w) exp(-dt / tau).
    """
    n = len(drivers)
    kwargs = {} if substep_s is None else {"substep_s": substep_s}
    fleet = Fleet(capacity=n, integrator=integrator, **kwargs)
    slots = fleet.add([vehicle] * n, speed_kmh / 3.6, driver=drivers)
    if yaw_inertia_kgm2 is not None:
        # the class's parameter row is shared by the fleet's vehicles of the class (as physics.perturb does)
        fleet._cp[fleet._class_id(vehicle), CP_IZ] = float(yaw_inertia_kgm2)
    decay = math.exp(-dt_s / load_lag_s) if load_lag_s > 0.0 else 0.0
    w_eff = None
    pts = fleet.body_sample_points_m(slots)
    steps = int(round(duration_s / dt_s))
    rec = {k: np.empty((steps + 1, n)) for k in ("y", "psi", "r", "A", "ltr")}
    t = np.arange(steps + 1) * dt_s
    ang = np.full(n, math.radians(wind_angle_deg))
    u = np.full(n, speed_kmh / 3.6)
    rows = np.arange(n)
    for k in range(steps + 1):
        rec["y"][k] = fleet.lateral_offset_m[slots]
        rec["psi"][k] = fleet.yaw_angle_rad[slots]
        rec["r"][k] = fleet.yaw_rate_radps[slots]
        rec["A"][k] = fleet.steering_wheel_angle_rad(slots)
        rec["ltr"][k] = fleet.load_transfer_ratio[slots]
        if k == steps:
            break
        x = fleet.x_m[slots][:, None] - pts
        w = np.where(np.isfinite(pts), wind_xt(x, t[k], rows), np.nan)
        if load_lag_s > 0.0:
            w_eff = np.where(np.isfinite(pts), 0.0, np.nan) if w_eff is None else w_eff
            w_eff = w + (w_eff - w) * decay
            w = w_eff
        fleet.advance(slots, dt_s, u, w, ang)
    rec["t"] = t
    rec["status"] = fleet.status[slots].copy()
    return rec


def _pulse_batch(vehicle, speed_kmh, winds, drivers, wind_duration_s, total_s, **kw):
    winds = np.asarray(winds, float)
    nw, nd = winds.size, len(drivers)
    w_row = np.repeat(winds, nd)
    d_all = drivers * nw

    def wind_xt(x, t, rows):
        on = ONSET_S <= t < ONSET_S + wind_duration_s
        return np.broadcast_to((w_row[rows] if on else 0.0 * w_row[rows])[:, None], x.shape)

    rec = run_batch(vehicle, speed_kmh, wind_xt, d_all, ONSET_S + total_s, **kw)
    return rec, nw, nd


def fig12_responses(speed_kmh: float, winds_mps, vehicle: str = "compact_car",
                    driver: DriverParams | None = None, phases: int = DEFAULT_PHASES, **kw) -> pd.DataFrame:
    """Fig. 12: per wind speed, the phase-averaged largest course deviation and largest |yaw angle| within
    10 s of a 2 s uniform wind from calm, with the driver.

    Parameters
    ----------
    speed_kmh : float
        Held speed [km/h].
    winds_mps : array of float
        Wind speeds [m/s].
    vehicle : str, optional
        The vehicle class (default "compact_car").
    driver : DriverParams, optional
        The driver (default: the class's own default driver), copied at each sampling phase.
    phases : int, optional
        Driver sampling phases k / phases of T to average over.
    **kw
        Passed to :func:`run_batch` (dt_s, wind_angle_deg, substep_s, integrator).

    Returns
    -------
    pandas.DataFrame
        speed_kmh, wind_mps, max_deviation_m (phase mean) and its min / max over the phases [m],
        max_yaw_angle_deg (phase mean) [deg].
    """
    drivers = _phased(driver, phases, vehicle)
    rec, nw, nd = _pulse_batch(vehicle, speed_kmh, winds_mps, drivers, 2.0, 10.0, **kw)
    dev = np.abs(rec["y"]).max(axis=0).reshape(nw, nd)
    yaw = np.degrees(np.abs(rec["psi"]).max(axis=0)).reshape(nw, nd)
    return pd.DataFrame({"speed_kmh": speed_kmh, "wind_mps": np.asarray(winds_mps, float),
                         "max_deviation_m": dev.mean(axis=1), "max_deviation_min_m": dev.min(axis=1),
                         "max_deviation_max_m": dev.max(axis=1), "max_yaw_angle_deg": yaw.mean(axis=1)})


def _first_crossing(winds, values, level):
    """The wind at which ``values`` first reach ``level`` (linear interpolation between grid winds); NaN
    if they never do on the grid, or already do at its first wind (the crossing lies below the grid)."""
    above = np.flatnonzero(values >= level)
    if above.size == 0:
        return float("nan")
    j = above[0]
    if j == 0:
        return float("nan")
    w0, w1, v0, v1 = winds[j - 1], winds[j], values[j - 1], values[j]
    return float(w0 + (level - v0) * (w1 - w0) / (v1 - v0))


def fig12_protrusion_wind(speed_kmh: float, vehicle: str = "compact_car", driver: DriverParams | None = None,
                          phases: int = DEFAULT_PHASES, threshold_m: float = 1.0, winds_mps=None,
                          detail: bool = False, **kw):
    """Fig. 12's protrusion wind: the wind speed (2 s from calm) at which the largest course deviation
    within 10 s reaches ``threshold_m``.

    Found per driver phase by linear interpolation on the wind grid and averaged over the phases (NaN if
    a phase's crossing lies outside the grid).

    Parameters
    ----------
    speed_kmh : float
        Held speed [km/h].
    vehicle : str, optional
        The vehicle class (default "compact_car").
    driver : DriverParams, optional
        The driver (default: the class's own default driver), copied at each sampling phase.
    phases : int, optional
        Driver sampling phases k / phases of T to average over.
    threshold_m : float, optional
        The course deviation that counts as a protrusion [m] (default 1.0, the paper's).
    winds_mps : array of float, optional
        The wind grid [m/s] (default 3-50 m/s in 0.5 m/s steps).
    detail : bool, optional
        Also return the per-phase thresholds.
    **kw
        Passed to :func:`run_batch` (dt_s, wind_angle_deg, substep_s, integrator).

    Returns
    -------
    float or (float, ndarray)
        The protrusion wind [m/s]; with ``detail`` also the per-phase thresholds [m/s].
    """
    winds = np.arange(3.0, 50.01, 0.5) if winds_mps is None else np.asarray(winds_mps, float)
    drivers = _phased(driver, phases, vehicle)
    rec, nw, nd = _pulse_batch(vehicle, speed_kmh, winds, drivers, 2.0, 10.0, **kw)
    dev = np.abs(rec["y"]).max(axis=0).reshape(nw, nd)
    per_phase = np.array([_first_crossing(winds, dev[:, j], threshold_m) for j in range(nd)])
    value = float(np.mean(per_phase))
    return (value, per_phase) if detail else value


def fig4_max_yaw_rate(speed_kmh: float, winds_mps, vehicle: str = "compact_car", **kw) -> np.ndarray:
    """Fig. 4(a): largest |yaw rate| without driver for a 1 s uniform wind from calm.

    Parameters
    ----------
    speed_kmh : float
        Held speed [km/h].
    winds_mps : array of float
        Wind speeds [m/s].
    vehicle : str, optional
        The vehicle class (default "compact_car").
    **kw
        Passed to :func:`run_batch`.

    Returns
    -------
    ndarray
        Largest |yaw rate| [deg/s] per wind speed.
    """
    rec, nw, nd = _pulse_batch(vehicle, speed_kmh, winds_mps, [None], 1.0, 5.0, **kw)
    return np.degrees(np.abs(rec["r"]).max(axis=0))


def fig4_lateral_displacement(speed_kmh: float, wind_mps: float = 25.0, vehicle: str = "compact_car",
                              duration_s: float = 5.0, **kw) -> pd.DataFrame:
    """Fig. 4(b): lateral displacement without driver, 1 s of wind from calm.

    Parameters
    ----------
    speed_kmh : float
        Held speed [km/h].
    wind_mps : float, optional
        Wind speed [m/s] (default 25).
    vehicle : str, optional
        The vehicle class (default "compact_car").
    duration_s : float, optional
        Simulated time after the onset [s] (default 5).
    **kw
        Passed to :func:`run_batch`.

    Returns
    -------
    pandas.DataFrame
        t_s [s], lateral_offset_m [m].
    """
    rec, _, _ = _pulse_batch(vehicle, speed_kmh, [wind_mps], [None], 1.0, duration_s, **kw)
    return pd.DataFrame({"t_s": rec["t"], "lateral_offset_m": rec["y"][:, 0]})


def _first_peak_time(t, r, t0):
    """Time after t0 of the first local extremum of the yaw rate in the direction of its first swing
    (ignoring wiggles below 10 % of the run's largest |r|)."""
    mask = t >= t0
    tt, rr = t[mask], r[mask]
    big = np.max(np.abs(rr))
    if big == 0:
        return float("nan")
    start = np.flatnonzero(np.abs(rr) > 0.1 * big)
    if start.size == 0:
        return float("nan")
    sign = np.sign(rr[start[0]])
    x = sign * rr
    for k in range(start[0] + 1, x.size - 1):
        if x[k] >= x[k - 1] and x[k] > x[k + 1]:
            # parabolic refinement of the peak between samples
            den = x[k - 1] - 2 * x[k] + x[k + 1]
            off = 0.5 * (x[k - 1] - x[k + 1]) / den if den != 0 else 0.0
            return float(tt[k] + off * (tt[1] - tt[0]) - t0)
    return float("nan")


def fig7_first_peak(kind: str = "pulse", speed_kmh: float = 90.0, wind_mps: float = 22.5,
                    vehicle: str = "compact_car", driver: DriverParams | None = None,
                    phases: int = DEFAULT_PHASES, dt_s: float = 0.005, detail: bool = False, **kw):
    """Fig. 7: time of the first yaw-rate peak after the wind first acts on the body, driver phase averaged.

    Parameters
    ----------
    kind : {"pulse", "section", "real_car"}
        "pulse": uniform wind for 0.6 s from t = 1 s (the simulator, Table 1); "section": a 15 m stretch of
        wind starting 30 m ahead of the front bumper (Kito et al.'s fans) with Table 1's car and
        quasi-steady loads; "real_car": the same section with the real-car model (the yaw inertia
        :data:`REAL_CAR_YAW_INERTIA_KGM2` and each strip's load lagged by tau = L / (2.2 V_rel),
        :data:`REAL_CAR_LAG_RISE_FACTOR`).
    speed_kmh : float, optional
        Held speed [km/h] (default 90).
    wind_mps : float, optional
        Wind speed [m/s] (default 22.5).
    vehicle : str, optional
        The vehicle class (default "compact_car").
    driver : DriverParams, optional
        The driver (default: the class's own default driver), copied at each sampling phase.
    phases : int, optional
        Driver sampling phases k / phases of T to average over.
    dt_s : float, optional
        Output and wind-sampling interval [s] (default 0.005).
    detail : bool, optional
        Also return the per-phase times.
    **kw
        Passed to :func:`run_batch` (dt_s, wind_angle_deg, substep_s, integrator).

    Returns
    -------
    float or (float, ndarray)
        The first-peak time [s]; with ``detail`` also the per-phase times [s].

    Raises
    ------
    ConfigError
        An unknown ``kind``.
    """
    drivers = _phased(driver, phases, vehicle)
    u = speed_kmh / 3.6
    if kind == "pulse":
        t0 = ONSET_S

        def wind_xt(x, t, rows):
            on = ONSET_S <= t < ONSET_S + 0.6
            return np.full(x.shape, wind_mps if on else 0.0)
    elif kind in ("section", "real_car"):
        start_x = 30.0
        t0 = start_x / u
        w = section(wind_mps, start_x, 15.0)

        def wind_xt(x, t, rows):
            return w(x, t)
        if kind == "real_car":
            length = load_vehicle_class(vehicle).length_m
            kw = {"yaw_inertia_kgm2": REAL_CAR_YAW_INERTIA_KGM2,
                  "load_lag_s": length / (REAL_CAR_LAG_RISE_FACTOR * math.hypot(u, wind_mps)), **kw}
    else:
        raise ConfigError("kind", kind, "'pulse', 'section' or 'real_car'")
    rec = run_batch(vehicle, speed_kmh, wind_xt, drivers, t0 + 3.0, dt_s=dt_s, **kw)
    times = np.array([_first_peak_time(rec["t"], rec["r"][:, j], t0) for j in range(len(drivers))])
    value = float(np.mean(times))
    return (value, times) if detail else value


def fig14_deviation(ramp_m: float, speed_kmh: float = 100.0, w0_mps: float = 25.0, hold_m: float = 300.0,
                    vehicle: str = "compact_car", driver: DriverParams | None = None,
                    phases: int = DEFAULT_PHASES, dt_s: float = 0.02, **kw) -> dict:
    """Fig. 14: course deviation in the cosine change of the wind ``cosine_gust(w0, 50 m, D, hold)``.

    Parameters
    ----------
    ramp_m : float
        Change distance D of Eq. (12) [m].
    speed_kmh : float, optional
        Held speed [km/h] (default 100).
    w0_mps : float, optional
        Wind speed after the change [m/s] (default 25).
    hold_m : float, optional
        Length of the full wind before it falls back [m] (default 300; not in the paper).
    vehicle : str, optional
        The vehicle class (default "compact_car").
    driver : DriverParams, optional
        The driver (default: the class's own default driver), copied at each sampling phase.
    phases : int, optional
        Driver sampling phases k / phases of T to average over.
    dt_s : float, optional
        Output and wind-sampling interval [s] (default 0.02).
    **kw
        Passed to :func:`run_batch` (dt_s, wind_angle_deg, substep_s, integrator).

    Returns
    -------
    dict
        "t_s" [s], "x_m" [m], "lateral_offset_m" (phase mean) [m], "max_deviation_m" (phase mean of the
        largest |offset|) [m], "per_phase_m" [m].

    References
    ----------
    Maruyama & Yamazaki (2006), Eq. (12) and Fig. 14.
    """
    drivers = _phased(driver, phases, vehicle)
    start_x = FIG14_START_X_M
    gust = cosine_gust(w0_mps, start_x, ramp_m, hold_m)
    length = start_x + 2 * ramp_m + hold_m + 150.0
    duration = length / (speed_kmh / 3.6) + 8.0

    def wind_xt(x, t, rows):
        return gust(x, t)

    rec = run_batch(vehicle, speed_kmh, wind_xt, drivers, duration, dt_s=dt_s, **kw)
    mean_y = rec["y"].mean(axis=1)
    per_phase = np.abs(rec["y"]).max(axis=0)
    return {"t_s": rec["t"], "x_m": rec["t"] * speed_kmh / 3.6, "lateral_offset_m": mean_y,
            "max_deviation_m": float(per_phase.mean()), "per_phase_m": per_phase}


def fig14_max_deviation(ramp_m: float, **kw) -> float:
    """Fig. 14: the phase-averaged largest course deviation for change distance D.

    Parameters
    ----------
    ramp_m : float
        Change distance D [m].
    **kw
        Passed to :func:`fig14_deviation`.

    Returns
    -------
    float
        The largest course deviation [m].
    """
    return fig14_deviation(ramp_m, **kw)["max_deviation_m"]
