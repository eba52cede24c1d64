"""validation.cases edge cases: a crossing outside the wind grid is NaN, never the grid's end; a missing
driver is the class's own default driver (as ``Fleet.add(driver=True)``)."""
import math

import numpy as np

from crosswind_traci.physics.driver import default_driver
from crosswind_traci.validation import cases


def test_first_crossing_inside_below_and_above_the_grid():
    winds = np.array([10.0, 11.0, 12.0])
    assert cases._first_crossing(winds, np.array([0.5, 0.9, 1.3]), 1.0) == 11.25
    assert math.isnan(cases._first_crossing(winds, np.array([1.2, 1.5, 2.0]), 1.0))   # below the grid
    assert math.isnan(cases._first_crossing(winds, np.array([0.2, 0.3, 0.4]), 1.0))   # above the grid


def test_protrusion_wind_is_nan_when_the_first_grid_wind_already_protrudes():
    # 40 m/s at 120 km/h moves the car far more than 1 m (Fig. 12: ~12 m/s is enough)
    value, per_phase = cases.fig12_protrusion_wind(120.0, phases=1, winds_mps=[40.0, 41.0], detail=True)
    assert math.isnan(value) and np.isnan(per_phase).all()


def test_missing_driver_is_the_class_default():
    coach = cases._phased(None, 2, "coach")
    assert default_driver("coach") != default_driver()          # otherwise the test could not fail
    assert [d.key() for d in coach] == [default_driver("coach").key()] * 2
    assert [d.phase for d in coach] == [0.0, 0.5]
    assert cases._phased(None, 1, "compact_car")[0] == default_driver("compact_car") != default_driver()
