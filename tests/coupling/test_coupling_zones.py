"""The default activation gust: no shipped vehicle class protrudes below it (docs/glossary.md, "Gust zones")."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

LANE_WIDTH_M = 3.6  # the expressway's lanes


@pytest.mark.parametrize("vehicle", ["compact_car", "light_van", "box_truck_empty", "box_truck_laden", "coach"])
def test_no_class_protrudes_at_the_activation_gust(vehicle):
    """A step from calm to the activation gust, held 30 s, at 60/90/120 km/h and driver phases 0 and 0.5,
    each class driven by its own default driver (``default_driver(vehicle)``, as the coupling's Fleet does).

    Measured 2026-12-14 (outline's largest reach from the lane centre at 1.0 m/s; the lane's half-width is
    1.8 m): compact_car 0.974, light_van 1.149, box_truck_empty 1.483 (binding: 0.555 m of margin, 0.24 m of
    it used; protrudes from a 2.33 m/s step), box_truck_laden 1.375, coach 1.384 m. Protrusion onsets of the
    step: car 8.36, van 3.85, empty truck 2.33, laden truck 4.23, coach 3.96 m/s."""
    from crosswind_traci.coupling.events import outline_half_width_m
    from crosswind_traci.coupling.zones import DEFAULT_ACTIVATION_GUST_MPS
    from crosswind_traci.physics import simulate_vehicle, vehicle_classes
    from crosswind_traci.physics.classes import load_vehicle_class
    from crosswind_traci.physics.driver import default_driver
    from crosswind_traci.wind import pulse

    if vehicle not in vehicle_classes():
        pytest.skip(f"class {vehicle} not shipped")
    vc = load_vehicle_class(vehicle)
    worst = 0.0
    for speed_kmh in (60.0, 90.0, 120.0):
        for phase in (0.0, 0.5):
            df = simulate_vehicle(vehicle, speed_kmh, wind=pulse(DEFAULT_ACTIVATION_GUST_MPS, 0.5, 30.0),
                                  duration_s=20.0, dt_s=0.05, driver=replace(default_driver(vehicle), phase=phase))
            reach = np.abs(df["lateral_offset_m"].to_numpy()) + outline_half_width_m(
                vc.length_m, vc.width_m, np.radians(df["yaw_angle_deg"].to_numpy()))
            worst = max(worst, float(reach.max()))
    assert worst < LANE_WIDTH_M / 2, f"{vehicle}: outline reaches {worst:.2f} m from the lane centre"
    # and the gust does move it (at least 0.1 m for every class, the car being the stiffest at 0.12 m): the
    # check is on a responding vehicle, not on one the wind never reached
    assert worst > vc.width_m / 2 + 0.1, f"{vehicle}: outline reaches only {worst:.3f} m"
