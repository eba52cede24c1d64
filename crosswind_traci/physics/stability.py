"""Closed-loop stability checks of Yoshimoto's driver on a vehicle class, over its operating envelope.

The analysis (linearisation, monodromy matrix, two-sided gain margins) is :mod:`~crosswind_traci.physics.
margins` (its names are re-exported here). The checks:

- :func:`loop_cell` one operating point of the loop: the vehicle trimmed in a steady local mean wind at
  90 deg (its wheel loads and friction use there) and whether the sampled loop is stable about it (both
  gain margins > 1);
- :func:`check_driver` refuses (ConfigError) a driver whose loop is unstable at any drivable operating
  point of 40-130 km/h x local mean wind 0-20 m/s (or a given envelope) and says which way its gain must
  move; :func:`check_population` verifies a population's (tau, T) box on the same envelope;
- :func:`check_operating_envelope` the check the coupling runs before SUMO starts: a class, its highest
  speed and the highest local mean wind it can meet, over every drawable driver of a population; the error
  names the class, the speed, the wind and the margin, and the speed limit that would be stable;
- :func:`stable_set` the table of every operating point of a class (stable, unstable, lifted or sliding
  in the mean wind alone, no trim).

A point is *drivable* where the vehicle can be trimmed with every wheel on the ground and no axle at its
friction limit; beyond that the mean wind alone lifts a wheel or slides the vehicle (an event of the
physics, not a limit cycle of the loop), and the check does not ask the driver to hold it.
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..errors import ConfigError
from . import columns as C
from . import kernel as K
from .classes import load_vehicle_class
from .driver import DriverParams, DriverPopulation, default_driver
from .incidents import SLIDE_FRACTION, WHEEL_LIFT_LTR
from .margins import (STABILITY_SPEEDS_KMH, _class_arrays, _monodromy_parts, _operating_point,  # noqa: F401
                      gain_margins, linearise, margins_table, spectral_radius)

#: the steps of the local mean winds of the stability checks [m/s]
STABILITY_WIND_STEP_MPS = 5.0
#: the highest local mean wind [m/s] (90 deg, trimmed) at which ``check_driver`` (and so ``Fleet.add``)
#: checks a driver by default: operators stop wind-sensitive vehicles above a 15 m/s mean and slow all
#: traffic to 50 km/h above 20 m/s (Great Belt), and close roads at 25 m/s (Japanese expressways, Great
#: Belt, Oresund; docs/references.md, Operators' practice); a run's own envelope is checked before it
#: starts (:func:`check_operating_envelope`)
DEFAULT_CHECK_WIND_MPS = 20.0


@dataclass(frozen=True)
class LoopCell:
    """One operating point of the driver-vehicle loop (:func:`loop_cell`).

    Parameters
    ----------
    speed_kmh : float
        Speed [km/h].
    wind_mps : float
        Steady local mean wind at 90 deg the vehicle is trimmed in [m/s].
    trimmed : bool
        Whether a trimmed straight-running state exists there.
    axle_ltr, vehicle_ltr, friction_use : float
        The trimmed state's largest axle load transfer ratio, the vehicle's, and the axles' largest
        friction utilisation [-] (NaN without a trim).
    spectral_radius : float
        Of the sampled loop's one-period monodromy matrix about the trimmed state at the driver's own gain
        (< 1: stable, i.e. both gain margins > 1) [-] (NaN without a trim).
    """

    speed_kmh: float
    wind_mps: float
    trimmed: bool
    axle_ltr: float
    vehicle_ltr: float
    friction_use: float
    spectral_radius: float

    @property
    def drivable(self) -> bool:
        """Trimmed with every wheel on the ground and no axle at its friction limit."""
        return self.trimmed and self.axle_ltr < WHEEL_LIFT_LTR and self.friction_use < SLIDE_FRACTION

    @property
    def stable(self) -> bool:
        """The loop is stable about the trimmed state (both gain margins exceed 1)."""
        return bool(self.spectral_radius < 1.0)


@functools.lru_cache(maxsize=65536)
def _loop_cell_cached(vehicle_name: str, key: tuple, speed_kmh: float, wind_mps: float, aero_scale: float):
    vehicle = load_vehicle_class(vehicle_name)
    driver = DriverParams(*key[:4], 0.0, *key[4:])     # key() leaves out the phase (5th field)
    cp, tp, aero, pts = _class_arrays(vehicle, aero_scale)
    u = speed_kmh / 3.6
    try:
        s0, mem0, f0 = _operating_point(vehicle, u, driver, wind_mps, cp, tp, aero, pts)
    except ConfigError:
        return LoopCell(speed_kmh, wind_mps, False, math.nan, math.nan, math.nan, math.nan)
    _, out = K.rhs_single(s0, f0, u, float(vehicle.steering.n_at(u)), True, np.full(64, wind_mps), 0.0, 1.0,
                          cp, tp, aero, pts, 1.0, 12, mem0.copy())
    phi, gam, k = _monodromy_parts(vehicle, driver, u, wind_mps, aero_scale)
    rho = float(np.max(np.abs(np.linalg.eigvals(phi + np.outer(gam, k)))))
    return LoopCell(speed_kmh, wind_mps, True, float(out[C.O_LTR]), float(out[C.O_VLTR]),
                    float(out[C.O_SLIDE]), rho)


def loop_cell(vehicle: str, driver: DriverParams | None = None, speed_kmh: float = 100.0, wind_mps: float = 0.0,
              aero_scale: float = 1.0) -> LoopCell:
    """The loop at one operating point: trimmed in a steady local mean wind, and its stability there.

    Cached per (class, driver without its phase, speed, wind, aero scale): a run's checks repeat cells.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    driver : DriverParams, optional
        The driver (default: the class's own default driver).
    speed_kmh : float, optional
        Speed [km/h] (default 100).
    wind_mps : float, optional
        Steady local mean wind at 90 deg [m/s] (default 0: calm).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).

    Returns
    -------
    LoopCell
        The trimmed state's wheel loads and friction use, and the loop's spectral radius about it.

    Notes
    -----
    Stable at the driver's own gain (spectral radius of Phi + Gamma H K below 1, :func:`spectral_radius`)
    is the same as both gain margins above 1 (:func:`gain_margins`): one eigenvalue problem instead of the
    margins' scan.
    """
    driver = default_driver(vehicle) if driver is None else driver
    return _loop_cell_cached(vehicle, driver.key(), float(speed_kmh), float(wind_mps), float(aero_scale))


def envelope_grid(max_speed_kmh: float = STABILITY_SPEEDS_KMH[-1],
                  max_wind_mps: float = DEFAULT_CHECK_WIND_MPS) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The operating points a stability check covers up to a highest speed and local mean wind.

    Parameters
    ----------
    max_speed_kmh : float, optional
        Highest speed [km/h] (default 130).
    max_wind_mps : float, optional
        Highest local mean wind [m/s] (default :data:`DEFAULT_CHECK_WIND_MPS`).

    Returns
    -------
    speeds, winds : tuple of float
        :data:`STABILITY_SPEEDS_KMH` from 40 km/h up to the highest speed (and the highest speed itself),
        and local mean winds 0, 5, 10, ... up to the highest wind (and the highest wind itself).
    """
    top_v = max(float(max_speed_kmh), STABILITY_SPEEDS_KMH[0])
    speeds = sorted({float(v) for v in STABILITY_SPEEDS_KMH if v <= top_v} | {top_v})
    top_w = max(float(max_wind_mps), 0.0)
    n = int(math.floor(top_w / STABILITY_WIND_STEP_MPS + 1e-9))
    winds = sorted({k * STABILITY_WIND_STEP_MPS for k in range(n + 1)} | {top_w})
    return tuple(speeds), tuple(winds)


