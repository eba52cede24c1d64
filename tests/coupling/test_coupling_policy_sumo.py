"""Speed limits and bans by crosswind class acting inside SUMO (real libsumo, the expressway default scenario).

One shortened run of ``sumo_nets/expressway/scenario.toml`` (warm-up 240 s, cached in a temporary
``CROSSWIND_CACHE_DIR``; 120 s counted, peak demand, fast mode) with a ``[policy]`` as the scenario file
documents it: the ``bridge_midspan`` anemometer, a 10 s mean read 5 s late, a speed limit (on at 18 m/s,
off below 15 m/s, 80 km/h, at least 15 s) and a ban of the high-sided light classes (on at 25 m/s, off below
22 m/s, at least 600 s, i.e. for the rest of the run).

The scenario's wind is steady, so the run is given (``run_scenario(wind=...)``) the site's wind field with
a storm instead: U10 10 m/s, up to 25 m/s between 245 and 252 s, down to 8 m/s between 275 and 282 s (a
test device: the mast reads ~1.14 U10, so the reading crosses every threshold on the way up and the
limit's release on the way down, within a short run).

What the run does inside SUMO is watched by the policy controller itself: the fixture swaps in a subclass
of :class:`~crosswind_traci.coupling.policy.PolicyController` that, after each ``step``, records the
vehicles (road, position, speed, speedFactor), the lanes' maximum speeds and the reading, once a second.
It only reads; the run's behaviour is the shipped controller's.
"""
from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from coupling_helpers import expressway_scenario

pytestmark = pytest.mark.sumo

WARMUP_S = 240.0
END_S = 360.0
ANEMOMETER = "bridge_midspan"
AVERAGING_S, LAG_S = 10.0, 5.0
LIMIT = {"threshold_mps": 18.0, "release_mps": 15.0, "speed_kmh": 80.0, "min_duration_s": 15.0}
BANNED = ("box_truck_empty", "light_van", "coach")
BAN = {"threshold_mps": 25.0, "release_mps": 22.0, "classes": list(BANNED), "min_duration_s": 600.0}
#: the storm (window centres [s], U10 [m/s]); the direction stays from the north (across the road)
STORM_T_S = (0.0, 245.0, 252.0, 275.0, 282.0)
STORM_U10_MPS = (10.0, 10.0, 25.0, 25.0, 8.0)
#: time a vehicle needs to come down to the posted speed: the largest excess is 100 -> 80 km/h at the
#: largest speedFactor of the demand (1.3): 7.2 m/s, at the vTypes' decel of >= 4 m/s2: 1.8 s
SLOW_DOWN_S = 3.0


