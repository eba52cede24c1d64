"""A risk study leaves out the runs `crosswind run` would refuse for its operating envelope (the drivers'
stable set), lists them in refused_runs.csv and says so; the plausibility table compares the operators' rules
with the first incident as well as the lane exits."""
from __future__ import annotations

import pandas as pd

from crosswind_traci.studies.practice import first_incident
from crosswind_traci.studies.risk_study import REFUSED_RUNS_FILE, RiskDesign, _without_refused_runs
from crosswind_traci.sweep.run_check import envelope_refusals


def test_open_road_runs_outside_the_envelope_are_left_out_and_listed(tmp_path):
    design = RiskDesign(u10_mps=(10.0, 25.0), directions_deg=(0.0,), limit_policies=("always_80kmh",),
                        limit_u10_mps=(25.0,), replicates=1, end_s=420.0)
    spec = design.spec()
    refused = envelope_refusals(spec.runs, design.scenario)
    params = {r.run_id: r.parameters for r in spec.runs}
    # the default expressway at U10 25 without a limit: the light van at 120 km/h is outside its stable set;
    # U10 10, and U10 25 under an always-on 80 km/h limit, are inside
    assert {(params[i]["policy"], params[i]["wind_speed_mps"]) for i in refused} == {("open", 25.0)}
    assert all("light_van" in text for text in refused.values())
    said = []
    kept = _without_refused_runs(spec, design.scenario, tmp_path, said.append)
    assert len(kept.runs) == len(spec.runs) - len(refused) and not set(refused) & {r.run_id for r in kept.runs}
    table = pd.read_csv(tmp_path / REFUSED_RUNS_FILE)
    assert set(table["run_id"]) == set(refused) and table["reason"].str.contains("stable").all()
    assert said and "open U10 25 m/s from 0 deg" in said[0]


def test_first_incident_is_the_earliest_of_the_incident_types():
    nan = float("nan")
    worst = pd.DataFrame(
        [("van", "lift_off", "not_reached", nan, "not reached"), ("van", "sideslip", "bracketed", 19.0, "19 m/s"),
         ("van", "road_departure", "bracketed", 21.0, "21 m/s"),
         ("van", "protrusion", "not_bracketed", nan, "below 5")],
        columns=["vehicle_class", "event_type", "status_central", "reading_central_mps", "answer"])
    assert first_incident(worst, "van")["event_type"] == "sideslip"
    assert first_incident(worst, "car") is None
