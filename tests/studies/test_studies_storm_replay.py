"""Storm replay: the timeline alignment of events and rule actions on small hand tables, compression of the
storm and the rule, and the study file's validation."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.studies import storm_replay as S
from crosswind_traci.studies import storm_report as R
from crosswind_traci.studies import storm_study as F
from crosswind_traci.studies import storm_timeline as T

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def actions():
    # speed limit at 100 s, closure at 200 s, reopening at 400 s, limit lifted at 500 s
    return pd.DataFrame({"time_s": [100.0, 200.0, 400.0, 500.0],
                         "rule": ["speed_limit[0]", "closure", "closure", "speed_limit[0]"],
                         "on": [True, True, False, False], "reading_mps": [20.5, 25.2, 21.9, 16.8]})


def test_rule_intervals_from_the_policy_log(actions):
    iv = T.rule_intervals(actions, end_s=700.0).set_index("rule")
    assert iv.loc["speed_limit[0]", "start_s"] == 100.0 and iv.loc["speed_limit[0]", "end_s"] == 500.0
    assert iv.loc["closure", "start_s"] == 200.0 and iv.loc["closure", "end_s"] == 400.0
    assert iv["reopened"].all()
    still = T.rule_intervals(actions.iloc[:2], end_s=700.0).set_index("rule")
    assert still.loc["closure", "end_s"] == 700.0 and not still.loc["closure", "reopened"]


def test_events_are_placed_in_the_rule_state_in_force(actions):
    events = pd.DataFrame({"start_time_s": [50.0, 150.0, 250.0, 450.0, 600.0],
                           "event_type": ["protrusion", "protrusion", "conflict", "protrusion", "protrusion"]})
    out = T.align_events(events, actions, end_s=700.0)
    assert list(out["regime"]) == ["open", "speed_limit[0]", "closure+speed_limit[0]", "speed_limit[0]", "reopened"]
    assert list(out["last_action"]) == ["none", "speed_limit[0] on", "closure on", "closure off", "speed_limit[0] off"]
    assert math.isnan(out["since_action_s"].iloc[0])
    assert list(out["since_action_s"].iloc[1:]) == [50.0, 50.0, 50.0, 100.0]
    # an event exactly at an action's time is already under it (the rule acts before the step's events)
    at = T.align_events(pd.DataFrame({"start_time_s": [200.0], "event_type": ["protrusion"]}), actions, 700.0)
    assert at["regime"].iloc[0] == "closure+speed_limit[0]"


def test_regime_summary_durations_counts_and_rates(actions):
    events = pd.DataFrame({"start_time_s": [50.0, 60.0, 150.0, 250.0, 450.0, 600.0],
                           "event_type": ["protrusion", "protrusion", "protrusion", "conflict", "protrusion", "protrusion"]})
    aligned = T.align_events(events, actions, 700.0)
    summ = T.regime_summary(aligned, actions, start_s=0.0, end_s=700.0).set_index("regime")
    # open [0,100), limit [100,200) + [400,500), closed (with the limit) [200,400), reopened [500,700)
    assert summ.loc["open", "duration_h"] == pytest.approx(100 / 3600)
    assert summ.loc["speed_limit[0]", "duration_h"] == pytest.approx(200 / 3600)
    assert summ.loc["closure+speed_limit[0]", "duration_h"] == pytest.approx(200 / 3600)
    assert summ.loc["reopened", "duration_h"] == pytest.approx(200 / 3600)
    assert summ["duration_h"].sum() == pytest.approx(700 / 3600)
    assert summ.loc["open", "protrusion_count"] == 2 and summ.loc["open", "protrusion_per_h"] == pytest.approx(72.0)
    assert summ.loc["closure+speed_limit[0]", "conflict_count"] == 1
    assert summ.loc["closure+speed_limit[0]", "protrusion_count"] == 0
    assert summ.loc["closure+speed_limit[0]", "protrusion_per_h_hi"] > 0  # zero counts keep an upper bound


def test_no_actions_means_every_event_is_open():
    events = pd.DataFrame({"start_time_s": [10.0, 20.0], "event_type": ["protrusion", "conflict"]})
    empty = pd.DataFrame(columns=["time_s", "rule", "on", "reading_mps"])
    out = T.align_events(events, empty, 100.0)
    assert list(out["regime"]) == ["open", "open"] and list(out["last_action"]) == ["none", "none"]


def test_compression_divides_every_time_scale_of_storm_and_rule():
    policy = {"averaging_s": 600.0, "lag_s": 60.0, "speed_limit": [{"threshold_mps": 20.0, "speed_kmh": 80.0,
                                                                    "min_duration_s": 1800.0}],
              "closure": {"threshold_mps": 25.0, "min_duration_s": 1200.0}}
    c = F.compress_policy(policy, 10.0)
    assert c["averaging_s"] == 60.0 and c["lag_s"] == 6.0
    assert c["speed_limit"][0]["min_duration_s"] == 180.0 and c["closure"]["min_duration_s"] == 120.0
    assert c["closure"]["threshold_mps"] == 25.0 and policy["lag_s"] == 60.0  # thresholds kept, input untouched
    storm = F.storm_series({"kind": "series", "u10_mps": [10.0, 20.0, 30.0]})
    assert storm.time_s == (300.0, 900.0, 1500.0)
    comp = F.compressed_storm(storm, 10.0, start_s=300.0)
    assert comp.time_s == (330.0, 390.0, 450.0) and comp.u10_mps == storm.u10_mps


def test_shipped_storm_file_and_its_validation(tmp_path):
    study = F.load_study(ROOT / "analysis" / "sweeps" / "storm.toml")
    assert study.compression >= 1 and max(study.storm.u10_mps) > 25.0  # strong enough for the closure
    data, start, end = S.scenario_dict(study, True)
    assert end - start == pytest.approx(study.duration_s / study.compression)
    assert data["policy"]["lag_s"] == pytest.approx(study.policy["lag_s"] / study.compression)
    assert S.scenario_dict(study, False)[0]["policy"] == {}
    bad = tmp_path / "bad.toml"
    bad.write_text('[storm]\nkind = "series"\nu10_mps = [10.0, -5.0]\n[policy]\nlag_s = 60.0\n')
    with pytest.raises(ConfigError) as err:
        F.load_study(bad)
    assert "bad.toml" in str(err.value) and "storm.u10_mps" in str(err.value)
    bad.write_text('[run]\ncompression = 0.5\n[policy]\nlag_s = 60.0\n')
    with pytest.raises(ConfigError, match="run.compression"):
        F.load_study(bad)
    bad.write_text('[run]\npolicy = "no_such_rule"\n')
    with pytest.raises(ConfigError, match="run.policy"):
        F.load_study(bad)


def test_storm_zone_wind_uses_the_storms_peak():
    """The zones of a storm run are built from its peak gust, not the (calm) start."""
    from crosswind_traci.network import load_network_site
    from crosswind_traci.wind.field import WindField

    site = load_network_site("expressway")
    storm = F.compressed_storm(F.storm_series({"kind": "series", "u10_mps": [2.0, 30.0, 2.0]}), 10.0, 300.0)
    field = WindField(site, storm=storm, seed=1, duration_s=600.0, turbulence=False)
    wind = S.storm_wind(field, site)
    x = np.array([5400.0])
    peak = wind.zone_gust_mps(np.array([0]), x, np.array([1.0]))
    at_start = wind.local_gust_mps(np.array([0]), x, np.array([1.0]), 0.0)
    assert peak[0] > 10 * at_start[0] > 0


@pytest.mark.sumo
def test_compressed_shipped_storm_runs_and_its_timeline_lines_up(tmp_path):
    """The shipped storm compressed x60 (100 s of SUMO): the rule acts in storm order through the coupling's
    policy controller, and every simulated second and every event falls in exactly one rule state."""
    import dataclasses

    study = dataclasses.replace(F.load_study(ROOT / "analysis" / "sweeps" / "storm.toml"), compression=60.0,
                                compare_without_policy=False)
    out = S.replay_run(study, tmp_path / "with_policy", True)
    assert out["complete"]
    info, events, actions = R.read_run(tmp_path / "with_policy")
    order = [(a["rule"], bool(a["on"])) for _, a in actions.iterrows()]
    assert order[:2] == [("speed_limit[0]", True), ("closure", True)]  # the limit comes first on the way up
    assert ("closure", False) in order  # and the road reopens as the storm passes
    scenario, start, end = S.scenario_dict(study, True)
    # the rules' levels as the run got them (the study's [policy], compressed: the levels are unchanged),
    # under PolicyController's rule names
    pol = scenario["policy"]
    rules = {f"speed_limit[{i}]": r for i, r in enumerate(pol.get("speed_limit", []))}
    rules.update({f"ban[{i}]": r for i, r in enumerate(pol.get("ban", []))})
    if "closure" in pol:
        rules["closure"] = pol["closure"]
    assert {"speed_limit[0]", "closure"} <= set(rules)
    assert pol["closure"]["threshold_mps"] == study.policy["closure"]["threshold_mps"]
    switched = actions["on"].astype(bool)
    # each switch acts on the reading: on at or above its threshold, off below its release level
    assert all(r["reading_mps"] >= rules[r["rule"]]["threshold_mps"] for _, r in actions[switched].iterrows())
    assert all(r["reading_mps"] < rules[r["rule"]]["release_mps"] for _, r in actions[~switched].iterrows())
    aligned = T.align_events(events, actions, end)
    summ = T.regime_summary(aligned, actions, start, end)
    assert summ["duration_h"].sum() == pytest.approx((end - start) / 3600.0)
    assert summ[[c for c in summ.columns if c.endswith("_count")]].to_numpy().sum() == \
        int(events["event_type"].isin(["protrusion", "conflict", "lift_off", "sideslip"]).sum())
    assert (aligned["regime"] == "open").any()  # events before the first action


def test_recorded_storm_is_cut_and_turned_into_u10_by_the_masts_profile():
    from crosswind_traci.studies.climate import climate_dir
    from crosswind_traci.wind.profile import roughness_factor
    from crosswind_traci.wind.storm import read_anemometer_csv

    study = F.parse_study({"storm": {"kind": "anemometer_csv", "anemometer": "bridge_midspan", "start_h": 17.0,
                                     "hours": 2.0}, "policy": {"lag_s": 60.0}}, file="csv.toml")
    rec = read_anemometer_csv(climate_dir() / "storm.csv")
    assert len(study.storm.time_s) == 12 and study.storm.time_s[0] == pytest.approx(300.0)
    assert study.duration_s == pytest.approx(2 * 3600.0)
    # the record's window ending at 17:10 is the first kept one; U10 = mean / c_r(10 m above the 50 m deck)
    i = int(np.argmin(np.abs(np.asarray(rec.time_s) - (17 * 3600 + 600))))
    assert study.storm.u10_mps[0] == pytest.approx(rec.mean_mps[i] / float(roughness_factor(60.0, 0.3)), rel=1e-9)
    with pytest.raises(ConfigError, match="storm.anemometer"):
        F.parse_study({"storm": {"kind": "anemometer_csv", "anemometer": "nope"}, "policy": {"lag_s": 1.0}})
