"""Characteristic wind curves per vehicle class, in the manner of rail practice (EN 14067-6).

EN 14067-6 gives, for a train, the characteristic wind speed at which a safety criterion is just reached
(there: wheel unloading dQ/Q0 = 0.9) as a function of the vehicle speed and the wind angle, for a stated
idealised gust. Here, for each road vehicle class from the standalone physics
(:func:`crosswind_traci.simulate_vehicle`, the same ``Fleet`` the coupling uses), the critical speed of a
stated gust is found by bisection on the wind speed for these criteria (docs/glossary.md, "Events"):

- ``protrusion``: the body outline (length x width rectangle turned by the yaw angle) crosses a lane marking
  (a lane ``lane_width_m`` wide, the vehicle starting at its centre);
- ``ltr_warning``: an axle's load transfer ratio >= 0.9 (the level of EN 14067-6's dQ/Q0 criterion; a
  warning);
- ``wheel_lift``: an axle's load transfer ratio >= 1 at any instant (a warning: the vehicle rides on);
- ``lift_off``: the whole vehicle's load transfer ratio >= 1 held 0.5 s (an incident, the physics' own
  verdict: :mod:`crosswind_traci.physics.incidents`);
- ``sideslip``: an axle at its friction limit held 0.5 s (an incident, likewise).

Default gust (stated in every table): the seed paper's simulator condition, a uniform crosswind switched on
from calm for 2 s (Maruyama & Yamazaki 2006, Fig. 12), with the default driver, and 6 s of simulated time
after it for the overshoot. It is a property of the vehicle and driver model in that gust, **not a closure
threshold** (docs/glossary.md: thresholds refer to anemometer readings).

Wind angle: the response is largest with the wind somewhat against the direction of travel (Charuvisit et al.
2004), so curves are computed over relative angles 60-150 deg and each class's answer is the minimum over
angle, with the angle where it occurs (:func:`minimum_over_angle`).

Two searches, the same criteria: :func:`critical_wind_speed` (one case: an upward scan in 5 m/s steps, then
bisection in the first step where the criterion is met) and :func:`critical_wind_grid` (every vehicle speed,
angle and gust speed of a class as one vehicle of one vectorised ``Fleet`` run: a coarse scan, then a fine
grid inside the first coarse step where the criterion is met). Both assume the criterion does not switch on
and off within one scan step; nothing is assumed above the first crossing (a vehicle that lifts off is
frozen by the physics core, so it may protrude at 30 m/s and not at 60 m/s).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..physics.incidents import LTR_WARNING_LEVEL, WHEEL_LIFT_LTR
from ..physics import Fleet, load_vehicle_class, simulate_vehicle
from ..physics import columns as C
from ..wind import pulse

#: the criteria a characteristic curve can refer to (module docstring)
CRITERIA = ("protrusion", "ltr_warning", "wheel_lift", "lift_off", "sideslip")
#: JH expressway lane width (and the seed paper's 3.6 m lane) [m]
DEFAULT_LANE_WIDTH_M = 3.6
#: relative wind angles of the curves [deg]: 60-150 (90 = the seed paper's crosswind; beyond 90 the wind
#: has a component against the direction of travel, where the response peaks: Charuvisit et al. 2004)
DEFAULT_ANGLES_DEG = (60.0, 75.0, 90.0, 105.0, 120.0, 135.0, 150.0)
#: the searches' steps [m/s]: coarse scan, final resolution
COARSE_STEP_MPS = 2.0
FINE_STEP_MPS = 0.25


@dataclass(frozen=True)
class GustCase:
    """The idealised gust a characteristic curve refers to: uniform, on from calm at ``start_s`` for
    ``duration_s``; the run lasts ``start_s + duration_s + after_s``.

    Attributes
    ----------
    duration_s : float
        How long the gust blows [s] (2 s: the seed paper's Fig. 12).
    start_s : float
        Its onset [s].
    after_s : float
        Simulated time after it, for the driver's correction overshoot (period ~2T: assumption) [s].
    """

    duration_s: float = 2.0  # seed paper Fig. 12
    start_s: float = 0.5
    after_s: float = 6.0  # assumption: long enough for the driver's correction overshoot (period ~2T)

    @property
    def total_s(self) -> float:
        """The length of the run [s]."""
        return self.start_s + self.duration_s + self.after_s

    def wind(self, speed_mps: float):
        """The gust as a wind callable ``W(x_m, t_s)`` (:func:`crosswind_traci.wind.pulse`).

        Parameters
        ----------
        speed_mps : float
            The gust's wind speed [m/s].

        Returns
        -------
        callable
        """
        return pulse(speed_mps, self.start_s, self.duration_s)


def body_excursion_m(lateral_offset_m, yaw_angle_rad, *, length_m: float, width_m: float, cg_from_front_m: float,
                     lane_width_m: float = DEFAULT_LANE_WIDTH_M):
    """The largest distance of the body outline beyond either lane marking (negative: inside the lane).

    Parameters
    ----------
    lateral_offset_m : float or array
        Lateral offset y of the c.g. from the lane centre, left positive [m].
    yaw_angle_rad : float or array
        Yaw angle psi relative to the lane, nose-left positive [rad].
    length_m : float
        Body length [m].
    width_m : float
        Body width [m].
    cg_from_front_m : float
        Distance of the c.g. behind the front bumper [m].
    lane_width_m : float
        Lane width [m]; the markings lie at +-lane_width_m / 2.

    Returns
    -------
    float or array
        max over the corners of |lateral position| - lane_width_m / 2 [m], shaped as the inputs.

    Notes
    -----
    A corner at body coordinates (x_c forward of the c.g., y_c left) lies at the lateral position

        y + x_c sin(psi) + y_c cos(psi)

    (ISO 8855 axes, docs/glossary.md), with x_c in {cg_from_front, -(length - cg_from_front)} and
    y_c = +-width/2.
    """
    y = np.asarray(lateral_offset_m, dtype=float)[..., None]
    psi = np.asarray(yaw_angle_rad, dtype=float)[..., None]
    xc = np.array([cg_from_front_m, cg_from_front_m, -(length_m - cg_from_front_m), -(length_m - cg_from_front_m)])
    yc = np.array([width_m, -width_m, width_m, -width_m]) / 2.0
    lateral = y + xc * np.sin(psi) + yc * np.cos(psi)
    return np.max(np.abs(lateral), axis=-1) - lane_width_m / 2.0


def criterion_reached(trace: pd.DataFrame, criterion: str, geometry: dict,
                      lane_width_m: float = DEFAULT_LANE_WIDTH_M) -> bool:
    """Whether a ``simulate_vehicle`` trace reaches a criterion (module docstring).

    Parameters
    ----------
    trace : DataFrame
        ``lateral_offset_m``, ``yaw_angle_deg`` and ``load_transfer_ratio`` over time.
    criterion : str
        One of :data:`CRITERIA`.
    geometry : dict
        :func:`class_geometry` (for ``protrusion``).
    lane_width_m : float
        Lane width [m].

    Returns
    -------
    bool
    """
    if criterion == "protrusion":
        exc = body_excursion_m(trace["lateral_offset_m"].to_numpy(), np.radians(trace["yaw_angle_deg"].to_numpy()),
                               lane_width_m=lane_width_m, **geometry)
        return bool(np.max(exc) > 0.0)
    ltr = trace["load_transfer_ratio"].to_numpy()
    if criterion == "ltr_warning":
        return bool(np.max(ltr) >= LTR_WARNING_LEVEL)
    if criterion == "wheel_lift":
        return bool(np.max(ltr) >= WHEEL_LIFT_LTR)
    if criterion == "lift_off":
        return bool((trace["regime"] == "lifted").any())
    if criterion == "sideslip":
        return bool((trace["regime"] == "sideslip").any())
    raise ValueError(f"criterion {criterion!r}; allowed: {CRITERIA}")


def class_geometry(vehicle: str) -> dict:
    """Length, width and c.g. position behind the front bumper of a shipped class.

    Parameters
    ----------
    vehicle : str
        A vehicle class name.

    Returns
    -------
    dict
        ``length_m``, ``width_m``, ``cg_from_front_m`` [m] (the keywords of :func:`body_excursion_m`).
    """
    vc = load_vehicle_class(vehicle)
    return {"length_m": float(vc.length_m), "width_m": float(vc.width_m),
            "cg_from_front_m": float(vc.front_overhang_m + vc.lf_m)}


def critical_wind_speed(vehicle: str, speed_kmh: float, wind_angle_deg: float, criterion: str, *,
                        gust: GustCase = GustCase(), lane_width_m: float = DEFAULT_LANE_WIDTH_M,
                        max_wind_mps: float = 60.0, tolerance_mps: float = 0.25, driver=True,
                        simulate=None, scan_step_mps: float = 5.0) -> float:
    """The lowest gust speed [m/s] at which ``criterion`` is reached: a scan in ``scan_step_mps`` steps up to
    ``max_wind_mps``, then bisection to ``tolerance_mps`` inside the first step where it is reached.

    Parameters
    ----------
    vehicle : str
        A vehicle class name.
    speed_kmh : float
        Vehicle speed [km/h].
    wind_angle_deg : float
        Wind angle relative to the direction of travel [deg] (90: from the left).
    criterion : str
        One of :data:`CRITERIA`.
    gust : GustCase
        The idealised gust.
    lane_width_m : float
        Lane width [m].
    max_wind_mps : float
        Highest gust speed tried [m/s].
    tolerance_mps : float
        Width of the final bracket [m/s].
    driver : bool or DriverParams
        The driver, as :func:`crosswind_traci.simulate_vehicle` takes it (True: the class's default).
    simulate : callable, optional
        The simulation (default :func:`crosswind_traci.simulate_vehicle`; a test may pass a stand-in).
    scan_step_mps : float
        Step of the upward scan [m/s].

    Returns
    -------
    float
        The critical gust speed [m/s]: ``inf`` if not reached up to ``max_wind_mps``, 0.0 if reached already
        at ``tolerance_mps``.
    """
    if simulate is None:
        simulate = simulate_vehicle
    geometry = class_geometry(vehicle) if criterion == "protrusion" else {}

    def reached(u):
        trace = simulate(vehicle=vehicle, speed_kmh=speed_kmh, wind=gust.wind(u), duration_s=gust.total_s,
                         driver=driver, wind_angle_deg=wind_angle_deg)
        return criterion_reached(trace, criterion, geometry, lane_width_m)

    # scan upwards, then bisect in the first bracket: the response need not be monotonic over the whole
    # range (a vehicle that lifts off is frozen by the physics core and can no longer protrude)
    grid = np.arange(scan_step_mps, float(max_wind_mps) + 1e-9, scan_step_mps)
    if grid.size == 0 or grid[-1] < max_wind_mps - 1e-9:
        grid = np.append(grid, float(max_wind_mps))
    lo = 0.0
    for hi in grid:
        if reached(hi):
            break
        lo = hi
    else:
        return math.inf
    if lo == 0.0 and reached(tolerance_mps):
        return 0.0
    while hi - lo > tolerance_mps:
        mid = 0.5 * (lo + hi)
        if reached(mid):
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def _peak_responses(vehicle: str, speed_kmh, angle_deg, wind_mps, gust: GustCase, lane_width_m: float,
                    driver=True, on_second=None):
    """Peak body excursion [m] and peak load transfer ratio [-] of one vehicle per (speed, angle, wind)
    triple, all in one ``Fleet`` run (the integrator the coupling uses; the gust uniform along the body).

    ``on_second`` is called after each simulated second (for a progress bar)."""
    s = np.asarray(speed_kmh, dtype=float) / 3.6
    u = np.asarray(wind_mps, dtype=float)
    n = u.size
    fleet = Fleet(capacity=n)
    slots = fleet.add([vehicle] * n, s, 0.0, driver)
    points = fleet.body_sample_points_m(slots)
    used = np.isfinite(points)
    geo = class_geometry(vehicle)
    angle = np.radians(np.asarray(angle_deg, dtype=float))
    unit = gust.wind(1.0)  # the idealised callables are linear in their amplitude
    dt = 0.01  # simulate_vehicle's default output and wind-sampling step
    peak_exc = np.full(n, -np.inf)
    peak_ltr = np.zeros(n)
    steps = int(round(gust.total_s / dt))
    for k in range(steps):
        t = k * dt
        x = fleet.x_m[slots][:, None] - np.where(used, points, 0.0)
        w = np.asarray(unit(x.ravel(), t), dtype=float).reshape(x.shape) * u[:, None]
        fleet.advance(slots, dt, s, np.where(used, w, np.nan), angle)
        peak_exc = np.maximum(peak_exc, body_excursion_m(fleet.lateral_offset_m[slots], fleet.yaw_angle_rad[slots],
                                                         lane_width_m=lane_width_m, **geo))
        peak_ltr = np.maximum(peak_ltr, fleet.load_transfer_ratio[slots])
        if on_second is not None and (k + 1) % int(round(1.0 / dt)) == 0:
            on_second()
    return peak_exc, peak_ltr, np.asarray(fleet.incident[slots]).copy()


def _reached(criterion: str, peak_exc, peak_ltr, incident):
    if criterion == "protrusion":
        return peak_exc > 0.0
    if criterion == "ltr_warning":
        return peak_ltr >= LTR_WARNING_LEVEL
    if criterion == "wheel_lift":
        return peak_ltr >= WHEEL_LIFT_LTR
    if criterion == "lift_off":
        return incident == C.LIFTED
    if criterion == "sideslip":
        return incident == C.SIDESLIP
    raise ValueError(f"criterion {criterion!r}; allowed: {CRITERIA}")


def critical_wind_grid(vehicle: str, speeds_kmh, wind_angles_deg, criteria=("protrusion",), *,
                       gust: GustCase = GustCase(), lane_width_m: float = DEFAULT_LANE_WIDTH_M,
                       max_wind_mps: float = 60.0, coarse_step_mps: float = COARSE_STEP_MPS,
                       step_mps: float = FINE_STEP_MPS, driver=True, on_second=None) -> pd.DataFrame:
    """The critical gust speed of every (vehicle speed, wind angle, criterion) of one class: a coarse scan
    up to ``max_wind_mps``, then a grid of ``step_mps`` inside the first coarse step where each criterion is
    met (module docstring); two vectorised ``Fleet`` runs.

    Parameters
    ----------
    vehicle : str
        A vehicle class name.
    speeds_kmh : sequence of float
        Vehicle speeds [km/h].
    wind_angles_deg : sequence of float
        Relative wind angles [deg] (docs/glossary.md; 90: from the left).
    criteria : sequence of str
        Criteria of :data:`CRITERIA`.
    gust : GustCase
        The idealised gust.
    lane_width_m : float
        Lane width [m].
    max_wind_mps : float
        Highest gust speed tried [m/s].
    coarse_step_mps : float
        Step of the coarse scan [m/s].
    step_mps : float
        Resolution of the answer [m/s]: the lowest gust speed of the fine grid at which the criterion is met.
    driver : bool or DriverParams
        The driver, as ``Fleet.add`` takes it (True: the class's default).
    on_second : callable, optional
        Called after each simulated second of each run (progress).

    Returns
    -------
    DataFrame
        vehicle_class, criterion, speed_kmh, wind_angle_deg, critical_wind_mps (inf: not reached within
        ``max_wind_mps``).
    """
    for c in criteria:
        _reached(c, np.zeros(1), np.zeros(1), np.zeros(1))  # an unknown criterion fails before anything runs
    cases = [(float(v), float(a)) for v in speeds_kmh for a in wind_angles_deg]
    coarse = np.arange(coarse_step_mps, float(max_wind_mps) + 1e-9, coarse_step_mps)
    if coarse.size == 0 or coarse[-1] < max_wind_mps - 1e-9:
        coarse = np.append(coarse, float(max_wind_mps))
    v = np.repeat([c[0] for c in cases], coarse.size)
    a = np.repeat([c[1] for c in cases], coarse.size)
    exc, ltr, inc = _peak_responses(vehicle, v, a, np.tile(coarse, len(cases)), gust, lane_width_m, driver, on_second)
    first = {}
    for crit in criteria:
        hit = _reached(crit, exc, ltr, inc).reshape(len(cases), coarse.size)
        first[crit] = np.where(hit.any(axis=1), np.argmax(hit, axis=1), -1)
    # the fine grid: below each first coarse hit, for every case and criterion that has one
    fine = np.arange(step_mps, coarse_step_mps - 1e-9, step_mps)
    jobs = [(crit, i) for crit in criteria for i in range(len(cases)) if first[crit][i] >= 0]
    found = {}
    if jobs and fine.size:
        lows = np.array([coarse[first[c][i]] - coarse_step_mps if first[c][i] > 0 else 0.0 for c, i in jobs])
        winds = (lows[:, None] + fine[None, :]).ravel()
        exc2, ltr2, inc2 = _peak_responses(vehicle, np.repeat([cases[i][0] for _, i in jobs], fine.size),
                                     np.repeat([cases[i][1] for _, i in jobs], fine.size), winds, gust,
                                     lane_width_m, driver, on_second)
        for k, (crit, i) in enumerate(jobs):
            sl = slice(k * fine.size, (k + 1) * fine.size)
            hit = _reached(crit, exc2[sl], ltr2[sl], inc2[sl])
            found[(crit, i)] = float(winds[sl][np.argmax(hit)]) if hit.any() else float(coarse[first[crit][i]])
    rows = []
    for crit in criteria:
        for i, (speed, angle) in enumerate(cases):
            value = found.get((crit, i), float(coarse[first[crit][i]]) if first[crit][i] >= 0 else math.inf)
            rows.append({"vehicle_class": vehicle, "criterion": crit, "speed_kmh": speed, "wind_angle_deg": angle,
                         "critical_wind_mps": value})
    return pd.DataFrame(rows)


def characteristic_wind_curves(classes, speeds_kmh=(60.0, 80.0, 100.0, 120.0), wind_angles_deg=DEFAULT_ANGLES_DEG,
                               criteria=("protrusion", "ltr_warning"), *, progress: bool = True,
                               **kwargs) -> pd.DataFrame:
    """A table of critical gust speeds: one row per class, criterion, vehicle speed and wind angle
    (:func:`critical_wind_grid`), with a progress bar in simulated seconds.

    Parameters
    ----------
    classes : iterable of str
        Vehicle class names.
    speeds_kmh : iterable of float
        Vehicle speeds [km/h].
    wind_angles_deg : iterable of float
        Relative wind angles [deg].
    criteria : iterable of str
        Criteria of :data:`CRITERIA`.
    progress : bool
        Show a progress bar (what is simulated, in simulated seconds).
    **kwargs
        Passed to :func:`critical_wind_grid` (``gust``, ``lane_width_m``, ``step_mps``, ...).

    Returns
    -------
    DataFrame
        vehicle_class, criterion, speed_kmh, wind_angle_deg, critical_wind_mps (inf: not reached within
        ``max_wind_mps``), gust (text), calibration (the class file's "paper" or "extrapolated").
    """
    from tqdm import tqdm

    classes = list(classes)
    gust = kwargs.get("gust", GustCase())
    # each class: two runs (coarse scan, fine grid) of gust.total_s simulated seconds
    bar = tqdm(total=2 * len(classes) * int(math.floor(gust.total_s)), unit="sim-s", disable=not progress,
               desc="characteristic curves", dynamic_ncols=True)
    parts = []
    try:
        for cls in classes:
            bar.set_description(f"characteristic curves: {cls}")
            start = bar.n
            part = critical_wind_grid(cls, list(speeds_kmh), list(wind_angles_deg), tuple(criteria),
                                      on_second=lambda: bar.update(1), **kwargs)
            bar.update(max(0, start + 2 * int(math.floor(gust.total_s)) - bar.n))  # a run without a fine grid
            part["gust"] = f"uniform from calm for {gust.duration_s:g} s (seed paper Fig. 12)"
            part["calibration"] = getattr(load_vehicle_class(cls), "calibration", "")
            parts.append(part)
    finally:
        bar.close()
    return pd.concat(parts, ignore_index=True)


def minimum_over_angle(table: pd.DataFrame) -> pd.DataFrame:
    """Per class, criterion and vehicle speed: the lowest critical gust speed over the wind angles, and the
    angle where it occurs.

    Parameters
    ----------
    table : DataFrame
        :func:`characteristic_wind_curves`.

    Returns
    -------
    DataFrame
        vehicle_class, criterion, speed_kmh, critical_wind_min_mps, at_wind_angle_deg, critical_wind_90_mps (the
        seed paper's 90-deg value, NaN if not simulated), angles (the range searched, text).
    """
    rows = []
    for (cls, crit, v), g in table.groupby(["vehicle_class", "criterion", "speed_kmh"]):
        i = g["critical_wind_mps"].to_numpy(float).argmin()
        at90 = g.loc[np.isclose(g["wind_angle_deg"], 90.0), "critical_wind_mps"]
        rows.append({"vehicle_class": cls, "criterion": crit, "speed_kmh": v,
                     "critical_wind_min_mps": float(g["critical_wind_mps"].iloc[i]),
                     "at_wind_angle_deg": float(g["wind_angle_deg"].iloc[i]),
                     "critical_wind_90_mps": float(at90.iloc[0]) if len(at90) else np.nan,
                     "angles": f"{g['wind_angle_deg'].min():g}-{g['wind_angle_deg'].max():g} deg"})
    return pd.DataFrame(rows)
