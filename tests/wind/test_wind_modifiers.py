"""Local modifiers: Eq. (12) ramps exact, barrier shelter and recovery, tower wake depth and width,
valley / cutting plateaus, direction weighting. How the factors combine is tested through the WindField on
a site (tests/wind/test_wind_field.py)."""

import numpy as np
import pytest

from crosswind_traci.wind.idealised import cosine_gust
from crosswind_traci.wind.modifiers import (
    barrier_factor,
    barrier_shelter_at_height,
    cutting_shelter_factor,
    direction_weight,
    eq12_fall,
    tower_wake_factor,
    tunnel_entrance_factor,
    tunnel_exit_factor,
    valley_speedup_factor,
)


@pytest.mark.parametrize("ramp_m", [50.0, 100.0, 300.0, 500.0])  # the seed paper's Fig. 14 cases
def test_eq12_ramp_is_exact(ramp_m):
    w0 = 25.0  # Fig. 14: 25 m/s
    x = np.linspace(0.0, ramp_m, 101)
    paper = w0 / 2.0 * np.cos(x / ramp_m * np.pi) + w0 / 2.0  # Eq. (12), falling
    np.testing.assert_allclose(w0 * eq12_fall(x, 0.0, ramp_m), paper, rtol=0, atol=1e-12)
    # tunnel exit: the mirror image, rising from calm at the portal to w0 at D
    portal = 1000.0
    np.testing.assert_allclose(w0 * tunnel_exit_factor(portal + x, portal, ramp_m), w0 - paper, atol=1e-12)
    # tunnel entrance: falling over [portal - D, portal]
    np.testing.assert_allclose(w0 * tunnel_entrance_factor(portal - ramp_m + x, portal, ramp_m), paper, atol=1e-12)
    # and the same shape as the idealised cosine gust of the physics validation
    gust = cosine_gust(w0, portal, ramp_m, 200.0)
    np.testing.assert_allclose(gust(portal + x, 0.0), w0 - paper, atol=1e-12)


def test_tunnel_is_calm_inside_and_open_far_away():
    portal_in, length, ramp = 500.0, 1000.0, 100.0
    x = np.array([0.0, 399.0, 500.0, 900.0, 1500.0, 1600.0, 3000.0])
    entrance = tunnel_entrance_factor(x, portal_in, ramp, length)
    exit_ = tunnel_exit_factor(x, portal_in + length, ramp)
    total = entrance * exit_
    np.testing.assert_allclose(total, [1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0], atol=1e-12)
    ramp_x = np.linspace(portal_in - ramp + 1.0, portal_in - 1.0, 50)
    ramp_values = tunnel_entrance_factor(ramp_x, portal_in, ramp, length)
    assert np.all((ramp_values > 0.0) & (ramp_values < 1.0)) and np.all(np.diff(ramp_values) < 0)
    # halfway along the exit ramp: exactly w0 / 2
    assert tunnel_exit_factor(1550.0, 1500.0, 100.0) == pytest.approx(0.5, abs=1e-15)


def test_barrier_shelter_mid_barrier_and_recovery_at_a_gap():
    shelter, recovery = 0.5, 30.0
    first_start, length, gap = 0.0, 300.0, 40.0
    second_start = first_start + length + gap
    x = np.arange(-100.0, 800.0, 0.5)
    factor = np.minimum(barrier_factor(x, first_start, length, shelter, recovery),
                        barrier_factor(x, second_start, length, shelter, recovery))
    # the stated factor in the middle of each barrier
    assert barrier_factor(150.0, first_start, length, shelter, recovery) == pytest.approx(shelter, abs=1e-15)
    assert factor[(x >= recovery) & (x <= length - recovery)] == pytest.approx(shelter, abs=1e-15)
    # in the gap: the open-road wind
    in_gap = (x >= length) & (x <= second_start)
    np.testing.assert_allclose(factor[in_gap], 1.0, atol=1e-12)
    # recovery: from full shelter at `recovery` inside the end to the open road at the end, monotonic
    approach = (x >= length - recovery) & (x <= length)
    assert np.all(np.diff(factor[approach]) >= -1e-12)
    assert factor[np.argmin(np.abs(x - (length - recovery)))] == pytest.approx(shelter, abs=1e-12)
    # recovered to within 1 % of the open road within the stated distance: at the end itself
    assert factor[np.argmin(np.abs(x - length))] == pytest.approx(1.0, abs=1e-12)
    # halfway through the recovery: halfway between (the Eq. (12) shape)
    assert barrier_factor(length - recovery / 2, first_start, length, shelter, recovery) == pytest.approx(0.75)