def _gain_hint(driver: DriverParams, lower: float, upper: float) -> str:
    """Which way the driver's gain must move, from its margins at the failing operating point."""
    if upper <= 0.0 and lower <= 0.0:
        return "no gain_scale in 0.01-50 x this one is stable there: change preview_time_s or sampling_period_s"
    if upper <= 1.0:
        return (f"its gain is too HIGH: stable for gain_scale in ({driver.gain_scale / lower:.3g}, "
                f"{driver.gain_scale * upper:.3g}); a smaller gain_scale or a larger preview_time_s stabilise")
    return (f"its gain is too LOW for the trim integral: stable for gain_scale in "
            f"({driver.gain_scale / lower:.3g}, {driver.gain_scale * upper:.3g}); a larger gain_scale or a "
            f"longer trim_time_constant_s stabilise")


def first_unstable_cell(vehicle: str, driver: DriverParams, max_speed_kmh: float = STABILITY_SPEEDS_KMH[-1],
                        max_wind_mps: float = DEFAULT_CHECK_WIND_MPS, aero_scale: float = 1.0):
    """The first drivable operating point of the envelope at which the driver's loop is unstable.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    driver : DriverParams
        The driver.
    max_speed_kmh, max_wind_mps : float, optional
        The envelope (:func:`envelope_grid`).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).

    Returns
    -------
    LoopCell or None
        The unstable cell (calm first, then rising wind; low speeds first), or None if every drivable cell
        is stable.
    """
    speeds, winds = envelope_grid(max_speed_kmh, max_wind_mps)
    for w in winds:
        for v in speeds:
            cell = loop_cell(vehicle, driver, v, w, aero_scale)
            if cell.drivable and not cell.stable:
                return cell
    return None


