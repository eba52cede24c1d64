"""Scenario loading: valid files, CLI overrides, and bad input -> ConfigError before SUMO starts."""
from __future__ import annotations

import textwrap

import pytest

from crosswind_traci.coupling.scenario import load_scenario, with_overrides
from crosswind_traci.errors import ConfigError
from coupling_helpers import write_routes


@pytest.fixture
def scenario_dir(tmp_path, straight_nets):
    (tmp_path / "net.net.xml").write_bytes(straight_nets["right"].read_bytes())
    write_routes(tmp_path / "demand.rou.xml", [dict(id="v0", depart=0, departSpeed=25)])
    return tmp_path


def _write(d, body):
    p = d / "scenario.toml"
    p.write_text(textwrap.dedent(body))
    return p


BASE = """
    [scenario]
    name = "t"
    seed = 7
    end_s = 120
    [network]
    net_file = "net.net.xml"
    [demand]
    route_files = ["demand.rou.xml"]
    [wind]
    speed_mps = 25.0
    direction_deg = 180.0
    """


def test_valid_scenario_and_pinned_sumo_options(scenario_dir):
    sc = load_scenario(_write(scenario_dir, BASE))
    assert sc.seed == 7 and sc.end_s == 120.0 and sc.mode == "fast"
    assert sc.wind.speed_mps == 25.0 and sc.wind.direction_deg == 180.0
    opts = sc.sumo_option_dict()
    assert opts["step-length"] == 0.1 and opts["collision.action"] == "warn" and "lateral-resolution" not in opts
    args = sc.sumo_args()
    assert args[args.index("--seed") + 1] == "7" and args[args.index("--end") + 1] == "120"
    inter = with_overrides(sc, mode="interactive")
    assert inter.sumo_option_dict()["lateral-resolution"] == 0.8
    assert dict(sc.vtype_classes) == {"car": "compact_car"}
    d = sc.to_dict()
    assert d["sumo_options"]["step-length"] == 0.1 and d["wind"]["speed_mps"] == 25.0


def test_cli_overrides(scenario_dir):
    sc = load_scenario(_write(scenario_dir, BASE))
    o = with_overrides(sc, end_s=60, seed=3, mode="interactive", wind_speed_mps=10.0)
    assert (o.end_s, o.seed, o.mode, o.wind.speed_mps) == (60.0, 3, "interactive", 10.0)
    assert sc.wind.speed_mps == 25.0  # frozen: the original is untouched
    with pytest.raises(ConfigError, match="--wind-speed"):
        with_overrides(sc, wind_speed_mps=-1.0)
    with pytest.raises(ConfigError, match="--mode"):
        with_overrides(sc, mode="slow")


@pytest.mark.parametrize("patch, field", [
    (('net_file = "net.net.xml"', 'net_file = "missing.net.xml"'), "network.net_file"),
    (("speed_mps = 25.0", "speed_mps = -3.0"), "wind.speed_mps"),
    (("[wind]", "[sumo]\n    no-such-option = 1\n    [wind]"), "sumo.no-such-option"),
    (("[wind]", "[sumo]\n    net-file = \"x\"\n    [wind]"), "sumo.net-file"),
    (('name = "t"', 'name = "t"\n    mode = "slow"'), "scenario.mode"),
    (("end_s = 120", "end_s = -5"), "scenario.end_s"),
    (("[wind]", "[nonsense]\n    a = 1\n    [wind]"), "nonsense"),
])
def test_bad_input_names_file_field_and_value(scenario_dir, patch, field):
    path = _write(scenario_dir, BASE.replace(*patch))
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert info.value.field == field
    assert str(path) in str(info.value) or info.value.file is not None


