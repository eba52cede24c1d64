"""The risk model between and beyond its bins, by direction, and with draws: synthetic tables only."""
import math

import numpy as np
import pandas as pd
import pytest

from crosswind_traci.studies import climate as cl
from crosswind_traci.studies.evaluate import Traffic, UnitCosts, evaluate_climate, evaluate_records
from crosswind_traci.coupling.policy_library import POLICIES
from crosswind_traci.coupling.rules import Closure, Policy
from crosswind_traci.studies.risk_model import RiskModel, interpolation_weights, nearest_direction

TRAFFIC = Traffic(flow_vph={"car": 1000.0, "lorry": 100.0}, exposed_length_km=2.0,
                  free_speed_kmh={"car": 100.0, "lorry": 80.0}, class_heights_m={"car": 1.45, "lorry": 3.6})
COSTS = UnitCosts(per_event={"conflict_contact": 50_000.0, "lift_off": 500_000.0})
TYPES = ("conflict_contact", "lift_off")


def _curve(cls, event, bins, direction=None, limit=float("nan"), vehicle_km=1e5):
    rows = []
    for lo, hi, rate in bins:
        row = {"vehicle_class": cls, "event_type": event, "reading_lo_mps": lo, "reading_hi_mps": hi,
               "rate_per_vkm": rate, "speed_limit_kmh": limit, "count": round(rate * vehicle_km),
               "vehicle_km": vehicle_km}
        if direction is not None:
            row["direction_deg"] = direction
        rows.append(row)
    return rows


def test_gaps_are_interpolated_and_a_saturated_lowest_bin_is_held_below():
    w = interpolation_weights([4.0, 10.0], [6.0, 12.0], [2.0, 5.0, 7.5, 11.0, 20.0])
    assert np.allclose(w.sum(axis=1), 1.0)
    assert w[2].tolist() == [0.625, 0.375]  # 7.5 lies 1.5 of the 4 m/s gap from 6 to 10
    risk = RiskModel(pd.DataFrame(_curve("lorry", "lift_off", [(4.0, 6.0, 1e-5), (10.0, 12.0, 5e-5)])
                                  + _curve("car", "lift_off", [(4.0, 6.0, 0.0), (10.0, 12.0, 5e-5)])))
    u = np.array([1.0, 5.0, 8.0, 11.0, 30.0])
    lorry = risk.rate_per_vkm("lorry", "lift_off", u)
    # below the saturated lowest bin: held (never 0); in the gap: linear; above: the top bin held
    assert lorry.tolist() == pytest.approx([1e-5, 1e-5, 3e-5, 5e-5, 5e-5])
    car = risk.rate_per_vkm("car", "lift_off", u)
    assert car.tolist() == pytest.approx([0.0, 0.0, 2.5e-5, 5e-5, 5e-5])  # a zero lowest bin is 0 below it
    assert risk.lowest_mps("lorry", "lift_off") == 4.0


def test_events_from_below_the_simulated_range_are_reported():
    risk = RiskModel(pd.DataFrame(_curve("lorry", "lift_off", [(10.0, 60.0, 1e-5)])))
    climate = cl.DirectionalWeibull("one", (cl.WeibullSector(0.0, 1.0, 2.0, 10.0),))
    r = evaluate_climate([POLICIES["open"]], climate, risk, TRAFFIC, COSTS, event_types=TYPES).iloc[0]
    # the rate is held down to 0 m/s: every hour of the year counts, those below 10 m/s reported apart
    assert r["lift_off_per_year"] == pytest.approx(8766.0 * 200 * 1e-5, rel=1e-9)
    below = 8766.0 * (1 - math.exp(-1.0)) * 200 * 1e-5
    assert r["below_range_events_per_year"] == pytest.approx(below, rel=1e-3)


def test_nearest_direction_wraps_around_north():
    assert nearest_direction([350.0, 40.0, 50.0, 200.0], (0.0, 90.0, 180.0, 270.0)).tolist() == [0, 0, 90, 180]


def _two_direction_table():
    return pd.DataFrame(
        _curve("car", "conflict_contact", [(0.0, 15.0, 0.0), (15.0, 60.0, 2e-5)], direction=0.0)
        + _curve("lorry", "lift_off", [(0.0, 15.0, 0.0), (15.0, 60.0, 1e-4)], direction=0.0)
        + _curve("car", "conflict_contact", [(0.0, 15.0, 0.0), (15.0, 60.0, 1e-6)], direction=90.0)
        + _curve("lorry", "lift_off", [(0.0, 15.0, 0.0), (15.0, 60.0, 2e-6)], direction=90.0))


