"""The driver loop's stability over every operating point a run can produce (crosswind_traci.physics.stability):
each class x speed 40-130 km/h x local mean wind x drawable driver of a population, the check the coupling
runs before SUMO starts, and the classification of the operating points (docs/validation.md, Stability)."""
from __future__ import annotations

import numpy as np
import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.physics import stability
from crosswind_traci.physics.driver import DriverPopulation, named_population
from crosswind_traci.physics.fleet import Fleet


def test_envelope_grid_covers_the_highest_speed_and_wind():
    speeds, winds = stability.envelope_grid(115.0, 22.0)
    assert speeds[0] == 40.0 and speeds[-1] == 115.0 and 110.0 in speeds and 120.0 not in speeds
    assert winds == (0.0, 5.0, 10.0, 15.0, 20.0, 22.0)


def test_unstable_corner_is_refused_naming_class_speed_wind_margin_and_remedy():
    # the van's loop is unstable trimmed in 25 m/s at 130 km/h (docs/validation.md, Stability)
    with pytest.raises(ConfigError) as exc:
        stability.check_operating_envelope("light_van", 130.0, 30.0)
    err = exc.value
    assert err.field == "operating envelope"
    assert err.value == {"vehicle_class": "light_van", "speed_kmh": 130.0, "local_mean_wind_mps": 25.0}
    text = err.allowed
    assert "light_van" in text and "130 km/h" in text and "25 m/s" in text and "upper" in text
    assert "speed limit of at most 110 km/h" in text and "data/drivers/light_van.toml" in text
    # inside the stable set it passes, for every drawable driver of both shipped populations
    for name in ("calibrated", "preview_spread"):
        stability.check_operating_envelope("light_van", 110.0, 30.0, DriverPopulation(**named_population(name)))


@pytest.mark.parametrize("name", ["compact_car", "box_truck_laden"])
def test_classes_stable_to_the_closure_wind(name):
    # every closure rule stops traffic at a 25 m/s mean; the car is stable to 30 m/s at every speed
    stability.check_operating_envelope(name, 130.0, 30.0 if name == "compact_car" else 25.0,
                                       DriverPopulation(**named_population("preview_spread")))


def test_stable_set_classifies_wheel_lift_in_the_mean_wind():
    table = stability.stable_set("box_truck_empty", max_wind_mps=30.0)
    assert table[(130.0, 20.0)] == "wheel lift" and table[(110.0, 20.0)] == "stable"
    assert table[(130.0, 30.0)] == "no trim"
    assert "unstable" not in table.values()      # the empty truck's corners are wheel lifts, not limit cycles
    van = stability.stable_set("light_van", max_wind_mps=30.0)
    assert [k for k, v in van.items() if v == "unstable"] == [(130.0, 25.0), (120.0, 30.0), (130.0, 30.0)]


def test_verified_envelope_spares_the_drivers_own_checks(monkeypatch):
    pop = DriverPopulation(**named_population("preview_spread"))
    stability.check_operating_envelope("coach", 100.0, 20.0, pop)
    drivers = pop.draw(np.random.default_rng(7), 12, vehicle="coach")

    def no_recomputation(*args, **kwargs):
        raise AssertionError("a driver inside the verified envelope was checked again")

    monkeypatch.setattr(stability, "first_unstable_cell", no_recomputation)
    stability.check_driver("coach", drivers[0], max_wind_mps=20.0, max_speed_kmh=100.0)
    with pytest.raises(AssertionError):                     # a larger envelope is not covered
        stability.check_driver("coach", drivers[0], max_wind_mps=25.0, max_speed_kmh=100.0)


def test_fleet_add_checks_the_trimmed_winds():
    # the paper driver on the van: stable in calm air, unstable trimmed in 15 m/s at 100 km/h (and 20 m/s at
    # 90-130 km/h)
    from crosswind_traci.physics.driver import default_driver
    assert stability.first_unstable_cell("light_van", default_driver(), max_wind_mps=0.0) is None
    with pytest.raises(ConfigError, match="at 100 km/h trimmed in a 15 m/s local mean wind"):
        Fleet().add("light_van", 25.0, driver=default_driver())