#: (vehicle, driver key without tau and T, aero_scale) -> verified (tau_lo, tau_hi, T_lo, T_hi, max speed,
#: max wind) boxes
_VERIFIED: dict[tuple, list[tuple[float, ...]]] = {}


def _box_key(vehicle: str, driver: DriverParams, aero_scale: float) -> tuple:
    k = driver.key()
    return (vehicle, k[2:], float(aero_scale))


def _in_verified_box(vehicle: str, driver: DriverParams, aero_scale: float, max_speed_kmh: float,
                     max_wind_mps: float) -> bool:
    for lo_t, hi_t, lo_p, hi_p, top_v, top_w in _VERIFIED.get(_box_key(vehicle, driver, aero_scale), ()):
        if (lo_t <= driver.preview_time_s <= hi_t and lo_p <= driver.sampling_period_s <= hi_p
                and max_speed_kmh <= top_v and max_wind_mps <= top_w):
            return True
    return False


def check_driver(vehicle: str, driver: DriverParams, argument: str = "driver", aero_scale: float = 1.0,
                 max_wind_mps: float = DEFAULT_CHECK_WIND_MPS,
                 max_speed_kmh: float = STABILITY_SPEEDS_KMH[-1]) -> None:
    """Refuse a driver whose loop is unstable at a drivable operating point of the envelope.

    The envelope: 40 km/h to ``max_speed_kmh`` x calm to ``max_wind_mps`` of steady local mean wind at
    90 deg, the vehicle trimmed (:func:`envelope_grid`, :func:`loop_cell`; cells where the mean wind alone
    lifts a wheel or saturates an axle are not the loop's to hold). Drivers inside a population box
    verified by :func:`check_population` on the same or a larger envelope pass without recomputation.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    driver : DriverParams
        The driver.
    argument : str, optional
        The field named in the error (default ``"driver"``).
    aero_scale : float, optional
        Factor on every aerodynamic load, as ``physics.perturb.perturbed_fleet`` (default 1).
    max_wind_mps : float, optional
        Highest local mean wind of the envelope [m/s] (default :data:`DEFAULT_CHECK_WIND_MPS`).
    max_speed_kmh : float, optional
        Highest speed of the envelope [km/h] (default 130).

    Raises
    ------
    ConfigError
        Naming the speed and wind of the first unstable cell, both margins there and which way the gain
        must move (the loop with the trim integral is conditionally stable: too low a gain is unstable as
        well).
    """
    if _in_verified_box(vehicle, driver, aero_scale, max_speed_kmh, max_wind_mps):
        return
    cell = first_unstable_cell(vehicle, driver, max_speed_kmh, max_wind_mps, aero_scale)
    if cell is None:
        return
    lower, upper = gain_margins(vehicle, driver, cell.speed_kmh, cell.wind_mps, aero_scale)
    where = "in calm air" if cell.wind_mps == 0 else f"trimmed in a {cell.wind_mps:g} m/s local mean wind"
    raise ConfigError(argument, asdict(driver),
                      f"a driver whose closed-loop gain margins (lower and upper) both exceed 1 at 40-"
                      f"{max_speed_kmh:g} km/h in local mean winds of 0-{max_wind_mps:g} m/s for class "
                      f"{vehicle!r}" + ("" if aero_scale == 1.0 else f" with aero_coefficient_scale "
                      f"{aero_scale:g}") + f"; this one has lower {lower:.3f} / upper {upper:.3f} at "
                      f"{cell.speed_kmh:g} km/h {where} ({_gain_hint(driver, lower, upper)})")


