"""The coupling's events and zone exits on real libsumo (the shipped test track, left-hand, two 3.6 m lanes;
issue 9 items 4 and 8; docs/glossary.md, Events):

- a vehicle that leaves its gust zone keeps the offset it has: SUMO's posLat is continuous across the exit
  step (no snap to the lane centre), and it is handed back to SUMO only once back at the lane centre;
- at an extreme wind the vehicles have incidents (lift-off, sideslip, road departure): each incident vehicle
  is taken out (no event of it starts or ends after its incident, it is removed from SUMO), and no
  excursion exceeds the road width beyond its marking.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytestmark = pytest.mark.sumo

SPEED_MPS = 25.0  # 90 km/h


@pytest.fixture(scope="module")
def track():
    from crosswind_traci.network import load_network_site, net_file

    return load_network_site("test_track"), net_file("test_track")


def _vtype(cls: str) -> str:
    from crosswind_traci.physics.classes import load_vehicle_class

    v = load_vehicle_class(cls)
    return (f'<vType id="{cls}" sigma="0" speedDev="0" maxSpeed="{SPEED_MPS}" length="{v.length_m}" '
            f'width="{v.width_m}" height="{v.height_m}"><param key="crosswind.class" value="{cls}"/></vType>')


def _run(site, net, tmp_path, vehicles, wind, zones, watch=()):
    """Run SUMO with the coupling; returns the coupling and each watched vehicle's posLat per step."""
    import libsumo

    from crosswind_traci.coupling.plugin import CrosswindCoupling

    classes = sorted({c for _, c, _, _ in vehicles})
    vehicles = sorted(vehicles, key=lambda v: v[2])   # SUMO ignores vehicles out of departure order
    routes = tmp_path / "r.rou.xml"
    routes.write_text("<routes>" + "".join(_vtype(c) for c in classes)
                      + '<route id="r" edges="TT_runin TT_test_straight TT_runout"/>'
                      + "".join(f'<vehicle id="{v}" type="{c}" route="r" depart="{d}" departLane="{lane}" '
                                f'departSpeed="{SPEED_MPS}"/>' for v, c, d, lane in vehicles) + "</routes>")
    libsumo.start(["sumo", "-n", str(net), "-r", str(routes), "--step-length", "0.1", "--no-step-log",
                   "--collision.action", "warn"])
    lat = {v: {} for v in watch}
    try:
        coupling = CrosswindCoupling(libsumo, site, wind, zones, run_seed=3)
        coupling.enable_offset_log()
        while libsumo.simulation.getMinExpectedNumber() > 0:
            libsumo.simulationStep()
            t = round(libsumo.simulation.getTime(), 1)
            present = set(libsumo.vehicle.getIDList())
            for v in watch:
                if v in present:
                    lat[v][t] = (libsumo.vehicle.getLateralLanePosition(v),
                                 libsumo.vehicle.getLanePosition(v) + (2000.0 if libsumo.vehicle.getRoadID(v)
                                                                       == "TT_test_straight" else 0.0))
            coupling.step()
        coupling.finish()
    finally:
        libsumo.close()
    return coupling, lat


def test_no_snap_at_a_zone_exit_posLat_continuous_and_handed_back_at_the_lane_centre(track, tmp_path):
    from crosswind_traci.coupling.windsource import CallableWind
    from crosswind_traci.coupling.zones import GustZone
    from crosswind_traci.wind import section

    site, net = track
    # a wind that starts 100 m before the zone's end and blows on 400 m past it (a zone drawn shorter than
    # the wind, the worst case for a snap): at the exit the car is still deviating
    wind = CallableWind(section(20.0, 1400.0, 500.0), direction_deg=0.0)
    zone = GustZone("z", "forward", 900.0, 1500.0)
    coupling, lat = _run(site, net, tmp_path, [("car", "compact_car", 0, 0), ("van", "light_van", 4, 1)], wind,
                         [zone], watch=("car", "van"))
    for v in ("car", "van"):
        times = sorted(lat[v])
        pos = np.array([lat[v][t][1] for t in times])
        y = np.array([lat[v][t][0] for t in times])
        exit_k = int(np.argmax(pos >= 1500.0))
        assert 0 < exit_k < len(times) - 1
        # the step-to-step change of SUMO's posLat never exceeds what the dynamics moves in 0.1 s (the van's
        # ~1 m/s lateral speed; a snap from its ~2 m deviation would be 20 times that)
        jumps = np.abs(np.diff(y))
        assert jumps.max() < 0.15, (v, jumps.max())
        # at the exit the vehicle deviates, and keeps deviating after it (the old hand-back put it on the
        # lane centre in one step)
        assert abs(y[exit_k - 1]) > 0.1 and abs(y[exit_k + 1]) > 0.1, (v, y[exit_k - 1:exit_k + 2])
        assert abs(y[exit_k + 1] - y[exit_k - 1]) < 0.2
    # both simulated past the zone until they settled at the lane centre (or the track ended)
    assert coupling.handbacks["forced"] == 0
    last = {}
    for t, v, o in coupling.offset_log:
        last[v] = (t, o)
    for v, (t, o) in last.items():
        assert abs(o) <= 0.02 or t > 2600.0 / SPEED_MPS, (v, t, o)
    assert coupling.handbacks["decayed"] >= 1


