"""End-to-end runs of the default scenario on the expressway (real libsumo, pinned SUMO options).

Short runs to stay in budget: a 240 s warm-up (cached per network + demand + seed), then 40 s counted
at U10 = 25 m/s (the issue's condition) with peak demand. Checked: protrusions at exposed features and
none inside tunnels; behind a full barrier a protrusion rate reduced at least as much as its shelter
factor; none with zero wind; identical event tables for the same seeds, different ones for another seed;
nothing lost; exposure adds up to SUMO's driven distance in the zones; a closure strands nobody; a SUMO
error mid-run leaves partial outputs and ``complete: false``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from coupling_helpers import expressway_scenario

from crosswind_traci.errors import ConfigError, SimulationError

pytestmark = pytest.mark.sumo

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"
WARMUP_S = 240.0
COUNTED_S = 40.0


def _scenario(**changes) -> dict:
    """The shipped default scenario as a dict with absolute paths, shortened for tests."""
    raw = expressway_scenario(WARMUP_S, WARMUP_S + COUNTED_S)
    raw["wind"]["speed_mps"] = 25.0
    for key, value in changes.items():
        section, field = key.split("__")
        raw.setdefault(section, {})[field] = value
    return raw


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The module's runs, each made once; the warm states are cached in a temporary folder."""
    import os

    from crosswind_traci.coupling.run import run_scenario

    cache = tmp_path_factory.mktemp("warm")
    old = os.environ.get("CROSSWIND_CACHE_DIR")
    os.environ["CROSSWIND_CACHE_DIR"] = str(cache)
    made = {}

    def get(name, **kw):
        if name not in made:
            out = tmp_path_factory.mktemp(name)
            scenario = kw.pop("scenario", None) or _scenario()
            made[name] = run_scenario(scenario, out, **kw)
        return made[name]

    yield get
    if old is None:
        os.environ.pop("CROSSWIND_CACHE_DIR", None)
    else:
        os.environ["CROSSWIND_CACHE_DIR"] = old


def _events(res) -> pd.DataFrame:
    return pd.read_parquet(res.out_dir / "events.parquet")


def _tunnel_intervals(site):
    return [(f.carriageway, f.chainage_m, f.chainage_m + f.length_m) for f in site.features
            if f.kind == "tunnel_entrance"]


def test_protrusions_at_exposed_features_none_in_tunnels(runs):
    from crosswind_traci.network.site import load_site

    res = runs("u25")
    assert res.complete
    ev = _events(res)
    prot = ev[ev["event_type"] == "protrusion"]
    assert len(prot) > 0
    assert set(prot["feature_kind"]) - {"open_road"}, "no protrusion at any site feature"
    assert (ev["feature_kind"] != "tunnel").all()
    site = load_site(NETS / "expressway" / "expressway.site.toml")
    for cw, a, b in _tunnel_intervals(site):
        inside = (prot["direction"] == cw) & (prot["chainage_m"] > a + 1.0) & (prot["chainage_m"] < b - 1.0)
        assert not inside.any()
    # fast mode: every conflict says it is an unmitigated upper bound, and so do the files
    conf = ev[ev["event_type"] == "conflict"]
    assert conf["unmitigated_upper_bound"].all()
    assert 'unmitigatedUpperBound="true"' in (res.out_dir / "conflicts.xml").read_text()
    info = json.loads((res.out_dir / "run.json").read_text())
    assert any("upper bound" in n for n in info["notes"])
    assert info["complete"] is True and info["sumo_args"][info["sumo_args"].index("--step-length") + 1] == "0.1"


#: the slowest re-trim of the class drivers [s] (light_van: trim_time_constant_s = 10 s; the others 5 s)
SLOWEST_TRIM_S = 10.0


def _site_with_plain_barrier(tmp_path) -> tuple[Path, dict]:
    """The expressway's site file plus one long barrier along the open plain of WB (chainage 200-2300, the
    2.4 km before the interchange): the valley barriers are 300 m long, shorter than the drivers' re-trim
    after the barrier's own drop in wind, so they have no settled stretch to measure."""
    text = (NETS / "expressway" / "expressway.site.toml").read_text()
    text = text.replace('network = "expressway.net.xml"',
                        f'network = "{(NETS / "expressway" / "expressway.net.xml").as_posix()}"')
    barrier = {"name": "barrier_plain_WB", "carriageway": "WB", "edge": "WB_plain_east", "pos_m": 200.0,
               "length_m": 2100.0}
    text += "\n[[feature]]\nkind = \"barrier\"\n" + "".join(
        f"{k} = {v!r}\n".replace("'", '"') for k, v in barrier.items())
    path = tmp_path / "expressway_plain_barrier.site.toml"
    path.write_text(text)
    return path, barrier


