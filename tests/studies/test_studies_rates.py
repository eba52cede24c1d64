"""Poisson intervals, rates and threshold crossings: hand-computable values."""
import math

import numpy as np
import pandas as pd
import pytest

from crosswind_traci.studies.rates import bracketed_crossing, crossing_reading, poisson_interval, rate_with_interval
from crosswind_traci.studies.risk import interval_text, risk_curves, tolerable_readings


def test_garwood_interval_has_closed_forms_at_zero_and_one():
    lo, hi = poisson_interval([0, 1], 0.95)
    # k = 0: upper = chi2(0.975; 2)/2 = -ln(0.025); k = 1: lower = chi2(0.025; 2)/2 = -ln(0.975)
    assert lo[0] == 0.0 and hi[0] == pytest.approx(-math.log(0.025), rel=1e-12)
    assert lo[1] == pytest.approx(-math.log(0.975), rel=1e-12)
    # k = 1 upper: P(N <= 1 | mu) = 0.025 solved for mu (Garwood's definition)
    mu = hi[1]
    assert math.exp(-mu) * (1 + mu) == pytest.approx(0.025, rel=1e-9)


def test_garwood_interval_covers_the_mean_as_claimed():
    rng = np.random.default_rng(1)
    mu = 2.5
    k = rng.poisson(mu, 20000)
    lo, hi = poisson_interval(k, 0.9)
    coverage = np.mean((lo <= mu) & (mu <= hi))
    assert coverage >= 0.9  # exact intervals are conservative


def test_rates_scale_counts_and_intervals_and_refuse_zero_exposure():
    r, lo, hi = rate_with_interval([2, 0, 3], [4e5, 1e6, 0.0], scale=1e6)
    assert r[0] == pytest.approx(5.0) and r[1] == 0.0 and math.isnan(r[2])
    assert hi[1] == pytest.approx(-math.log(0.025))  # per million vehicle-km with 1 million vehicle-km
    with pytest.raises(ValueError):
        poisson_interval([-1])


def test_crossing_reading_interpolates_and_says_when_not_reached():
    u = [10.0, 15.0, 20.0, 25.0]
    # log-linear between the bracketing readings: 0.5 at 20 and 2.0 at 25 reach 1.0 half-way (in log)
    assert crossing_reading(u, [0.0, 0.1, 0.5, 2.0], 1.0) == pytest.approx(22.5)
    assert crossing_reading(u, [0.0, 0.1, 1.0, 2.0], 0.2) == pytest.approx(15.0 + 5.0 * math.log(2) / math.log(10))
    # at or above the level already at the lowest reading: not bracketed, never a threshold
    assert math.isnan(crossing_reading(u, [0.0, 0.1, 0.5, 2.0], 0.0))
    assert math.isnan(crossing_reading(u, [0.0, 0.1, 0.5, 0.9], 1.0))


def test_a_saturated_lowest_reading_is_not_bracketed_and_says_below():
    u = [5.0, 10.0, 15.0]
    c = bracketed_crossing(u, [20.0, 40.0, 80.0], 10.0)
    assert c.status == "not_bracketed" and not c.bracketed and math.isnan(c.reading_mps)
    assert c.text() == "not bracketed: below 5 m/s"
    ok = bracketed_crossing(u, [1.0, 100.0, 800.0], 10.0)
    assert ok.bracketed and ok.resolved and ok.reading_mps == pytest.approx(7.5) and ok.text() == "7.5 m/s"
    # no event below the crossing: it lies somewhere between the two readings, and says so
    gap = bracketed_crossing(u, [0.0, 40.0, 80.0], 10.0)
    assert gap.bracketed and not gap.resolved and gap.reading_mps == 5.0 and gap.text() == "between 5 and 10 m/s"
    high = bracketed_crossing(u, [0.0, 1.0, 2.0], 10.0)
    assert high.status == "not_reached" and high.text() == "not reached up to 15 m/s"
    assert bracketed_crossing(u, [np.nan] * 3, 1.0).status == "no_data"


