"""Per-class default drivers (data/drivers/<class>.toml) and the two-sided gain margins of the conditionally
stable driver loop (crosswind_traci.physics.stability, crosswind_traci.physics.margins).

The checks: every class ships its own driver (the compact car's calibrated one, the large classes' argued
ones with the perception feed-forward); every class driver is stable with both margins > 1.1 at every
drivable operating point of 40-130 km/h x local mean wind 0-20 m/s; the margins are where the spectral
radius really crosses 1 (both edges); a too-low gain is refused with a message that says "too LOW"; every
class's lane-keeping mode is damped; with their drivers the large classes deviate 1 m in a 2-s gust at
about the car's aerodynamic lateral acceleration, the laden truck and coach at more wind than the empty
truck.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from crosswind_traci.physics import Fleet
from crosswind_traci.physics.classes import load_vehicle_class
from crosswind_traci.physics.columns import AIR_DENSITY
from crosswind_traci.physics.driver import DriverPopulation, class_driver_names, default_driver
from crosswind_traci.physics.stability import (STABILITY_SPEEDS_KMH, _monodromy_parts, check_driver, gain_margins,
                                               loop_cell, margins_table, spectral_radius)
from crosswind_traci.validation.cases import fig12_protrusion_wind

LARGE = ("light_van", "box_truck_empty", "box_truck_laden", "coach")


def test_every_class_ships_its_own_driver():
    assert set(LARGE) | {"compact_car"} <= set(class_driver_names())
    paper, car = default_driver(), default_driver("compact_car")
    assert paper.feedforward_gain == 0.0                       # the seed paper's driver: no feed-forward
    assert car != paper and car.sampling_period_s == paper.sampling_period_s      # Table 3's T
    assert 0.0 < car.feedforward_gain < 1.0
    for name in LARGE:
        d = default_driver(name)
        assert d.sampling_period_s < car.sampling_period_s
        assert d.preview_time_s == paper.preview_time_s
        assert d.feedforward_gain > car.feedforward_gain and d.perception_lag_s == car.perception_lag_s


def _lane_keeping_mode(name, driver, speed_kmh):
    """(frequency [rad/s], damping ratio) of the least damped oscillatory closed-loop mode (Floquet
    multipliers of the sampled loop mapped to s = ln(mu) / T)."""
    phi, gam, k = _monodromy_parts(load_vehicle_class(name), driver, speed_kmh / 3.6)
    mu = np.linalg.eigvals(phi + np.outer(gam, k)).astype(complex)
    s = np.log(mu) / driver.sampling_period_s
    s = s[np.abs(s.imag) > 0.05]
    s = s[np.argmax(s.real)]
    return abs(s.imag), -s.real / abs(s)


@pytest.mark.parametrize("speed_kmh", [80.0, 120.0])
@pytest.mark.parametrize("name", ("compact_car",) + LARGE)
def test_every_class_drivers_lane_keeping_mode_is_damped(name, speed_kmh):
    # the class drivers are chosen by the margins (data/drivers/*.toml), not to copy the car's mode; their
    # least damped modes are 0.6-0.96 rad/s with damping ratios 0.14-0.23 (the car 0.85-0.90, 0.19-0.20)
    w, z = _lane_keeping_mode(name, default_driver(name), speed_kmh)
    assert 0.5 < w < 1.1 and z > 0.12, (name, w, z)


@pytest.mark.parametrize("wind", [0.0, 10.0, 20.0], ids=["calm", "wind10", "wind20"])
@pytest.mark.parametrize("name", ("compact_car",) + LARGE)
def test_class_driver_both_margins_above_one(name, wind):
    # both margins > 1.1 wherever the vehicle can be trimmed with its wheels on the ground (measured minima
    # over 0-20 m/s: car 1.14, van 1.15, empty truck 1.52, laden 1.64, coach 1.46); the empty truck's
    # trimmed front wheels lift at 120-130 km/h in 20 m/s: a wheel lift of the mean wind, not the loop's
    rows = {v: gain_margins(name, default_driver(name), v, wind) for v in STABILITY_SPEEDS_KMH
            if loop_cell(name, None, v, wind).drivable}
    assert len(rows) >= 8
    assert min(min(m) for m in rows.values()) > 1.1, {v: (round(lo, 2), round(hi, 2)) for v, (lo, hi) in rows.items()}


@pytest.mark.parametrize("name", ["coach", "light_van"])
def test_gain_margins_without_a_driver_use_the_class_default_driver(name):
    # no driver given means the class's own default driver (as Fleet.add(driver=True)),
    # not the paper driver, whether the class is given by name or as a VehicleClass
    own = gain_margins(name, default_driver(name), 100.0)
    assert own != gain_margins(name, default_driver(), 100.0)
    assert gain_margins(name, speed_kmh=100.0) == own
    assert gain_margins(load_vehicle_class(name), speed_kmh=100.0) == own
    assert margins_table(name, speeds_kmh=(100,)) == {100: own}


def test_margins_are_where_the_loop_turns_unstable_on_both_sides():
    vc = load_vehicle_class("box_truck_empty")
    d = default_driver()
    lower, upper = gain_margins("box_truck_empty", d, 40.0)
    assert 1.0 < lower < 2.0 and upper > 3.0       # conditionally stable: the lower edge is close
    assert spectral_radius(vc, d, 40 / 3.6, 1.03 / lower) < 1.0 < spectral_radius(vc, d, 40 / 3.6, 0.97 / lower)
    assert spectral_radius(vc, d, 40 / 3.6, 0.97 * upper) < 1.0 < spectral_radius(vc, d, 40 / 3.6, 1.03 * upper)


def test_too_low_gain_is_refused_as_too_low():
    # the paper driver at 0.9 x on the empty truck: unstable at 40 km/h because the trim integral dominates
    low = replace(default_driver(), gain_scale=0.9)
    lower, upper = gain_margins("box_truck_empty", low, 40.0)
    assert lower < 1.0 < upper
    with pytest.raises(ValueError, match="too LOW"):
        check_driver("box_truck_empty", low)
    high = replace(default_driver(), gain_scale=3.0)
    with pytest.raises(ValueError, match="too HIGH"):
        check_driver("compact_car", high)


def test_population_draws_around_class_driver():
    rng_a, rng_b = np.random.default_rng(5), np.random.default_rng(5)
    van = DriverPopulation().draw(rng_a, 20, vehicle="light_van")
    car = DriverPopulation().draw(rng_b, 20)
    assert all(d.key() == default_driver("light_van").key() for d in van)
    assert [d.phase for d in van] == [d.phase for d in car]          # same stream, same phases
    f = Fleet()
    s = f.add(["light_van"] * 20, 100 / 3.6, driver=van, trim_wind_speed_mps=20.0)
    assert np.allclose(f.period[s], 0.4) and np.allclose(f.ff_gain[s], 0.8)


def _aero_lateral_accel(name, speed_kmh, wind_mps):
    """Quasi-steady aerodynamic side force per unit mass [m/s^2] in a uniform 90-deg wind (Eq. 4 with the
    class's curve; rho of Table 1)."""
    vc = load_vehicle_class(name)
    u = speed_kmh / 3.6
    beta = np.degrees(np.arctan2(wind_mps, u))
    cy = np.interp(beta, vc.aero.yaw_angle_deg, vc.aero.side_force)
    return cy * 0.5 * AIR_DENSITY * (u * u + wind_mps ** 2) * vc.aero.reference_area_m2 / vc.mass_kg


def test_class_drivers_deviate_at_about_the_cars_aerodynamic_acceleration():
    # 1 m deviation in a 2-s gust from calm (the paper's Fig. 12 criterion), 4 driver phases, 100 km/h
    winds = np.arange(1.0, 25.01, 0.5)
    car = fig12_protrusion_wind(100.0, phases=8)
    # regression pin, not a published number (Fig. 12 gives no 100 km/h value): the compact car's
    # calibrated threshold (docs/validation.md, Calibration: 16.6 m/s)
    assert abs(car - 16.6) < 0.3
    a_car = _aero_lateral_accel("compact_car", 100.0, car)
    out = {}
    for name in LARGE:
        own = fig12_protrusion_wind(100.0, vehicle=name, driver=default_driver(name), phases=4, winds_mps=winds)
        # with its own driver each class deviates 1 m at 0.9-1.35 x the car's aerodynamic lateral
        # acceleration (the car: 1.38 m/s^2; measured: van 1.07, empty truck 1.34, laden 0.89, coach 1.02):
        # the thresholds differ mostly by the aerodynamic load per unit mass
        a = _aero_lateral_accel(name, 100.0, own)
        assert 0.8 * a_car < a < 1.45 * a_car, (name, own, a, a_car)
        out[name] = own
    # the paper driver gave the van and the empty truck ~3.6 m/s (docs/validation.md, before/after): now > 10
    assert min(out["light_van"], out["box_truck_empty"]) > 10.0
    # the heavy classes (11.5-15 t) need more wind than the light, tall empty truck (5 t, same body)
    assert out["box_truck_laden"] > out["box_truck_empty"] and out["coach"] > out["box_truck_empty"]


def _first_liftoff_from_calm(name, winds):
    """Lowest wind [m/s] of ``winds`` at which the class, with its own driver at 80 km/h, lifts off (LTR >= 1)
    when a steady 90-deg wind is switched on from calm and held 10 s; inf if none (sideslip does not count)."""
    speed = 80 / 3.6
    f = Fleet(capacity=winds.size)
    s = f.add([name] * winds.size, speed, driver=default_driver(name))
    pts = f.body_sample_points_m(s)
    wind = np.where(np.isfinite(pts), winds[:, None], np.nan)
    ltr = np.zeros(s.size)
    for _ in range(200):
        f.advance(s, 0.05, np.full(s.size, speed), wind, np.full(s.size, math.pi / 2))
        ltr = np.maximum(ltr, f.peak_load_transfer_ratio[s])
    lifted = (f.lifted[s] | (ltr >= 1.0)) & ~f.sideslip[s]
    return float(winds[lifted][0]) if lifted.any() else math.inf


def test_liftoff_ordering_holds_with_class_drivers():
    # issue 2 Sec. 5 with the class drivers: the empty box truck lifts off at a lower wind than the laden one;
    # the compact car does not lift off below 60 m/s (it slides first)
    winds = np.arange(10.0, 60.01, 2.0)
    empty = _first_liftoff_from_calm("box_truck_empty", winds)
    laden = _first_liftoff_from_calm("box_truck_laden", winds)
    assert empty < laden < np.inf, (empty, laden)
    assert _first_liftoff_from_calm("compact_car", winds) == np.inf
