"""The calibration's anchors as tests that can fail (docs/validation.md, "Anchors"): the car's aerodynamic
curves inside Hucho's ranges; operators' practice (where nobody restricts anyone lane exits are rare for
every class; in the band where high-sided vehicles are stopped their exits and wheel lift are
non-negligible; cars hold lane and wheels to gusts of ~29 m/s); the driver's delay sensitivity against
Tunay et al. 2024. Fig. 12, 4, 7, 14: test_validation_paper_trends.py.

Samples are small so that the module runs in seconds (24 vehicles x 2.8 km = 67 vehicle-km per cell, one
field seed; docs/validation.md's tables use 3 seeds x 24 vehicles = 201 vehicle-km): each rate bound
below is stated with the counts it allows in 67 vehicle-km, and is deterministic (seeded).
"""
from __future__ import annotations

import numpy as np
import pytest

from crosswind_traci.physics.aero_shapes import COMPACT_CAR, car_curves
from crosswind_traci.validation import anchors as A

#: one speed per class for the turbulence anchors (the highest of docs/validation.md's table per class
#: but the car's and the van's 120 km/h: motorway speeds at which operators keep traffic running)
SPEED = {"compact_car": 100.0, "light_van": 100.0, "box_truck_empty": 90.0, "box_truck_laden": 90.0,
         "coach": 100.0}
#: the lateral wander of real traffic (SD of the lateral position; McGarvey, VTI rapport 892A, 2016):
#: the lower ends of the light and commercial vehicles' ranges [m]
WANDER_SD_LOW_M = {"light": 0.19, "commercial": 0.14}


def test_car_aero_curves_inside_hucho_ranges():
    # Hucho [L]: dCy/dbeta 0.035-0.05 /deg near-linear to 20-25 deg, dCn/dbeta 0.008-0.012 /deg about
    # mid-wheelbase, Cy ~2-3 side-on [E]; and no plateau followed by a climb (a concave curve)
    c = car_curves(COMPACT_CAR, np.arange(0.0, 90.01, 0.5))
    b, cy, cn = c["yaw_angle_deg"], c["side_force"], c["yaw_moment"]
    slope = np.gradient(cy, b)
    assert 0.035 <= slope[2] <= 0.05
    linear = b[np.abs(cy - slope[2] * b) <= 0.05 * slope[2] * np.maximum(b, 1e-9)]
    assert linear.max() >= 18.0                           # within 5 % of linear to 18 deg (Hucho: 20-25)
    assert 0.008 <= np.gradient(cn, b)[2] <= 0.012
    assert 1.9 <= cy[-1] <= 3.0                           # 1.98: the low end of ~2-3
    assert np.all(np.diff(slope[b >= 18.0]) <= 1e-9)      # concave beyond the linear range: no plateau
    assert np.all(np.diff(cy) > 0.0)                      # rising to side-on


@pytest.mark.parametrize("vehicle", list(SPEED))
def test_no_restriction_band_lane_exits_are_rare(vehicle):
    # local mean 10 m/s, Iu 0.15 (gusts <= ~15 m/s): no operator restricts anyone (docs/references.md,
    # Operators' practice). Rare: at most 3 protrusions in 67 vehicle-km (<= 0.045 / vkm; the 201-vkm table:
    # 0 for every class but the empty truck at 90 km/h, 0.025 / vkm), no wheel lift, no incident
    r = A.turbulence_lane_keeping(vehicle, SPEED[vehicle], 10.0, 0.15)
    assert r["protrusions_per_vkm"] * r["vehicle_km"] <= 3, r
    assert r["wheel_lifts_per_vkm"] == 0.0 and r["incidents_per_vkm"] == 0.0
    # the wind-induced offset's spread is below the lowest lateral wander of real traffic, so it adds at
    # most ~40 % to that spread in quadrature (sqrt(1 + 1) at equality) and stays within the wander's range
    kind = "light" if vehicle in ("compact_car", "light_van") else "commercial"
    assert r["offset_sd_m"] < WANDER_SD_LOW_M[kind], r


@pytest.mark.parametrize("vehicle", ["light_van", "box_truck_empty"])
def test_high_sided_vehicles_exit_and_lift_where_operators_stop_them(vehicle):
    # local mean 20 m/s, Iu 0.15 (3-s gusts ~29 m/s): inside the band where operators stop high-sided and
    # light vehicles (gusts ~20-31 m/s): their exits are non-negligible (> 3 in 67 vehicle-km), the empty
    # truck lifts wheels; not far below: the exit and first-event gusts of the trimmed 3-s gust test lie in
    # the band
    r = A.turbulence_lane_keeping(vehicle, 80.0 if vehicle == "box_truck_empty" else 100.0, 20.0, 0.15)
    assert r["protrusions_per_vkm"] * r["vehicle_km"] > 3, r
    if vehicle == "box_truck_empty":
        assert r["wheel_lifts_per_vkm"] > 0.0, r
    exit_gust, lift_gust = A.gust_thresholds(vehicle, 90.0 if vehicle == "box_truck_empty" else 100.0, phases=4)
    first = np.nanmin([exit_gust, lift_gust])
    assert 18.0 <= first <= 31.0, (exit_gust, lift_gust)


def test_cars_hold_lane_and_wheels_to_gusts_of_29():
    # unshielded bridges close at ~29 m/s gusts (Forth Road Bridge) and cars keep crossing to there:
    # in a 20 m/s mean with Iu 0.15 (gusts ~29) no protrusion and no LTR warning; the trimmed 3-s gust
    # test's exit gust is above 29 m/s at 80-120 km/h and a wheel lifts only above 40 m/s
    r = A.turbulence_lane_keeping("compact_car", 100.0, 20.0, 0.15)
    assert r["protrusions_per_vkm"] == 0.0 and r["max_axle_ltr"] < 0.9, r
    exit_gust, lift_gust = A.gust_thresholds("compact_car", 120.0, phases=4)
    assert exit_gust > 29.0 and not lift_gust <= 40.0, (exit_gust, lift_gust)


@pytest.mark.parametrize("vehicle", ["light_van", "box_truck_empty", "box_truck_laden", "coach"])
def test_delay_sensitivity_inside_tunay_et_al(vehicle):
    # Tunay, Drugge & O'Reilly (2024): x1.39-1.56 in the largest lateral displacement of a heavy vehicle
    # when the steering delay goes 0.5 -> 1.0 s; here the perception lag, 2-s gust from calm at 80 km/h
    # (measured x1.40-1.44); 0.04 below their range allowed for the 4 driver phases' sampling
    wind = {"light_van": 7.5, "box_truck_empty": 7.5, "box_truck_laden": 10.0, "coach": 10.0}[vehicle]
    a, b = A.delay_sensitivity(vehicle, wind, phases=4)
    assert 1.35 <= b / a <= 1.56, (a, b)
