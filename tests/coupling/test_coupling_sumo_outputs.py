"""SUMO-native outputs (issue 11): events located on SUMO's edges and lanes, conflicts.xml in the SSM
device's shape with each measure's time, position and speeds, events.add.xml POIs above the road. Real
libsumo on a straight right-hand network; the physics stand-in pushes v0 (lane 0) into lane 1 beside v1."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

from coupling_helpers import StubFleet, write_routes
from crosswind_traci.coupling.outputs import write_outputs
from crosswind_traci.coupling.plugin import CrosswindCoupling
from crosswind_traci.coupling.sumo_outputs import SumoOutputs
from crosswind_traci.coupling.windsource import CallableWind
from crosswind_traci.coupling.zones import GustZone
from crosswind_traci.wind import pulse

pytestmark = pytest.mark.sumo

CW = SimpleNamespace(name="EB", edges=("e",), edge_start_chainage_m=(0.0,), edge_length_m=(2000.0,),
                     gap_edges=(), gap_length_m=(), length_m=2000.0)


@pytest.fixture(scope="module")
def run(straight_nets, tmp_path_factory):
    import libsumo as t

    d = tmp_path_factory.mktemp("sumo_out")
    routes = write_routes(d / "r.rou.xml", [dict(id="v0", depart=0, departLane=0, departSpeed=25),
                                            dict(id="v1", depart=0, departLane=1, departSpeed=25)])
    # wind from the south: an eastbound vehicle is pushed to its left, from lane 0 towards lane 1
    wind = CallableWind(pulse(15.0, 0.0, 1000.0), direction_deg=180.0)
    t.start(["sumo", "-n", str(straight_nets["right"]), "-r", str(routes), "--step-length", "0.1", "--no-step-log",
             "--no-warnings", "--collision.action", "warn"])
    positions = {}
    try:
        c = CrosswindCoupling(t, [CW], wind, [GustZone("EB_z0", "EB", 500.0, 1500.0)], fleet=StubFleet(gain=0.1),
                              lefthand=False, driver_factory=lambda cls, s: s)
        for _ in range(700):
            t.simulationStep()
            now = round(t.simulation.getTime(), 3)
            c.step()
            for v in t.vehicle.getIDList():
                positions[(now, v)] = (t.vehicle.getPosition(v), t.vehicle.getSpeed(v), t.vehicle.getLaneID(v))
        c.finish()
    finally:
        t.close()
    info = {}
    paths = write_outputs(d / "out", run_id="r1", mode="fast", event_rows=c.events.rows,
                          exposure_rows=c.exposure_rows(), info=info, sumo=SumoOutputs.of(c))
    return c, positions, paths


def test_events_carry_sumos_edge_lane_pos_and_xy(run):
    c, positions, _ = run
    rows = c.events.rows
    assert any(r["event_type"] == "conflict" for r in rows)
    for r in rows:
        (x, y), _, lane = positions[(round(r["start_time_s"], 3), r["vehicle_id"])]
        assert (r["edge"], r["lane"]) == ("e", lane) and lane in ("e_0", "e_1")
        assert (r["x_m"], r["y_m"]) == pytest.approx((x, y), abs=1e-6)
        assert r["pos_m"] == pytest.approx(r["chainage_m"], abs=1e-6)  # one edge from chainage 0
        assert np.isnan(r["lon_deg"]) and np.isnan(r["lat_deg"])  # a network without a projection


def test_conflicts_xml_has_the_ssm_shape_with_each_measures_time_position_and_speeds(run):
    c, positions, paths = run
    root = ET.parse(paths["conflicts"]).getroot()
    assert root.tag == "SSMLog"
    conflicts = root.findall("conflict")
    rows = [r for r in c.events.rows if r["event_type"] == "conflict"]
    assert len(conflicts) == len(rows) > 0
    for el in conflicts:
        assert set(el.attrib) == {"begin", "end", "ego", "foe"}
        times = [float(v) for v in el.find("timeSpan").get("values").split()]
        ego = [tuple(map(float, p.split(","))) for p in el.find("egoPosition").get("values").split()]
        foe = [tuple(map(float, p.split(","))) for p in el.find("foePosition").get("values").split()]
        assert len(times) == len(ego) == len(foe) == len(el.find("egoVelocity").get("values").split())
        assert times[0] == pytest.approx(float(el.get("begin"))) and times[-1] <= float(el.get("end")) + 1e-9
        for t_s, p in zip(times, ego):
            assert p == pytest.approx(positions[(round(t_s, 3), el.get("ego"))][0], abs=0.01)
        gap = el.find("crosswind.minLateralGap")
        t_gap = float(gap.get("time"))
        (x, y), speed, _ = positions[(round(t_gap, 3), el.get("ego"))]
        assert tuple(map(float, gap.get("position").split(","))) == pytest.approx((x, y), abs=0.01)
        assert float(gap.get("speed")) == pytest.approx(speed, rel=1e-5)
        assert float(gap.get("foeSpeed")) == pytest.approx(positions[(round(t_gap, 3), el.get("foe"))][1], rel=1e-5)
        row = next(r for r in rows if r["vehicle_id"] == el.get("ego") and r["start_time_s"] == float(el.get("begin")))
        assert float(gap.get("value")) == pytest.approx(row["min_lateral_gap_m"], rel=1e-5)
        assert el.find("crosswind.minLateralTTC").get("time") and el.find("crosswind.maxExcursion").get("position")
        assert el.find("crosswind.event").get("lane") == row["lane"]


def test_events_add_xml_draws_each_event_above_the_road_translucent(run):
    c, _, paths = run
    pois = ET.parse(paths["event_pois"]).getroot().findall("poi")
    assert len(pois) == len(c.events.rows)
    for p in pois:
        assert float(p.get("layer")) > 0 and int(p.get("color").split(",")[3]) < 255
        assert p.get("type").startswith("crosswind.")
    assert ET.parse(paths["zones"]).getroot().tag == "additional"  # carriageways without geometry: no polygon