def test_barrier_shelter_fades_above_the_barrier():
    assert barrier_shelter_at_height(0.5, 3.0, 1.5) == pytest.approx(0.5)
    assert barrier_shelter_at_height(0.5, 3.0, 3.0) == pytest.approx(0.5)
    assert barrier_shelter_at_height(0.5, 3.0, 4.5) == pytest.approx(0.75)
    assert barrier_shelter_at_height(0.5, 3.0, 9.0) == pytest.approx(1.0)


@pytest.mark.parametrize("deficit, width, overspeed, flank", [(0.65, 10.0, 0.15, 5.0), (0.8, 12.0, 0.1, 3.0)])
def test_tower_wake_deficit_width_and_overspeed_match_parameters(deficit, width, overspeed, flank):
    centre = 5000.0
    x = centre + np.linspace(-30.0, 30.0, 60001)  # 1 mm steps
    factor = tower_wake_factor(x, centre, deficit, width, overspeed, flank)
    assert factor.min() == pytest.approx(1.0 - deficit, abs=1e-12)
    assert x[np.argmin(factor)] == pytest.approx(centre, abs=1e-3)
    # the deficit's full width: below 1 just inside centre +- W/2, back to 1 at it, above 1 just outside
    edges = centre + np.array([-1.0, 1.0]) * width / 2
    np.testing.assert_allclose(tower_wake_factor(edges, centre, deficit, width, overspeed, flank), 1.0, atol=1e-12)
    inside = tower_wake_factor(edges + np.array([1e-3, -1e-3]), centre, deficit, width, overspeed, flank)
    beyond = tower_wake_factor(edges + np.array([-1e-3, 1e-3]), centre, deficit, width, overspeed, flank)
    assert np.all(inside < 1.0) and np.all(beyond > 1.0)
    assert factor.max() == pytest.approx(1.0 + overspeed, abs=1e-9)
    peaks = x[factor > 1.0 + overspeed - 1e-9]
    np.testing.assert_allclose(np.sort(np.abs(peaks - centre)).max(), width / 2 + flank / 2, atol=2e-3)
    outside = np.abs(x - centre) > width / 2 + flank
    np.testing.assert_allclose(factor[outside], 1.0)


def test_valley_and_cutting_plateaus_with_linear_transitions():
    x = np.array([0.0, 75.0, 100.0, 300.0, 550.0, 575.0, 700.0])
    np.testing.assert_allclose(valley_speedup_factor(x, 100.0, 450.0, 1.3, 50.0),
                               [1.0, 1.15, 1.3, 1.3, 1.3, 1.15, 1.0])
    np.testing.assert_allclose(cutting_shelter_factor(x, 100.0, 450.0, 0.5, 50.0),
                               [1.0, 0.75, 0.5, 0.5, 0.5, 0.75, 1.0])


def test_direction_weight():
    assert direction_weight(0.0, 90.0) == pytest.approx(1.0)  # wind from the north across an eastward road
    assert direction_weight(180.0, 90.0) == pytest.approx(1.0)
    assert direction_weight(90.0, 90.0) == pytest.approx(0.0, abs=1e-12)  # headwind
    assert direction_weight(270.0, 90.0) == pytest.approx(0.0, abs=1e-12)  # tailwind
    assert direction_weight(45.0, 90.0) == pytest.approx(np.sqrt(0.5))
