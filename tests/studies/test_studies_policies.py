"""Closure-policy evaluation on a small synthetic risk curve and climate: hand-computable numbers."""
import math

import pandas as pd
import pytest

from crosswind_traci.studies import climate as cl
from crosswind_traci.studies.evaluate import (RiskModel, Traffic, UnitCosts, evaluate_climate, evaluate_records,
                                              pareto_front)
from crosswind_traci.coupling.policy_library import POLICIES, resolve_classes, scenario_table
from crosswind_traci.coupling.rules import Ban, Closure, Policy, Rule, SpeedLimit, rule_active

K, C = 2.0, 10.0
CLIMATE = cl.DirectionalWeibull("one", (cl.WeibullSector(0.0, 1.0, K, C),), gust_factor=1.5)


def H(u):  # hours per year above u for the one-sector climate
    return 8766.0 * math.exp(-(u / C) ** K)


def _rows(cls, event, rate, limit=float("nan")):
    # a curve that is 0 in its lowest bin [0, 20) (bracketed) and `rate` from 20 m/s
    return [{"vehicle_class": cls, "event_type": event, "reading_lo_mps": lo, "reading_hi_mps": hi,
             "rate_per_vkm": r, "speed_limit_kmh": limit} for lo, hi, r in ((0.0, 20.0, 0.0), (20.0, 60.0, rate))]


# car: contacts at 1e-5 per vkm from 20 m/s (5e-6 under an 80 km/h limit); lorry: lift-offs 1e-4 from 20
RISK = RiskModel(pd.DataFrame(_rows("car", "conflict_contact", 1e-5) + _rows("car", "conflict_contact", 5e-6, 80.0)
                              + _rows("lorry", "lift_off", 1e-4)))
TRAFFIC = Traffic(flow_vph={"car": 1000.0, "lorry": 100.0}, exposed_length_km=2.0,
                  free_speed_kmh={"car": 100.0, "lorry": 80.0}, class_heights_m={"car": 1.45, "lorry": 3.6})
COSTS = UnitCosts(per_event={"conflict_contact": 50_000.0, "lift_off": 500_000.0}, value_of_time_per_vehicle_hour=20.0)
TYPES = ("conflict_contact", "lift_off")


def _eval(*policies):
    return evaluate_climate(policies, CLIMATE, RISK, TRAFFIC, COSTS, event_types=TYPES).set_index("policy")


def test_open_road_expected_events_are_hours_times_vehicle_km_times_rate():
    r = _eval(POLICIES["open"]).loc["open"]
    assert r["conflict_contact_per_year"] == pytest.approx(H(20) * 1000 * 2 * 1e-5, rel=1e-9)
    assert r["lift_off_per_year"] == pytest.approx(H(20) * 100 * 2 * 1e-4, rel=1e-9)
    assert r["closure_hours_per_year"] == 0 and r["delay_vehicle_hours_per_year"] == 0
    assert r["cost_per_year"] == pytest.approx(H(20) * (0.02 * 50_000 + 0.02 * 500_000), rel=1e-9)


def test_closure_at_25_removes_events_above_it_and_costs_detour_time():
    p = Policy("close25", "", closure=Closure(25.0, 22.0, detour_delay_s=900.0))
    r = _eval(p).loc["close25"]
    assert r["closure_hours_per_year"] == pytest.approx(H(25), rel=1e-9)
    assert r["conflict_contact_per_year"] == pytest.approx((H(20) - H(25)) * 0.02, rel=1e-9)
    assert r["delay_detour_vehicle_hours"] == pytest.approx(H(25) * 1100 * 0.25, rel=1e-9)
    expected = (H(20) - H(25)) * (0.02 * 50_000 + 0.02 * 500_000) + H(25) * 1100 * 0.25 * 20.0
    assert r["cost_per_year"] == pytest.approx(expected, rel=1e-9)
    # the same rule on gusts (gust = 1.5 x mean here) acts at the same hours
    g = Policy("gust", "", reading="gust", closure=Closure(25.0 * 1.5, 22.0, detour_delay_s=900.0))
    assert _eval(g).loc["gust", "closure_hours_per_year"] == pytest.approx(H(25), rel=1e-9)


def test_speed_limit_uses_its_own_curve_and_costs_travel_time():
    p = Policy("limit", "", speed_limits=(SpeedLimit(20.0, 18.0, speed_kmh=80.0),))
    out = evaluate_climate([p], CLIMATE, RISK, TRAFFIC, COSTS, event_types=TYPES)
    r = out.iloc[0]
    assert r["conflict_contact_per_year"] == pytest.approx(H(20) * 2000 * 5e-6, rel=1e-9)
    # lorries: free speed 80 = the limit, no delay and (no own curve needed) the same lift-off rate
    assert r["lift_off_per_year"] == pytest.approx(H(20) * 200 * 1e-4, rel=1e-9)
    assert r["delay_speed_limit_vehicle_hours"] == pytest.approx(H(20) * 1000 * 2 * (1 / 80 - 1 / 100), rel=1e-9)
    assert out.attrs["assumed_no_speed_benefit_kmh"] == [80.0]  # the lorry had no 80 km/h curve