def _scenario() -> dict:
    raw = expressway_scenario(WARMUP_S, END_S)  # jam teleports live: a vehicle stranded behind a ban would show
    raw["policy"] = {"anemometer": ANEMOMETER, "averaging_s": AVERAGING_S, "lag_s": LAG_S,
                     "speed_limit": [dict(LIMIT)], "ban": [dict(BAN)]}
    return raw


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The run, once, with what the observing controller saw."""
    import crosswind_traci.coupling.policy as policy_module
    import crosswind_traci.coupling.run as run_module
    from crosswind_traci.coupling.run import run_scenario
    from crosswind_traci.coupling.scenario import load_scenario
    from crosswind_traci.coupling.windsource import FieldWind
    from crosswind_traci.network.site import load_site
    from crosswind_traci.wind.field import WindField
    from crosswind_traci.wind.storm import StormSeries

    seen: dict = {}

    class ObservingController(policy_module.PolicyController):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            seen["controller"] = self
            self.watch_edges = list(self.limit_edges) + ["EB_off_ramp", "WB_off_ramp", "EB_on_ramp", "WB_on_ramp"]
            self.departed, self.arrived, self.samples, self.lanes, self.readings = [], [], [], [], []

        def step(self, t_s):
            t = self.traci
            # the class before the controller may remove a vehicle that departed in this step
            departed = [(v, self._class_of(v)) for v in t.simulation.getDepartedIDList()]
            super().step(t_s)
            self.departed += [(t_s, v, c) for v, c in departed]
            self.arrived += [(t_s, v) for v in t.simulation.getArrivedIDList()]
            if int(round(t_s * 10)) % 10:
                return
            self.readings.append((t_s, self.reading_mps(t_s), *[r.active for r in self.rules.values()]))
            self.lanes.append((t_s, {e: t.lane.getMaxSpeed(f"{e}_0") for e in self.watch_edges}))
            veh = t.vehicle
            for v in veh.getIDList():
                cls = self._class_of(v)
                route_end = veh.getRoute(v)[-1] if cls in BANNED else ""
                self.samples.append((t_s, v, cls, veh.getRoadID(v), veh.getLanePosition(v), veh.getSpeed(v),
                                     veh.getSpeedFactor(v), route_end))

    raw = _scenario()
    scenario = load_scenario(raw)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    storm = StormSeries(STORM_T_S, STORM_U10_MPS, (0.0,) * len(STORM_T_S), "test storm")
    field = WindField(site, storm=storm, turbulence_intensity=scenario.wind.turbulence_intensity,
                      seed=scenario.wind_seed, duration_s=END_S - WARMUP_S + 1.0)
    wind = FieldWind(field, site, anemometer=ANEMOMETER)
    mp = pytest.MonkeyPatch()
    mp.setenv("CROSSWIND_CACHE_DIR", str(tmp_path_factory.mktemp("warm")))
    mp.setattr(run_module, "PolicyController", ObservingController)
    out = tmp_path_factory.mktemp("policy_run")
    try:
        res = run_scenario(scenario, out, wind=wind)
    finally:
        mp.undo()
    c = seen["controller"]
    samples = pd.DataFrame(c.samples, columns=["t", "vid", "cls", "edge", "pos_m", "speed_mps", "speed_factor",
                                               "route_end"])
    # chainage along the carriageway, for the vehicles on it
    start = {e: (cw.name, a) for cw in site.carriageways for e, a in zip(cw.edges, cw.edge_start_chainage_m)}
    samples["cw"] = samples["edge"].map(lambda e: start.get(e, (None, 0.0))[0])
    samples["chainage_m"] = samples["edge"].map(lambda e: start.get(e, (None, math.nan))[1]) + samples["pos_m"]
    readings = pd.DataFrame(c.readings, columns=["t", "reading_mps", *c.rules])
    log = res.info["policy_log"]
    return SimpleNamespace(
        res=res, info=json.loads((out / "run.json").read_text()), controller=c, site=site, field=field,
        samples=samples, readings=readings, lanes=c.lanes,
        departed=pd.DataFrame(c.departed, columns=["t", "vid", "cls"]),
        arrived=pd.DataFrame(c.arrived, columns=["t", "vid"]),
        events=pd.read_parquet(out / "events.parquet"), exposure=pd.read_parquet(out / "exposure.parquet"),
        switches={(e["rule"], e["on"]): e["time_s"] for e in log}, log=log)


# ---------------------------------------------------------------------------------------------- speed limit
def test_speed_limit_switches_on_the_lagged_mean_and_releases_as_configured(run):
    r, rd = run.readings, run.readings.set_index("t")
    t_on, t_off = run.switches[("speed_limit[0]", True)], run.switches[("speed_limit[0]", False)]
    # the reading is the mast's mean over [t - lag - averaging, t - lag] of the run's wind field
    for t in (t_on, t_off, 300.0):
        mean, _ = run.field.anemometer_reading(ANEMOMETER, math.floor(t) - LAG_S, window_s=AVERAGING_S)
        assert rd.loc[t, "reading_mps"] == pytest.approx(mean, rel=1e-9)
    # on: in the first second in which the reading reaches the threshold
    before = r[r["t"] < t_on]
    assert (before["reading_mps"] < LIMIT["threshold_mps"]).all() and not before["speed_limit[0]"].any()
    assert rd.loc[t_on, "reading_mps"] >= LIMIT["threshold_mps"] and rd.loc[t_on, "speed_limit[0]"]
    # the storm rises at 245 s; the 10 s mean 5 s late crosses 18 m/s ~13 s later
    assert 250.0 < t_on < 265.0
    # hysteresis: between release and threshold the limit stays on
    on = r[(r["t"] >= t_on) & (r["t"] < t_off)]
    assert on["speed_limit[0]"].all()
    assert ((on["reading_mps"] < LIMIT["threshold_mps"]) & (on["reading_mps"] >= LIMIT["release_mps"])).any()
    # off: in the first second with the reading below release once the minimum duration has passed
    may_release = on[on["t"] - t_on >= LIMIT["min_duration_s"]]
    assert (may_release["reading_mps"] >= LIMIT["release_mps"]).all()
    assert rd.loc[t_off, "reading_mps"] < LIMIT["release_mps"] and t_off - t_on >= LIMIT["min_duration_s"]
    assert not r[r["t"] >= t_off]["speed_limit[0]"].any()
    # the ban's minimum duration (600 s) holds it beyond its release level to the end of the run
    last = r.iloc[-1]
    assert last["reading_mps"] < BAN["release_mps"] and last["ban[0]"]
    assert run.info["policy_counts"]["rules_active_at_end"] == ["ban[0]"]


def test_speed_limit_posted_on_zone_sections_and_upstream_and_lifted(run):
    c = run.controller
    limit = LIMIT["speed_kmh"] / 3.6
    t_on, t_off = run.switches[("speed_limit[0]", True)], run.switches[("speed_limit[0]", False)]
    original = dict(run.lanes[0][1])
    assert all(v > limit + 1.0 for e, v in original.items() if e in c.limit_edges)
    for t, speeds in run.lanes:
        for e, v in speeds.items():
            posted = e in c.limit_edges and t_on <= t < t_off
            assert v == pytest.approx(limit if posted else original[e]), (t, e)
    # every zone edge is limited, and so is the road upstream of each zone's start (the sign is posted
    # before the exposed section): at least 100 m, more than the 50 m a car needs from 36 to 29 m/s
    assert c.zone_edges <= set(c.limit_edges)
    for z in run.res.info["zones"]:
        if z["start_chainage_m"] <= 0.0:
            continue  # a zone from the carriageway's start: vehicles are inserted under the limit
        cw = run.site.carriageway(z["carriageway"])
        k = next(k for k, a in enumerate(cw.edge_start_chainage_m)
                 if a <= z["start_chainage_m"] < a + cw.edge_length_m[k])
        j = k  # the limited stretch that leads into the zone: back from the edge the zone starts on
        while j > 0 and cw.edges[j - 1] in c.limit_edges:
            j -= 1
        assert cw.edges[k] in c.limit_edges
        assert cw.edge_start_chainage_m[j] <= z["start_chainage_m"] - 100.0, z


def test_speed_limit_holds_vehicles_at_the_posted_speed(run):
    """Vehicles on limited edges drive at or below the posted speed times their own speedFactor (SUMO's
    per-vehicle deviation from a limit) once they have had time to slow down, and faster after it is lifted."""
    c, s = run.controller, run.samples
    limit = LIMIT["speed_kmh"] / 3.6
    t_on, t_off = run.switches[("speed_limit[0]", True)], run.switches[("speed_limit[0]", False)]
    on_limited = s[s["edge"].isin(c.limit_edges)].copy()
    on_limited["over"] = on_limited["speed_mps"] / (limit * on_limited["speed_factor"])
    before = on_limited[on_limited["t"] < t_on]
    held = on_limited[(on_limited["t"] >= t_on + SLOW_DOWN_S) & (on_limited["t"] < t_off)]
    after = on_limited[on_limited["t"] >= t_off + 10.0]
    # without the limit most vehicles drive faster than 80 km/h x speedFactor (the test can fail)
    assert (before["over"] > 1.0).mean() > 0.5
    assert len(held) > 5000 and held["vid"].nunique() > 400
    assert held["over"].max() <= 1.0 + 1e-6, held.loc[held["over"].idxmax()].to_dict()
    # and they drive at the limit, not stopped: the free-flowing majority within 10 % of it
    assert (held["over"] > 0.9).mean() > 0.5
    # vehicles reaching a zone's start (a zone past a tunnel: the limit posted upstream) already comply
    starts = [(z["carriageway"], z["start_chainage_m"]) for z in run.res.info["zones"] if z["start_chainage_m"] > 0]
    at_start = np.zeros(len(held), bool)
    for cw, x0 in starts:
        at_start |= ((held["cw"] == cw) & (held["chainage_m"] >= x0) & (held["chainage_m"] < x0 + 100.0)).to_numpy()
    assert at_start.sum() >= 20 and held[at_start]["over"].max() <= 1.0 + 1e-6
    # lifted: back above 80 km/h x speedFactor
    assert (after["over"] > 1.0).mean() > 0.5


# ------------------------------------------------------------------------------------------------------ ban
def test_ban_diverts_banned_classes_at_the_entry_points_and_strands_nobody(run):
    c, s, dep = run.controller, run.samples, run.departed
    t_on = run.switches[("ban[0]", True)]
    assert ("ban[0]", False) not in run.switches
    banned_dep = dep[dep["cls"].isin(BANNED)]
    other_dep = dep[~dep["cls"].isin(BANNED)]
    # (a) insertion: every banned vehicle departing while the ban is on is removed at once (every route
    # of the demand touches a zone) and never seen again; those before the ban drive
    during = banned_dep[banned_dep["t"] >= t_on]
    assert len(during) >= 5
    assert all(c.diverted.get(v, {}).get("where") == "insertion" for v in during["vid"])
    assert not set(during["vid"]) & set(s["vid"])
    before_ban = banned_dep[banned_dep["t"] < t_on]["vid"]
    assert len(before_ban) > 0 and not any(c.diverted.get(v, {}).get("where") == "insertion" for v in before_ban)
    # other classes keep being inserted and driving
    others_during = other_dep[other_dep["t"] >= t_on]
    assert len(others_during) > 50 and not set(others_during["vid"]) & set(c.diverted)
    sampled_after = others_during[others_during["t"] < s["t"].max()]
    assert np.isin(sampled_after["vid"], s["vid"]).mean() > 0.95

    # (b) nobody new: after the switch, the banned vehicles on the road are those already on it
    banned = s[s["cls"].isin(BANNED)]
    present = set(banned[banned["t"] == t_on]["vid"])
    assert len(present) >= 30
    assert set(banned[banned["t"] >= t_on]["vid"]) <= present

    # (c) the interchange: banned vehicles reaching a diverge edge are sent down the off-ramp, and
    # none of them is seen on the carriageway beyond it; none on a diverge edge still heads on
    road = {e for cw in run.site.carriageways for e in cw.edges}
    at_ic = {v: d for v, d in c.diverted.items() if d["where"].startswith("interchange")}
    assert len(at_ic) >= 3
    for v, d in at_ic.items():
        edge = d["where"].split(":")[1]
        later = banned[(banned["vid"] == v) & (banned["t"] > d["time_s"])]
        assert set(later["route_end"]) <= {c.diverge[edge]}, (v, set(later["route_end"]))
        assert set(later["edge"]) & road <= {edge}, (v, set(later["edge"]))
        # down its own off-ramp to the ramp's exit, not across the interchange to the far side
        left_by = {e for e in later["edge"] if not e.startswith(":")} - road
        assert left_by <= {edge.split("_")[0] + "_off_ramp", c.diverge[edge]}, (v, left_by)
    exits = {"local_north_out", "local_south_out"}
    on_diverge = banned[banned["edge"].isin(list(c.diverge)) & (banned["t"] >= t_on)]
    assert len(on_diverge) > 0 and on_diverge["route_end"].isin(exits).all(), on_diverge.drop_duplicates("vid")

    # (d) nobody stranded: every banned vehicle on the road keeps moving, none stands anywhere for long
    # (a yield at a local junction is traffic); each one on the road at the switch has arrived or is still
    # driving at the end; no teleports (a waiting vehicle would jam and teleport)
    during_ban = banned[banned["t"] >= t_on]
    assert during_ban[during_ban["edge"].isin(list(road))]["speed_mps"].min() > 2.0
    standing = during_ban[during_ban["speed_mps"] < 0.1].groupby("vid").size()
    assert (standing <= 10).all(), standing
    arrived = set(run.arrived["vid"])
    last = banned[banned["t"] == banned["t"].max()]
    assert present <= arrived | set(last["vid"])
    assert run.info["counts"]["teleports"] == 0


def test_ban_empties_the_entry_zone_and_shows_in_the_outputs(run):
    """Outputs: run.json's log and counts, events only of vehicles already past an entry point at the switch,
    and in the entry zone EB_z0 (fed only by insertion) the banned classes' exposure limited to the vehicles
    that entered it before the switch, while the other classes keep entering."""
    c, s, dep = run.controller, run.samples, run.departed
    t_on = run.switches[("ban[0]", True)]
    t_lim = run.switches[("speed_limit[0]", True)]
    # run.json
    log = [e for e in run.info["policy_log"] if e["rule"] == "ban[0]"]
    assert len(log) == 1 and log[0]["on"] and log[0]["reading_mps"] >= BAN["threshold_mps"]
    assert t_lim < t_on  # the storm's rising reading passes the limit's threshold first
    pc = run.info["policy_counts"]
    assert pc["diverted"] == len(c.diverted) and pc["diverted_by_entry"]["insertion"] >= 5
    assert pc["diverted_by_entry"]["interchange"] >= 3
    assert {d["vehicle_class"] for d in c.diverted.values()} <= set(BANNED)
    # a ban without a [policy.closure] records the scenario's default detour (10 km, 600 s), not 0
    assert pc["detour_vehicle_km"] == pytest.approx(10.0 * pc["diverted"])
    assert pc["detour_delay_vehicle_h"] == pytest.approx(600.0 / 3600.0 * pc["diverted"])

    # events: banned-class events come only from vehicles on the road before the switch
    arr = run.arrived
    before = set(dep[dep["t"] < t_on]["vid"]) | set(s[s["t"] < t_on]["vid"]) | set(arr[arr["t"] < t_on]["vid"])
    ev = run.events[run.events["vehicle_class"].isin(BANNED)]
    assert len(ev) > 0 and set(ev["vehicle_id"]) <= before

    # the entry zone EB_z0 = EB_approach_west (chainage 0-800, fed by insertion only)
    zone = next(z for z in run.res.info["zones"] if z["name"] == "EB_z0")
    assert zone["start_chainage_m"] == 0.0 and zone["end_chainage_m"] <= 800.0 + 1.0
    in_z0 = s[(s["edge"] == "EB_approach_west") & (s["chainage_m"] <= zone["end_chainage_m"])]
    banned_z0 = in_z0[in_z0["cls"].isin(BANNED)]
    # the banned vehicles in it at the switch drive out, and nobody of their class follows
    n_t = banned_z0.groupby("t").size().reindex(sorted(s["t"].unique()), fill_value=0)
    assert n_t.loc[t_on] >= 1
    cleared_at = n_t[(n_t.index > t_on) & (n_t == 0)].index.min()
    assert cleared_at < t_on + 60.0 and (n_t[n_t.index >= cleared_at] == 0).all()
    assert not (ev[(ev["zone"] == "EB_z0")]["start_time_s"] > cleared_at).any()
    # exposure: one passage per vehicle through the zone, all of them before the switch for the banned
    ex = run.exposure[run.exposure["zone"] == "EB_z0"]
    ex_banned = ex[ex["vehicle_class"].isin(BANNED)]
    ex_other = ex[~ex["vehicle_class"].isin(BANNED)]
    assert ex_banned["passages"].sum() == banned_z0["vid"].nunique() >= 1
    assert ex_banned["vehicle_km"].sum() <= ex_banned["passages"].sum() * (zone["end_chainage_m"] / 1000.0) + 1e-9
    others_z0 = in_z0[~in_z0["cls"].isin(BANNED)]
    assert ex_other["passages"].sum() == others_z0["vid"].nunique()
    # the other classes keep entering: more of their passages after the switch than before it
    first_seen = others_z0.groupby("vid")["t"].min()
    assert (first_seen > t_on).sum() > (first_seen <= t_on).sum() > 0
    # per passage the banned classes' share of EB_z0 falls far below their share of the traffic
    share_demand = s[s["t"] == s["t"].min()]["cls"].isin(BANNED).mean()
    share_exposure = ex_banned["passages"].sum() / ex["passages"].sum()
    assert share_exposure < 0.6 * share_demand, (share_exposure, share_demand)


def test_nothing_lost_under_the_policy(run):
    k = run.info["counts"]
    assert run.info["complete"] is True
    assert k["loaded_at_start"] + k["departed"] == k["arrived"] + k["running_at_end"] + k["diverted_removed"]
    assert k["diverted_removed"] == run.info["policy_counts"]["diverted_by_entry"]["insertion"]
    assert k["teleports"] == 0 and k["collisions"] == 0 and k["pending_insertions_at_end"] == 0
