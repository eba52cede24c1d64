"""The plugin object in a TraCI loop on a small straight network (mechanism; physics stand-in)."""
from __future__ import annotations

import os
from types import SimpleNamespace

import numpy as np
import pytest

from crosswind_traci.coupling.plugin import CrosswindCoupling
from crosswind_traci.coupling.windsource import CallableWind
from crosswind_traci.coupling.zones import GustZone, ZoneMap, zones_from_gust_profile
from crosswind_traci.seeds import derive_seed
from crosswind_traci.wind import pulse
from coupling_helpers import StubFleet, sumo_binary, write_routes

CW = SimpleNamespace(name="EB", edges=("e",), edge_start_chainage_m=(0.0,), edge_length_m=(2000.0,),
                     gap_edges=(), gap_length_m=(), length_m=2000.0)
ZONE = GustZone("EB_z0", "EB", 500.0, 1500.0)


def _run(backend, net, routes, wind, steps=600, mode="fast", fleet=None, lefthand=False, seed=1):
    if backend == "libsumo":
        import libsumo as t
    else:
        import traci as t
    args = [sumo_binary("sumo") if backend == "traci" else "sumo", "-n", str(net), "-r", str(routes),
            "--step-length", "0.1", "--no-step-log", "--no-warnings", "--collision.action", "warn"]
    if mode == "interactive":
        args += ["--lateral-resolution", "0.8"]
    t.start(args)
    try:
        fleet = fleet or StubFleet()
        # the stand-in fleet takes the driver's seed itself as its "driver" (to check the derivation)
        c = CrosswindCoupling(t, [CW], wind, [ZONE], fleet=fleet, mode=mode, run_seed=seed, lefthand=lefthand,
                              driver_factory=lambda cls, s: s)
        c.enable_offset_log()
        sumo_lat = []
        for _ in range(steps):
            t.simulationStep()
            now = t.simulation.getTime()
            sumo_lat.extend((now, v, t.vehicle.getLateralLanePosition(v)) for v in c.active_vehicle_ids)
            c.step()
        c.finish()
        return c, fleet, sumo_lat
    finally:
        t.close()


def test_zone_map_locates_vehicles_and_lists_only_zone_edges():
    cw2 = SimpleNamespace(name="WB", edges=("w1", "w2"), edge_start_chainage_m=(0.0, 1000.0),
                          edge_length_m=(1000.0, 1000.0), gap_edges=(":j_0", ""), gap_length_m=(5.0, 0.0))
    zm = ZoneMap([CW, cw2], [ZONE, GustZone("WB_z0", "WB", 1200.0, 1800.0)])
    assert set(zm.edges) == {"e", "w2"}  # w1 and its junction gap lie outside every zone
    z = zm.locate([0, 0, 0, 1, 1], [100.0, 500.0, 1500.0, 1199.0, 1700.0])
    assert z.tolist() == [-1, 0, 0, -1, 1]


def test_zones_from_gust_profile_with_hysteresis_and_run_in():
    x = np.arange(0.0, 3000.0, 10.0)
    g = np.where((x > 1000) & (x < 2000), 12.0, 5.0)
    g[(x > 1400) & (x < 1450)] = 7.5  # a dip within the hysteresis band does not split the zone
    zones = zones_from_gust_profile("EB", x, g, activation_mps=8.0, hysteresis_mps=1.0, run_in_m=100.0)
    assert len(zones) == 1
    assert zones[0].start_chainage_m == pytest.approx(1010.0 - 100.0)
    assert zones[0].end_chainage_m == pytest.approx(2000.0)
    assert zones_from_gust_profile("EB", x, g, activation_mps=13.0) == ()


