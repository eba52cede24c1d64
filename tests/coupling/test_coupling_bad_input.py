"""Bad and implausible input to `crosswind run`: a ConfigError naming file, field, value and what is allowed,
before SUMO starts (and before the warm state), or a stated warning (issue 12, items 7, 8, 10)."""
from __future__ import annotations

import gzip
import json
import tomllib
import warnings
from pathlib import Path

import pytest

from crosswind_traci.coupling import run as R
from crosswind_traci.coupling.run_inputs import check_run_inputs
from crosswind_traci.coupling.scenario import implausible_inputs, load_scenario, with_overrides
from crosswind_traci.coupling.warm_state import check_state_file
from crosswind_traci.errors import ConfigError, ImplausibleInputWarning, SimulationError
from crosswind_traci.network.site import load_site
from crosswind_traci.sweep.scenario import dumps_toml

TRACK = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"


def _raw() -> dict:
    raw = tomllib.loads((TRACK / "scenario.toml").read_text())
    raw["network"] = {k: str(TRACK / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(TRACK / f) for f in raw["demand"]["route_files"]]
    return raw


def _file(tmp_path: Path, raw: dict) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(dumps_toml(raw))
    return path


@pytest.fixture
def no_sumo(monkeypatch):
    """SUMO and the warm state must not be reached."""
    def refuse(*a, **k):
        raise AssertionError("SUMO or the warm state was reached")

    monkeypatch.setattr(R, "sumo_module", refuse)
    monkeypatch.setattr(R, "resolve_warm_state", refuse)


@pytest.mark.parametrize("section, key, value, field", [
    ("sumo", "time-to-teleport", "abc", "sumo.time-to-teleport"),      # SUMO's TIME
    ("sumo", "collision.action", "remove", "sumo.collision.action"),   # the docs: nobody is removed
    ("sumo", "collision.action", "teleport", "sumo.collision.action"),
    ("sumo", "no-step-log", "maybe", "sumo.no-step-log"),              # SUMO's BOOL
    ("wind", "seed", -1, "wind.seed"),
    ("wind", "seed", 2 ** 31, "wind.seed"),
    ("wind", "direction_deg", 360.0, "wind.direction_deg"),            # [0, 360), as sweeps
    ("scenario", "end_s", 1e8, "scenario.end_s"),
    ("policy", "speed_limit", [1, 2], "policy.speed_limit[0]"),
    ("policy", "closure", 3, "policy.closure"),
    ("policy", "anemometer", "nope", "policy.anemometer"),             # checked against the site's
])
def test_bad_scenario_values_stop_before_the_warm_state(tmp_path, no_sumo, section, key, value, field):
    raw = _raw()
    table = raw.setdefault(section, {})
    *heads, last = key.split(".")  # `collision.action = ...` is a nested table in TOML
    for head in heads:
        table = table.setdefault(head, {})
    table[last] = value
    path = _file(tmp_path, raw)
    with pytest.raises(ConfigError) as info:
        R.run_scenario(path, tmp_path / "out")
    assert info.value.field == field and info.value.file == str(path)
    assert repr(info.value.value) in str(info.value) and info.value.allowed
    assert not (tmp_path / "out").exists()  # nothing written


def test_accepted_sumo_values_of_each_type(tmp_path):
    raw = _raw()
    raw["sumo"].update({"time-to-teleport": "0:05:00", "no-step-log": "true", "collision": {"action": "none"}})
    assert load_scenario(_file(tmp_path, raw)).sumo_option_dict()["time-to-teleport"] == "0:05:00"


@pytest.mark.parametrize("content", [b"this is not XML <<<", b"<routes/>", b""])
def test_a_network_that_is_not_a_sumo_network_is_refused(tmp_path, content):
    bad = tmp_path / "bad.net.xml"
    bad.write_bytes(content)
    raw = _raw()
    raw["network"]["net_file"] = str(bad)
    path = _file(tmp_path, raw)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.field == "network.net_file" and info.value.file == str(path)
    assert "SUMO network" in info.value.allowed


def test_a_site_whose_network_is_not_xml_names_the_site_file(tmp_path):
    bad = tmp_path / "bad.net.xml"
    bad.write_text("garbage <<<")
    with pytest.raises(ConfigError) as info:
        load_site(TRACK / "test_track.site.toml", net_file=bad)
    assert info.value.field == "site.network" and info.value.file.endswith("test_track.site.toml")
    assert "XML" in info.value.allowed


def test_load_state_must_be_a_sumo_state(tmp_path, no_sumo):
    not_state = tmp_path / "state.xml.gz"
    not_state.write_bytes(gzip.compress(b"<routes/>"))
    garbage = tmp_path / "garbage.xml"
    garbage.write_text("no xml")
    for bad in (not_state, garbage, tmp_path / "missing.xml"):
        with pytest.raises(ConfigError) as info:
            R.run_scenario(_raw(), tmp_path / "out", load_state=bad)
        assert info.value.field == "--load-state" and str(bad) in str(info.value)
    good = tmp_path / "good.xml.gz"
    good.write_bytes(gzip.compress(b'<?xml version="1.0"?>\n<!-- c -->\n<snapshot time="1.00"/>'))
    assert check_state_file(good) == good


def test_end_option_has_an_upper_bound_and_is_named_in_its_errors(no_sumo, tmp_path):
    sc = load_scenario(_raw())
    with pytest.raises(ConfigError) as info:
        with_overrides(sc, end_s=1e8)
    assert info.value.field == "--end" and "1e+07" in info.value.allowed
    raw = _raw()
    raw["demand"]["warmup_s"] = 300.0
    with pytest.raises(ConfigError) as info:
        check_run_inputs(raw, {"end_s": 200.0})  # before the warm-up's end: the option is to blame
    assert info.value.field == "--end" and "300" in info.value.allowed
    raw["scenario"]["end_s"] = 200.0
    with pytest.raises(ConfigError) as info:
        check_run_inputs(raw)
    assert info.value.field == "scenario.end_s"


def test_wind_direction_360_is_refused_alike_by_file_option_and_sweep():
    from crosswind_traci.sweep.spec import parse_sweep

    sc = load_scenario(_raw())
    with pytest.raises(ConfigError, match="--wind-direction"):
        with_overrides(sc, wind_direction_deg=360.0)
    assert with_overrides(sc, wind_direction_deg=0.0).wind.direction_deg == 0.0
    with pytest.raises(ConfigError, match="grid.wind_direction_deg"):
        parse_sweep({"sweep": {"runner": "standin"}, "grid": {"wind_direction_deg": [360.0]}}, file="s.toml")


def test_demand_with_vtypes_but_no_traffic_is_refused(tmp_path):
    routes = tmp_path / "types.rou.xml"
    routes.write_text('<routes><vType id="car"><param key="crosswind.class" value="compact_car"/></vType>'
                      '<route id="r" edges="TT_runin"/></routes>')
    raw = _raw()
    raw["demand"]["route_files"] = [str(routes)]
    path = _file(tmp_path, raw)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.field == "demand.route_files" and "<flow>" in info.value.allowed
    assert info.value.file == str(path)


def test_u10_that_looks_like_km_per_h_is_said_loudly(tmp_path, no_sumo):
    """72 typed for 72 km/h: beyond any 10-minute mean on record near the ground (69.8 m/s); a warning that
    gives the km/h reading; 60 m/s (a record-class typhoon) passes quietly."""
    sc = load_scenario(_raw())
    (text,) = implausible_inputs(with_overrides(sc, wind_speed_mps=72.0))
    assert "72 m/s" in text and "20.0 m/s" in text and "km/h" in text
    assert implausible_inputs(with_overrides(sc, wind_speed_mps=60.0)) == []
    # (no_sumo stops the run right after run.json is first written: a SimulationError)
    with pytest.warns(ImplausibleInputWarning, match="20.0 m/s"), pytest.raises(SimulationError, match="reached"):
        R.run_scenario(_raw(), tmp_path / "out", wind_speed_mps=72.0)
    assert "20.0 m/s" in json.loads((tmp_path / "out" / "run.json").read_text())["warnings"][0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(SimulationError, match="reached"):
            R.run_scenario(_raw(), tmp_path / "out2", wind_speed_mps=30.0)


def test_the_cli_prints_the_warning(tmp_path, no_sumo, capsys):
    from crosswind_traci import cli

    rc = cli.main(["run", str(_file(tmp_path, _raw())), "--out", str(tmp_path / "out"), "--wind-speed", "72"])
    err = capsys.readouterr().err
    assert rc == 1 and "crosswind run: warning:" in err and "20.0 m/s" in err
