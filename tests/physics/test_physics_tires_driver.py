"""Tire files, the driver's closed-loop stability, the trim integral and the paper's 1 m threshold."""
import math
from dataclasses import replace

import numpy as np
import pytest

import crosswind_traci as cw
from crosswind_traci.physics import columns as C
from crosswind_traci.physics import kernel as K
from crosswind_traci.physics import stability as stability_module
from crosswind_traci.physics.classes import load_tire_set, tire_sets, vehicle_classes
from crosswind_traci.physics.driver import DriverPopulation, default_driver
from crosswind_traci.physics.stability import (STABILITY_SPEEDS_KMH, check_population, gain_margins, margins_table,
                                               spectral_radius)
from crosswind_traci.physics.fleet import Fleet
from crosswind_traci.validation.cases import fig12_protrusion_wind


@pytest.mark.parametrize("name", tire_sets())
def test_tire_file_lateral_force_opposes_slip_and_torque_aligns(name):
    t = load_tire_set(name)
    tp = t.as_array()
    fz0 = t.nominal_load_n
    alphas = np.radians(np.linspace(-20, 20, 81))
    for fz in (0.5 * fz0, fz0, 1.5 * fz0):
        fy = np.array([K._mf(a, fz, tp, 1.0)[0] for a in alphas])
        trail = np.array([K._mf(a, fz, tp, 1.0)[1] for a in alphas])
        # our slip angle is (wheel heading - velocity direction): the force points where the wheel
        # points, i.e. against the sliding velocity of the contact patch
        nz = alphas != 0
        assert np.all(np.sign(fy[nz]) == np.sign(alphas[nz]))
        # aligning: in the linear range the trail is positive, so the torque -t Fy turns the wheel
        # towards its velocity
        small = np.abs(alphas) < np.radians(3)
        assert np.all(trail[small] > 0)
        assert 0.005 < trail[np.argmin(np.abs(alphas))] < 0.1     # 0.5-10 cm pneumatic trail
        # peak friction 0.6-1.3 (dry road, passenger to truck tires)
        mu_peak = np.max(np.abs(fy)) / fz
        assert 0.6 < mu_peak < 1.3
        # the friction scale scales the peak
        wet = max(abs(K._mf(a, fz, tp, 0.7)[0]) for a in alphas)
        assert wet / np.max(np.abs(fy)) == pytest.approx(0.7, rel=0.03)


def test_default_population_is_phase_only_and_seeded():
    rng1, rng2 = np.random.default_rng(7), np.random.default_rng(7)
    a = DriverPopulation().draw(rng1, 50)
    b = DriverPopulation().draw(rng2, 50)
    assert a == b
    assert len({d.key() for d in a}) == 1
    phases = np.array([d.phase for d in a])
    assert phases.min() >= 0 and phases.max() < 1 and phases.std() > 0.2


@pytest.mark.parametrize("vehicle", vehicle_classes())
def test_gain_margin_above_one_for_every_class_and_drawable_driver(vehicle):
    # the default population varies only the phase, which does not change the loop (Floquet multipliers
    # of a periodic sample-and-hold loop do not depend on where the period starts)
    d = default_driver(vehicle)
    table = margins_table(vehicle, d, STABILITY_SPEEDS_KMH)
    assert min(min(m) for m in table.values()) > 1.0, table
    # the upper margin is where the loop really becomes unstable: spectral radius crosses 1 there
    upper = {v: m[1] for v, m in table.items()}
    v = min(upper, key=upper.get)
    g = upper[v]
    assert spectral_radius(cw.physics.load_vehicle_class(vehicle), d, v / 3.6, 0.97 * g) < 1.0
    assert spectral_radius(cw.physics.load_vehicle_class(vehicle), d, v / 3.6, 1.05 * g) > 1.0


@pytest.mark.parametrize("wind", [10.0, 20.0, 25.0, 30.0])
def test_compact_car_stays_stable_trimmed_in_side_wind(wind):
    # the margin about the trimmed state in a steady side wind (the operating point in a storm): the car's
    # driver keeps both > 1.05 up to a 30 m/s local mean (measured >= 1.07); the paper driver's upper
    # margin is 1.00 at 90-100 km/h in 25 m/s and 0.96-0.99 in 30 m/s: the deck case's growing oscillation
    table = margins_table("compact_car", default_driver("compact_car"), STABILITY_SPEEDS_KMH, wind_mps=wind)
    assert min(min(m) for m in table.values()) > 1.05, table
    if wind >= 25.0:
        paper = margins_table("compact_car", default_driver(), (90, 100), wind_mps=wind)
        assert min(m[1] for m in paper.values()) < (1.0 if wind >= 30.0 else 1.01)


