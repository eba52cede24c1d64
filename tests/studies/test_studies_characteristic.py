"""Characteristic wind curves: body outline geometry, bisection, and the paper car against Fig. 12."""
import math

import numpy as np
import pandas as pd
import pytest

from crosswind_traci.studies import characteristic as ch
from crosswind_traci.studies.characteristic import (GustCase, body_excursion_m, critical_wind_speed,
                                                    criterion_reached)


def test_body_excursion_of_a_straight_and_a_yawed_rectangle():
    geo = dict(length_m=4.0, width_m=1.7, cg_from_front_m=1.8, lane_width_m=3.6)
    # straight: the outline's edge is at |y| + W/2
    assert body_excursion_m(0.0, 0.0, **geo) == pytest.approx(0.85 - 1.8)
    assert body_excursion_m(-1.0, 0.0, **geo) == pytest.approx(1.0 + 0.85 - 1.8)
    # yawed nose-left by psi: the front-left corner reaches y + 1.8 sin psi + 0.85 cos psi
    psi = math.radians(5.0)
    assert body_excursion_m(0.5, psi, **geo) == pytest.approx(0.5 + 1.8 * math.sin(psi) + 0.85 * math.cos(psi) - 1.8)
    # the rear corner swings the other way: mirror symmetry
    assert body_excursion_m(-0.5, -psi, **geo) == pytest.approx(body_excursion_m(0.5, psi, **geo))


def test_bisection_finds_a_known_threshold_with_a_stand_in_model():
    # stand-in: the offset grows as (u / 20)^2 m, so protrusion (|y| + 0.85 > 1.8) starts at u = 20 sqrt(0.95)
    def simulate(vehicle, speed_kmh, wind, duration_s, driver, wind_angle_deg):
        u = float(np.max(wind(np.zeros(1), np.array([1.0]))))
        return pd.DataFrame({"lateral_offset_m": [0.0, -(u / 20.0) ** 2], "yaw_angle_deg": [0.0, 0.0],
                             "load_transfer_ratio": [0.0, u / 100.0],
                             "regime": ["full", "lifted" if u >= 50.0 else "full"]})

    geometry = {"length_m": 4.0, "width_m": 1.7, "cg_from_front_m": 1.8}
    original = ch.class_geometry
    ch.class_geometry = lambda name: geometry
    try:
        u = critical_wind_speed("x", 80.0, 90.0, "protrusion", simulate=simulate, tolerance_mps=0.01)
        assert u == pytest.approx(20.0 * math.sqrt(0.95), abs=0.01)
        assert critical_wind_speed("x", 80.0, 90.0, "wheel_lift", simulate=simulate) == math.inf  # LTR 0.6 at 60
        assert critical_wind_speed("x", 80.0, 90.0, "ltr_warning", simulate=simulate, max_wind_mps=95.0,
                                   tolerance_mps=0.01) == pytest.approx(90.0, abs=0.01)
        # lift-off is the physics' verdict (the regime after the held load transfer), not the peak LTR
        assert critical_wind_speed("x", 80.0, 90.0, "lift_off", simulate=simulate,
                                   tolerance_mps=0.01) == pytest.approx(50.0, abs=0.01)
    finally:
        ch.class_geometry = original
    with pytest.raises(ValueError):
        criterion_reached(pd.DataFrame({"load_transfer_ratio": [0.0]}), "rollover", {})


def test_paper_car_protrudes_near_fig12_thresholds():
    pytest.importorskip("crosswind_traci.physics.simulate")
    # Fig. 12: a 1 m course deviation (about the protrusion of a 1.7 m car in a 3.6 m lane) at ~22 m/s for
    # 80 km/h and ~12 m/s for 120 km/h; +-4 m/s covers the driver-phase spread of 1-3 m/s (docs/references.md,
    # "The seed paper")
    u80 = critical_wind_speed("compact_car", 80.0, 90.0, "protrusion", gust=GustCase(), tolerance_mps=0.5)
    u120 = critical_wind_speed("compact_car", 120.0, 90.0, "protrusion", gust=GustCase(), tolerance_mps=0.5)
    assert 18.0 <= u80 <= 26.0 and 8.0 <= u120 <= 16.0 and u120 < u80


def test_grid_search_agrees_with_the_bisection_and_finds_the_minimum_over_angle():
    # the vectorised grid and the one-case bisection use the same Fleet and criterion: they agree within
    # their resolutions (0.25 m/s fine grid, 0.25 m/s bisection tolerance)
    grid = ch.critical_wind_grid("compact_car", [100.0], [90.0, 120.0], ("protrusion",), max_wind_mps=40.0)
    u90 = grid.loc[grid["wind_angle_deg"] == 90.0, "critical_wind_mps"].item()
    assert u90 == pytest.approx(critical_wind_speed("compact_car", 100.0, 90.0, "protrusion", tolerance_mps=0.25),
                                abs=0.5)
    low = ch.minimum_over_angle(grid).iloc[0]
    assert low["critical_wind_min_mps"] == grid["critical_wind_mps"].min()
    assert low["at_wind_angle_deg"] == grid.loc[grid["critical_wind_mps"].idxmin(), "wind_angle_deg"]
    assert low["critical_wind_90_mps"] == u90 and low["angles"] == "90-120 deg"


def test_minimum_over_angle_on_a_synthetic_table():
    table = pd.DataFrame({"vehicle_class": "van", "criterion": "protrusion", "speed_kmh": 80.0,
                          "wind_angle_deg": [60.0, 90.0, 120.0, 150.0], "critical_wind_mps": [12.0, 9.0, 7.5, math.inf]})
    low = ch.minimum_over_angle(table).iloc[0]
    assert low["critical_wind_min_mps"] == 7.5 and low["at_wind_angle_deg"] == 120.0 and low["critical_wind_90_mps"] == 9.0
    assert ch.DEFAULT_ANGLES_DEG[0] == 60.0 and ch.DEFAULT_ANGLES_DEG[-1] == 150.0
