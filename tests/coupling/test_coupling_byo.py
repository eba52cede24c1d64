"""Bring your own network, end to end (issue 11; docs/networks.md, "Bring your own network"): a small
right-hand motorway written here as plain XML with OpenStreetMap-style ids and types (a bridge by type),
built with netconvert, ``crosswind make-site``, then ``crosswind run --sumo-config`` on the user's own
``.sumocfg`` and route file (vTypes by SUMO vClass only, no crosswind parameter), on real libsumo."""
from __future__ import annotations

import json
import subprocess
import xml.etree.ElementTree as ET

import pandas as pd
import pytest

from coupling_helpers import sumo_binary
from crosswind_traci import cli
from crosswind_traci.network.site import load_site

pytestmark = [pytest.mark.sumo, pytest.mark.slow]

#: eastbound on the south side, westbound on the north (driving on the right); a bridge from 800 to 1400 m
STATIONS = (0, 800, 1400, 2400)
TYPES = {"highway.motorway": "", "highway.motorway_bridge": ""}
LOCATION = ('<location netOffset="-371161.81,-4844193.57" convBoundary="0.00,0.00,2400.00,20.00" '
            'origBoundary="7.40,43.74,7.44,43.75" '
            'projParameter="+proj=utm +zone=32 +ellps=WGS84 +datum=WGS84 +units=m +no_defs"/>')


def _plain_xml(folder):
    """Nodes, edges and types of the motorway (OSM-like ids: way#part, the reverse way negated)."""
    nodes, edges = [LOCATION], []
    for side, y, order in (("e", -7, STATIONS), ("w", 7, STATIONS[::-1])):
        nodes += [f'<node id="{side}{k}" x="{x}" y="{y}"/>' for k, x in enumerate(order)]
        for k in range(len(order) - 1):
            lo = min(order[k], order[k + 1])
            typ = "highway.motorway_bridge" if lo == 800 else "highway.motorway"
            part = k if side == "e" else len(order) - 2 - k
            eid = f"{'' if side == 'e' else '-'}4711#{part}"
            edges.append(f'<edge id="{eid}" from="{side}{k}" to="{side}{k + 1}" type="{typ}"/>')
    types = [f'<type id="{t}" priority="14" numLanes="2" speed="27.78" width="3.75" oneway="true"/>' for t in TYPES]
    (folder / "m.nod.xml").write_text("<nodes>\n" + "\n".join(nodes) + "\n</nodes>\n")
    (folder / "m.edg.xml").write_text("<edges>\n" + "\n".join(edges) + "\n</edges>\n")
    (folder / "m.typ.xml").write_text("<types>\n" + "\n".join(types) + "\n</types>\n")
    subprocess.run([sumo_binary("netconvert"), "-n", str(folder / "m.nod.xml"), "-e", str(folder / "m.edg.xml"),
                    "-t", str(folder / "m.typ.xml"), "-o", str(folder / "m.net.xml"), "--no-turnarounds"],
                   check=True, capture_output=True)
    return folder / "m.net.xml"


ROUTES = """<routes>
    <!-- the car's speed spread cut at 1.2 (SUMO's passenger default draws up to ~1.4 x the 100 km/h limit,
         beyond the 130 km/h to which the compact car's drivers are stable: the run would be refused) -->
    <vType id="car" vClass="passenger" speedFactor="normc(1,0.1,0.2,1.2)"/>
    <vType id="hgv" vClass="truck"/>
    <route id="east" edges="4711#0 4711#1 4711#2"/>
    <route id="west" edges="-4711#2 -4711#1 -4711#0"/>
    <flow id="e_car" type="car" route="east" begin="0" end="150" vehsPerHour="1800" departLane="best" departSpeed="max"/>
    <flow id="e_hgv" type="hgv" route="east" begin="0" end="150" vehsPerHour="600" departLane="best" departSpeed="max"/>
    <flow id="w_car" type="car" route="west" begin="0" end="150" vehsPerHour="1800" departLane="best" departSpeed="max"/>
</routes>
"""
SUMOCFG = """<configuration>
    <input><net-file value="m.net.xml"/><route-files value="m.rou.xml"/></input>
    <time><begin value="0"/><end value="150"/><step-length value="0.1"/></time>
    <output><tripinfo-output value="tripinfo.xml"/></output>
</configuration>
"""


@pytest.fixture(scope="module")
def byo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("byo")
    net = _plain_xml(folder)
    site_file = folder / "m.site.toml"
    assert cli.main(["make-site", str(net), "--out", str(site_file)]) == 0
    (folder / "m.rou.xml").write_text(ROUTES)
    (folder / "m.sumocfg").write_text(SUMOCFG)
    out = folder / "out"
    assert cli.main(["run", "--sumo-config", str(folder / "m.sumocfg"), "--site", str(site_file), "--out", str(out),
                     "--wind-speed", "32", "--wind-direction", "0", "--no-progress"]) == 0
    return folder, load_site(site_file), out


def test_make_site_finds_both_directions_and_the_bridge(byo):
    _, site, _ = byo
    assert site.driving_side == "right" and [cw.name for cw in site.carriageways] == ["EB", "WB"]
    assert site.carriageway("EB").edges == ("4711#0", "4711#1", "4711#2")
    assert site.geo.has_projection


def test_the_run_uses_the_users_config_and_locates_events_on_sumos_edges_and_lanes(byo):
    folder, site, out = byo
    info = json.loads((out / "run.json").read_text())
    assert info["complete"] and info["warm_state"]["origin"] == "none"  # no warm-up for a user's config
    assert info["scenario"]["vtype_classes"] == {"car": "compact_car", "hgv": "box_truck_empty"}
    assert (folder / "tripinfo.xml").is_file()  # the configuration's own output, next to it
    events = pd.read_parquet(out / "events.parquet")
    assert len(events) > 0
    edges = {e for cw in site.carriageways for e in cw.edges}
    assert set(events["edge"]) <= edges
    assert all(lane.rpartition("_")[0] == edge for edge, lane in zip(events["edge"], events["lane"]))
    assert events["lon_deg"].between(7.39, 7.45).all() and events["lat_deg"].between(43.73, 43.76).all()
    # the event POIs and the zones the run used, above the road, for sumo-gui
    pois = ET.parse(out / "events.add.xml").getroot().findall("poi")
    assert len(pois) == len(events)
    zones = ET.parse(out / "zones.add.xml").getroot().findall("poly")
    assert [z.get("id") for z in zones] == [f"gustzone.{z['name']}" for z in info["zones"]]
    assert zones and all(int(z.get("layer")) > 0 and int(z.get("color").split(",")[3]) < 255 for z in zones)
