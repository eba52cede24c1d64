"""Closed-loop gain margins, both sides, for every shipped class at 40-130 km/h, in calm and trimmed in a steady
90-deg side wind of 10 and 20 m/s (crosswind_traci.physics.stability: (lower, upper) factors; the loop with the
trim integral is conditionally stable, so a driver is allowed where both exceed 1).

Two drivers per class: the paper driver and the class's own default driver (``default_driver(name)``,
data/drivers/<class>.toml, what ``Fleet.add(driver=True)`` uses). Only drivable operating points count
(``stability.loop_cell``: trimmed with every wheel on the ground and no axle at its friction limit): the
empty truck's trimmed front wheels lift at 120-130 km/h in 20 m/s, whatever the driver. With the paper
driver the light van is unstable in 20 m/s side wind at 90-130 km/h: those cells are asserted to stay
unstable, so a change that fixes them shows up; the van's own driver is stable there.
"""
from __future__ import annotations

import pytest

from crosswind_traci.physics.classes import vehicle_classes
from crosswind_traci.physics.driver import default_driver
from crosswind_traci.physics.stability import STABILITY_SPEEDS_KMH, gain_margins, loop_cell

#: (class, wind) -> speeds [km/h] known to be unstable with the PAPER driver (see the module docstring)
KNOWN_UNSTABLE_PAPER_DRIVER = {("light_van", 20.0): range(90, 131, 10)}


def _drivable_margins(name, driver, wind):
    return {v: gain_margins(name, driver, v, wind) for v in STABILITY_SPEEDS_KMH
            if loop_cell(name, driver, v, wind).drivable}


def _fmt(table):
    return {v: (round(lo, 3), round(hi, 3)) for v, (lo, hi) in table.items()}


@pytest.mark.parametrize("wind", [0.0, 10.0, 20.0], ids=["calm", "wind10", "wind20"])
@pytest.mark.parametrize("name", vehicle_classes())
def test_paper_driver_both_margins_above_one(name, wind):
    table = _drivable_margins(name, default_driver(), wind)
    known = set(KNOWN_UNSTABLE_PAPER_DRIVER.get((name, wind), ()))
    stable = {v: m for v, m in table.items() if v not in known}
    assert len(table) >= 8 and min(min(m) for m in stable.values()) > 1.0, _fmt(table)
    if known:
        assert all(min(table[v]) <= 1.0 for v in known), _fmt({v: table[v] for v in known})


@pytest.mark.parametrize("wind", [0.0, 10.0, 20.0], ids=["calm", "wind10", "wind20"])
@pytest.mark.parametrize("name", vehicle_classes())
def test_class_default_driver_both_margins_above_one(name, wind):
    # every class with its own default driver, no exceptions (wheel lift in the trim aside)
    table = _drivable_margins(name, default_driver(name), wind)
    assert min(min(m) for m in table.values()) > 1.0, _fmt(table)


def test_large_vehicle_class_drivers_keep_headroom():
    # the class drivers' gains were set by the margins (data/drivers/*.toml): upper >= 1.35 (empty truck),
    # 1.6 (laden), 1.45 (coach), > 1.1 (van, 1.15 at 130 km/h in 20 m/s); the lower (integral) margin >= 1.9
    floor = {"light_van": 1.12, "box_truck_empty": 1.35, "box_truck_laden": 1.6, "coach": 1.43}
    for name, level in floor.items():
        for wind in (0.0, 10.0, 20.0):
            table = _drivable_margins(name, default_driver(name), wind)
            assert min(m[1] for m in table.values()) >= level, (name, wind, _fmt(table))
            assert min(m[0] for m in table.values()) >= 1.9, (name, wind, _fmt(table))