def test_gain_margin_predicts_growing_oscillation():
    # above its margin the nonlinear closed loop oscillates with growing amplitude; below, it settles
    g = gain_margins("compact_car", default_driver(), 90.0)[1]
    amps = []
    for scale in (0.8 * g, 1.25 * g):
        f = Fleet()
        s = f.add("compact_car", 90 / 3.6, driver=replace(default_driver(), gain_scale=scale),
                  check_stability=False)
        f.state[s[0], C.Y] = 0.05
        ys = []
        for _ in range(300):
            f.advance(s, 0.1, 90 / 3.6, np.zeros((1, f.sample_points)), math.pi / 2)
            ys.append(f.lateral_offset_m[s[0]])
        ys = np.abs(np.array(ys))
        amps.append((ys[:50].max(), ys[-50:].max()))
    assert amps[0][1] < 0.5 * amps[0][0]
    assert amps[1][1] > amps[1][0]


def test_unstable_driver_and_population_are_refused():
    bad = replace(default_driver(), gain_scale=3.0)
    with pytest.raises(ValueError, match="driver") as exc:
        Fleet().add("compact_car", 25.0, driver=bad)
    assert "gain margin" in str(exc.value) and "3.0" in str(exc.value)
    with pytest.raises(ValueError, match="driver"):
        cw.simulate_vehicle("compact_car", 100.0, None, 1.0, driver=bad)
    with pytest.raises(ValueError, match="driver population"):
        check_population("compact_car", DriverPopulation(replace(default_driver(), gain_scale=1.0),
                                                         preview_time_spread_s=0.0,
                                                         sampling_period_spread_s=0.3))


def test_trim_constant_20mps_at_100kmh_settles_below_10cm():
    df = cw.simulate_vehicle("compact_car", 100.0, lambda x, t: np.full(np.shape(x), 20.0), 30.0)
    assert abs(df["lateral_offset_m"].iloc[-1]) < 0.1
    # without the trim integral a proportional driver keeps a standing deviation (issue 2: 0.7-1.5 m)
    no_trim = replace(default_driver(), trim_time_constant_s=0.0)
    df0 = cw.simulate_vehicle("compact_car", 100.0, lambda x, t: np.full(np.shape(x), 20.0), 30.0,
                              driver=no_trim)
    assert 0.5 < abs(df0["lateral_offset_m"].iloc[-1]) < 2.0


def test_trimmed_start_is_an_equilibrium():
    sp = np.array([100.0, 60.0, 120.0]) / 3.6
    ang = np.array([math.pi / 2, math.pi / 3, 3 * math.pi / 2])
    w = np.array([20.0, 15.0, 10.0])
    f = Fleet()
    s = f.add(["compact_car"] * 3, sp, trim_wind_speed_mps=w, trim_wind_angle_rad=ang)
    assert np.all(np.abs(f.state[s, C.PSI]) > 1e-4)      # it is crabbing into the wind
    for _ in range(100):
        f.advance(s, 0.1, sp, np.repeat(w[:, None], f.sample_points, 1), ang)
    assert np.all(np.abs(f.lateral_offset_m[s]) < 1e-6)
    assert np.all(np.abs(f.yaw_rate_radps[s]) < 1e-6)


def test_trim_moves_fig12_thresholds_by_less_than_1mps():
    # the car's driver with and without its trim integral (measured: 0.5 / 0.3 m/s at 80 / 120 km/h)
    winds = np.arange(5.0, 35.01, 1.0)
    no_trim = replace(default_driver("compact_car"), trim_time_constant_s=0.0)
    for v in (80.0, 120.0):
        with_trim = fig12_protrusion_wind(v, phases=4, winds_mps=winds)
        without = fig12_protrusion_wind(v, driver=no_trim, phases=4, winds_mps=winds)
        assert abs(with_trim - without) < 1.0


def test_population_with_spreads_is_verified_once_then_accepted(monkeypatch):
    # the paper's driver has little margin (docs/references.md): a wide spread is refused, a narrow one passes
    with pytest.raises(ValueError, match="driver population"):
        check_population("compact_car", DriverPopulation(preview_time_spread_s=0.2,
                                                         sampling_period_spread_s=0.05))
    pop = DriverPopulation(preview_time_spread_s=0.1, sampling_period_spread_s=0.02)   # an assumption
    check_population("compact_car", pop)
    drivers = pop.draw(np.random.default_rng(3), 40, vehicle="compact_car")
    assert len({d.key() for d in drivers}) == 40

    def no_recomputation(*args, **kwargs):
        raise AssertionError("a driver inside the verified box was checked again")

    # verified once: the drawn drivers (40 new keys) pass without a new stability computation
    monkeypatch.setattr(stability_module, "first_unstable_cell", no_recomputation)
    f = Fleet()
    s = f.add(["compact_car"] * 40, 100 / 3.6, driver=drivers)
    assert np.allclose(f.tau[s], [d.preview_time_s for d in drivers])