def population_drivers(vehicle: str, population: DriverPopulation, grid: int = 5) -> list[DriverParams]:
    """The drivers of a population's (tau, T) box on a grid x grid lattice (corners included).

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    population : DriverPopulation
        The population (its base driver for this class and its spreads).
    grid : int, optional
        Lattice points per axis of the box (default 5; the loop's stability is smooth in both).

    Returns
    -------
    list of DriverParams
        The distinct lattice drivers (phase 0: the phase does not change the loop's stability).
    """
    b = population.base_driver(vehicle)
    taus = np.unique(b.preview_time_s + np.linspace(-1, 1, grid) * population.preview_time_spread_s)
    pers = np.unique(b.sampling_period_s + np.linspace(-1, 1, grid) * population.sampling_period_spread_s)
    return [replace(b, preview_time_s=float(t), sampling_period_s=float(p), phase=0.0) for t in taus for p in pers]


def check_population(vehicle: str, population: DriverPopulation, grid: int = 5, aero_scale: float = 1.0,
                     max_wind_mps: float = DEFAULT_CHECK_WIND_MPS,
                     max_speed_kmh: float = STABILITY_SPEEDS_KMH[-1]) -> None:
    """Verify every driver the population can draw for ``vehicle`` (:func:`check_driver` on its box).

    The drivers of the population's (tau, T) lattice (:func:`population_drivers`) must be stable at every
    drivable operating point of the envelope. A verified box is remembered, so :func:`check_driver` (and
    ``Fleet.add``) accept its drivers without recomputing.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    population : DriverPopulation
        The population (its base driver for this class and its spreads).
    grid : int, optional
        Lattice points per axis of the box (default 5).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).
    max_wind_mps : float, optional
        Highest local mean wind of the envelope [m/s] (default :data:`DEFAULT_CHECK_WIND_MPS`).
    max_speed_kmh : float, optional
        Highest speed of the envelope [km/h] (default 130).

    Raises
    ------
    ConfigError
        A driver of the box fails :func:`check_driver` (field ``"driver population"``).
    """
    drivers = population_drivers(vehicle, population, grid)
    for d in drivers:
        check_driver(vehicle, d, argument="driver population", aero_scale=aero_scale, max_wind_mps=max_wind_mps,
                     max_speed_kmh=max_speed_kmh)
    taus = [d.preview_time_s for d in drivers]
    pers = [d.sampling_period_s for d in drivers]
    _VERIFIED.setdefault(_box_key(vehicle, drivers[0], aero_scale), []).append(
        (min(taus), max(taus), min(pers), max(pers), float(max_speed_kmh), float(max_wind_mps)))