@pytest.mark.sumo
@pytest.mark.parametrize("backend", ["libsumo", "traci"])
def test_plugin_offsets_reach_sumo_with_one_step_lag(straight_nets, tmp_path, backend):
    routes = write_routes(tmp_path / "r.rou.xml", [dict(id="v0", depart=0, departLane=1, departSpeed=25),
                                                   dict(id="v1", depart=5, departLane=0, departSpeed=25)])
    # wind from the north: an eastbound vehicle sees it from its left (90 deg) and is pushed right
    wind = CallableWind(pulse(15.0, 0.0, 1000.0), direction_deg=0.0)
    c, fleet, sumo_lat = _run(backend, straight_nets["right"], routes, wind, steps=700)
    log = {(round(t, 3), v): o for t, v, o in c.offset_log}
    pairs = [(lat, log[(round(t, 3), v)]) for t, v, lat in sumo_lat if (round(t, 3), v) in log]
    assert len(pairs) > 200
    got, want = np.array(pairs).T
    # SUMO after the step to t + dt shows the model's offset for t + dt (right-hand net: posLat = offset)
    np.testing.assert_allclose(got, want, atol=1e-9)
    assert want.min() < -0.5  # pushed to the right
    # only vehicles in the zone get a state; each is removed when it leaves; driver seeds from the ids
    assert sorted(d for _, _, d in fleet.added) == sorted(derive_seed(1, v) for v in ("v0", "v1"))
    assert len(fleet.removed) == 2 and not c.active_vehicle_ids
    # with the zone 500..1500 m long, each of the two vehicles passes once: 2 passages, ~2 vehicle-km
    exp = c.exposure_rows()
    assert sum(r["passages"] for r in exp) == 2
    assert sum(r["vehicle_km"] for r in exp) == pytest.approx(2.0, abs=0.01)


@pytest.mark.sumo
def test_plugin_left_hand_sign_and_protrusion_and_conflict(straight_nets, tmp_path):
    # left-hand net: lane 0 is the left (outer) lane, lane 1 the right one. Wind from the south pushes
    # an eastbound vehicle to its left: v0 on lane 1 protrudes into lane 0 where v1 runs alongside.
    routes = write_routes(tmp_path / "r.rou.xml", [dict(id="v0", depart=0, departLane=1, departSpeed=25),
                                                   dict(id="v1", depart=0, departLane=0, departSpeed=25)])
    wind = CallableWind(pulse(15.0, 0.0, 1000.0), direction_deg=180.0)
    c, fleet, sumo_lat = _run("libsumo", straight_nets["left"], routes, wind, steps=700, lefthand=True,
                              fleet=StubFleet(gain=0.1))
    v0 = [lat for t, v, lat in sumo_lat if v == "v0"]
    # glossary offset is positive to the left; SUMO's posLat in a left-hand net points right
    assert min(v0) < -0.8
    rows = c.events.rows
    prot = [r for r in rows if r["event_type"] == "protrusion" and r["vehicle_id"] == "v0"]
    assert prot and all(r["side"] == "left" and r["beyond"] == "lane" for r in prot)
    assert max(r["peak_excursion_m"] for r in prot) > 0.1
    conf = [r for r in rows if r["event_type"] == "conflict" and r["vehicle_id"] == "v0"]
    assert conf and conf[0]["other_vehicle"] == "v1"
    assert conf[0]["unmitigated_upper_bound"] is True  # fast mode
    # v0 and v1 are identical, side by side and pushed alike: both offsets are equal at every step, so their
    # centres stay one lane width (3.6 m) apart and the gap is 3.6 - 2 h, h = the outline's half-extent
    # W/2 cos(psi) + L/2 |sin(psi)| (events.outline_half_width_m). Without yaw that is 3.6 - 1.7 = 1.9 m; the
    # stub's yaw (offset rate / speed) is largest when v0 first protrudes, which gives the minimum
    # (measured 1.78 m at yaw 0.026 rad): farther than the 0.6 m near-miss gap, so a "proximity"
    off = {}
    for t_s, v, o in c.offset_log:
        off.setdefault(v, []).append((t_s, o))
    t0, y0 = np.array(off["v0"]).T
    t1, y1 = np.array(off["v1"]).T
    np.testing.assert_array_equal(t0, t1)
    np.testing.assert_allclose(y0, y1, atol=1e-12)
    yaw = np.diff(y0, prepend=0.0) / 0.1 / 27.78  # the stub's yaw; both at the net's limit (sigma 0)
    h = 0.5 * 1.7 * np.cos(yaw) + 0.5 * 4.5 * np.abs(np.sin(yaw))
    protruding = np.abs(y0) + h - 3.6 / 2 > 0.0
    assert protruding.any()
    expected_gap = float(np.min((3.6 - 2.0 * h)[protruding]))
    assert 3.6 - 1.7 - 4.5 * np.abs(yaw).max() < expected_gap < 3.6 - 1.7
    assert conf[0]["min_lateral_gap_m"] == pytest.approx(expected_gap, abs=1e-6)
    assert conf[0]["conflict_kind"] == "proximity"
    assert np.isinf(conf[0]["lateral_ttc_s"])  # the same lateral speed: never closing
    # v1 on the outer lane 0 pushed left protrudes onto the hard shoulder
    p1 = [r for r in rows if r["event_type"] == "protrusion" and r["vehicle_id"] == "v1"]
    assert all(r["beyond"] == "shoulder" for r in p1)


