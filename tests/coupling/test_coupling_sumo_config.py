"""A user's own .sumocfg as a run's network, demand and options; SUMO vClass -> crosswind class (issue 11).
The configuration checks run ``sumo --save-template`` (the option names); no simulation here: the run from a
.sumocfg is tests/coupling/test_coupling_byo.py."""
from __future__ import annotations

import os

import pytest

from coupling_helpers import build_straight_net
from crosswind_traci.coupling.scenario import load_scenario
from crosswind_traci.coupling.sumo_config import read_sumo_config, run_source, without_options
from crosswind_traci.coupling.vclass import VCLASS_DEFAULTS, class_geometry, crosswind_class
from crosswind_traci.errors import ConfigError
from crosswind_traci.physics.classes import vehicle_classes

ROUTES = ('<routes><vType id="lorry" vClass="truck"/><vType id="bus" vClass="bus" length="12" width="2.49" '
          'height="3.5"/><route id="r" edges="e"/>'
          '<flow id="f" route="r" begin="0" end="60" period="2"/><flow id="g" type="lorry" route="r" begin="0" '
          'end="60" period="5"/></routes>')


def _cfg(folder, *, options="", inputs='<net-file value="n.net.xml"/><route-files value="r.rou.xml"/>'):
    path = folder / "u.sumocfg"
    path.write_text(f"<configuration><input>{inputs}</input><time><begin value=\"10\"/><end value=\"70\"/>"
                    f"<step-length value=\"0.2\"/></time>{options}</configuration>")
    return path


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("cfg")
    build_straight_net(d, name="n")
    (d / "r.rou.xml").write_text(ROUTES)
    (d / "n.site.toml").write_text("")  # the site is not read by load_scenario
    return d


def test_a_config_gives_the_network_demand_times_and_options(folder):
    cfg = _cfg(folder, options='<output><tripinfo-output value="trips.xml"/></output>'
                               '<processing><time-to-teleport value="300"/></processing>')
    sc = load_scenario({"network": {"sumo_config": str(cfg), "site_file": str(folder / "n.site.toml")}})
    assert sc.net_file == folder / "n.net.xml" and sc.route_files == (folder / "r.rou.xml",)
    assert (sc.begin_s, sc.end_s, sc.warmup_s, sc.step_length_s) == (10.0, 70.0, 0.0, 0.2)  # no warm-up by default
    opts = sc.sumo_option_dict()
    assert opts["time-to-teleport"] == "300"  # the user's value replaces the pinned -1
    assert opts["tripinfo-output"] == str(folder / "trips.xml")  # next to the configuration, as with sumo -c
    assert opts["collision.action"] == "warn"  # a pinned default the configuration does not set
    assert dict(sc.vtype_classes) == {"DEFAULT_VEHTYPE": "compact_car", "lorry": "box_truck_empty", "bus": "coach"}
    # the scenario's [sumo] and [demand] replace the configuration's
    sc2 = load_scenario({"network": {"sumo_config": str(cfg)}, "sumo": {"step-length": 0.1},
                         "demand": {"warmup_s": 20.0}, "scenario": {"end_s": 90.0}})
    assert (sc2.step_length_s, sc2.warmup_s, sc2.end_s) == (0.1, 20.0, 90.0)


@pytest.mark.parametrize("options, inputs, field", [
    ('<processing><step-length value="2"/></processing>', None, "step-length"),
    ('<processing><collision.action value="teleport"/></processing>', None, "collision.action"),
    ('<processing><no-such-option value="1"/></processing>', None, "no-such-option"),
    ('<input><load-state value="s.xml"/></input>', None, "load-state"),
    ("", '<route-files value="r.rou.xml"/>', "net-file"),
    ("", '<net-file value="missing.net.xml"/>', "net-file"),
])
def test_bad_configs_name_the_file_and_the_option(folder, options, inputs, field):
    kwargs = {"options": options} if inputs is None else {"options": options, "inputs": inputs}
    cfg = _cfg(folder, **kwargs)
    with pytest.raises(ConfigError) as info:
        read_sumo_config(cfg)
    assert info.value.field == field and info.value.file == str(cfg) and info.value.allowed