def test_barrier_reduces_protrusions_at_least_by_its_shelter_factor(runs, tmp_path_factory):
    """Behind a full barrier the protrusion rate drops at least as much as its shelter factor implies.

    The same road with and without a long barrier (same seeds: in fast mode SUMO's traffic is the same in
    both runs, so the exposure is too). The barrier's shelter factor 0.5 halves the wind behind it, and
    protrusions grow faster than linearly with the wind, so their number there must drop at least to
    shelter x the unsheltered number. "Behind the full barrier" is its full-shelter stretch minus a
    settling length at its start: a vehicle trimmed to the open-road wind meets the barrier's drop in side
    force as a reverse gust and drifts upwind until its driver has re-trimmed (the held counter-steer
    decays with the trim integral: 3 time constants of the slowest class driver, 95 %, at the speed
    limit). Those end effects are real and are the barrier studies' business (they count every event);
    tests/physics/test_physics_barrier_lull.py checks them on the model.
    """
    from crosswind_traci.network.site import load_site

    site_file, spec = _site_with_plain_barrier(tmp_path_factory.mktemp("plain_barrier"))
    barrier = next(f for f in load_site(site_file).features if f.name == spec["name"])
    raw = _scenario()
    raw["network"]["site_file"] = str(site_file)
    with_b = _events(runs("u25_plain_barrier", scenario=raw))
    without = _events(runs("u25"))  # the default site: nothing on the plain
    settle_m = 3.0 * SLOWEST_TRIM_S * 100.0 / 3.6
    a = barrier.chainage_m + barrier.recovery_length_m + settle_m
    b = barrier.chainage_m + barrier.length_m - barrier.recovery_length_m
    assert b - a > 1000.0, "the settled stretch must be long enough to hold a sample of protrusions"

    def behind(ev):
        prot = ev[(ev["event_type"] == "protrusion") & (ev["direction"] == barrier.carriageway)]
        return int(((prot["chainage_m"] >= a) & (prot["chainage_m"] <= b)).sum())

    n_with, n_without = behind(with_b), behind(without)
    assert n_without >= 10, "the unsheltered stretch must protrude for the comparison to mean anything"
    assert n_with <= barrier.shelter_factor * n_without, (n_with, n_without)


def test_same_seeds_identical_events_other_seed_different(runs):
    a = _events(runs("u25"))
    b = _events(runs("u25_again"))
    pd.testing.assert_frame_equal(a.drop(columns="run_id"), b.drop(columns="run_id"))
    c = _events(runs("u25_seed43", seed=43))
    assert len(c) > 0
    merged = a.drop(columns="run_id").reset_index(drop=True)
    other = c.drop(columns="run_id").reset_index(drop=True)
    assert not merged.equals(other)


def test_no_wind_no_events(runs):
    res = runs("calm", wind_speed_mps=0.0)
    assert res.complete
    assert len(_events(res)) == 0
    assert res.info["zones"] == []  # the local gust never reaches the activation speed


def test_nothing_lost_and_exposure_adds_up(runs):
    res = runs("u25")
    c = res.info["counts"]
    assert c["teleports"] == 0 and c["collisions"] == 0
    # SUMO's own lane changes go on inside the zones (they are re-referenced, not frozen)
    assert res.info["coupling"]["lane_changes_in_zones"]["sumo"] > 0
    assert c["loaded_at_start"] + c["departed"] == c["arrived"] + c["running_at_end"] + c.get("diverted_removed", 0)
    ex = pd.read_parquet(res.out_dir / "exposure.parquet")
    # the zones hold most of the road: vehicle-km per counted second ~ vehicles in zones x speed
    km = ex["vehicle_km"].sum()
    zone_steps = res.info["coupling"]["zone_vehicle_steps"]
    assert km > 0 and ex["passages"].sum() > 0
    # every zone vehicle-step moves a vehicle 0.1 s x its speed (20-35 m/s in free flow): km within that
    assert 0.1 * 15.0 * zone_steps / 1000 < km < 0.1 * 45.0 * zone_steps / 1000


def test_closure_strands_nobody(runs):
    raw = _scenario()
    raw["policy"] = {"averaging_s": 60.0, "lag_s": 10.0,
                     "closure": {"threshold_mps": 20.0, "release_mps": 18.0, "min_duration_s": 1800.0,
                                 "detour_length_m": 15000.0, "detour_delay_s": 900.0}}
    res = runs("closure", scenario=raw)
    c = res.info["counts"]
    pc = res.info["policy_counts"]
    assert res.info["policy_log"][0]["rule"] == "closure" and res.info["policy_log"][0]["on"]
    assert pc["diverted"] > 0 and pc["diverted_by_entry"].get("insertion", 0) > 0
    assert c["loaded_at_start"] + c["departed"] == c["arrived"] + c["running_at_end"] + c["diverted_removed"]
    assert c["teleports"] == 0  # nobody waits on a closed lane (a stranded vehicle would jam and teleport)
    assert c["pending_insertions_at_end"] == 0


def test_sumo_error_mid_run_flushes_partial_outputs(runs, tmp_path, monkeypatch):
    from crosswind_traci.coupling.plugin import CrosswindCoupling
    from crosswind_traci.coupling.run import run_scenario

    step = CrosswindCoupling.step

    def failing_step(self):  # a SUMO-side error (an unknown vehicle) 5 s into the counted part
        step(self)
        if self.traci.simulation.getTime() >= WARMUP_S + 5.0:
            self.traci.vehicle.getSpeed("crosswind-no-such-vehicle")

    monkeypatch.setattr(CrosswindCoupling, "step", failing_step)
    with pytest.raises(SimulationError):
        run_scenario(_scenario(), tmp_path)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["complete"] is False and "error" in info
    assert (tmp_path / "events.parquet").is_file() and (tmp_path / "conflicts.xml").is_file()


def test_bad_input_stops_before_sumo_starts(tmp_path):
    from crosswind_traci.coupling.run import run_scenario

    raw = _scenario()
    raw["network"]["net_file"] = str(tmp_path / "missing.net.xml")
    with pytest.raises(ConfigError, match="network.net_file"):
        run_scenario(raw, tmp_path / "a")
    raw = _scenario(wind__speed_mps=-1.0)
    with pytest.raises(ConfigError, match="wind.speed_mps"):
        run_scenario(raw, tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