@pytest.mark.sumo
def test_no_wind_no_events_and_interactive_mode_restores_lane_change_mode(straight_nets, tmp_path):
    routes = write_routes(tmp_path / "r.rou.xml", [dict(id="v0", depart=0, departLane=1, departSpeed=25)])
    wind = CallableWind(pulse(0.0, 0.0, 1000.0), direction_deg=0.0)
    c, fleet, _ = _run("libsumo", straight_nets["right"], routes, wind, steps=400, mode="interactive")
    assert c.events.rows == []
    assert np.all(fleet.lateral_offset_m == 0.0)


@pytest.mark.sumo
def test_interactive_neighbour_reacts_fast_records_conflict_without_reaction(straight_nets, tmp_path):
    """v0 (lane 1) is pushed right towards v1 alongside on lane 0 (right-hand net: lane 0 is right); v1's
    class does not respond to the wind in the stand-in fleet, so only SUMO can move or slow it."""
    routes = tmp_path / "r.rou.xml"
    routes.write_text(
        '<routes><vType id="car" sigma="0" speedDev="0" length="4.5" width="1.7">'
        '<param key="crosswind.class" value="compact_car"/></vType>'
        '<vType id="stiff" sigma="0" speedDev="0" length="4.5" width="1.7">'
        '<param key="crosswind.class" value="stiff_stub"/></vType><route id="r" edges="e"/>'
        '<vehicle id="v0" type="car" route="r" depart="0" departLane="1" departPos="200" departSpeed="25"/>'
        '<vehicle id="v1" type="stiff" route="r" depart="0" departLane="0" departPos="197" departSpeed="25"/>'
        '</routes>')
    wind = CallableWind(pulse(15.0, 0.0, 1000.0), direction_deg=0.0)  # from the left of eastbound: pushes right

    def run(mode):
        import libsumo as t

        args = ["sumo", "-n", str(straight_nets["right"]), "-r", str(routes), "--step-length", "0.1",
                "--no-step-log", "--no-warnings", "--collision.action", "warn"]
        if mode == "interactive":
            args += ["--lateral-resolution", "0.8"]
        t.start(args)
        try:
            c = CrosswindCoupling(t, [CW], wind, [GustZone("EB_z0", "EB", 0.0, 2000.0)], fleet=StubFleet(gain=0.13, gain_by_class={"stiff_stub": 0.0}),
                                  mode=mode, lefthand=False, driver_factory=lambda cls, s: s)
            v1_lat, v1_speed = [], []
            for _ in range(300):
                t.simulationStep()
                c.step()
                if "v1" in t.vehicle.getIDList():
                    v1_lat.append(t.vehicle.getLateralLanePosition("v1"))
                    v1_speed.append(t.vehicle.getSpeed("v1"))
            c.finish()
            return c, np.array(v1_lat), np.array(v1_speed)
        finally:
            t.close()

    fast, lat_f, speed_f = run("fast")
    inter, lat_i, speed_i = run("interactive")
    conf_f = [r for r in fast.events.rows if r["event_type"] == "conflict" and r["vehicle_id"] == "v0"]
    assert conf_f and conf_f[0]["other_vehicle"] == "v1" and conf_f[0]["unmitigated_upper_bound"]
    # fast: SUMO's models never react: v1 neither slows (after it has accelerated to the limit from its
    # 25 m/s departure) nor moves
    assert speed_f[20:].min() > 27.78 - 1e-6 and np.abs(lat_f).max() < 1e-9
    # interactive: SUMO's sublane model sees v0's offset and v1 reacts: it brakes or moves away (v1 is in
    # the zone too, so the coupling re-places it each step: a reaction shows as braking, or as the 1 mm
    # nudge being taken further)
    assert speed_i[20:].min() < 27.78 - 0.5 or lat_i.min() < -0.1
    conf_i = [r for r in inter.events.rows if r["event_type"] == "conflict"]
    assert all(not r["unmitigated_upper_bound"] for r in conf_i)


