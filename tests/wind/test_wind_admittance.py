"""The height-wise aerodynamic admittance (wind.spectra.height_admittance) and what it moves in lane keeping
(validation.anchors.turbulence_lane_keeping's body_averaging; docs/validation.md, "Aerodynamic admittance")."""
from __future__ import annotations

import numpy as np
import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.validation import anchors as A
from crosswind_traci.validation.anchor_tables import deck_length_scale_m
from crosswind_traci.wind.spectra import VERTICAL_DECAY, height_admittance


def test_admittance_is_the_variance_of_the_height_average_of_a_coherent_field():
    # chi^2 = (1 / h^2) int int exp(-C f |z1 - z2| / U) dz1 dz2, evaluated by quadrature
    h, u = 3.5, 20.0
    z = (np.arange(400) + 0.5) / 400 * h
    for f in (0.01, 0.3, 1.0, 4.0):
        coh = np.exp(-VERTICAL_DECAY * f * np.abs(z[:, None] - z[None, :]) / u)
        assert height_admittance(f, h, u) == pytest.approx(coh.mean(), rel=1e-4)


def test_admittance_is_one_at_low_frequency_and_falls_as_two_over_eta():
    f = np.array([0.0, 1e-9, 1e-3, 0.1, 1.0, 10.0, 100.0])
    chi2 = height_admittance(f, 4.0, 25.0)
    assert chi2[0] == 1.0 and chi2[1] == pytest.approx(1.0)
    assert np.all(np.diff(chi2) < 0.0) and np.all(chi2 > 0.0)
    eta = VERTICAL_DECAY * 100.0 * 4.0 / 25.0
    assert chi2[-1] == pytest.approx(2.0 / eta, rel=2.0 / eta)
    # continuous across the small-eta branch
    e = 1e-2 * 25.0 / (VERTICAL_DECAY * 4.0)
    assert height_admittance(e * (1 - 1e-12), 4.0, 25.0) == pytest.approx(height_admittance(e * (1 + 1e-12), 4.0, 25.0),
                                                                      abs=1e-10)


def test_height_admittance_moves_the_lane_keeping_of_a_tall_vehicle_little():
    # the measurement behind docs/validation.md: a 3.6 m box truck at 80 km/h in a 20 m/s mean (Iu 0.15) on
    # the deck's length scale; the admittance removes variance, so the offset spread falls, by a few %
    kw = dict(n_vehicles=12, road_m=1500.0, seed=3, length_scale_m=deck_length_scale_m())
    points = A.turbulence_lane_keeping("box_truck_empty", 80.0, 20.0, 0.15, **kw)
    height = A.turbulence_lane_keeping("box_truck_empty", 80.0, 20.0, 0.15, body_averaging="points+height", **kw)
    centre = A.turbulence_lane_keeping("box_truck_empty", 80.0, 20.0, 0.15, body_averaging="centre", **kw)
    ratio = height["offset_sd_m"] / points["offset_sd_m"]
    assert 0.9 < ratio < 1.0, (points, height)
    assert 0.9 < centre["offset_sd_m"] / points["offset_sd_m"] < 1.1, (points, centre)
    assert height["max_axle_ltr"] <= points["max_axle_ltr"] + 1e-9


def test_unknown_body_averaging_is_refused():
    with pytest.raises(ConfigError, match="body_averaging"):
        A.turbulence_lane_keeping("compact_car", 80.0, 10.0, 0.1, n_vehicles=1, road_m=300.0, body_averaging="area")
