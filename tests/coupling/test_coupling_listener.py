"""The coupling as a traci.StepListener with libsumo and with the socket client (issue 11): it steps after
every simulationStep exactly as the plain loop does, and closing SUMO closes its events."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from types import SimpleNamespace

import pytest

from coupling_helpers import StubFleet, sumo_binary, write_routes
from crosswind_traci.coupling.listener import CrosswindListener, fcd_options
from crosswind_traci.coupling.plugin import CrosswindCoupling
from crosswind_traci.coupling.windsource import CallableWind
from crosswind_traci.coupling.zones import GustZone
from crosswind_traci.wind import pulse

pytestmark = pytest.mark.sumo

CW = SimpleNamespace(name="EB", edges=("e",), edge_start_chainage_m=(0.0,), edge_length_m=(2000.0,),
                     gap_edges=(), gap_length_m=(), length_m=2000.0)
ZONES = [GustZone("EB_z0", "EB", 500.0, 1500.0)]


def _module(backend):
    if backend == "libsumo":
        import libsumo as t
    else:
        import traci as t
    return t


def _args(backend, net, routes, extra=()):
    return [sumo_binary("sumo") if backend == "traci" else "sumo", "-n", str(net), "-r", str(routes),
            "--step-length", "0.1", "--no-step-log", "--no-warnings", "--collision.action", "warn", *extra]


def _wind():
    return CallableWind(pulse(15.0, 0.0, 1000.0), direction_deg=180.0)


@pytest.mark.parametrize("backend", ["libsumo", "traci"])
def test_listener_steps_as_the_loop_does_and_close_finishes(straight_nets, tmp_path, backend):
    t = _module(backend)
    routes = write_routes(tmp_path / "r.rou.xml", [dict(id="v0", depart=0, departLane=0, departSpeed=25),
                                                   dict(id="v1", depart=0, departLane=1, departSpeed=25)])
    fcd = tmp_path / "fcd.xml"
    # the plain loop
    t.start(_args(backend, straight_nets["right"], routes))
    try:
        loop = CrosswindCoupling(t, [CW], _wind(), ZONES, fleet=StubFleet(gain=0.1), driver_factory=lambda c, s: s)
        loop.enable_offset_log()
        for _ in range(450):
            t.simulationStep()
            loop.step()
        loop.finish()
    finally:
        t.close()
    # the listener, SUMO stepping it (and writing FCD with posLat)
    t.start(_args(backend, straight_nets["right"], routes, fcd_options(fcd)))
    listener = CrosswindListener(t, [CW], _wind(), ZONES, fleet=StubFleet(gain=0.1), driver_factory=lambda c, s: s)
    listener.coupling.enable_offset_log()
    listener_id = t.addStepListener(listener)
    try:
        for _ in range(450):
            t.simulationStep()
        assert listener.coupling.events.open_count() > 0  # a protrusion still open at 45 s
        # removing it cleans up (closes the open events); libsumo's close does not remove listeners (SUMO
        # 1.28: they would step on in the next simulation of the process), traci's does
        assert t.removeStepListener(listener_id)
    finally:
        t.close()
    assert listener.finished and listener.coupling.events.open_count() == 0
    assert listener.coupling.offset_log == loop.offset_log and len(loop.offset_log) > 100
    assert [r["event_type"] for r in listener.coupling.events.rows] == [r["event_type"] for r in loop.events.rows]
    lat = [float(v.get("posLat")) for v in ET.parse(fcd).getroot().iter("vehicle") if v.get("id") == "v0"]
    assert max(lat) > 0.5  # the offsets (pushed left) in SUMO's FCD