def check_operating_envelope(vehicle: str, max_speed_kmh: float, max_local_mean_mps: float,
                             population: DriverPopulation | None = None, aero_scale: float = 1.0,
                             grid: int = 5) -> None:
    """Refuse a run in which a vehicle class could meet an operating point where its drivers' loop is
    unstable: the check the coupling calls before SUMO starts.

    Every drawable driver of the population (:func:`population_drivers`) must be stable at every drivable
    operating point of 40 km/h to ``max_speed_kmh`` x calm to ``max_local_mean_mps`` (:func:`envelope_grid`,
    :func:`loop_cell`). A verified envelope is remembered (as :func:`check_population`'s box), so the
    drivers' own checks in ``Fleet.add`` do not recompute it.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    max_speed_kmh : float
        The highest speed the class can drive in the run [km/h] (its speed limit or vType maxSpeed).
    max_local_mean_mps : float
        The highest local mean wind it can meet [m/s] (docs/glossary.md: at its height on the road).
    population : DriverPopulation, optional
        The run's driver population (default: each class's own default driver, only the phase drawn).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).
    grid : int, optional
        Lattice points per axis of the population's (tau, T) box (default 5).

    Raises
    ------
    ConfigError
        Field ``"operating envelope"``: names the class, the speed and the local mean wind of the first
        unstable point, the gain margins there, the highest speed limit at which the class is stable up to
        that wind (and the highest wind it is stable in at the given speed), and what to change.
    """
    population = DriverPopulation() if population is None else population
    drivers = population_drivers(vehicle, population, grid)
    if all(_in_verified_box(vehicle, d, aero_scale, max_speed_kmh, max_local_mean_mps) for d in drivers):
        return
    for d in drivers:
        cell = first_unstable_cell(vehicle, d, max_speed_kmh, max_local_mean_mps, aero_scale)
        if cell is None:
            continue
        lower, upper = gain_margins(vehicle, d, cell.speed_kmh, cell.wind_mps, aero_scale)
        speeds, winds = envelope_grid(max_speed_kmh, max_local_mean_mps)
        ok_speed = [v for v in speeds if all(first_unstable_cell(vehicle, dd, v, max_local_mean_mps, aero_scale)
                                             is None for dd in drivers)]
        ok_wind = [w for w in winds if all(first_unstable_cell(vehicle, dd, max_speed_kmh, w, aero_scale)
                                           is None for dd in drivers)]
        speed_hint = (f"a speed limit of at most {max(ok_speed):.0f} km/h for this class while local means reach "
                      f"{max_local_mean_mps:.1f} m/s" if ok_speed else "no speed of 40 km/h or more is stable there")
        wind_hint = (f"or closing to it above a local mean of {max(ok_wind):.1f} m/s at {max_speed_kmh:.0f} km/h"
                     if ok_wind else "")
        # both margins 0: no scaling of this driver's gain is stable (gain_margins' convention)
        margins = (f"gain margins lower {lower:.2f} / upper {upper:.2f} (both must exceed 1)" if upper > 0.0 else
                   "gain margins lower 0 / upper 0: no gain of this driver keeps the loop stable there")
        raise ConfigError("operating envelope",
                          {"vehicle_class": vehicle, "speed_kmh": cell.speed_kmh, "local_mean_wind_mps": cell.wind_mps},
                          f"an envelope in which every drawable driver of class {vehicle!r} is stable: at "
                          f"{cell.speed_kmh:g} km/h trimmed in a {cell.wind_mps:g} m/s local mean wind the driver "
                          f"(preview {d.preview_time_s:g} s, sampling period {d.sampling_period_s:g} s) has "
                          f"{margins}; change the scenario: "
                          f"{speed_hint} {wind_hint}".rstrip() + f", or a driver for the class "
                          f"(data/drivers/{vehicle}.toml: {_gain_hint(d, lower, upper)})")
    taus = [d.preview_time_s for d in drivers]
    pers = [d.sampling_period_s for d in drivers]
    _VERIFIED.setdefault(_box_key(vehicle, drivers[0], aero_scale), []).append(
        (min(taus), max(taus), min(pers), max(pers), float(max_speed_kmh), float(max_local_mean_mps)))


def stable_set(vehicle: str, population: DriverPopulation | None = None, max_speed_kmh: float = 130.0,
               max_wind_mps: float = 30.0, aero_scale: float = 1.0, grid: int = 5) -> dict[tuple[float, float], str]:
    """Every operating point of a class over the drawable drivers of a population, classified.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    population : DriverPopulation, optional
        The driver population (default: each class's own default driver).
    max_speed_kmh, max_wind_mps : float, optional
        The envelope (default 130 km/h, 30 m/s; :func:`envelope_grid`).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).
    grid : int, optional
        Lattice points per axis of the population's (tau, T) box (default 5).

    Returns
    -------
    dict
        (speed [km/h], local mean wind [m/s]) -> "stable" (every driver's loop stable about the trimmed
        state), "unstable" (some driver's is not), "wheel lift" (the trimmed state has an axle's wheels
        lifted), "friction limit" (an axle at its friction limit in the trim) or "no trim".
    """
    population = DriverPopulation() if population is None else population
    drivers = population_drivers(vehicle, population, grid)
    speeds, winds = envelope_grid(max_speed_kmh, max_wind_mps)
    out = {}
    for w in winds:
        for v in speeds:
            cells = [loop_cell(vehicle, d, v, w, aero_scale) for d in drivers]
            if not all(c.trimmed for c in cells):
                out[(v, w)] = "no trim"
            elif any(c.axle_ltr >= WHEEL_LIFT_LTR for c in cells):
                out[(v, w)] = "wheel lift"
            elif any(c.friction_use >= SLIDE_FRACTION for c in cells):
                out[(v, w)] = "friction limit"
            else:
                out[(v, w)] = "stable" if all(c.stable for c in cells) else "unstable"
    return out
