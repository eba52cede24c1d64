"""The coupling's hot path: what its speed-ups rely on, and the plugin contract.

- The lane lists of a zone edge, concatenated in lane order, are SUMO's edge list (same vehicles, same
  order): the coupling polls lanes to get each vehicle's lane index with the list (SUMO 1.28.0 behaviour,
  pinned here in both modes while the coupling moves vehicles sideways).
- A user's own subscriptions (a vehicle variable subscription and an edge context subscription) keep
  delivering while the coupling runs; the coupling adds no subscription of its own.
- Summing the exposure rows in batches gives the per-step sums (to rounding).
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import traci.constants as tc

from crosswind_traci.coupling import exposure as exposure_module
from crosswind_traci.coupling.plugin import CrosswindCoupling
from crosswind_traci.coupling.windsource import CallableWind
from crosswind_traci.coupling.zones import GustZone
from coupling_helpers import StubFleet, write_routes

CW = SimpleNamespace(name="EB", edges=("e",), edge_start_chainage_m=(0.0,), edge_length_m=(2000.0,),
                     gap_edges=(), gap_length_m=(), length_m=2000.0)
ZONE = GustZone("EB_z0", "EB", 300.0, 1700.0)
WIND = CallableWind(lambda x, t: np.full(np.shape(x), 14.0), direction_deg=0.0, mean_mps=0.0, gust_mps=14.0)


def _routes(tmp_path):
    vehicles = [dict(id=f"v{i}", depart=f"{0.8 * i:.1f}", departLane=str(i % 2), departSpeed="max")
                for i in range(40)]
    return write_routes(tmp_path / "r.rou.xml", vehicles)


def _start(t, net, routes, mode):
    args = ["sumo", "-n", str(net), "-r", str(routes), "--step-length", "0.1", "--no-step-log",
            "--no-warnings", "--collision.action", "warn"]
    if mode == "interactive":
        args += ["--lateral-resolution", "0.8"]
    t.start(args)


@pytest.mark.sumo
@pytest.mark.parametrize("mode", ["fast", "interactive"])
def test_lane_lists_are_the_edge_list_and_user_subscriptions_keep_working(straight_nets, tmp_path, mode):
    import libsumo as t

    _start(t, straight_nets["right"], _routes(tmp_path), mode)
    try:
        c = CrosswindCoupling(t, [CW], WIND, [ZONE], fleet=StubFleet(gain=0.1), mode=mode, run_seed=3,
                              lefthand=False, driver_factory=lambda cls, s: s)
        t.edge.subscribeContext("e", tc.CMD_GET_VEHICLE_VARIABLE, 0.0, [tc.VAR_SPEED])
        subscribed = None
        compared = in_zone_steps = context_steps = vehicle_steps = 0
        for _ in range(600):
            t.simulationStep()
            c.step()
            ids = list(t.edge.getLastStepVehicleIDs("e"))
            if subscribed is None and ids:
                subscribed = ids[0]
                t.vehicle.subscribe(subscribed, [tc.VAR_LANEPOSITION, tc.VAR_SPEED])
            by_lane = [v for k in range(t.edge.getLaneNumber("e")) for v in t.lane.getLastStepVehicleIDs(f"e_{k}")]
            assert by_lane == ids
            compared += bool(ids)
            in_zone_steps += bool(c.active_vehicle_ids)
            ctx = t.edge.getContextSubscriptionResults("e")
            # the coupling subscribes to nothing: the only subscriptions are the user's
            assert set(t.vehicle.getAllSubscriptionResults()) <= {subscribed}
            assert set(t.edge.getAllContextSubscriptionResults()) <= {"e"}
            assert not t.lane.getAllContextSubscriptionResults() and not t.vehicle.getAllContextSubscriptionResults()
            if ctx:  # the user's context subscription still delivers the edge's vehicles and their speeds
                # (SUMO collects it before inserting the step's new vehicles: a subset of the edge list)
                assert set(ctx) <= set(ids)
                for v, values in ctx.items():
                    assert values[tc.VAR_SPEED] == pytest.approx(t.vehicle.getSpeed(v))
                context_steps += 1
            if subscribed is not None and subscribed in ids:
                res = t.vehicle.getSubscriptionResults(subscribed)
                assert res[tc.VAR_LANEPOSITION] == pytest.approx(t.vehicle.getLanePosition(subscribed))
                assert res[tc.VAR_SPEED] == pytest.approx(t.vehicle.getSpeed(subscribed))
                vehicle_steps += 1
        c.finish()
        assert compared > 300 and in_zone_steps > 200 and context_steps > 300 and vehicle_steps > 100
        # the coupling moved vehicles (the comparison ran with offsets applied)
        assert c.timings.zone_vehicle_steps > 1000
    finally:
        t.close()


@pytest.mark.sumo
def test_batched_exposure_equals_per_step_sums(straight_nets, tmp_path, monkeypatch):
    import libsumo as t

    routes = _routes(tmp_path)
    tables = []
    for flush_rows in (1, exposure_module.EXPOSURE_FLUSH_ROWS):
        monkeypatch.setattr(exposure_module, "EXPOSURE_FLUSH_ROWS", flush_rows)
        _start(t, straight_nets["right"], routes, "fast")
        try:
            c = CrosswindCoupling(t, [CW], WIND, [ZONE], fleet=StubFleet(gain=0.1), mode="fast", run_seed=3,
                                  lefthand=False, driver_factory=lambda cls, s: s)
            for _ in range(500):
                t.simulationStep()
                c.step()
            c.finish()
            tables.append(c.exposure_rows())
        finally:
            t.close()
    per_step, batched = tables
    assert len(per_step) == len(batched) > 0
    total = 0.0
    for a, b in zip(per_step, batched):
        labels = [k for k in a if k not in ("vehicle_km", "anemometer_mean_mps")]  # no anemometer here: NaN
        assert [a[k] for k in labels] == [b[k] for k in labels]
        assert np.isnan(a["anemometer_mean_mps"]) and np.isnan(b["anemometer_mean_mps"])
        assert b["vehicle_km"] == pytest.approx(a["vehicle_km"], rel=1e-12)
        total += a["vehicle_km"]
    assert total > 0.5  # 40 vehicles, part of the 1.4 km zone each


def test_field_wind_caches_equal_the_field_in_a_changing_storm():
    """FieldWind's cached anemometer reading and its local-mean key (what lets the coupling keep its
    tables) follow a storm whose U10 and direction change: equal to the field's own values at every time,
    and the key changes exactly when the local mean does."""
    from crosswind_traci.coupling.windsource import FieldWind
    from crosswind_traci.network import load_network_site
    from crosswind_traci.wind.field import WindField
    from crosswind_traci.wind.storm import StormSeries

    site = load_network_site("expressway")
    storm = StormSeries((300.0, 900.0, 1500.0), (18.0, 24.0, 24.0), (350.0, 10.0, 10.0))
    field = WindField(site, storm=storm, seed=1, duration_s=60.0, turbulence=False)
    wind = FieldWind(field, site)
    name = wind.anemometer_name
    x = np.arange(0.0, 3000.0, 50.0)
    h = np.full(x.shape, 1.5)
    previous = None
    changes = 0
    for t in np.arange(0.0, 2400.0, 30.0):
        assert wind.anemometer_reading(t) == float(field.anemometer_mean_mps(name, t))
        key = wind.local_mean_key(t)
        mean = field.local_mean_mps(site.carriageways[0].name, x, h, t)
        if previous is not None:
            same_key = key == previous[0]
            assert same_key == bool(np.array_equal(mean, previous[1]))
            changes += not same_key
        previous = (key, mean)
    assert changes >= 10  # the storm changes between 300 s and 900 s, holds after 900 s
