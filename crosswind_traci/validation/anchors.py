"""The calibration's independent anchors beyond the seed paper: standalone responses per class, lane
keeping in the package's own synthetic turbulence, the gusts at which each class leaves its lane or lifts
a wheel, and the driver model's sensitivity to its delay (docs/validation.md, "Anchors").

Every function runs the physics core alone (``Fleet``, no SUMO), one vehicle per driver sampling phase:

- :func:`standalone_response` one class in an idealised wind: trimmed in a local mean, then a gust or a
  step of the mean (a barrier start), the largest |offset| and the event quantities;
- :func:`turbulence_lane_keeping` vehicles of one class driving a straight road through synthetic
  turbulence (``wind.turbulence.synthesise_normalised_grid``: Kaimal spectrum, Davenport coherence),
  trimmed in its mean: protrusions, wheel lifts, LTR warnings and incidents per vehicle-km, and the
  standard deviation of the wind-induced offset (to compare with the lateral wander of traffic); with
  ``body_averaging`` it also measures whether the body's aerodynamic admittance matters;
- :func:`gust_thresholds` trimmed in a local mean U, a 3-s gust to 1.5 U (a 3-s gust factor of 1.5,
  Wieringa's value at a turbulence intensity of ~0.17): the gust at which the phase-mean largest offset
  reaches the lane margin, and the gust at which half the phases lift a wheel;
- :func:`delay_sensitivity` the largest offset in a 2-s gust from calm with the driver's perception lag
  0.5 and 1.0 s (Tunay, Drugge & O'Reilly 2024: x1.39-1.56 for a heavy vehicle).

The protrusion is the body rectangle (turned by its yaw angle) beyond a marking of a 3.6 m lane, as the
coupling counts it (``coupling.events``); a run's excursions enter only as counts here.

References
----------
Maruyama & Yamazaki (2006), Table 1 (lane 3.6 m). McGarvey, VTI rapport 892A (2016): lateral wander.
Tunay, Drugge & O'Reilly, Appl. Sci. 14 (2024) 270. Wieringa (1973): gust factors. docs/references.md.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..coupling.events import marking_excursions_m, outline_half_width_m
from ..errors import ConfigError
from ..physics.classes import load_vehicle_class
from ..physics.driver import DriverParams, default_driver
from ..physics.incidents import LTR_WARNING_LEVEL, WHEEL_LIFT_LTR
from ..physics.perturb import perturbed_fleet
from ..wind.spectra import default_length_scale_m, height_admittance
from ..wind.turbulence import make_generator, synthesise_normalised_grid

#: lane width of the anchors [m] (the seed paper's 3.6 m)
LANE_WIDTH_M = 3.6
#: driver sampling phases per case (the phase is part of the driver population: docs/references.md)
PHASES = 8
#: the 3-s gust factor of :func:`gust_thresholds` (Wieringa: 1.45 / 1.60 at Iu 0.15 / 0.20)
GUST_FACTOR = 1.5
#: how :func:`turbulence_lane_keeping` lets the body average the gusts
BODY_AVERAGING = ("points", "centre", "points+height")


def lane_margin_m(vehicle: str) -> float:
    """The lateral room on either side of a vehicle at the lane centre: (lane width - width) / 2 [m].

    Parameters
    ----------
    vehicle : str
        The vehicle class name.

    Returns
    -------
    float
        The margin [m].
    """
    return 0.5 * (LANE_WIDTH_M - load_vehicle_class(vehicle).width_m)


def _phased(vehicle: str, driver: DriverParams | None, n: int, step: float | None = None) -> list[DriverParams]:
    d = default_driver(vehicle) if driver is None else driver
    return [replace(d, phase=((k * step) % 1.0) if step else k / n) for k in range(n)]


def standalone_response(vehicle: str, speed_kmh: float, mean_mps: float, wind_mps: float, duration_s: float,
                        total_s: float, driver: DriverParams | None = None, phases: int = PHASES,
                        dt_s: float = 0.02, aero_scale: float = 1.0, onset_s: float = 1.0) -> dict:
    """One class trimmed in a steady local mean wind (90 deg), then ``wind_mps`` from ``onset_s`` for
    ``duration_s`` (``math.inf``: a step of the mean, e.g. a barrier start).

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    speed_kmh : float
        Held speed [km/h].
    mean_mps : float
        The local mean wind the vehicle is trimmed in [m/s] (0: calm, at the lane centre).
    wind_mps : float
        The wind during the gust (or after the step) [m/s].
    duration_s : float
        The gust's duration [s] (inf: held to the end).
    total_s : float
        Simulated time [s].
    driver : DriverParams, optional
        The driver (default: the class's own), copied at ``phases`` sampling phases.
    phases : int, optional
        Driver phases (default 8).
    dt_s : float, optional
        Coupling step [s] (default 0.02).
    aero_scale : float, optional
        Factor on every aerodynamic load (``physics.perturb.perturbed_fleet``; default 1).
    onset_s : float, optional
        When the gust or step starts [s] (default 1).

    Returns
    -------
    dict
        "max_offset_m" (phase mean of the largest |offset| of the c.g.) and its per-phase values
        "per_phase_m", "max_axle_ltr", "max_vehicle_ltr", "max_friction_use" (largest over phases and time),
        "incidents" (vehicles with a lift-off or sideslip).
    """
    drivers = _phased(vehicle, driver, phases)
    n = len(drivers)
    fleet = perturbed_fleet(aero_coefficient_scale=aero_scale, capacity=n)
    slots = fleet.add([vehicle] * n, speed_kmh / 3.6, driver=drivers, trim_wind_speed_mps=mean_mps,
                      check_stability=False)
    u = np.full(n, speed_kmh / 3.6)
    ang = np.full(n, math.pi / 2)
    peak = np.zeros(n)
    axle = vehicle_ltr = friction = 0.0
    for k in range(int(round(total_s / dt_s))):
        t = k * dt_s
        w = wind_mps if onset_s <= t < onset_s + duration_s else mean_mps
        fleet.advance(slots, dt_s, u, np.full((n, fleet.sample_points), w), ang)
        peak = np.maximum(peak, fleet.peak_abs_offset_m[slots])
        axle = max(axle, float(fleet.peak_axle_ltr[slots].max()))
        vehicle_ltr = max(vehicle_ltr, float(fleet.peak_vehicle_ltr[slots].max()))
        friction = max(friction, float(fleet.friction_use[slots].max()))
    return {"max_offset_m": float(peak.mean()), "per_phase_m": peak, "max_axle_ltr": axle,
            "max_vehicle_ltr": vehicle_ltr, "max_friction_use": friction,
            "incidents": int(np.count_nonzero(fleet.frozen[slots]))}


#: the standalone cases of docs/validation.md: name -> (speed [km/h], mean [m/s], wind [m/s], duration [s],
#: total [s])
STANDALONE_CASES = {
    "80 km/h, 2-s gust from calm, 5 m/s": (80.0, 0.0, 5.0, 2.0, 11.0),
    "80 km/h, 2-s gust from calm, 7.5 m/s": (80.0, 0.0, 7.5, 2.0, 11.0),
    "80 km/h, trimmed 10, 3-s gust to 15": (80.0, 10.0, 15.0, 3.0, 14.0),
    "100 km/h, trimmed 10, 3-s gust to 15": (100.0, 10.0, 15.0, 3.0, 14.0),
    "80 km/h, trimmed 15, 3-s gust to 22.5": (80.0, 15.0, 22.5, 3.0, 14.0),
    "100 km/h, trimmed 15, 3-s gust to 22.5": (100.0, 15.0, 22.5, 3.0, 14.0),
    "80 km/h, trimmed 20, 3-s gust to 30": (80.0, 20.0, 30.0, 3.0, 14.0),
    "100 km/h, trimmed 20, 3-s gust to 30": (100.0, 20.0, 30.0, 3.0, 14.0),
    "80 km/h, 20 m/s mean halving (barrier start)": (80.0, 20.0, 10.0, math.inf, 30.0),
    "100 km/h, 20 m/s mean halving (barrier start)": (100.0, 20.0, 10.0, math.inf, 30.0),
}


def turbulence_lane_keeping(vehicle: str, speed_kmh: float, mean_mps: float, turbulence_intensity: float,
                            n_vehicles: int = 24, road_m: float = 3000.0, runin_m: float = 200.0, seed: int = 1,
                            dt_s: float = 0.1, length_scale_m: float | None = None,
                            driver: DriverParams | None = None, aero_scale: float = 1.0,
                            body_averaging: str = "points") -> dict:
    """Vehicles of one class on a straight road through synthetic along-wind turbulence at 90 deg.

    Each vehicle enters the same frozen-in-time field at another time (shifted by the field's period over
    the vehicles), trimmed in the mean, with its own driver phase (golden-ratio steps); counting starts
    after ``runin_m``.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    speed_kmh : float
        Held speed [km/h].
    mean_mps : float
        The local mean wind [m/s].
    turbulence_intensity : float
        Iu = sigma_u / U [-].
    n_vehicles : int, optional
        Vehicles (default 24).
    road_m : float, optional
        Road length [m] (default 3000); the field covers it at 2.5 m spacing for 600 s.
    runin_m : float, optional
        Distance before counting [m] (default 200).
    seed : int, optional
        Seed of the field's generator (``wind.turbulence.make_generator``).
    dt_s : float, optional
        Coupling step and the field's time step [s] (default 0.1).
    length_scale_m : float, optional
        The integral length scale L [m] (default ``wind.spectra.default_length_scale_m(10)``).
    driver : DriverParams, optional
        The driver (default: the class's own).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).
    body_averaging : {"points", "centre", "points+height"}, optional
        How the body averages the gusts: "points" (the model, and the coupling: each sample point along
        the body reads the field where it is), "centre" (every point reads the body's centre: no averaging
        along the body), "points+height" (the model's points in a field filtered in time at every position
        by the height-wise admittance over the class's height, ``wind.spectra.height_admittance``; the
        measurement of docs/validation.md, "Aerodynamic admittance").

    Returns
    -------
    dict
        "vehicle_km", per vehicle-km: "protrusions_per_vkm" (entries of the body outline beyond a marking),
        "wheel_lifts_per_vkm" (an axle's LTR reaching 1), "ltr_warnings_per_vkm" (>= 0.9),
        "incidents_per_vkm" (lift-off or sideslip); "offset_sd_m" (the wind-induced offset's standard
        deviation about the lane centre), "max_axle_ltr", "max_excursion_m".
    """
    dx = 2.5
    n_x = int(road_m / dx) + 1
    n_t = int(round(600.0 / dt_s))
    ell = default_length_scale_m(10.0) if length_scale_m is None else length_scale_m
    if body_averaging not in BODY_AVERAGING:
        raise ConfigError("body_averaging", body_averaging, " or ".join(repr(b) for b in BODY_AVERAGING))
    field = synthesise_normalised_grid(n_x, dx, n_t, dt_s, mean_mps, ell, make_generator(seed)).astype(float)
    vc = load_vehicle_class(vehicle)
    if body_averaging == "points+height":
        # the time series at every position filtered by the admittance (the field is periodic in time)
        gain = np.sqrt(height_admittance(np.fft.rfftfreq(n_t, dt_s), vc.height_m, mean_mps))
        field = np.fft.irfft(np.fft.rfft(field, axis=0) * gain[:, None], n_t, axis=0)
    field = mean_mps + (turbulence_intensity * mean_mps) * field
    drivers = _phased(vehicle, driver, n_vehicles, step=0.6180339887)
    n = len(drivers)
    fleet = perturbed_fleet(aero_coefficient_scale=aero_scale, capacity=n)
    slots = fleet.add([vehicle] * n, speed_kmh / 3.6, driver=drivers, trim_wind_speed_mps=mean_mps,
                      check_stability=False)
    pts = fleet.body_sample_points_m(slots)
    used = np.isfinite(pts[0])
    if body_averaging == "centre":
        pts[:, used] = np.mean(pts[:, used], axis=1, keepdims=True)
    u = np.full(n, speed_kmh / 3.6)
    ang = np.full(n, math.pi / 2)
    shift = (np.arange(n) * (n_t // n)) % n_t
    rows = np.arange(n)[:, None]
    wind = np.zeros((n, fleet.sample_points))
    counts = {"protrusions": 0, "wheel_lifts": 0, "ltr_warnings": 0}
    state = {key: np.zeros(n, bool) for key in counts}
    offsets, max_ltr, max_exc = [], 0.0, -np.inf
    for k in range(int((road_m - 10.0) / u[0] / dt_s)):
        x = fleet.x_m[slots][:, None] - pts[:, used]
        pos = np.clip(x / dx, 0.0, n_x - 1.001)
        i0 = pos.astype(np.int64)
        frac = pos - i0
        row = field[(k + shift) % n_t]
        wind[:, used] = row[rows, i0] * (1.0 - frac) + row[rows, i0 + 1] * frac
        fleet.advance(slots, dt_s, u, wind, ang)
        if fleet.x_m[slots].min() < runin_m:
            continue
        alive = ~fleet.frozen[slots]
        y = fleet.lateral_offset_m[slots]
        half = outline_half_width_m(vc.length_m, vc.width_m, fleet.yaw_angle_rad[slots])
        exc = np.maximum(*marking_excursions_m(y, half, LANE_WIDTH_M))
        ltr = fleet.peak_axle_ltr[slots]
        for key, now in (("protrusions", exc > 0.0), ("wheel_lifts", ltr >= WHEEL_LIFT_LTR),
                         ("ltr_warnings", ltr >= LTR_WARNING_LEVEL)):
            now = now & alive
            counts[key] += int(np.count_nonzero(now & ~state[key]))
            state[key] = now
        offsets.append(y[alive])
        max_ltr = max(max_ltr, float(ltr.max()))
        max_exc = max(max_exc, float(exc.max()))
    vkm = n * (road_m - 10.0 - runin_m) / 1000.0
    off = np.concatenate(offsets) if offsets else np.zeros(1)
    out = {f"{key}_per_vkm": value / vkm for key, value in counts.items()}
    out.update({"vehicle_km": vkm, "incidents_per_vkm": float(np.count_nonzero(fleet.frozen[slots])) / vkm,
                "offset_sd_m": float(np.sqrt(np.mean(off ** 2))), "max_axle_ltr": max_ltr,
                "max_excursion_m": max_exc})
    return out


def gust_thresholds(vehicle: str, speed_kmh: float, driver: DriverParams | None = None, factor: float = GUST_FACTOR,
                    means_mps=None, phases: int = PHASES, aero_scale: float = 1.0) -> tuple[float, float]:
    """The gusts at which a class leaves its lane and lifts a wheel: trimmed in a local mean U (90 deg), a
    3-s gust to ``factor`` x U.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    speed_kmh : float
        Held speed [km/h].
    driver : DriverParams, optional
        The driver (default: the class's own), at ``phases`` sampling phases.
    factor : float, optional
        Gust / mean (default :data:`GUST_FACTOR`).
    means_mps : array of float, optional
        The local means tried [m/s] (default 4-36 in 1 m/s steps; the top ones are dropped where the
        vehicle cannot be trimmed).
    phases : int, optional
        Driver phases (default 8).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).

    Returns
    -------
    exit_gust, lift_gust : float
        The gust [m/s] at which the phase-mean largest |offset| reaches :func:`lane_margin_m`, and at which
        half the phases lift a wheel (an axle's LTR reaching 1), by linear interpolation between the means
        tried; NaN if never reached.
    """
    means = np.arange(4.0, 36.01, 1.0) if means_mps is None else np.asarray(means_mps, float)
    drivers = _phased(vehicle, driver, phases)
    while True:
        n = means.size * len(drivers)
        fleet = perturbed_fleet(aero_coefficient_scale=aero_scale, capacity=n)
        mean_row = np.repeat(means, len(drivers))
        try:
            slots = fleet.add([vehicle] * n, speed_kmh / 3.6, driver=drivers * means.size,
                              trim_wind_speed_mps=mean_row, check_stability=False)
            break
        except ValueError:        # no steady state at the top means: the vehicle cannot be held there
            means = means[:-1]
    u = np.full(n, speed_kmh / 3.6)
    ang = np.full(n, math.pi / 2)
    peak, lifted = np.zeros(n), np.zeros(n, bool)
    for k in range(int(round(14.0 / 0.02))):
        t = k * 0.02
        w = factor * mean_row if 1.0 <= t < 4.0 else mean_row
        fleet.advance(slots, 0.02, u, np.repeat(w[:, None], fleet.sample_points, 1), ang)
        peak = np.maximum(peak, fleet.peak_abs_offset_m[slots])
        lifted |= fleet.peak_axle_ltr[slots] >= WHEEL_LIFT_LTR
    peak = peak.reshape(means.size, len(drivers)).mean(axis=1)
    share = lifted.reshape(means.size, len(drivers)).mean(axis=1)
    return factor * _crossing(means, peak, lane_margin_m(vehicle)), factor * _crossing(means, share, 0.5)


def _crossing(x, values, level):
    i = np.flatnonzero(values >= level)
    if i.size == 0:
        return math.nan
    i = int(i[0])
    if i == 0:
        return float(x[0])
    return float(x[i - 1] + (level - values[i - 1]) * (x[i] - x[i - 1]) / (values[i] - values[i - 1]))


def delay_sensitivity(vehicle: str, wind_mps: float, speed_kmh: float = 80.0, lags_s=(0.5, 1.0),
                      phases: int = PHASES) -> tuple[float, float]:
    """The largest |offset| of a 2-s gust from calm with the driver's perception lag at two values.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    wind_mps : float
        The gust [m/s].
    speed_kmh : float, optional
        Held speed [km/h] (default 80).
    lags_s : pair of float, optional
        The perception lags compared [s] (default 0.5 and 1.0, Tunay et al.'s steering delays).
    phases : int, optional
        Driver phases (default 8).

    Returns
    -------
    offsets : tuple of float
        The phase-mean largest |offset| [m] at each lag (their ratio is the delay sensitivity).
    """
    base = default_driver(vehicle)
    return tuple(standalone_response(vehicle, speed_kmh, 0.0, wind_mps, 2.0, 11.0,
                                     driver=replace(base, perception_lag_s=lag), phases=phases)["max_offset_m"]
                 for lag in lags_s)