@pytest.mark.sumo
@pytest.mark.parametrize("mode", ["fast", "interactive"])
def test_sumo_overtakes_inside_a_zone(straight_nets, tmp_path, mode):
    """SUMO's own lane changes go on in a zone: v0 overtakes a slow vehicle (speed gain)."""
    routes = tmp_path / "r.rou.xml"
    routes.write_text(
        '<routes><vType id="car" sigma="0" speedDev="0" length="4.5" width="1.7">'
        '<param key="crosswind.class" value="compact_car"/></vType>'
        '<vType id="slow" sigma="0" speedDev="0" length="4.5" width="1.7" maxSpeed="15">'
        '<param key="crosswind.class" value="compact_car"/></vType><route id="r" edges="e"/>'
        '<vehicle id="slow" type="slow" route="r" depart="0" departLane="0" departPos="150" departSpeed="15"/>'
        '<vehicle id="v0" type="car" route="r" depart="0" departLane="0" departPos="60" departSpeed="25"/>'
        '</routes>')
    import libsumo as t

    args = ["sumo", "-n", str(straight_nets["right"]), "-r", str(routes), "--step-length", "0.1", "--no-step-log",
            "--no-warnings", "--collision.action", "warn"]
    if mode == "interactive":
        args += ["--lateral-resolution", "0.8"]
    t.start(args)
    try:
        c = CrosswindCoupling(t, [CW], CallableWind(pulse(8.0, 0.0, 1000.0), direction_deg=0.0),
                              [GustZone("EB_z0", "EB", 0.0, 2000.0)], fleet=StubFleet(gain=0.02), mode=mode,
                              lefthand=False, driver_factory=lambda cls, s: s)
        lanes = []
        for _ in range(400):
            t.simulationStep()
            c.step()
            if "v0" in t.vehicle.getIDList():
                lanes.append(t.vehicle.getLaneIndex("v0"))
        ahead = t.vehicle.getLanePosition("v0") > t.vehicle.getLanePosition("slow")
    finally:
        t.close()
    assert 1 in lanes and ahead  # it changed to the left lane and passed
    assert c.lane_changes["sumo"] >= 1 and c.lane_changes["wind_crossings"] == 0


def test_policy_speed_limit_caps_and_restores_each_lanes_own_limit(straight_nets):
    """coupling.policy on a net whose lanes of one edge have different limits (a slower lane 1): a posted
    limit caps each lane at min(own, limit) and lifting it gives every lane back its own limit, not lane 0's.
    A recording stand-in for traci.lane/edge (the SUMO side is covered by test_coupling_policy_sumo.py)."""
    from crosswind_traci.coupling.policy import PolicyController
    from crosswind_traci.coupling.rules import Policy, SpeedLimit

    own = {"e_0": 33.33, "e_1": 22.22}  # 120 and 80 km/h
    speeds = dict(own)
    traci_stub = SimpleNamespace(
        lane=SimpleNamespace(getMaxSpeed=lambda lane: speeds[lane], setMaxSpeed=speeds.__setitem__),
        edge=SimpleNamespace(getLaneNumber=lambda e: 2))
    reading = {"mps": 0.0}
    wind = SimpleNamespace(anemometer_window_mps=lambda name, t, window_s: (reading["mps"], reading["mps"]))
    site = SimpleNamespace(anemometers=[SimpleNamespace(name="A1")], net_file=straight_nets["right"],
                           carriageways=[CW], carriageway=lambda name: CW)
    rules = (SpeedLimit(15.0, 12.0, 0.0, speed_kmh=100.0), SpeedLimit(20.0, 17.0, 0.0, speed_kmh=60.0))
    pc = PolicyController(traci_stub, Policy(anemometer="A1", lag_s=0.0, speed_limits=rules), site, wind,
                          [ZONE])
    assert pc.limit_edges == ["e"]
    reading["mps"] = 16.0  # 100 km/h: lane 0 capped, lane 1 (80 km/h) keeps its own, lower limit
    pc.step(10.0)
    assert speeds == pytest.approx({"e_0": 100 / 3.6, "e_1": 22.22})
    reading["mps"] = 21.0  # 60 km/h on both
    pc.step(20.0)
    assert speeds == pytest.approx({"e_0": 60 / 3.6, "e_1": 60 / 3.6})
    reading["mps"] = 5.0  # both lifted: each lane back to its own limit
    pc.step(30.0)
    assert [e["on"] for e in pc.log] == [True, True, False, False]
    assert speeds == own