def test_vtype_without_a_class_for_its_vclass_is_refused_listing_the_classes(scenario_dir):
    (scenario_dir / "demand.rou.xml").write_text(
        '<routes><vType id="bike" vClass="motorcycle"/><route id="r" edges="e"/>'
        '<vehicle id="v0" type="bike" route="r" depart="0"/></routes>')
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(scenario_dir, BASE))
    assert info.value.field == "vType[bike].vClass" and info.value.file.endswith("demand.rou.xml")
    assert "compact_car (4 x 1.7 x 1.45 m)" in info.value.allowed and "truck -> box_truck_empty" in info.value.allowed


def test_vehicle_with_default_type_is_a_passenger_car(scenario_dir):
    (scenario_dir / "demand.rou.xml").write_text('<routes><route id="r" edges="e"/>'
                                                 '<vehicle id="v0" route="r" depart="0"/></routes>')
    sc = load_scenario(_write(scenario_dir, BASE))
    assert dict(sc.vtype_classes) == {"DEFAULT_VEHTYPE": "compact_car"}


def test_study_keys_demand_scale_drivers_and_road(scenario_dir):
    body = BASE + """
    [drivers]
    preview_time_s = 1.3
    preview_time_spread_s = 0.1
    [road]
    friction_coefficient = 0.7
    """
    body = body.replace('route_files = ["demand.rou.xml"]', 'route_files = ["demand.rou.xml"]\n    scale = 0.5')
    sc = load_scenario(_write(scenario_dir, body))
    assert sc.demand_scale == 0.5 and sc.sumo_option_dict()["scale"] == 0.5
    assert sc.friction_scale == 0.7
    pop = sc.drivers.population()
    assert pop.preview_time_s == 1.3 and pop.preview_time_spread_s == 0.1
    assert pop.base_driver("coach").preview_time_s == 1.3  # it replaces each class driver's tau
    with pytest.raises(ConfigError, match="drivers.nonsense"):
        load_scenario(_write(scenario_dir, BASE + "\n    [drivers]\n    nonsense = 1\n"))
    with pytest.raises(ConfigError, match="road.friction_coefficient"):
        load_scenario(_write(scenario_dir, BASE + "\n    [road]\n    friction_coefficient = 3.0\n"))


def test_shipped_scenarios_load():
    from pathlib import Path

    nets = Path(__file__).resolve().parents[2] / "sumo_nets"
    default = load_scenario(nets / "expressway" / "scenario.toml")
    assert default.mode == "fast" and default.wind.speed_mps == 20.0
    assert default.sumo_option_dict()["step-length"] == 0.1
    assert {"compact_car", "coach"} <= set(dict(default.vtype_classes).values())
    track = load_scenario(nets / "test_track" / "scenario.toml")
    assert track.site_file is not None and track.site_file.is_file()


@pytest.mark.sumo
def test_cli_run_on_the_test_track_over_a_traci_socket(tmp_path):
    """`crosswind run` end to end with the `sumo` binary over a socket (the second back-end)."""
    import json
    from pathlib import Path

    from crosswind_traci import cli

    scenario = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track" / "scenario.toml"
    out = tmp_path / "run"
    rc = cli.main(["run", str(scenario), "--out", str(out), "--end", "60", "--backend", "traci", "--no-progress",
                   "--wind-speed", "18"])
    assert rc == 0
    info = json.loads((out / "run.json").read_text())
    assert info["complete"] and info["backend"] == "traci" and info["scenario"]["wind"]["speed_mps"] == 18.0
    assert info["coupling"]["zone_vehicle_steps"] > 0
    for name in ("events.parquet", "exposure.parquet", "conflicts.xml"):
        assert (out / name).is_file()


