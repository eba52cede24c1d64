"""The operating envelope checked before SUMO starts (issue 9, item 2; crosswind_traci.coupling.envelope): a
class that would meet a speed and a local mean wind outside its drivers' stable set is refused with a message
naming the class, the speed, the wind and the margins, nothing written; a posted speed limit that keeps the
class inside its stable set lets the run go ahead."""
from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from crosswind_traci.coupling import run as R
from crosswind_traci.coupling.envelope import mean_wind, run_envelope, speed_factor_upper_bound
from crosswind_traci.coupling.run_inputs import check_run_inputs
from crosswind_traci.errors import ConfigError

EXPRESSWAY = Path(__file__).resolve().parents[2] / "sumo_nets" / "expressway"


def _raw(u10: float, **policy) -> dict:
    raw = tomllib.loads((EXPRESSWAY / "scenario.toml").read_text())
    raw["network"] = {k: str(EXPRESSWAY / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(EXPRESSWAY / f) for f in raw["demand"]["route_files"]]
    raw["wind"]["speed_mps"] = u10
    if policy:
        raw["policy"] = policy
    return raw


def test_speed_factor_upper_bound_reads_sumo_distributions():
    assert speed_factor_upper_bound("normc(1,0.1,0.2,1.2)", None) == 1.2
    assert speed_factor_upper_bound("normc(1.1,0)", None) == 1.1
    assert speed_factor_upper_bound("1.05", "0") == 1.05
    # no cut of its own: mean + 4 deviations (SUMO's cut at 2 is a numerical bound), the vClass's deviation
    assert speed_factor_upper_bound("1.05", None) == pytest.approx(1.45)      # passenger: dev 0.1
    assert speed_factor_upper_bound(None, None, "truck") == pytest.approx(1.2)  # truck: dev 0.05
    assert speed_factor_upper_bound("normc(1,0.4)", None) == 2.0               # at most SUMO's cut
    assert speed_factor_upper_bound(None, "0") == 1.0


def test_run_outside_the_stable_set_refused_before_sumo_with_class_speed_wind_and_margins(tmp_path, monkeypatch):
    started = []
    monkeypatch.setattr(R, "resolve_warm_state", lambda *a, **k: started.append(1))
    out = tmp_path / "out"
    # the default expressway at U10 30: deck local means ~37 m/s; the light van's drivers at 120 km/h (the
    # 100 km/h limit x its speedFactor bound 1.2) are unstable from a ~25-30 m/s local mean (docs/validation.md)
    with pytest.raises(ConfigError) as info:
        R.run_scenario(_raw(30.0), out, end_s=360.0)
    err = info.value
    assert err.field == "operating envelope"
    assert err.value["vehicle_class"] == "light_van" and err.value["speed_kmh"] == 120.0
    text = str(err)
    assert "light_van" in text and "km/h" in text and "local mean" in text and "m/s" in text
    assert "gain margins lower" in text and "upper" in text and "U10 30" in text
    assert "speed limit of at most" in text               # what to change
    assert not out.exists() and not started               # nothing written, no warm state, no SUMO


def test_within_the_stable_set_passes_and_a_speed_limit_brings_a_storm_inside_it():
    scenario, site = check_run_inputs(_raw(20.0))
    wind = mean_wind(scenario, site)
    env = run_envelope(scenario, site, wind, R.build_zones(scenario, site, wind))
    assert set(env) == {"compact_car", "light_van", "box_truck_empty", "box_truck_laden", "coach"}
    assert env["light_van"].max_speed_kmh == pytest.approx(120.0, abs=0.1)
    assert 20.0 < env["light_van"].max_local_mean_mps < 30.0   # the deck's mean at U10 20 (~24.5 m/s)
    # U10 25 without a rule: refused (the van at 120 km/h in a ~30.6 m/s local mean)
    scenario, site = check_run_inputs(_raw(25.0))
    wind = mean_wind(scenario, site)
    with pytest.raises(ConfigError, match="light_van"):
        run_envelope(scenario, site, wind, R.build_zones(scenario, site, wind))
    # with a posted 80 km/h for every class once the bridge's 10-minute mean reaches 10 m/s: checked in
    # pieces (full speed below the threshold, 80 x speedFactor bound above), and inside the stable set
    limited = _raw(25.0, anemometer="bridge_midspan", speed_limit=[
        {"threshold_mps": 10.0, "release_mps": 9.0, "speed_kmh": 80.0, "min_duration_s": 600.0}])
    scenario, site = check_run_inputs(limited)
    wind = mean_wind(scenario, site)
    env = run_envelope(scenario, site, wind, R.build_zones(scenario, site, wind))
    pieces = env["light_van"].checked
    assert len(pieces) == 2 and pieces[1][0] == pytest.approx(96.0, abs=0.1)   # 80 km/h x 1.2
    assert pieces[0][1] < pieces[1][1]


def test_a_ban_or_a_closure_ends_a_class_envelope_at_its_threshold():
    """U10 25 without a rule is refused for the light van (above); banning it once the bridge's mean reaches
    10 m/s ends its envelope there (one piece, up to the local mean at that reading), and a closure does so
    for every class."""
    ban = _raw(25.0, anemometer="bridge_midspan", ban=[
        {"threshold_mps": 10.0, "release_mps": 9.0, "classes": ["light_van"], "min_duration_s": 600.0}])
    scenario, site = check_run_inputs(ban)
    wind = mean_wind(scenario, site)
    zones = R.build_zones(scenario, site, wind)
    reading = max(float(wind.anemometer_reading(t)) for t in (scenario.begin_s, scenario.end_s))
    try:
        env = run_envelope(scenario, site, wind, zones)
    except ConfigError as err:   # another class, not banned, may still meet the storm: never the van
        assert err.value["vehicle_class"] != "light_van"
    else:
        assert len(env["light_van"].checked) == 1
    closed = _raw(25.0, anemometer="bridge_midspan", closure={"threshold_mps": 10.0, "release_mps": 9.0,
                                                              "min_duration_s": 600.0})
    scenario, site = check_run_inputs(closed)
    env = run_envelope(scenario, site, wind, zones)
    for cls, e in env.items():
        assert len(e.checked) == 1, cls
        # up to the local mean at a 10 m/s reading, not the storm's
        assert e.checked[0][1] == pytest.approx(e.max_local_mean_mps * 10.0 / reading, rel=0.02), cls
