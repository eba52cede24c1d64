"""Real libsumo runs of the perturbation keys on the test track (U10 = 25 m/s, 60 s, ~2 s per run):
``physics.aero_coefficient_scale = 0`` removes every wind-induced event, ``demand.vehicle_mix`` changes
the classes SUMO inserts."""
from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci.coupling.run import run_scenario
from crosswind_traci.coupling.scenario import load_scenario

TRACK = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"
RUN = dict(end_s=60.0, wind_speed_mps=25.0)


def _run(out, **sections):
    raw = tomllib.loads((TRACK / "scenario.toml").read_text())
    for section, table in sections.items():
        raw.setdefault(section, {}).update(table)
    res = run_scenario(load_scenario(raw, base_dir=TRACK), out, **RUN)
    assert res.complete
    return res, pd.read_parquet(Path(out) / "events.parquet"), pd.read_parquet(Path(out) / "exposure.parquet")


@pytest.fixture(scope="module")
def base_run(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("base"))


@pytest.mark.sumo
def test_zero_aero_scale_gives_no_events(base_run, tmp_path):
    res0, events0, exposure0 = base_run
    assert len(events0) > 0  # the same run with the wind's loads protrudes (the test can fail)
    res, events, exposure = _run(tmp_path, physics={"aero_coefficient_scale": 0.0})
    assert len(events) == 0
    assert res.info["scenario"]["aero_coefficient_scale"] == 0.0
    # same traffic (the scale is not in any seed): the same vehicles pass the zones
    assert exposure["passages"].sum() == exposure0["passages"].sum() > 0


@pytest.mark.sumo
def test_vehicle_mix_changes_the_inserted_classes(base_run, tmp_path):
    _, _, exposure0 = base_run
    assert "compact_car" in set(exposure0["vehicle_class"])  # the level's own mix: 70 % cars
    res, _, exposure = _run(tmp_path, demand={"vehicle_mix": {"coach": 0.5, "light_van": 0.5}})
    classes = exposure.groupby("vehicle_class")["passages"].sum()
    assert set(classes.index) == {"coach", "light_van"} and classes.min() > 0
    assert res.info["counts"]["departed"] > 0
    assert res.info["scenario"]["vehicle_mix"] == {"coach": 0.5, "light_van": 0.5}
    assert ".mix-" in res.info["scenario"]["route_files"][0]