def test_tolerable_readings_flag_a_saturated_lowest_bin_per_direction():
    # direction 0: 50 events in 1e5 vehicle-km already in the lowest bin (500 per million): not bracketed;
    # direction 90: none in the lowest bin, 50 in the next: bracketed, with an interval around it
    rows = []
    for d, counts in ((0.0, (50, 80)), (90.0, (0, 50))):
        for (lo, hi), k in zip(((4.0, 6.0), (10.0, 12.0)), counts):
            rows.append({"vehicle_class": "van", "event_type": "protrusion", "wind_direction_deg": d,
                         "reading_lo_mps": lo, "reading_hi_mps": hi, "reading_mps": (lo + hi) / 2, "count": k,
                         "vehicle_km": 1e5})
    curves = pd.DataFrame(rows)
    tol = tolerable_readings(curves, 10.0, by=("wind_direction_deg",)).set_index("wind_direction_deg")
    assert tol.loc[0.0, "status_central"] == "not_bracketed" and math.isnan(tol.loc[0.0, "reading_central_mps"])
    assert tol.loc[0.0, "answer"] == "not bracketed: below 5 m/s"
    assert tol.loc[90.0, "status_central"] == "bracketed" and not tol.loc[90.0, "resolved"]
    assert tol.loc[90.0, "answer"] == "between 5 and 11 m/s"
    # the zero count's upper bound (3.69 per 1e5 vkm = 36.9 per million) is above 10: the interval's lower end
    # is not bracketed either, and says so
    assert tol.loc[90.0, "status_cautious"] == "not_bracketed"
    assert interval_text(tol.loc[90.0]).startswith("below 5 to ")


def test_risk_curves_keep_zero_counts_and_form_rates_per_mvkm_and_passage():
    events = pd.DataFrame({"vehicle_class": ["car", "car", "lorry", "car"],
                           "event_type": ["protrusion", "protrusion", "protrusion", "conflict"],
                           "conflict_kind": ["", "", "", "near_miss"],
                           "anemometer_mean_mps": [21.0, 22.0, 23.0, 24.0]})
    exposure = pd.DataFrame({"vehicle_class": ["car", "car", "lorry", "lorry"],
                             "anemometer_mean_mps": [17.0, 22.0, 17.0, 22.0],
                             "vehicle_km": [1e5, 2e5, 1e4, 5e4], "passages": [2e4, 4e4, 2e3, 1e4]})
    curves = risk_curves(events, exposure, [15.0, 20.0, 25.0])
    row = curves.query("vehicle_class == 'car' and event_type == 'protrusion' and reading_mps == 22.5").iloc[0]
    assert row["count"] == 2 and row["rate_per_mvkm"] == pytest.approx(10.0)
    assert row["rate_per_passage"] == pytest.approx(2 / 4e4)
    zero = curves.query("vehicle_class == 'lorry' and event_type == 'lift_off' and reading_mps == 17.5").iloc[0]
    assert zero["count"] == 0 and zero["rate_per_mvkm"] == 0.0
    assert zero["rate_per_mvkm_hi"] == pytest.approx(-math.log(0.025) / 1e4 * 1e6)
    nm = curves.query("vehicle_class == 'car' and event_type == 'conflict_near_miss' and reading_mps == 22.5")
    assert nm["count"].item() == 1
    # 2 classes x 2 bins x (the coupling's event types + contact + near miss)
    from crosswind_traci.studies.risk import EVENT_TYPES
    assert len(EVENT_TYPES) == 8 and len(curves) == 2 * 2 * (len(EVENT_TYPES) + 2)
    tol = tolerable_readings(curves, 5.0)
    car = tol.set_index("vehicle_class").loc["car"]
    # car protrusion: 0 at 17.5, 10 at 22.5 per mvkm -> reaches 5 between the two
    assert car["answer"] == "between 17.5 and 22.5 m/s" and car["reading_central_mps"] == 17.5
    # the zero count's upper bound at 17.5 (36.9 per million) is above 5: the cautious end is not bracketed
    assert car["status_cautious"] == "not_bracketed" and math.isnan(car["reading_cautious_mps"])
