"""Barrier placement: layouts -> site features (validated), cost and per-km arithmetic, the subset search,
and one real end-to-end comparison on common random numbers."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.network import load_network_site, site_file
from crosswind_traci.network.site import load_site
from crosswind_traci.studies import barriers as B
from crosswind_traci.studies.barriers.report import _plot_where
from crosswind_traci.sweep.engine import run_sweep
from crosswind_traci.sweep.spec import parse_sweep


@pytest.fixture(scope="module")
def site():
    return load_network_site("expressway")


def _layout(segments, name="test"):
    return B.parse_layout({"name": name, "segment": segments}, 0, file="layouts.toml")


def test_candidate_layout_becomes_one_barrier_feature_of_the_candidates_length(site):
    cand = site.barrier_candidates[0]
    lay = _layout([{"candidate": cand.name, "porosity": 0.3}])
    tables = B.layout_features(site, lay)
    assert len(tables) == 1 and tables[0]["kind"] == "barrier" and tables[0]["carriageway"] == cand.carriageway
    assert tables[0]["length_m"] == pytest.approx(cand.length_m, abs=1e-2)
    new = B.layout_site(site, lay, file="layouts.toml")
    barriers = [f for f in new.features if f.kind == "barrier"]
    # "replace": the site's own (valley) barriers are gone, the layout's one is there with its porosity
    assert len(barriers) == 1 and barriers[0].porosity == pytest.approx(0.3)
    assert barriers[0].shelter_factor == pytest.approx(0.45)  # site model: 0.15 + porosity
    kept = B.layout_site(site, lay, site_barriers="keep")
    assert sum(f.kind == "barrier" for f in kept.features) == 1 + sum(f.kind == "barrier" for f in site.features)


def test_written_layout_site_loads_with_the_layouts_barriers(site, tmp_path):
    lay = _layout([{"exposure": ["bridge_deck"], "porosity": 0.35}])
    path, tables = B.write_layout_site(site_file("expressway"), site, lay, tmp_path / "x.site.toml")
    loaded = load_site(path)
    got = sorted((f.carriageway, round(f.length_m)) for f in loaded.features if f.kind == "barrier")
    assert got == sorted((t["carriageway"], round(t["length_m"])) for t in tables)
    assert B.barrier_length_m(tables) == pytest.approx(2 * 1400.0, abs=5.0)  # the 1.4 km deck, both ways


def test_gaps_at_towers_and_tapered_ends(site):
    gaps = B.layout_features(site, _layout([{"exposure": ["bridge_deck"], "gaps_at": "bridge_tower"}]))
    full = B.layout_features(site, _layout([{"exposure": ["bridge_deck"]}]))
    towers = [f for f in site.features if f.kind == "bridge_tower"]
    assert len(gaps) == len(full) + len(towers)  # each tower cuts one barrier in two
    removed = B.barrier_length_m(full) - B.barrier_length_m(gaps)
    assert removed == pytest.approx(sum(f.end_chainage_m - f.start_chainage_m for f in towers), abs=0.1)
    for t in gaps:  # no barrier over a tower's affected stretch
        for f in towers:
            if f.carriageway == t["carriageway"]:
                assert t["chainage_m"] + t["length_m"] <= f.start_chainage_m + 1e-6 or t["chainage_m"] >= f.end_chainage_m - 1e-6
    taper = B.layout_features(site, _layout([{"exposure": ["bridge_deck"], "taper_m": 100.0, "taper_porosity": 0.6}]))
    assert len(taper) == 3 * len(full)
    ends = [t for t in taper if t["name"].endswith(("taperA", "taperB"))]
    assert all(t["porosity"] == 0.6 and t["length_m"] == pytest.approx(100.0) for t in ends)
    assert B.barrier_length_m(taper) == pytest.approx(B.barrier_length_m(full), abs=0.01)


def test_porosity_outside_0_1_is_refused_naming_file_and_field(site):
    with pytest.raises(ConfigError) as err:
        _layout([{"candidate": "bridge_main_EB", "porosity": 1.5}], name="bad")
    text = str(err.value)
    assert "layouts.toml" in text and "layout[0] (bad).segment[0].porosity" in text and "1.5" in text
    with pytest.raises(ConfigError, match=r"segment\[0\].taper_porosity"):
        _layout([{"candidate": "bridge_main_EB", "taper_m": 50.0, "taper_porosity": -0.1}])


def test_overlapping_barriers_are_refused_by_the_site_api(site):
    cw = site.carriageway("EB")
    lay = _layout([{"carriageway": "EB", "chainage_m": [9300.0, 9800.0]},
                   {"carriageway": "EB", "chainage_m": [9700.0, 10200.0]}], name="overlap")
    assert cw.length_m > 10200.0
    with pytest.raises(ConfigError) as err:
        B.layout_site(site, lay, file="layouts.toml")
    assert "layouts.toml" in str(err.value) and "layout[0] (overlap)" in str(err.value) and "chainage_m" in str(err.value)


def test_unknown_candidate_and_bad_locators_are_refused(site):
    with pytest.raises(ConfigError, match=r"segment\[0\].candidate"):
        B.layout_features(site, _layout([{"candidate": "no_such_candidate"}]), file="layouts.toml")
    with pytest.raises(ConfigError, match="exactly one of"):
        _layout([{"candidate": "bridge_main_EB", "exposure": ["bridge_deck"]}])
    with pytest.raises(ConfigError, match=r"segment\[0\].carriageway"):
        _layout([{"chainage_m": [0.0, 100.0]}])


def test_shipped_study_file_parses_and_every_layout_is_valid(site, tmp_path):
    study = B.load_study(Path(__file__).resolve().parents[2] / "analysis" / "sweeps" / "barriers.toml")
    names = [lay.name for lay in study.layouts]
    for required in ("none", "full_length", "exposed_features", "bridge_gaps_at_towers", "bridge_tapered"):
        assert required in names
    site2, files, tables = B.prepare_layouts(study, tmp_path)
    assert B.ALL_CANDIDATES in files and tables["none"] == []
    assert B.barrier_length_m(tables["full_length"]) > B.barrier_length_m(tables["exposed_features"]) > 0


def test_layout_runs_keep_their_ids_when_the_results_folder_moves(tmp_path):
    """The sweep's run ids and seeds hash each layout site file's content, not its path (results in another
    folder resume instead of re-running); the layouts are distinct runs."""
    study = B.load_study(Path(__file__).resolve().parents[2] / "analysis" / "sweeps" / "barriers.toml")
    specs = []
    for folder in ("here", "there/deeper"):
        _, files, _ = B.prepare_layouts(study, tmp_path / folder)
        specs.append(parse_sweep(B.sweep_table(study, files), file="<barriers>"))
    a, b = specs
    assert [(r.run_id, r.seed) for r in a.runs] == [(r.run_id, r.seed) for r in b.runs]
    points = len(files) * len(study.wind_speed_mps) * len(study.wind_direction_deg) * study.replicates
    assert len({r.run_id for r in a.runs}) == len(a.runs) == points
    assert a.runs[0].parameters["barrier_layout"] != b.runs[0].parameters["barrier_layout"]


# ------------------------------------------------------------------ arithmetic on hand tables
def test_cost_and_per_km_arithmetic_on_a_hand_table():
    counts = pd.DataFrame([
        {"layout": "none", "barrier_m": 0.0, "hours": 2.0, "vehicle_km": 1000.0, "protrusion_count": 100, "conflict_count": 20},
        {"layout": "A", "barrier_m": 1000.0, "hours": 2.0, "vehicle_km": 1000.0, "protrusion_count": 60, "conflict_count": 10},
        {"layout": "B", "barrier_m": 500.0, "hours": 2.0, "vehicle_km": 1000.0, "protrusion_count": 110, "conflict_count": 24},
    ])
    out = B.layout_effects(counts, cost_per_m=2000.0, life_years=30, discount_rate=0.04).set_index("layout")
    assert out.loc["none", "protrusion_per_h"] == 50.0 and out.loc["A", "protrusion_per_h"] == 30.0
    assert out.loc["A", "protrusion_avoided_per_h"] == 20.0
    assert out.loc["A", "protrusion_avoided_per_h_per_km"] == 20.0  # 20 per hour over 1 km
    assert out.loc["B", "conflict_avoided_per_h_per_km"] == pytest.approx(-4.0)  # 12 - 10 = -2 per h over 0.5 km
    assert out.loc["A", "protrusion_per_mvkm"] == pytest.approx(60_000.0)
    assert out.loc["A", "capital_cost"] == 2_000_000.0 and out.loc["B", "capital_cost"] == 1_000_000.0
    # conflicts: 10/h -> 5/h, 5 avoided per hour: 2e6 / 5
    assert out.loc["A", "capital_per_conflict_avoided_per_h"] == pytest.approx(400_000.0)
    assert math.isnan(out.loc["B", "capital_per_conflict_avoided_per_h"])  # nothing avoided
    crf = 0.04 / (1 - 1.04 ** -30)
    assert crf == pytest.approx(0.05783, abs=1e-5)
    assert out.loc["A", "annual_cost"] == pytest.approx(2e6 * crf)
    # the conservative interval of the avoided rate contains the difference and is wider than either interval
    lo, hi = out.loc["A", "protrusion_avoided_per_h_lo"], out.loc["A", "protrusion_avoided_per_h_hi"]
    assert lo < 20.0 < hi
    assert hi - lo > out.loc["A", "protrusion_per_h_hi"] - out.loc["A", "protrusion_per_h_lo"]


def test_candidate_effects_count_events_inside_each_stretch(site):
    c = site.barrier_candidates[0]
    mid = 0.5 * (c.start_chainage_m + c.end_chainage_m)
    ev = pd.DataFrame({"layout": ["none", "none", "none", "all_candidates", "none"],
                       "event_type": ["protrusion", "protrusion", "conflict", "protrusion", "protrusion"],
                       "direction": [c.carriageway] * 4 + ["XX"],
                       "chainage_m": [mid, mid + 1, mid, mid, mid]})
    out = B.candidate_effects(ev, site, hours_none=0.5, hours_all=0.5).set_index("candidate")
    assert out.loc[c.name, "protrusion_without"] == 2 and out.loc[c.name, "protrusion_with"] == 1
    assert out.loc[c.name, "protrusion_avoided_per_h"] == pytest.approx(2.0)  # (2 - 1) / 0.5 h
    assert out.loc[c.name, "conflict_avoided_per_h"] == pytest.approx(2.0)


def test_short_and_long_candidates_are_charged_with_the_drift_past_their_ends():
    """A barrier's own drift: vehicles trimmed to its shelter drift where the full wind returns, just past its
    end, until their drivers re-trim. Counting only the stretch credits a short barrier with avoided events
    that reappear behind it; charging the re-trim length past the end does not."""
    from types import SimpleNamespace

    def cand(name, a, b):
        return SimpleNamespace(name=name, carriageway="EB", start_chainage_m=a, end_chainage_m=b, length_m=b - a)

    short, long_ = cand("short", 1000.0, 1100.0), cand("long", 3000.0, 5000.0)
    site = SimpleNamespace(barrier_candidates=(short, long_))
    rows = []
    # without barriers: one protrusion every 50 m along the whole road
    rows += [("none", x) for x in np.arange(0.0, 7000.0, 50.0)]
    # with both built: none inside the stretches, elsewhere as before, plus 6 drift protrusions 100-300 m past
    # each end (inside the re-trim length of 417 m at 100 km/h, T_i = 5 s)
    rows += [("all_candidates", x) for x in np.arange(0.0, 7000.0, 50.0)
             if not (1000.0 <= x <= 1100.0 or 3000.0 <= x <= 5000.0)]
    rows += [("all_candidates", x) for end in (1100.0, 5000.0) for x in np.linspace(1.0, 200.0, 6) + end + 100.0]
    ev = pd.DataFrame([{"layout": lay, "event_type": "protrusion", "direction": "EB", "chainage_m": x,
                        "vehicle_class": "compact_car"} for lay, x in rows])
    out = B.candidate_effects(ev, site, hours_none=1.0, hours_all=1.0, event_types=("protrusion",)).set_index("candidate")
    retrim = B.retrim_length_m("compact_car")
    assert retrim == pytest.approx(3 * 5.0 * 100 / 3.6)
    assert out.loc["short", "downstream_m"] == pytest.approx(retrim)
    # inside only: the short barrier "avoids" its 3 events; charged with its drift it adds 3 (6 drift events)
    assert out.loc["short", "protrusion_inside_without"] - out.loc["short", "protrusion_inside_with"] == 3
    assert out.loc["short", "protrusion_avoided_per_h"] == pytest.approx(3 - 6)
    # the long barrier keeps most of its benefit: 41 inside, 6 drift events past its end
    assert out.loc["long", "protrusion_avoided_per_h"] == pytest.approx(41 - 6)
    assert out.loc["long", "protrusion_avoided_per_h"] > 0 > out.loc["short", "protrusion_avoided_per_h"]
    # each event is charged once: an event past the short barrier but beyond the long one's start belongs to it
    near = pd.DataFrame([{"layout": "all_candidates", "event_type": "protrusion", "direction": "EB",
                          "chainage_m": 3010.0, "vehicle_class": "light_van"}])  # van: 833 m, still the long one's
    two = B.candidate_effects(near, SimpleNamespace(barrier_candidates=(cand("a", 2500.0, 2900.0), long_)), 1.0, 1.0,
                              event_types=("protrusion",)).set_index("candidate")
    assert two.loc["a", "protrusion_with"] == 0 and two.loc["long", "protrusion_with"] == 1


# ------------------------------------------------------------------ the search
def test_exhaustive_search_finds_the_known_optimum_that_greedy_misses():
    items = pd.DataFrame({"candidate": ["A", "B", "C", "D"], "length_m": [600.0, 500.0, 500.0, 300.0],
                          "avoided": [7.0, 5.0, 5.0, -1.0], "other": [0.0, 1.0, 0.0, 9.0]})
    best = B.best_subset(items, 1000.0, "avoided", tie_break="other", method="exhaustive")
    assert best["candidates"] == ["B", "C"] and best["value"] == 10.0 and best["length_m"] == 1000.0
    greedy = B.best_subset(items, 1000.0, "avoided", method="greedy")
    assert greedy["candidates"] == ["A"] and greedy["value"] == 7.0  # A has the best ratio, then nothing fits
    assert "D" not in B.best_subset(items, 5000.0, "avoided")["candidates"]  # a harmful candidate is never built
    assert B.best_subset(items, 100.0, "avoided")["candidates"] == []


def test_search_breaks_ties_by_the_second_event_then_by_length():
    items = pd.DataFrame({"candidate": ["A", "B", "C"], "length_m": [400.0, 400.0, 300.0],
                          "avoided": [3.0, 3.0, 3.0], "other": [1.0, 2.0, 2.0]})
    best = B.best_subset(items, 450.0, "avoided", tie_break="other")
    assert best["candidates"] == ["C"]  # B and C tie on both events; C is shorter


# ------------------------------------------------------------------ one real end-to-end comparison
@pytest.mark.sumo
def test_full_barrier_does_not_increase_protrusions_on_common_random_numbers(tmp_path, monkeypatch):
    study = B.parse_study({"study": {"wind_speed_mps": 22.0, "wind_direction_deg": 0.0, "end_s": 330.0},
                           "layout": [{"name": "none"},
                                      {"name": "full_length", "segment": [{"exposure": list(B.EXPOSED_KINDS)}]}]},
                          file="e2e.toml")
    monkeypatch.chdir(tmp_path)  # a relative output folder, as `--out results/...` gives
    site, files, tables = B.prepare_layouts(study, "layouts_out", include_candidates=False)
    spec = parse_sweep(B.sweep_table(study, files), file="e2e")
    assert len({r.seed for r in spec.runs}) == 1  # both layouts on the same seed (common random numbers)
    result = run_sweep(spec, tmp_path / "sweep", workers=2, progress=False)
    assert result.report["complete"], result.report
    runs, events, exposure = B.load_results(tmp_path / "sweep", files)
    counts = B.count_table(runs, events, exposure, {k: B.barrier_length_m(v) for k, v in tables.items()}).set_index("layout")
    assert counts.loc["none", "protrusion_count"] > 20  # enough wind for the comparison to mean something
    assert counts.loc["full_length", "protrusion_count"] <= counts.loc["none", "protrusion_count"]
    # same traffic: the exposure differs only through the zones, not the demand
    assert counts.loc["full_length", "hours"] == counts.loc["none", "hours"] > 0
    # where: the profile along the road holds every protrusion once, in the bin of its start
    where = B.protrusions_by_chainage(events)
    per_layout = where.groupby("layout")["protrusions"].sum()
    assert per_layout["none"] == counts.loc["none", "protrusion_count"]
    assert per_layout["full_length"] == counts.loc["full_length", "protrusion_count"]
    assert (where["chainage_bin_m"] % B.WHERE_BIN_M == 0).all()
    fig = _plot_where(where, tables)
    assert len(fig.axes) == where["direction"].nunique()