def test_incident_vehicles_leave_and_excursions_never_exceed_the_road_width(track, tmp_path):
    import pandas as pd

    from crosswind_traci.coupling.events import INCIDENT_TYPES, WARNING_TYPES
    from crosswind_traci.coupling.outline import DEFAULT_MEDIAN_SIDE_WIDTH_M, DEFAULT_SHOULDER_WIDTH_M
    from crosswind_traci.coupling.windsource import CallableWind
    from crosswind_traci.coupling.zones import GustZone
    from crosswind_traci.wind import section

    site, net = track
    # 70 m/s over 1 km, far beyond any trim (U10 72 once gave a 162.9 m "protrusion")
    wind = CallableWind(section(70.0, 1200.0, 1000.0), direction_deg=0.0)
    vehicles = [(f"{c}{k}", c, 3 * k + i, k % 2) for i, c in enumerate(
        ("compact_car", "light_van", "box_truck_empty", "coach")) for k in range(3)]
    coupling, _ = _run(site, net, tmp_path, vehicles, wind, [GustZone("z", "forward", 1000.0, 2300.0)])
    ev = pd.DataFrame(coupling.events.rows)
    assert len(ev) > 0
    incidents = ev[ev["event_type"].isin(INCIDENT_TYPES)]
    assert len(incidents) >= 4 and sum(coupling.incidents.values()) == len(incidents)
    assert incidents["vehicle_id"].is_unique                      # once per vehicle
    assert set(incidents["vehicle_id"]) <= set(coupling.removed_vehicles) | {None}
    assert {"lift_off", "road_departure"} & set(incidents["event_type"])
    for _, inc in incidents.iterrows():
        later = ev[(ev["vehicle_id"] == inc["vehicle_id"]) & ~ev["event_type"].isin(INCIDENT_TYPES)]
        # its other events end at the incident at the latest; none starts after it
        assert (later["start_time_s"] <= inc["end_time_s"] + 1e-9).all()
        assert (later["end_time_s"] <= inc["end_time_s"] + 1e-9).all()
        if inc["event_type"] in ("lift_off", "sideslip"):
            assert inc["end_time_s"] - inc["start_time_s"] == pytest.approx(0.5, abs=0.11)   # the 0.5-s hold
    assert set(ev["event_type"]) <= set(INCIDENT_TYPES) | set(WARNING_TYPES) | {"protrusion", "conflict"}
    # the excursion is capped by the road width beyond the marking: the shoulder, the median strip, or the
    # other lane plus the strip beyond it (two 3.6 m lanes)
    cap = {"shoulder": DEFAULT_SHOULDER_WIDTH_M, "median": DEFAULT_MEDIAN_SIDE_WIDTH_M,
           "lane": 3.6 + max(DEFAULT_SHOULDER_WIDTH_M, DEFAULT_MEDIAN_SIDE_WIDTH_M)}
    prot = ev[ev["event_type"].isin(["protrusion", "road_departure"])]
    assert len(prot) > 0
    assert (prot["peak_excursion_m"] <= prot["beyond"].map(cap) + 1e-9).all(), prot["peak_excursion_m"].max()
    assert prot["peak_excursion_m"].max() <= 2 * 3.6 + DEFAULT_SHOULDER_WIDTH_M