def test_a_climate_of_one_sector_reproduces_the_single_direction_result():
    table = _two_direction_table()
    policies = [POLICIES["open"], Policy("close20", "", closure=Closure(20.0, 17.0))]
    directional = RiskModel(table)
    one_sector = cl.DirectionalWeibull("north", (cl.WeibullSector(20.0, 1.0, 2.0, 9.0),))  # nearest: 0 deg
    got = evaluate_climate(policies, one_sector, directional, TRAFFIC, COSTS, event_types=TYPES)
    alone = RiskModel(table[table["direction_deg"] == 0.0].drop(columns="direction_deg"))
    want = evaluate_climate(policies, one_sector, alone, TRAFFIC, COSTS, event_types=TYPES)
    cols = [c for c in want.columns if c.endswith("_per_year") or c.endswith("_hours")]
    pd.testing.assert_frame_equal(got[cols], want[cols])
    # two sectors of the same Weibull: the frequency-weighted sum of the two single-direction results
    two = cl.DirectionalWeibull("two", (cl.WeibullSector(0.0, 0.3, 2.0, 9.0), cl.WeibullSector(90.0, 0.7, 2.0, 9.0)))
    both = evaluate_climate(policies, two, directional, TRAFFIC, COSTS, event_types=TYPES).set_index("policy")
    east = RiskModel(table[table["direction_deg"] == 90.0].drop(columns="direction_deg"))
    w0 = evaluate_climate(policies, one_sector, alone, TRAFFIC, COSTS, event_types=TYPES).set_index("policy")
    w90 = evaluate_climate(policies, one_sector, east, TRAFFIC, COSTS, event_types=TYPES).set_index("policy")
    for col in ("conflict_contact_per_year", "lift_off_per_year", "closure_hours_per_year"):
        assert both[col].to_numpy() == pytest.approx((0.3 * w0[col] + 0.7 * w90[col]).to_numpy(), rel=1e-9)


def test_records_use_the_curves_of_their_direction():
    times = pd.date_range("2025-01-01", periods=4, freq="10min")
    rec = pd.DataFrame({"time": times, "mean_mps": 20.0, "gust_mps": 28.0, "direction_deg": [10.0, 10.0, 80.0, 100.0]})
    out = evaluate_records([POLICIES["open"]], rec, RiskModel(_two_direction_table()), TRAFFIC, COSTS,
                           event_types=TYPES, per_year=False).iloc[0]
    h = 1 / 6
    assert out["conflict_contact_per_year"] == pytest.approx(2 * h * 2000 * 2e-5 + 2 * h * 2000 * 1e-6)


def test_draws_give_intervals_that_hold_the_central_value_and_widen_with_dispersion():
    table = pd.DataFrame(_curve("lorry", "lift_off", [(0.0, 60.0, 1e-4)], vehicle_km=1e5)
                         + _curve("car", "conflict_contact", [(0.0, 15.0, 0.0), (15.0, 60.0, 0.0)], vehicle_km=1e4))
    climate = cl.DirectionalWeibull("one", (cl.WeibullSector(0.0, 1.0, 2.0, 9.0),))

    def run(**kw):
        return evaluate_climate([POLICIES["open"]], climate, RiskModel(table, draws=2000, seed=3, **kw), TRAFFIC,
                                COSTS, event_types=TYPES).iloc[0]

    r = run()
    assert r["lift_off_per_year_lo"] < r["lift_off_per_year"] < r["lift_off_per_year_hi"]
    # 10 events: the interval is about Garwood's for 10 (4.8-18.4), scaled to the year
    k_lo, k_hi = r["lift_off_per_year_lo"] / r["lift_off_per_year"] * 10, r["lift_off_per_year_hi"] / r["lift_off_per_year"] * 10
    assert 4.3 < k_lo < 6.0 and 16.0 < k_hi < 19.5
    # no contact seen in 1e4 vehicle-km: 0 expected with no sampling spread, but what the exposure cannot rule
    # out (the Garwood upper bound 3.69 / 1e4 per vkm over the simulated readings) is reported apart
    assert r["conflict_contact_per_year"] == 0.0 and r["conflict_contact_per_year_hi"] == 0.0
    assert r["conflict_contact_per_year_unresolved"] == pytest.approx(8766.0 * 2000 * 3.6889 / 1e4, rel=1e-3)
    assert r["incidents_lorry_per_year"] == r["lift_off_per_year"]
    assert r["cost_per_year_lo"] <= r["cost_per_year"] <= r["cost_per_year_hi"]
    wide = run(dispersion=4.0)
    assert wide["lift_off_per_year_hi"] - wide["lift_off_per_year_lo"] > 1.5 * (r["lift_off_per_year_hi"]
                                                                                 - r["lift_off_per_year_lo"])
    none = evaluate_climate([POLICIES["open"]], climate, RiskModel(table), TRAFFIC, COSTS, event_types=TYPES).iloc[0]
    assert math.isnan(none["lift_off_per_year_lo"])