@pytest.mark.sumo
def test_warm_state_save_and_load_give_the_same_run(tmp_path, monkeypatch):
    """--save-state writes the warm state; --load-state starts from it: the same run, the same events."""
    import tomllib
    from pathlib import Path

    import pandas as pd

    from crosswind_traci.coupling.run import run_scenario

    monkeypatch.setenv("CROSSWIND_CACHE_DIR", str(tmp_path / "cache"))
    base = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"
    raw = tomllib.loads((base / "scenario.toml").read_text())
    raw["network"] = {k: str(base / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(base / f) for f in raw["demand"]["route_files"]]
    raw["demand"]["warmup_s"] = 90.0
    raw["scenario"]["end_s"] = 120.0
    raw["wind"]["speed_mps"] = 22.0
    state = tmp_path / "warm.xml.gz"
    a = run_scenario(raw, tmp_path / "a", save_state=state)
    assert state.is_file() and a.info["warm_state"]["origin"] == "built"
    b = run_scenario(raw, tmp_path / "b", load_state=state)
    assert b.info["warm_state"]["origin"] == "given"
    assert a.info["counts"]["loaded_at_start"] == b.info["counts"]["loaded_at_start"] > 0
    assert a.info["counted_from_s"] == b.info["counted_from_s"] == 90.0
    ea = pd.read_parquet(tmp_path / "a" / "events.parquet").drop(columns="run_id")
    eb = pd.read_parquet(tmp_path / "b" / "events.parquet").drop(columns="run_id")
    pd.testing.assert_frame_equal(ea, eb)
    xa = pd.read_parquet(tmp_path / "a" / "exposure.parquet")
    assert xa["vehicle_km"].sum() > 0  # counted only after the warm-up


# ---------------------------------------------------------------------------------------------------
# perturbation keys: physics.aero_coefficient_scale, site.shelter_factor_scale, demand.vehicle_mix
def _track_raw():
    """The shipped test-track scenario as a dict (its route file is build-nets' test_track.mixed.rou.xml)."""
    import tomllib
    from pathlib import Path

    d = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"
    return tomllib.loads((d / "scenario.toml").read_text()), d


def test_perturbation_keys_are_read_with_defaults():
    raw, d = _track_raw()
    sc = load_scenario(raw, base_dir=d)
    assert (sc.aero_coefficient_scale, sc.shelter_factor_scale, sc.vehicle_mix) == (1.0, 1.0, ())
    raw["physics"] = {"aero_coefficient_scale": 0.0}
    raw["site"] = {"shelter_factor_scale": 1.2}
    raw["demand"]["vehicle_mix"] = {"coach": 0.25, "light_van": 0.75}
    sc = load_scenario(raw, base_dir=d)
    assert sc.aero_coefficient_scale == 0.0 and sc.shelter_factor_scale == 1.2
    assert dict(sc.vehicle_mix) == {"coach": 0.25, "light_van": 0.75}
    assert sc.to_dict()["vehicle_mix"] == {"coach": 0.25, "light_van": 0.75}
    # a level name of the network's demand file stands for that level's mix
    raw["demand"]["vehicle_mix"] = "mixed"
    from crosswind_traci.network.demand import load_demand

    assert dict(load_scenario(raw, base_dir=d).vehicle_mix) == load_demand(d / "test_track.demand.toml").levels["mixed"].mix


@pytest.mark.parametrize("section, key, value, field", [
    ("physics", "aero_coefficient_scale", -0.5, "physics.aero_coefficient_scale"),
    ("physics", "aero_coefficient_scale", 20.0, "physics.aero_coefficient_scale"),
    ("physics", "aero_coefficient_scale", "x", "physics.aero_coefficient_scale"),
    ("physics", "nonsense", 1.0, "physics.nonsense"),
    ("site", "shelter_factor_scale", 2.5, "site.shelter_factor_scale"),
    ("site", "shelter_factor_scale", -0.1, "site.shelter_factor_scale"),
    ("demand", "vehicle_mix", {"compact_car": 0.5, "coach": 0.4}, "demand.vehicle_mix"),
    ("demand", "vehicle_mix", {"tractor": 1.0}, "demand.vehicle_mix.tractor"),
    ("demand", "vehicle_mix", {"coach": 1.5, "light_van": -0.5}, "demand.vehicle_mix.coach"),
    ("demand", "vehicle_mix", "rush_hour", "demand.vehicle_mix"),
    ("demand", "vehicle_mix", 3, "demand.vehicle_mix"),
])
def test_bad_perturbation_values_stop_before_sumo_starts(tmp_path, monkeypatch, section, key, value, field):
    from crosswind_traci.coupling import run as R

    def no_sumo(*a, **k):
        raise AssertionError("SUMO was started")

    monkeypatch.setattr(R, "sumo_module", no_sumo)
    raw, d = _track_raw()
    raw.setdefault(section, {})[key] = value
    with pytest.raises(ConfigError) as info:
        R.run_scenario(_scenario_file(tmp_path, raw, d), tmp_path / "out")
    assert info.value.field == field
    assert info.value.file is not None and str(info.value.file).endswith("scenario.toml")
    assert info.value.allowed and field in str(info.value)  # what is allowed, said with the field


def _scenario_file(tmp_path, raw, d):
    """``raw`` written as a scenario file in ``tmp_path`` with its paths pointing at ``d``."""
    from crosswind_traci.sweep.scenario import dumps_toml

    raw = dict(raw)
    raw["network"] = {k: str(d / v) for k, v in raw["network"].items()}
    raw["demand"] = {**raw["demand"], "route_files": [str(d / f) for f in raw["demand"]["route_files"]]}
    path = tmp_path / "scenario.toml"
    path.write_text(dumps_toml(raw))
    return path


def test_vehicle_mix_needs_build_nets_route_files(scenario_dir):
    body = BASE.replace('route_files = ["demand.rou.xml"]',
                        'route_files = ["demand.rou.xml"]\n    vehicle_mix = { car = 1.0 }')
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(scenario_dir, body))
    assert info.value.field == "demand.vehicle_mix" and "build-nets" in info.value.allowed