def test_not_a_config_and_files_named_twice_are_refused(folder):
    bad = folder / "bad.sumocfg"
    bad.write_text("<routes/>")
    with pytest.raises(ConfigError, match="<configuration> root"):
        read_sumo_config(bad)
    cfg = _cfg(folder)
    with pytest.raises(ConfigError) as info:
        load_scenario({"network": {"sumo_config": str(cfg), "net_file": str(folder / "n.net.xml")}})
    assert info.value.field == "network.net_file"
    with pytest.raises(ConfigError) as info:
        load_scenario({"network": {"sumo_config": str(cfg)}, "demand": {"route_files": [str(folder / "r.rou.xml")]}})
    assert info.value.field == "demand.route_files"


def test_run_source_needs_one_source_and_a_site(folder):
    cfg = _cfg(folder)
    for args, field in (((None, None, None), "SCENARIO / --sumo-config"), ((None, cfg, None), "--site"),
                        ((None, cfg, folder / "nope.toml"), "--site")):
        with pytest.raises(ConfigError) as info:
            run_source(*args)
        assert info.value.field == field
    with pytest.raises(ConfigError) as info:
        run_source(None, cfg, folder / "n.site.toml", -1.0)
    assert info.value.field == "--warmup"
    assert run_source(None, cfg, folder / "n.site.toml", 30.0).warmup_s == 30.0


def test_without_options_drops_an_option_and_its_value():
    assert without_options(["sumo", "--fcd-output", "a.xml", "--seed", "1"], "--fcd-output") == ["sumo", "--seed", "1"]


def test_every_vclass_default_is_a_shipped_class_and_the_rules_take_turns():
    assert set(VCLASS_DEFAULTS.values()) <= set(vehicle_classes())
    assert crosswind_class("t", None, None) == "compact_car"  # no vClass: SUMO's passenger
    assert crosswind_class("t", None, "truck") == "box_truck_empty"
    assert crosswind_class("t", None, "truck", by_vclass={"truck": "box_truck_laden"}) == "box_truck_laden"
    assert crosswind_class("t", "coach", "truck", by_vclass={"truck": "box_truck_laden"}) == "coach"  # the param
    assert crosswind_class("t", "coach", "truck", by_vtype={"t": "light_van"}) == "light_van"  # the scenario
    with pytest.raises(ConfigError) as info:
        crosswind_class("t", "bus", None)
    assert "coach (12 x 2.49 x 3.5 m)" in info.value.allowed
    assert class_geometry("compact_car") == (4.0, 1.7, 1.45)


def test_a_vtype_whose_dimensions_contradict_its_class_is_refused(folder, tmp_path):
    (tmp_path / "r.rou.xml").write_text('<routes><vType id="car" length="5"/><route id="r" edges="e"/>'
                                        '<vehicle id="v" type="car" route="r" depart="0"/></routes>')
    with pytest.raises(ConfigError) as info:
        load_scenario({"network": {"net_file": str(folder / "n.net.xml")},
                       "demand": {"route_files": [str(tmp_path / "r.rou.xml")]}})
    assert info.value.field == "vType[car].length" and info.value.value == 5.0 and "4 m" in info.value.allowed
    # a scenario table naming a class that is not shipped
    with pytest.raises(ConfigError) as info:
        load_scenario({"network": {"net_file": str(folder / "n.net.xml")}, "vehicles": {"by_vtype": {"car": "suv"}},
                       "demand": {"route_files": [str(tmp_path / "r.rou.xml")]}})
    assert info.value.field == "vehicles.by_vtype.car" and "compact_car" in info.value.allowed


def test_a_scenario_file_names_its_config_relative_to_itself(folder, tmp_path):
    cfg = _cfg(folder)
    (tmp_path / "s.toml").write_text(f'[network]\nsumo_config = "{os.path.relpath(cfg, tmp_path)}"\n'
                                     '[demand]\nwarmup_s = 5.0\n')
    sc = load_scenario(tmp_path / "s.toml")
    assert sc.sumo_config == cfg and sc.net_file == folder / "n.net.xml" and sc.warmup_s == 5.0
    assert sc.to_dict()["sumo_config"] == str(cfg)


def test_crosswind_run_names_a_missing_site_and_exits_1(folder, tmp_path, capsys):
    from crosswind_traci import cli

    assert cli.main(["run", "--sumo-config", str(_cfg(folder)), "--out", str(tmp_path / "o")]) == 1
    assert "--site" in capsys.readouterr().err and not (tmp_path / "o").exists()
