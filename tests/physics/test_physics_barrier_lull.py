"""A barrier's start seen by a trimmed vehicle: the drop in side force is a reverse gust (no SUMO).

A vehicle trimmed to the open-road wind holds a counter-steer against it. Where a barrier begins, the wind
falls to ``shelter_factor`` x the open wind within the barrier's recovery length (~1 s at 100 km/h), the
held counter-steer is suddenly too much and the vehicle drifts upwind until the driver's trim integral has
re-trimmed it (crosswind_traci.physics.driver: trim_time_constant_s). This is the end effect that keeps
the short valley barriers of the default site from reducing protrusions behind them (docs/wind.md,
barriers), and the reason tests/coupling/test_coupling_expressway.py measures a barrier's shelter only
beyond 3 trim time constants from its start.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from crosswind_traci.physics import Fleet, vehicle_classes
from crosswind_traci.physics.driver import default_driver

SPEED_MPS = 100.0 / 3.6
DT_S = 0.1
BARRIER_AHEAD_M = 200.0   # the barrier starts 200 m ahead of the front bumper (7.2 s)
RECOVERY_M = 30.0         # the site's default recovery length (10 x a 3 m barrier)


def _through_barrier_start(vehicle: str, open_mps: float, sheltered_mps: float, angle_rad: float,
                           duration_s: float = 45.0) -> tuple[np.ndarray, np.ndarray]:
    """Offset trace [m] (positive left) of a vehicle trimmed to ``open_mps`` meeting a linear drop to
    ``sheltered_mps`` over RECOVERY_M, BARRIER_AHEAD_M ahead; returns (t_s, offset_m)."""
    fleet = Fleet()
    slot = fleet.add([vehicle], [SPEED_MPS], 0.0, [default_driver(vehicle)], [open_mps], [angle_rad])
    points = fleet.body_sample_points_m(slot)[0]
    x_m, offsets = 0.0, []
    for _ in range(int(round(duration_s / DT_S))):
        into = x_m - points - BARRIER_AHEAD_M  # metres of each body point past the barrier start
        wind = open_mps + (sheltered_mps - open_mps) * np.clip(into / RECOVERY_M, 0.0, 1.0)
        wind = np.where(np.isnan(points), np.nan, wind)
        fleet.advance(slot, DT_S, [SPEED_MPS], wind[None, :], [angle_rad])
        x_m += SPEED_MPS * DT_S
        offsets.append(float(fleet.lateral_offset_m[slot][0]))
    return np.arange(1, len(offsets) + 1) * DT_S, np.array(offsets)


@pytest.mark.parametrize("vehicle", sorted(vehicle_classes()))
def test_barrier_start_pushes_a_trimmed_vehicle_upwind_and_the_driver_retrims(vehicle):
    t, y = _through_barrier_start(vehicle, 20.0, 10.0, math.pi / 2)  # from the left: upwind = positive
    upwind, downwind = y.max(), -y.min()
    assert upwind > 0.05, "a halving of the wind at a barrier's start must move a trimmed vehicle upwind"
    assert downwind < 0.3 * upwind
    # re-trimmed: beyond 3 trim time constants after the drop the offset is a small part of the peak
    t_drop = BARRIER_AHEAD_M / SPEED_MPS
    settled = t > t_drop + 3.0 * default_driver(vehicle).trim_time_constant_s
    assert settled.any()
    assert np.abs(y[settled]).max() <= 0.1 * upwind


@pytest.mark.parametrize("vehicle", ["compact_car", "light_van"])
def test_barrier_start_drift_grows_with_the_drop_and_mirrors(vehicle):
    peaks = [_through_barrier_start(vehicle, 24.0, 24.0 * s, math.pi / 2, 20.0)[1].max() for s in (0.75, 0.5, 0.25)]
    assert peaks[0] < peaks[1] < peaks[2]
    _, left = _through_barrier_start(vehicle, 24.0, 12.0, math.pi / 2, 20.0)
    _, right = _through_barrier_start(vehicle, 24.0, 12.0, -math.pi / 2, 20.0)
    np.testing.assert_allclose(right, -left, atol=1e-9)
    _, same = _through_barrier_start(vehicle, 24.0, 24.0, math.pi / 2, 20.0)
    assert np.abs(same).max() < 1e-3  # no drop, no drift: the trim holds