def test_ban_of_high_sided_vehicles_removes_their_events_only():
    p = Policy("ban", "", bans=(Ban(20.0, 17.0, classes=("high_sided",)),))
    r = _eval(p).loc["ban"]
    assert r["lift_off_per_year"] == 0.0
    assert r["conflict_contact_per_year"] == pytest.approx(H(20) * 0.02, rel=1e-9)
    assert r["delay_detour_vehicle_hours"] == pytest.approx(H(20) * 100 * 600 / 3600, rel=1e-9)
    assert r["ban_hours_per_year"] == pytest.approx(H(20), rel=1e-9)
    assert resolve_classes(("high_sided", "car"), TRAFFIC.class_heights_m) == ("lorry", "car")


def test_rule_with_lag_hysteresis_and_minimum_duration_on_a_series():
    u = [10, 26, 24, 23, 21, 20, 26, 10]
    rule = Rule(25.0, 22.0, min_duration_s=1200.0)
    assert rule_active(u, 600.0, rule).tolist() == [False, True, True, True, False, False, True, True]
    assert rule_active(u, 600.0, rule, lag_s=600.0).tolist() == [False, False, True, True, True, False, False, True]
    # no hysteresis, no minimum: on exactly where the reading is at or above the threshold
    assert rule_active(u, 600.0, Rule(25.0, None, 0.0)).tolist() == [x >= 25 for x in u]


def test_records_evaluation_counts_events_during_the_lag_and_holding_delay():
    times = pd.date_range("2025-01-01", periods=6, freq="10min")
    rec = pd.DataFrame({"time": times, "mean_mps": [10.0, 26.0, 27.0, 26.0, 10.0, 10.0],
                        "gust_mps": [15.0, 39.0, 40.0, 39.0, 15.0, 15.0], "direction_deg": 270.0})
    traffic = Traffic({"car": 1000.0}, 2.0, {"car": 100.0}, {"car": 1.45})
    hold = Policy("hold", "", lag_s=600.0, closure=Closure(25.0, 22.0, min_duration_s=0.0, hold=True))
    out = evaluate_records([hold, POLICIES["open"]], rec, RISK, traffic, COSTS, event_types=TYPES,
                           per_year=False).set_index("policy")
    # the closure sees the reading 10 min late: on for steps 2-4 (30 min); step 1 (26 m/s) is still open
    r = out.loc["hold"]
    assert r["closure_hours_per_year"] == pytest.approx(0.5)
    assert r["conflict_contact_per_year"] == pytest.approx((1 / 6) * 2000 * 1e-5)
    assert r["delay_holding_vehicle_hours"] == pytest.approx(1000 * 0.5 ** 2 / 2)
    assert r["delay_detour_vehicle_hours"] == 0.0
    assert out.loc["open", "conflict_contact_per_year"] == pytest.approx(0.5 * 2000 * 1e-5)


def test_pareto_front_marks_exactly_the_dominated_policies():
    t = pd.DataFrame({"policy": list("ABCDE"), "accident_cost_per_year": [1, 2, 3, 5, 2],
                      "delay_vehicle_hours_per_year": [5, 2, 3, 1, 2]})
    out = pareto_front(t).set_index("policy")
    assert out["dominated"].to_dict() == {"A": False, "B": False, "C": True, "D": False, "E": False}
    assert set(out.loc["C", "dominated_by"].split(", ")) == {"B", "E"}


def test_every_library_policy_evaluates_and_converts_to_the_coupling_table():
    out = evaluate_climate(list(POLICIES.values()), cl.load_weibull(), RISK, TRAFFIC, COSTS, event_types=TYPES)
    assert len(out) == len(POLICIES) and out["cost_per_year"].notna().all()
    assert (out["conflict_contact_per_year"] <= out.set_index("policy").loc["open", "conflict_contact_per_year"]
            + 1e-12).all()
    table = scenario_table(POLICIES["great_belt"], TRAFFIC.class_heights_m)
    assert table["ban"][0]["classes"] == ["lorry"] and table["closure"]["threshold_mps"] == 25.0
    assert [s["speed_kmh"] for s in table["speed_limit"]] == [80.0, 50.0]
    q = scenario_table(POLICIES["queensferry_gust"])
    assert q["reading"] == "gust" and q["closure"]["threshold_mps"] == pytest.approx(100 * 0.44704)


def test_a_limit_without_its_curve_borrows_the_nearest_higher_limit():
    p = Policy("limit60", "", speed_limits=(SpeedLimit(20.0, 18.0, speed_kmh=60.0),))
    risk = RiskModel(RISK.table)
    out = evaluate_climate([p], CLIMATE, risk, TRAFFIC, COSTS, event_types=TYPES).iloc[0]
    assert out["conflict_contact_per_year"] == pytest.approx(H(20) * 2000 * 5e-6, rel=1e-9)  # the 80 km/h curve
    assert risk.substituted_limits == {60.0: 80.0}
