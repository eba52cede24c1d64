"""One car on the test track in Kito et al.'s condition: the coupled run equals simulate_vehicle.

Condition (the seed paper's Fig. 7): 90 km/h, a 15 m section of 22.5 m/s crosswind from
the left on the test straight, a vType with sigma = 0 and speedDev = 0 so SUMO holds the speed, a fixed
driver phase. The coupled offsets (after aligning the one-step lag) equal ``simulate_vehicle`` run with
the same 0.1 s wind sampling within 1 cm, and SUMO's ``getLateralLanePosition`` (and FCD ``posLat`` in
interactive mode) equal the coupled offsets (left-hand track: posLat = -offset).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest

pytestmark = pytest.mark.sumo

SPEED_MPS = 25.0  # 90 km/h
WIND_MPS = 22.5


@pytest.fixture(scope="module")
def track():
    from crosswind_traci.network import load_network_site, net_file

    return load_network_site("test_track"), net_file("test_track")


def _routes(path):
    from crosswind_traci.physics.classes import load_vehicle_class

    car = load_vehicle_class("compact_car")
    # departPos 0.3 m: keeps the wind sample points off the section's edges (at an edge, float rounding
    # of SUMO's positions and of the standalone run's decides which side a point falls on)
    path.write_text(
        f'<routes><vType id="car" sigma="0" speedDev="0" maxSpeed="{SPEED_MPS}" length="{car.length_m}" '
        f'width="{car.width_m}" height="{car.height_m}"><param key="crosswind.class" value="compact_car"/>'
        '</vType><route id="r" edges="TT_runin TT_test_straight TT_runout"/>'
        f'<vehicle id="kito" type="car" route="r" depart="0" departLane="0" departPos="0.3" '
        f'departSpeed="{SPEED_MPS}"/></routes>')
    return path


@pytest.mark.parametrize("mode", ["fast", "interactive"])
def test_kito_condition_equals_simulate_vehicle(track, tmp_path, mode):
    import libsumo

    from crosswind_traci.coupling.plugin import CrosswindCoupling
    from crosswind_traci.coupling.windsource import CallableWind
    from crosswind_traci.coupling.zones import GustZone
    from crosswind_traci.physics import simulate_vehicle
    from crosswind_traci.physics.driver import default_driver
    from crosswind_traci.wind import section

    site, net = track
    feature = next(f for f in site.features if f.kind == "wind_section")
    driver = replace(default_driver(), phase=0.25)  # fixed driver phase
    fcd = tmp_path / "fcd.xml"
    args = ["sumo", "-n", str(net), "-r", str(_routes(tmp_path / "kito.rou.xml")), "--step-length", "0.1",
            "--no-step-log", "--fcd-output", str(fcd), "--fcd-output.attributes", "pos,lane,posLat"]
    if mode == "interactive":
        args += ["--lateral-resolution", "0.8"]
    libsumo.start(args)
    try:
        # wind from the north: the eastbound car sees it from its left (90 deg)
        wind = CallableWind(section(WIND_MPS, feature.start_chainage_m, feature.length_m), direction_deg=0.0)
        coupling = CrosswindCoupling(libsumo, site, wind, [GustZone("kito", "forward", 1900.0, 2300.0)], mode=mode,
                                     driver_factory=lambda cls, seed: driver)
        coupling.enable_offset_log()
        sumo_lat, x0 = {}, None
        while libsumo.simulation.getMinExpectedNumber() > 0:
            libsumo.simulationStep()
            now = round(libsumo.simulation.getTime(), 1)
            if "kito" in coupling.active_vehicle_ids:
                sumo_lat[now] = libsumo.vehicle.getLateralLanePosition("kito")
            if x0 is None and "kito" in libsumo.vehicle.getIDList():
                chainage = float(site.carriageway("forward").edge_pos_to_chainage(
                    np.array([libsumo.vehicle.getRoadID("kito")]), np.array([libsumo.vehicle.getLanePosition("kito")]))[0])
            coupling.step()
            if x0 is None and "kito" in coupling.active_vehicle_ids:
                x0 = chainage  # the chainage at which the car entered the zone
    finally:
        libsumo.close()
    times = np.array([t for t, _, _ in coupling.offset_log])
    offsets = np.array([o for _, _, o in coupling.offset_log])
    n = offsets.size
    assert n > 100
    # standalone: the car starts at x = 0 where the coupled one entered the zone (chainage x0)
    ref = simulate_vehicle("compact_car", SPEED_MPS * 3.6, wind=section(WIND_MPS, feature.start_chainage_m - x0,
                                                                       feature.length_m),
                           duration_s=n * 0.1, driver=driver, dt_s=0.1, wind_angle_deg=90.0)
    expected = ref["lateral_offset_m"].to_numpy()[1:n + 1]  # offset k set after step k = row k + 1
    assert np.abs(expected).max() > 0.2  # the gust does move the car
    np.testing.assert_allclose(offsets, expected, atol=0.01)
    # SUMO shows them (left-hand track: posLat = -offset), one step later as documented
    lat = np.array([sumo_lat.get(round(t, 1), np.nan) for t in times[:-1]])
    np.testing.assert_allclose(lat, -offsets[:-1], atol=1e-9)
    if mode == "interactive":
        pos_lat = {round(float(ts.get("time")), 1): float(v.get("posLat"))
                   for ts in ET.parse(fcd).getroot().iter("timestep") for v in ts.iter("vehicle")
                   if v.get("id") == "kito" and v.get("posLat") is not None}
        # SUMO writes the FCD row of step t after the TraCI commands that follow step t (measured, SUMO
        # 1.28): its posLat at t is the offset set then, i.e. the model's offset for t + dt
        fcd_lat = np.array([pos_lat.get(round(t - 0.1, 1), np.nan) for t in times])
        assert np.isfinite(fcd_lat).all()
        np.testing.assert_allclose(fcd_lat, -offsets, atol=0.005 + 1e-9)  # FCD writes 2 decimals