def test_a_directional_model_asks_for_the_direction():
    with pytest.raises(ValueError, match="direction_deg"):
        RiskModel(_two_direction_table()).rate_per_vkm("car", "conflict_contact", 20.0)


def _replicates(counts_by_cell):
    events, exposure, runs = [], [], []
    for cell, counts in counts_by_cell.items():
        for r, k in enumerate(counts):
            rid = f"{cell}-{r}"
            runs.append({"run_id": rid, "param_wind_speed_mps": cell})
            exposure.append({"run_id": rid, "vehicle_class": "van", "vehicle_km": 100.0})
            events += [{"run_id": rid, "vehicle_class": "van", "event_type": "protrusion"}] * int(k)
    return pd.DataFrame(events), pd.DataFrame(exposure), pd.DataFrame(runs)


def test_replicates_measure_the_spread_beyond_poisson():
    from crosswind_traci.studies.uncertainty import dispersion_map, replicate_dispersion

    rng = np.random.default_rng(1)
    poisson = {u: rng.poisson(20.0, size=6) for u in (10.0, 20.0, 30.0)}
    clustered = {u: 5 * rng.poisson(4.0, size=6) for u in (10.0, 20.0, 30.0)}  # events in clusters of 5
    p = replicate_dispersion(*_replicates(poisson), event_types=("protrusion",)).iloc[0]
    c = replicate_dispersion(*_replicates(clustered), event_types=("protrusion",)).iloc[0]
    assert p["dof"] == 15 and 0.4 < p["dispersion_measured"] < 2.0
    assert c["dispersion_measured"] > 2.5 and c["dispersion"] == c["dispersion_measured"]
    single = replicate_dispersion(*_replicates({10.0: [7]}), event_types=("protrusion",)).iloc[0]
    assert single["dof"] == 0 and single["dispersion"] == 1.0  # one replicate: nothing measured, Poisson assumed
    table = replicate_dispersion(*_replicates(clustered), event_types=("protrusion", "conflict"))
    assert dispersion_map(table)[("van", "conflict_contact")] == 1.0


def test_below_a_limit_curve_the_open_roads_curve_applies():
    from crosswind_traci.coupling.rules import SpeedLimit

    table = pd.DataFrame(_curve("car", "conflict_contact", [(0.0, 20.0, 0.0), (20.0, 60.0, 1e-5)])
                         + _curve("car", "conflict_contact", [(20.0, 60.0, 5e-6)], limit=80.0))
    risk = RiskModel(table)
    u = np.array([12.0, 30.0])
    # a limit measured only from 20 m/s says nothing about 12 m/s: the open road's 0 there, not its 5e-6 held
    assert risk.rate_per_vkm("car", "conflict_contact", u, 80.0).tolist() == pytest.approx([0.0, 5e-6])
    climate = cl.DirectionalWeibull("one", (cl.WeibullSector(0.0, 1.0, 2.0, 10.0),))
    limit = Policy("limit10", "", speed_limits=(SpeedLimit(10.0, 9.0, speed_kmh=80.0),))
    traffic = Traffic({"car": 1000.0}, 2.0, {"car": 100.0}, {"car": 1.45})
    r = evaluate_climate([limit], climate, risk, traffic, COSTS, event_types=("conflict_contact",)).iloc[0]
    assert r["conflict_contact_per_year"] == pytest.approx(8766.0 * math.exp(-4.0) * 2000 * 5e-6, rel=1e-9)
    assert r["below_range_events_per_year"] == 0.0