def test_run_applies_the_keys_before_sumo(tmp_path, monkeypatch):
    """run_scenario's apply_perturbations: mixed route file (same flows, new split), scaled site, scaled fleet."""
    import xml.etree.ElementTree as ET

    from crosswind_traci.coupling.run import apply_perturbations
    from crosswind_traci.network.site import load_site
    from crosswind_traci.physics.columns import AIR_DENSITY, CP_RHO

    monkeypatch.setenv("CROSSWIND_CACHE_DIR", str(tmp_path / "cache"))
    raw, d = _track_raw()
    raw["physics"] = {"aero_coefficient_scale": 0.5}
    raw["site"] = {"shelter_factor_scale": 0.8}
    raw["demand"]["vehicle_mix"] = {"coach": 0.25, "light_van": 0.75}
    sc = load_scenario(raw, base_dir=d)
    site = load_site(sc.site_file, net_file=sc.net_file)
    sc2, site2, fleet = apply_perturbations(sc, site, None)
    (rf,) = sc2.route_files
    assert rf.parent == tmp_path / "cache" / "route_files"
    flows = {f.get("type"): float(f.get("period")[4:-1]) for f in ET.parse(rf).getroot().iter("flow")}
    total = 900.0 / 3600.0  # the level's flow on its one route [veh/s]
    assert flows == pytest.approx({"coach": 0.25 * total, "light_van": 0.75 * total}, rel=1e-5)
    assert apply_perturbations(sc, site, None)[0].route_files == sc2.route_files  # content-named: reused
    assert site2 is not site and len(site2.features) == len(site.features)
    fleet.add("compact_car", 25.0)
    assert fleet._cp[fleet._class_index["compact_car"], CP_RHO] == pytest.approx(0.5 * AIR_DENSITY)
    with pytest.raises(ConfigError, match="physics.aero_coefficient_scale"):
        apply_perturbations(sc, site, object())  # a caller's own fleet cannot also take the scale
    with pytest.raises(ConfigError, match="site.shelter_factor_scale"):
        apply_perturbations(sc, site, None, wind=object())  # nor a caller's own wind the shelter scale
    plain = load_scenario(_track_raw()[0], base_dir=d)
    assert apply_perturbations(plain, site, None) == (plain, site, None)  # defaults: nothing changes


def test_driver_population_by_name_or_table():
    from crosswind_traci.physics.driver import named_population, population_names

    raw, d = _track_raw()
    assert {"calibrated", "preview_spread"} <= set(population_names())
    raw["drivers"] = {"population": "preview_spread"}
    sc = load_scenario(raw, base_dir=d)
    spreads = named_population("preview_spread")
    assert sc.drivers.preview_time_spread_s == spreads["preview_time_spread_s"] > 0
    assert sc.drivers.sampling_period_spread_s == spreads["sampling_period_spread_s"]
    raw["drivers"] = {"population": {"preview_time_spread_s": 0.1}, "preview_time_s": 1.2}
    sc = load_scenario(raw, base_dir=d)
    assert (sc.drivers.preview_time_spread_s, sc.drivers.sampling_period_spread_s, sc.drivers.preview_time_s) \
        == (0.1, 0.0, 1.2)
    # the drawn drivers do spread (seeded by vehicle: the same id, the same driver)
    import numpy as np

    taus = [sc.drivers.population().draw(np.random.default_rng(k), 1, "coach")[0].preview_time_s for k in range(20)]
    assert max(taus) - min(taus) > 0.05 and all(abs(t - 1.2) <= 0.1 for t in taus)


@pytest.mark.parametrize("drivers, field", [
    ({"population": "nervous"}, "drivers.population"),
    ({"population": 3}, "drivers.population"),
    ({"population": {"gain_spread": 0.1}}, "drivers.population.gain_spread"),
    ({"population": "preview_spread", "preview_time_spread_s": 0.1}, "drivers.preview_time_spread_s"),
])
def test_bad_driver_population_names_the_field(drivers, field):
    raw, d = _track_raw()
    raw["drivers"] = drivers
    with pytest.raises(ConfigError) as info:
        load_scenario(raw, base_dir=d)
    assert info.value.field == field and info.value.allowed


def test_unstable_driver_population_stops_before_sumo_starts(tmp_path, monkeypatch):
    """A spread of the sampling period takes the class drivers out of their stable set
    (data/driver_populations.toml): the run refuses it before SUMO starts, naming the first class checked
    (since the class drivers of issue 9: the empty box truck)."""
    from crosswind_traci.coupling import run as R

    def no_sumo(*a, **k):
        raise AssertionError("SUMO was started")

    monkeypatch.setattr(R, "sumo_module", no_sumo)
    raw, d = _track_raw()
    raw["drivers"] = {"population": {"sampling_period_spread_s": 0.1}}
    with pytest.raises(ConfigError) as info:
        R.run_scenario(_scenario_file(tmp_path, raw, d), tmp_path / "out")
    assert info.value.field == "drivers.population" and "class 'box_truck_empty'" in info.value.allowed
    assert str(info.value.file).endswith("scenario.toml")


def test_aero_scale_that_destabilises_a_driver_stops_before_sumo_starts(tmp_path, monkeypatch):
    """An aerodynamic scale of 2 takes a class driver out of its stable set (physics.driver.check_driver with
    aero_scale; since the class drivers of issue 9 the laden box truck is the first class found): a run
    refuses it before SUMO starts, naming the class."""
    from crosswind_traci.coupling import run as R

    def no_sumo(*a, **k):
        raise AssertionError("SUMO was started")

    monkeypatch.setattr(R, "sumo_module", no_sumo)
    raw, d = _track_raw()
    raw["physics"] = {"aero_coefficient_scale": 2.0}
    with pytest.raises(ConfigError) as info:
        R.run_scenario(_scenario_file(tmp_path, raw, d), tmp_path / "out")
    assert info.value.field == "physics.aero_coefficient_scale" and "class 'box_truck_laden'" in info.value.allowed
